"""Results of the optimal-control tasks: statuses, the collocation trajectory, the result.

An :class:`OptimizationResult` is ``success`` only when Ipopt converged *and*
the re-simulation of its optimum (:mod:`launchopt.ocp.verify`) clears every
constraint within the stated tolerance. An infeasible problem is a result
with ``success=False``, never an exception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from ..obstacles import ClearanceRequirement
from ..settings import Task
from ..trajectory import Trajectory, _Derived
from .plan import PilotPlan
from .schedule import BurnerSchedule
from .verify import Verification

__all__ = ["Task", "OptimizationStatus", "status_from_ipopt", "CollocationTrajectory", "OptimizationResult"]


class OptimizationStatus(str, Enum):
    """Outcome of an optimisation, Ipopt's raw status folded into a few cases."""

    SUCCESS = "success"  #: Ipopt converged and the re-simulation clears everything
    ACCEPTABLE = "acceptable"  #: Ipopt stopped at its "acceptable" tolerances; re-simulation clears everything
    INFEASIBLE = "infeasible"  #: no decision meets the constraints (Ipopt's verdict or the diagnosis)
    ITERATION_LIMIT = "iteration_limit"  #: Ipopt ran out of iterations or time (max_iter, max_wall_time, max_cpu_time)
    RESTORATION_FAILED = "restoration_failed"  #: Ipopt's feasibility restoration failed
    INVALID_NUMBER = "invalid_number"  #: NaN or inf in the functions or the solution
    SOLVER_ERROR = "solver_error"  #: any other failure of Ipopt
    VERIFICATION_FAILED = "verification_failed"  #: Ipopt converged but the re-simulation violates a constraint
    NOT_REACHED = "not_reached"  #: an obstacle is not reached within the longest flight; the ground-only answer is given

    @property
    def is_success(self) -> bool:
        return self in (OptimizationStatus.SUCCESS, OptimizationStatus.ACCEPTABLE)


_IPOPT_STATUS = {
    "Solve_Succeeded": OptimizationStatus.SUCCESS,
    "Solved_To_Acceptable_Level": OptimizationStatus.ACCEPTABLE,
    "Infeasible_Problem_Detected": OptimizationStatus.INFEASIBLE,
    "Maximum_Iterations_Exceeded": OptimizationStatus.ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": OptimizationStatus.ITERATION_LIMIT,
    "Maximum_WallTime_Exceeded": OptimizationStatus.ITERATION_LIMIT,
    "Restoration_Failed": OptimizationStatus.RESTORATION_FAILED,
    "Invalid_Number_Detected": OptimizationStatus.INVALID_NUMBER,
}


def status_from_ipopt(return_status: str) -> OptimizationStatus:
    """Fold Ipopt's ``return_status`` into an :class:`OptimizationStatus` (others: SOLVER_ERROR)."""
    return _IPOPT_STATUS.get(return_status, OptimizationStatus.SOLVER_ERROR)


