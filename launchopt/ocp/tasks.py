"""Optimal-control tasks on a launch: the least release temperature that clears everything.

:func:`min_launch_temperature` transcribes the launch (:mod:`launchopt.ocp.launch`),
solves it with Ipopt, and re-simulates the optimum
(:mod:`launchopt.ocp.verify`). Burners stay off, so the release temperature
is the only decision: with the paper's frozen envelope temperature the task
is the continuous counterpart of a bisection over the simulator (the tests
check that they agree); with the ``open_envelope`` thermal model T_g cools
along the flight from the chosen release value.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any, Mapping

import numpy as np

from ..errors import ParameterError
from ..model import build_model, model_options
from ..obstacles import ClearanceRequirement
from ..params import Scenario
from .collocation import CollocationMethod, collocation_scheme
from .flight import free_flight
from .launch import LaunchNlp, LaunchObjective, PhasePlan, launch_nlp, launch_values, plan_phases
from .result import CollocationTrajectory, OptimizationResult, OptimizationStatus, Task, status_from_ipopt
from .verify import HEIGHT_TOLERANCE, CheckKind, Verification, verify_launch

__all__ = ["DEFAULT_SMOOTH_ABS", "min_launch_temperature"]

#: Smoothing of |v| v in the NLP, v sqrt(v^2 + eps^2): its error is below eps^2 / 2 = 5e-7 (m/s)^2,
#: a vertical acceleration of ~5e-9 m/s^2 for case U, about 1e-5 m of height over 60 s. [m/s]
DEFAULT_SMOOTH_ABS = 1e-3
_DEFAULT_IPOPT = {"ipopt.tol": 1e-9, "ipopt.max_iter": 300}


def _celsius(kelvin: float) -> str:
    return f"{kelvin - 273.15:.2f} degC"


def _check_inputs(scenario: Scenario, clearance: ClearanceRequirement, max_temperature: float, intervals: int) -> None:
    if not isinstance(clearance, ClearanceRequirement):
        raise ParameterError("clearance", f"expected a ClearanceRequirement, got {clearance!r}")
    if isinstance(max_temperature, bool) or not isinstance(max_temperature, (int, float)) or not math.isfinite(max_temperature):
        raise ParameterError("max_envelope_temperature", f"expected a finite number, got {max_temperature!r}")
    ambient = scenario.site.temperature
    if not ambient < max_temperature <= 600.0:
        raise ParameterError(
            "max_envelope_temperature", f"expected a value in ({ambient:.2f}, 600] K (above ambient), got {max_temperature:g} K"
        )
    if isinstance(intervals, bool) or not isinstance(intervals, int) or not 4 <= intervals <= 2000:
        raise ParameterError("intervals", f"expected an integer in [4, 2000], got {intervals!r}")
    for obstacle in clearance.obstacles:
        if obstacle.distance <= scenario.launch.distance:
            raise ParameterError(
                "obstacles", f"{obstacle.name!r} at {obstacle.distance:g} m is not downwind of the release point "
                f"({scenario.launch.distance:g} m)"
            )


def _collocation_trajectory(problem: LaunchNlp, plan: PhasePlan, variables: Mapping[str, np.ndarray]) -> CollocationTrajectory:
    """The solution's states at nodes and collocation points, in time order."""
    model, scheme = problem.model, problem.scheme
    durations = variables["durations"].ravel()
    lengths = np.concatenate([np.full(count, durations[k] / count) for k, count in enumerate(plan.intervals)])
    node_times = np.concatenate([[0.0], np.cumsum(lengths)])
    point_times = (node_times[:-1, None] + lengths[:, None] * scheme.tau[None, 1:]).ravel()
    held = variables["U"] if problem.free_controls else np.zeros((model.n_controls, problem.n_intervals))
    node_controls = np.hstack([held, held[:, -1:]])
    point_controls = np.repeat(held, scheme.degree, axis=1)
    t = np.concatenate([node_times, point_times])
    order = np.argsort(t, kind="stable")
    states = np.hstack([variables["X"], variables["Xc"]]).T[order]
    controls = np.hstack([node_controls, point_controls]).T[order]
    is_node = np.concatenate([np.ones(node_times.size, bool), np.zeros(point_times.size, bool)])[order]
    boundary_times = tuple(float(node_times[plan.boundary_node(k)]) for k in range(len(plan.boundaries)))
    return CollocationTrajectory(t[order], states, controls, is_node, model.state_names, model.control_names, boundary_times)


