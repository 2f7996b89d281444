"""Robust tasks: one decision for every uncertain value (worst_case), or for all but a risk of them (chance).

With ``optimize.robust`` a task answers for the scenario's ``uncertainty:``
instead of its own values. The decision is one for every scenario — the
release temperature, and with burners the burn plan q(t) on a common time
grid (:mod:`launchopt.ocp.shared`): open loop, non-anticipative, what a
pilot who does not know the wind can fly. Each scenario is a flight with its
own states in one multi-flight collocation NLP (:func:`launchopt.ocp.driver.solve`).

- :mod:`launchopt.ocp.worst_case`: clear every value in the bounds;
- :mod:`launchopt.ocp.chance`: P(strike) <= risk over the distributions.

Every answer is then verified by a fresh Monte Carlo of at least 10,000
launches on the compiled batch grid (:mod:`launchopt.ocp.montecarlo`), and
its P(strike) reported with its Wilson interval (:class:`RobustReport`).

:class:`RobustProblem` is what both methods work on: the task's own
specification of one scenario, the uncertain values, the settings, and the
solve, fly and verify steps they share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from ..obstacles import ClearanceRequirement
from ..params import Scenario
from ..settings import RobustSettings, Task
from ..trajectory import Trajectory
from ..uncertainty import Uncertainty, scenario_at
from .driver import solve
from .montecarlo import Decision, Launches, fly_many
from .result import OptimizationResult, OptimizationStatus
from .schedule import BurnerSchedule
from .spec import SolveOptions, Specification
from .verify import check_flight

__all__ = ["RobustReport", "RobustProblem", "finish"]

#: The flown horizon of a Monte Carlo: this times the longest flight of the NLP's scenarios, plus _EXTRA (a
#: cooler or calmer draw takes longer to get there), at most the longest flight allowed.
_LONGER = 1.5
_EXTRA = 10.0  # [s]


@dataclass(frozen=True)
class RobustReport:
    """How a robust answer was found and how it fared in its verification (the summary's ``robust``).

    Attributes
    ----------
    method : str
        ``worst_case`` or ``chance``.
    scenarios : tuple of dict
        The uncertain values of each flight of the final NLP. [SI]
    worst_scenario : dict
        The values of the verification's tightest launch (least clearance). [SI]
    risk_estimate : float or None
        The verification Monte Carlo's share of strikes (None: nothing to verify). [-]
    risk_interval : (float, float) or None
        Its Wilson interval at ``confidence``. [-]
    verification_samples : int
        Launches of that Monte Carlo.
    confidence : float
        Of the interval. [-]
    risk : float or None
        chance: the largest P(strike) allowed. [-]
    design_risk : float or None
        chance: the P(strike) the answer was designed for (below ``risk``, so
        that the verification's upper bound passes). [-]
    exact : bool
        chance: the answer is the single-scenario answer at a quantile, and its
        P(strike) is ``design_risk`` exactly (one decision, a strike monotone in one value).
    monotone : bool or None
        chance with one value: whether the scan found the strikes on one side of one value.
    back_off : float
        chance by sampled scenarios: the height added to every requirement of the NLP's scenarios. [m]
    scan_points, scan_strikes : int
        worst_case: values of the fine verification scan, and how many strike.
    iterations : int
        Solves of the NLP.
    plan_risk_estimate, plan_risk_interval
        With burners: the same for the pilot's whole-burner plan. [-]
    note : str
        What the answer guarantees, in words.
    trajectories : tuple of Trajectory
        The re-simulated flight of every scenario of the NLP (the scenario fan).
    """

    method: str
    scenarios: tuple[dict[str, float], ...]
    worst_scenario: dict[str, float]
    risk_estimate: float | None
    risk_interval: tuple[float, float] | None
    verification_samples: int
    confidence: float
    risk: float | None = None
    design_risk: float | None = None
    exact: bool = False
    monotone: bool | None = None
    back_off: float = 0.0
    scan_points: int = 0
    scan_strikes: int = 0
    iterations: int = 0
    plan_risk_estimate: float | None = None
    plan_risk_interval: tuple[float, float] | None = None
    note: str = ""
    trajectories: tuple[Trajectory, ...] = field(default=(), repr=False)

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures (SI)."""
        return {
            "method": self.method,
            "scenarios": [dict(s) for s in self.scenarios],
            "worst_scenario": dict(self.worst_scenario),
            "risk_estimate": self.risk_estimate,
            "risk_interval": None if self.risk_interval is None else list(self.risk_interval),
            "verification_samples": self.verification_samples,
            "confidence": self.confidence,
            "risk": self.risk,
            "design_risk": self.design_risk,
            "exact": self.exact,
            "monotone": self.monotone,
            "back_off_m": self.back_off,
            "scan_points": self.scan_points,
            "scan_strikes": self.scan_strikes,
            "iterations": self.iterations,
            "burn_plan_risk_estimate": self.plan_risk_estimate,
            "burn_plan_risk_interval": None if self.plan_risk_interval is None else list(self.plan_risk_interval),
            "note": self.note,
        }


@dataclass(frozen=True)
class RobustProblem:
    """A task over the uncertain values: what the robust methods solve, fly and verify.

    Attributes
    ----------
    task : Task
        The task answered robustly.
    scenario : Scenario
        The launch over its planned flight, at its own values (the uncertain ones are replaced per scenario).
    uncertainty : Uncertainty
        The uncertain values.
    settings : RobustSettings
        Method, risk, confidence, samples, seed.
    specify : callable
        ``specify(scenario, clearance) -> Specification``: the task's own specification of one scenario.
    options : SolveOptions
        How every NLP is solved.
    """

    task: Task
    scenario: Scenario
    uncertainty: Uncertainty
    settings: RobustSettings
    specify: Callable[[Scenario, ClearanceRequirement], Specification]
    options: SolveOptions

    @property
    def clearance(self) -> ClearanceRequirement:
        return self.scenario.clearance

    @property
    def burns(self) -> bool:
        """The burners are decisions (q(t) shared by every scenario)."""
        return self.specify(self.scenario, self.clearance).controls is not None

    def centre(self) -> dict[str, float]:
        """Each value's median (an interval's middle): the first scenario of every NLP (min_fuel's objective reads it). [SI]"""
        return {v.path: v.shift(self.scenario) + v.distribution.median for v in self.uncertainty.values}

    def at(self, values: dict[str, float]) -> Scenario:
        return scenario_at(self.scenario, values)

    def specification(self, designs: list[dict[str, float]], back_off: float = 0.0) -> Specification:
        """One flight for each set of values, sharing the decision; ``back_off`` added to every margin. [m]"""
        clearance = replace(self.clearance, margin=self.clearance.margin + back_off)
        specs = [self.specify(self.at(values), clearance) for values in designs]
        return replace(specs[0], flights=tuple(flight for spec in specs for flight in spec.flights))

    def solve(self, designs: list[dict[str, float]], back_off: float = 0.0) -> OptimizationResult:
        """The multi-flight NLP over ``designs``, solved and each flight verified (:func:`~launchopt.ocp.driver.solve`)."""
        return solve(self.specification(designs, back_off), self.options)

    def decision(self, result: OptimizationResult) -> Decision:
        """What ``result`` decides: its release temperature and, with burners, its q(t) held to any end."""
        schedule = None
        if result.schedule is not None:
            grid = result.extras.get("control_grid")
            schedule = result.schedule if grid is None else _common_schedule(result, grid)
        return Decision(result.launch_temperature, schedule)

    def plan_decision(self, result: OptimizationResult) -> Decision | None:
        """The pilot's whole-burner plan as a decision (None without one)."""
        if result.pilot_plan is None:
            return None
        return Decision(result.launch_temperature, None, tuple(result.pilot_plan.burns))

    def horizon(self, result: OptimizationResult) -> float:
        """How long a Monte Carlo flies: longer than every flight of the NLP, at most the longest flight allowed. [s]"""
        ends = [float(v.t[-1]) for _, v in result.extras.get("flights", ()) if v is not None and v.t.size]
        longest = max(ends, default=self.scenario.simulation.duration)
        return min(self.scenario.simulation.duration, _LONGER * longest + _EXTRA) if self.scenario.simulation.auto else \
            self.scenario.simulation.duration

    def fly(self, decision: Decision, values: dict[str, np.ndarray], horizon: float) -> Launches:
        """Fly ``decision`` at every set of ``values`` (:func:`~launchopt.ocp.montecarlo.fly_many`)."""
        return fly_many(self.scenario, values, decision, horizon, tolerance=self.options.tolerance)

    def streams(self, count: int) -> list[np.random.Generator]:
        """``count`` independent random streams from the seed (design, verification, ...)."""
        return [np.random.default_rng(s) for s in np.random.SeedSequence(self.settings.seed).spawn(count)]

    def verify(self, decision: Decision, horizon: float, rng: np.random.Generator) -> Launches:
        """A fresh Monte Carlo of ``samples`` launches of ``decision`` (intervals drawn uniformly)."""
        return self.fly(decision, self.uncertainty.sample(self.scenario, rng, self.settings.samples), horizon)

    def trajectories(self, result: OptimizationResult) -> tuple[Trajectory, ...]:
        """The re-simulated flight of every scenario of ``result``."""
        return tuple(v.trajectory for _, v in result.extras.get("flights", ()) if v is not None and v.trajectory is not None)

    def describe(self, values: dict[str, float]) -> str:
        """``"wind.speed 8 kn"``: values in the units the file used."""
        return ", ".join(f"{path} {self.uncertainty.shown(path, value)}" for path, value in values.items())


def _common_schedule(result: OptimizationResult, grid) -> BurnerSchedule:
    """The one burn plan of a multi-flight result: the grid's values, held to the end of its longest flight."""
    end = max([float(v.t[-1]) for _, v in result.extras.get("flights", ()) if v is not None and v.t.size] + [result.schedule.edges[-1]])
    held = [float(result.schedule.at(0.5 * (a + b))) for a, b in zip((0.0, *grid.times), (*grid.times, end))]
    return grid.schedule(np.array(held), end)


def _shown(problem: RobustProblem, result: OptimizationResult, report: RobustReport):
    """The scenario a result shows (index, name, verification against the true requirements).

    worst_case: the binding one (least height slack). chance: the first (the values' medians, or the
    quantile's scenario of an exact answer): the draws beside it sit at the design quantile, and with a
    back-off their requirements are not the true ones. Its verification is checked again against the
    scenario's own margin when the NLP's requirements carried a back-off.
    """
    judged = [v for _, v in result.extras.get("flights", ())]
    if not judged:
        return 0, "", result.verification
    if report.method == "worst_case":
        slacks = [math.inf if v is None or v.tightest is None else v.tightest.slack for v in judged]
        index, name = int(np.argmin(slacks)), "binding scenario"
    else:
        index, name = 0, "scenario of the quantile" if report.exact else "median scenario"
    verification = judged[index]
    if report.back_off != 0.0 and verification.trajectory is not None and verification.continued_from is None:
        flown = verification.trajectory
        verification = check_flight(flown.t, flown.states, flown.state_names, problem.clearance, result.max_envelope_temperature,
                                    tolerance=problem.options.tolerance, trajectory=flown)
    return index, name, verification


def finish(problem: RobustProblem, result: OptimizationResult, report: RobustReport, passed: bool, verdict: str) -> OptimizationResult:
    """``result`` with its robust report, the verification of the scenario it shows, and the message saying both.

    A converged NLP whose every flight clears but whose verification Monte Carlo (or scan) fails is VERIFICATION_FAILED.
    """
    status, verification, message = result.status, result.verification, f"{verdict}; {result.message}"
    if result.success:
        index, name, verification = _shown(problem, result, report)
        designs = report.scenarios
        where = "" if index >= len(designs) else f" ({problem.describe(designs[index])})"
        spec = problem.specification([problem.centre()])
        answer = spec.words.of(spec.words.answer, result.objective)
        decision = problem.decision(result)
        if decision.schedule is not None:
            answer += f" ({decision.schedule.describe()})"
        plan = ""
        if result.pilot_plan is not None and report.plan_risk_estimate is not None:
            low, high = report.plan_risk_interval
            burns = ", ".join(f"{b.burners} burner{'s' if b.burners > 1 else ''} {b.start:g}-{b.end:g} s" for b in result.pilot_plan.burns)
            plan = f"; pilot plan ({burns or 'no burn'}) in the same Monte Carlo: P(strike) {report.plan_risk_estimate:.4g} [{low:.4g}, {high:.4g}]"
        message = f"{verdict}; {answer}; {name}{where}: {verification.message}{plan}"
        if not passed:
            status = OptimizationStatus.VERIFICATION_FAILED
    objective = result.objective if status.is_success else math.nan
    return replace(result, status=status, success=status.is_success, message=message, objective=objective, robust=report,
                   verification=verification, clearance=problem.clearance)