def _readonly(array) -> np.ndarray:
    array = np.array(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class CollocationTrajectory:
    """The NLP's trajectory at its nodes and collocation points, sorted in time, SI.

    ``states[k]`` and ``controls[k]`` belong to ``t[k]``; ``is_node[k]`` tells
    an interval boundary from a collocation point.
    """

    t: np.ndarray
    states: np.ndarray = _Derived(_readonly)  #: or a callable computing it on first reading (a shooting answer's flight)
    controls: np.ndarray
    is_node: np.ndarray
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    phase_boundaries: tuple[float, ...] = ()  #: times of the phase boundaries (obstacle edges crossed) [s]

    def __post_init__(self):
        for name in ("t", "controls", "is_node"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    def state(self, name: str) -> np.ndarray:
        """Samples of the state ``name``. [SI]"""
        return self.states[:, self.state_names.index(name)]

    def control(self, name: str) -> np.ndarray:
        """Samples of the control ``name``. [-]"""
        return self.controls[:, self.control_names.index(name)]


def _finite_or_none(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of one optimal-control task.

    Attributes
    ----------
    task : Task
        The task that was run.
    success : bool
        Ipopt converged and the verification passed.
    status : OptimizationStatus
        The outcome in a few cases.
    solver_status : str
        Ipopt's raw ``return_status``.
    message : str
        One plain-words sentence (or two) with the numbers.
    objective : float
        The optimised quantity in SI (the release temperature [K] for
        MIN_LAUNCH_TEMPERATURE, the propane [kg] for MIN_FUEL); NaN unless
        the optimum was verified.
    launch_temperature : float
        Envelope temperature at release of the solver's last iterate. [K]
    max_envelope_temperature : float
        Never-exceed envelope temperature used as a constraint. [K]
    clearance : ClearanceRequirement
        Obstacles and margin.
    collocation : CollocationTrajectory or None
        The NLP's trajectory.
    iterations : int
        Ipopt iterations.
    solve_time : float
        Wall-clock time of the Ipopt call (building excluded). [s]
    build_time : float
        Wall-clock time spent building the solver; 0 when it came from the cache. [s]
    verification : Verification or None
        Re-simulation of the optimum; None when Ipopt returned nothing usable.
    diagnosis : Verification or None
        For an unsuccessful solve, the re-simulation of the best the balloon
        can do: at the never-exceed temperature (frozen T_g), or with the
        burners heating as hard as allowed (:func:`~launchopt.ocp.schedule.hottest_schedule`).
    intervals : tuple of int
        Collocation intervals per phase.
    extras : dict
        Task-specific details (the phase plan, ...).
    schedule : BurnerSchedule or None
        The optimal burner fraction q(t), when the burners were decisions.
    pilot_plan : PilotPlan or None
        The optimum as on/off burns of whole burners, re-simulated.
    reaction_delay : float
        Burners off before this time. [s]
    minimised : str
        The state the task minimised (``"Tg"`` at release: the summary's
        ``min_launch_temperature_K``; ``"fuel_mass"``).
    robust : RobustReport or None
        A robust task's method, scenarios and verification Monte Carlo
        (:class:`launchopt.ocp.robust.RobustReport`); None for one scenario.
    """

    task: Task
    success: bool
    status: OptimizationStatus
    solver_status: str
    message: str
    objective: float
    launch_temperature: float
    max_envelope_temperature: float
    clearance: ClearanceRequirement
    collocation: CollocationTrajectory | None
    iterations: int
    solve_time: float
    build_time: float = 0.0
    verification: Verification | None = None
    diagnosis: Verification | None = None
    intervals: tuple[int, ...] = ()
    extras: dict[str, Any] = field(default_factory=dict)
    schedule: BurnerSchedule | None = None
    pilot_plan: PilotPlan | None = None
    reaction_delay: float = 0.0
    minimised: str = "Tg"
    robust: Any = None

    @property
    def trajectory(self) -> Trajectory | None:
        """The verified re-simulation of the optimum (launchopt.simulate), if any."""
        return None if self.verification is None else self.verification.trajectory

    @property
    def fuel(self) -> float | None:
        """Propane burnt over the horizon in the re-simulation (0 without burners). [kg]"""
        trajectory = self.trajectory
        if trajectory is None or "fuel_mass" not in trajectory.state_names:
            return None
        return _finite_or_none(float(trajectory.state("fuel_mass")[-1]))

    def _plan_fuel(self) -> float | None:
        if self.pilot_plan is not None:
            return self.pilot_plan.fuel
        if self.schedule is None and self.fuel is not None:
            return 0.0  # burners were not decisions: the plan is "no burn"
        return None

    def summary(self) -> dict[str, Any]:
        """The figures of the result as a JSON-ready dict (SI; keys carry units).

        ``obstacles[i]`` holds the obstacle's own figures
        (:meth:`~launchopt.obstacles.ClearanceObstacle.summary`) and, at the
        re-simulated flight's tightest point over it, ``required_m`` and
        ``achieved_m`` (for a block: height + margin, and the least height over
        the span); for an unsuccessful solve, those of the ``diagnosis`` flight
        (the hottest allowed). ``achieved_m`` None: not reached.
        """
        verification = None
        if self.verification is not None:
            verification = {
                "clears": self.verification.clears,
                "max_violation_m": _finite_or_none(self.verification.max_violation),
                "temperature_violation_K": _finite_or_none(self.verification.temperature_violation),
                "tolerance_m": self.verification.tolerance,
            }
        return {
            "task": self.task.value,
            "success": self.success,
            "status": self.status.value,
            "solver_status": self.solver_status,
            "message": self.message,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time,
            "min_launch_temperature_K": _finite_or_none(self.objective) if self.minimised == "Tg" else None,
            "max_envelope_temperature_K": self.max_envelope_temperature,
            "clearance_margin_m": self.clearance.margin,
            "intervals": sum(self.intervals),
            "flight_time_s": None if self.collocation is None else _finite_or_none(float(self.collocation.t[-1])),
            "release_temperature_K": _finite_or_none(self.launch_temperature),
            "reaction_delay_s": self.reaction_delay,
            "fuel_kg": self.fuel,
            "burner_schedule": None if self.schedule is None else {
                "edges_s": [float(v) for v in self.schedule.edges],
                "fractions": [float(v) for v in self.schedule.fractions],
            },
            "burn_plan": [] if self.pilot_plan is None else self.pilot_plan.as_dicts(),
            "burn_plan_fuel_kg": self._plan_fuel(),
            "burn_plan_verification": None if self.pilot_plan is None else self.pilot_plan.summary(),
            "verification": verification,
            "diagnosis": None if self.diagnosis is None else {
                "envelope_temperature_K": self.max_envelope_temperature,
                "clears": self.diagnosis.clears,
                "max_violation_m": _finite_or_none(self.diagnosis.max_violation),
            },
            "obstacles": self._obstacle_rows(),
            "robust": None if self.robust is None else self.robust.summary(),
        }

    def _obstacle_rows(self) -> list[dict[str, Any]]:
        checks = self.verification if self.verification is not None else self.diagnosis
        rows = []
        for obstacle in self.clearance.obstacles:
            check = None if checks is None else checks.check(obstacle.name)
            rows.append({
                "name": obstacle.name,
                **obstacle.summary(),
                "required_m": obstacle.required_height(self.clearance.margin) if check is None else check.required,
                "achieved_m": None if check is None else _finite_or_none(check.achieved),
            })
        return rows