def _diagnose(diagnosis: Verification, max_temperature: float, horizon: float) -> str:
    """Plain words for why no release temperature up to the limit works (frozen T_g, no burners)."""
    if diagnosis.trajectory is None:
        return f"even the flight at {_celsius(max_temperature)} could not be simulated: {diagnosis.message}"
    reasons = []
    for check in diagnosis.failures:
        if check.kind is CheckKind.GROUND:
            if not diagnosis.trajectory.lifted_off:
                reasons.append(f"the balloon does not lift off at {_celsius(max_temperature)} (Eq. 5 not met)")
            else:
                contact = diagnosis.continued_from
                when = "" if contact is None else f" (ground contact at {contact:.1f} s)"
                reasons.append(f"the balloon is back on the ground before the {horizon:g} s horizon even at {_celsius(max_temperature)}{when}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved <= 0.0:
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; the balloon is back on the ground before it gets there")
        elif check.kind is CheckKind.OBSTACLE:
            reasons.append(
                f"{check.name} {check.where} needs {check.required:.2f} m; the best reachable height there is "
                f"{check.achieved:.2f} m at {_celsius(max_temperature)}"
            )
        else:
            reasons.append(check.describe())
    return f"no release temperature up to {_celsius(max_temperature)} clears: " + "; ".join(reasons)


def _solve(scenario, clearance, max_temperature, intervals, scheme, smooth_abs, solver_options):
    """Guess flight, phase plan, (cached) built NLP and one Ipopt solve."""
    options = model_options(scenario, smooth_abs=smooth_abs)
    model = build_model(options)
    p = model.parameters(scenario)
    horizon = scenario.simulation.duration
    initial_state = model.scenario_initial_state(scenario)
    guess_start = initial_state.copy()
    guess_start[model.state_index("Tg")] = max_temperature  # drifts furthest; feasible if anything is
    guess_t, guess_states = free_flight(options, p, guess_start, horizon, horizon / 1200.0)
    plan = plan_phases(clearance, guess_t, guess_states[:, model.state_index("x")], intervals)
    started = time.perf_counter()
    problem = launch_nlp(options, scheme.key, plan.intervals, False, LaunchObjective.RELEASE_TEMPERATURE, solver_options)
    build_time = time.perf_counter() - started
    values = launch_values(
        problem, plan, parameters=p, horizon=horizon, initial_state=initial_state, free_initial=("Tg",),
        temperature_range=(scenario.site.temperature, max_temperature), guess_t=guess_t, guess_states=guess_states,
    )
    return problem, plan, problem.nlp.solve(**values), build_time


def _judge(scenario, clearance, max_temperature, tolerance, status, temperature, solver_status):
    """Verify a converged optimum, or diagnose a failed solve: (status, message, verification, diagnosis)."""
    if status.is_success:
        optimum = replace(scenario, launch=replace(scenario.launch, envelope_temperature=min(temperature, max_temperature)))
        verification = verify_launch(optimum, clearance, max_temperature, tolerance=tolerance)
        if verification.clears:
            return status, f"minimum release temperature {temperature:.3f} K ({_celsius(temperature)}); {verification.message}", verification, None
        return OptimizationStatus.VERIFICATION_FAILED, f"Ipopt converged to {temperature:.3f} K but the {verification.message}", verification, None
    hottest = replace(scenario, launch=replace(scenario.launch, envelope_temperature=max_temperature))
    diagnosis = verify_launch(hottest, clearance, max_temperature, tolerance=tolerance)
    if not diagnosis.clears:
        return OptimizationStatus.INFEASIBLE, _diagnose(diagnosis, max_temperature, scenario.simulation.duration), None, diagnosis
    message = (
        f"Ipopt stopped ({solver_status}) although the flight at {_celsius(max_temperature)} "
        f"clears every constraint, so the problem is feasible: see solver_status"
    )
    return status, message, None, diagnosis


def min_launch_temperature(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    max_envelope_temperature: float | None = None,
    intervals: int = 60,
    method: CollocationMethod | str = CollocationMethod.LEGENDRE,
    degree: int = 3,
    smooth_abs: float = DEFAULT_SMOOTH_ABS,
    tolerance: float = HEIGHT_TOLERANCE,
    ipopt_options: Mapping[str, Any] | None = None,
) -> OptimizationResult:
    """The least envelope temperature at release that clears the ground and every obstacle.

    Minimises T_g(0) over the horizon ``scenario.simulation.duration`` subject
    to the model (frozen T_g: the paper's assumption; no burners), z >= 0
    after release, z >= height + margin over each obstacle's span and
    ambient <= T_g <= ``max_envelope_temperature``. The rest of the release
    state is the scenario's; its own envelope temperature and burn schedule
    are ignored (burners stay off).

    Parameters
    ----------
    scenario : Scenario
        The launch.
    clearance : ClearanceRequirement, optional
        Obstacles and margin; default none (ground only).
    max_envelope_temperature : float, optional
        Never-exceed envelope temperature; default the scenario's
        ``thermal.never_exceed_temperature`` (120 degC = 393.15 K unless set).
        Envelope fabric (coated nylon ripstop) loses strength fast above
        about 120-125 degC, which is why flight manuals put the maximum
        envelope temperature there and crown temperature flags melt at about
        that value; the paper takes 393 K as the hot end of normal operation.
        T_g is the *mean* hot-air temperature, which runs below the crown's,
        so the limit is optimistic for the fabric at the top: lower it for a
        margin. [K]
    intervals : int
        Collocation intervals over the horizon, shared among the phases.
    method : {"legendre", "radau"}
        Collocation roots.
    degree : int
        Collocation points per interval.
    smooth_abs : float
        Smoothing of |v| v in the NLP (:class:`launchopt.model.ModelOptions`). [m/s]
    tolerance : float
        Height tolerance of the verification. [m]
    ipopt_options : mapping, optional
        Extra Ipopt options (``{"ipopt.max_iter": 50}``); they are part of the
        cached solver's key.

    Returns
    -------
    OptimizationResult
        ``success`` only if Ipopt converged and the re-simulation at the
        optimum clears everything within ``tolerance``. When Ipopt fails, the
        flight at the never-exceed temperature is simulated as a diagnosis;
        if even that one violates a constraint, the status is INFEASIBLE
        (a hotter envelope lifts more and weighs less at every instant, so it
        is the best this balloon can do) and the message names the
        constraint with its numbers.

    Raises
    ------
    ParameterError
        Invalid inputs (never for an infeasible problem).
    SolverError
        The initial-guess flight could not be integrated.
    """
    clearance = ClearanceRequirement() if clearance is None else clearance
    scenario = replace(scenario, burners=replace(scenario.burners, schedule=()))
    if max_envelope_temperature is None:
        max_envelope_temperature = scenario.thermal.never_exceed_temperature
    _check_inputs(scenario, clearance, max_envelope_temperature, intervals)
    max_envelope_temperature = float(max_envelope_temperature)
    solver_options = tuple(sorted({**_DEFAULT_IPOPT, **dict(ipopt_options or {})}.items()))
    problem, plan, solution, build_time = _solve(
        scenario, clearance, max_envelope_temperature, intervals, collocation_scheme(method, degree), smooth_abs, solver_options
    )
    temperature = float(solution.variables["X"][problem.model.state_index("Tg"), 0])
    finite = all(np.all(np.isfinite(v)) for v in solution.variables.values())
    status = status_from_ipopt(solution.return_status) if finite else OptimizationStatus.INVALID_NUMBER
    status, message, verification, diagnosis = _judge(
        scenario, clearance, max_envelope_temperature, tolerance, status, temperature, solution.return_status
    )
    return OptimizationResult(
        task=Task.MIN_LAUNCH_TEMPERATURE,
        success=status.is_success,
        status=status,
        solver_status=solution.return_status,
        message=message,
        objective=temperature if finite and verification is not None else math.nan,
        launch_temperature=temperature if finite else math.nan,
        max_envelope_temperature=max_envelope_temperature,
        clearance=clearance,
        collocation=_collocation_trajectory(problem, plan, solution.variables) if finite else None,
        iterations=solution.iterations,
        solve_time=solution.solve_time,
        build_time=build_time,
        verification=verification,
        diagnosis=diagnosis,
        intervals=plan.intervals,
        extras={"phase_plan": plan},
    )
