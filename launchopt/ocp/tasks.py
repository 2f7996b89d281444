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
from .horizon import cut_guess, flight_end_words, flight_intervals, flight_span, ground_only, not_reached_message
from .fuel import DEFAULT_FUEL_WEIGHT, BurnerSolve, burner_inputs, diagnose_burning, make_pilot_plan, solve_with_burners
from .launch import DEFAULT_IPOPT_OPTIONS, LaunchObjective, launch_nlp, launch_values, plan_phases
from .plan import DEFAULT_MIN_BURN, DEFAULT_PLAN_RESOLUTION
from .result import OptimizationResult, OptimizationStatus, Task, status_from_ipopt
from .schedule import verify_schedule
from .solution import burner_schedule, celsius, check_inputs, collocation_trajectory
from .verify import HEIGHT_TOLERANCE, CheckKind, Verification, verify_launch

__all__ = ["DEFAULT_SMOOTH_ABS", "min_launch_temperature", "not_reached_result"]

#: Smoothing of |v| v in the NLP, v sqrt(v^2 + eps^2): its error is below eps^2 / 2 = 5e-7 (m/s)^2,
#: a vertical acceleration of ~5e-9 m/s^2 for case U, about 1e-5 m of height over 60 s. [m/s]
DEFAULT_SMOOTH_ABS = 1e-3


def _diagnose(diagnosis: Verification, max_temperature: float, scenario) -> str:
    """Plain words for why no release temperature up to the limit works (frozen T_g, no burners)."""
    if diagnosis.trajectory is None:
        return f"even the flight at {celsius(max_temperature)} could not be simulated: {diagnosis.message}"
    reasons = []
    contact = diagnosis.continued_from
    for check in diagnosis.failures:
        if check.kind is CheckKind.GROUND:
            if not diagnosis.trajectory.lifted_off:
                reasons.append(f"the balloon does not lift off at {celsius(max_temperature)} (Eq. 5 not met)")
            else:
                when = "" if contact is None else f" (ground contact at {contact:.1f} s)"
                reasons.append(f"the balloon is back on the ground before {flight_end_words(scenario)} even at {celsius(max_temperature)}{when}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved is None:
            why = "the balloon is back on the ground long before it gets there" if contact is not None else "it is not reached"
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; {why}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved <= 0.0:
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; the balloon is back on the ground before it gets there")
        elif check.kind is CheckKind.OBSTACLE:
            reasons.append(
                f"{check.name} {check.where} needs {check.required:.2f} m; the best reachable height there is "
                f"{check.achieved:.2f} m at {celsius(max_temperature)}"
            )
        else:
            reasons.append(check.describe())
    return f"no release temperature up to {celsius(max_temperature)} clears: " + "; ".join(reasons)


def _solve(scenario, clearance, max_temperature, intervals, scheme, smooth_abs, solver_options):
    """Guess flight, phase plan, (cached) built NLP and one Ipopt solve; a str (why) when the obstacles are not reached."""
    options = model_options(scenario, smooth_abs=smooth_abs)
    model = build_model(options)
    p = model.parameters(scenario)
    span = flight_span(scenario, clearance)
    horizon = span.duration
    initial_state = model.scenario_initial_state(scenario)
    guess_start = initial_state.copy()
    guess_start[model.state_index("Tg")] = max_temperature  # drifts furthest; feasible if anything is
    guess_t, guess_states = free_flight(options, p, guess_start, horizon, horizon / 1200.0)
    ix = model.state_index("x")
    cut = cut_guess(span, guess_t, guess_states, ix)
    if cut is None:
        end = guess_states[-1]
        return not_reached_message(span, clearance, end[ix], end[model.state_index("z")], f"the flight released at {celsius(max_temperature)}")
    guess_t, guess_states = cut
    plan = plan_phases(clearance, guess_t, guess_states[:, ix], flight_intervals(span, intervals, float(guess_t[-1])))
    started = time.perf_counter()
    problem = launch_nlp(options, scheme.key, plan.intervals, False, LaunchObjective.RELEASE_TEMPERATURE, solver_options,
                         free_horizon=span.auto)
    build_time = time.perf_counter() - started
    values = launch_values(
        problem, plan, parameters=p, horizon=horizon, initial_state=initial_state, free_initial=("Tg",),
        temperature_range=(scenario.site.temperature, max_temperature), guess_t=guess_t, guess_states=guess_states,
        tail=span.tail,
    )
    return problem, plan, problem.nlp.solve(**values), build_time


def not_reached_result(why: str, ground_only: OptimizationResult, clearance: ClearanceRequirement) -> OptimizationResult:
    """NOT_REACHED with the ground-only answer; INFEASIBLE if even that has none (the ground alone cannot be met)."""
    if ground_only.status is OptimizationStatus.INFEASIBLE:
        return replace(ground_only, message=f"{why}; and {ground_only.message}", clearance=clearance)
    answer = "" if not ground_only.success else " (the answer over the whole flight, ground only)"
    return replace(ground_only, status=OptimizationStatus.NOT_REACHED, success=False, clearance=clearance,
                   message=f"{why}; without it: {ground_only.message}{answer}")


def _judge(scenario, clearance, max_temperature, tolerance, status, temperature, solver_status):
    """Verify a converged optimum, or diagnose a failed solve: (status, message, verification, diagnosis)."""
    if status.is_success:
        optimum = replace(scenario, launch=replace(scenario.launch, envelope_temperature=min(temperature, max_temperature)))
        verification = verify_launch(optimum, clearance, max_temperature, tolerance=tolerance)
        if verification.clears:
            return status, f"minimum release temperature {temperature:.3f} K ({celsius(temperature)}); {verification.message}", verification, None
        return OptimizationStatus.VERIFICATION_FAILED, f"Ipopt converged to {temperature:.3f} K but the {verification.message}", verification, None
    hottest = replace(scenario, launch=replace(scenario.launch, envelope_temperature=max_temperature))
    diagnosis = verify_launch(hottest, clearance, max_temperature, tolerance=tolerance)
    if not diagnosis.clears:
        return OptimizationStatus.INFEASIBLE, _diagnose(diagnosis, max_temperature, scenario), None, diagnosis
    message = (
        f"Ipopt stopped ({solver_status}) although the flight at {celsius(max_temperature)} "
        f"clears every constraint, so the problem is feasible: see solver_status"
    )
    return status, message, None, diagnosis


def _burning_result(scenario, clearance, limit, reaction_delay, tolerance, solved: BurnerSolve, final_bounds, min_burn,
                    plan_resolution) -> OptimizationResult:
    """Verify (or diagnose) a min_launch_temperature solve with the burners as decisions."""
    status, horizon = solved.status, scenario.simulation.duration
    finals = {"min_final_height": final_bounds.get("z", (None,))[0], "min_final_climb_rate": final_bounds.get("vz", (None,))[0]}
    temperature = solved.state("Tg", 0) if solved.finite else math.nan
    verification = diagnosis = schedule = pilot = None
    if status.is_success:
        optimum = replace(scenario, launch=replace(scenario.launch, envelope_temperature=min(temperature, limit)))
        schedule = burner_schedule(solved.problem, solved.plan, solved.solution.variables, horizon)
        verification = verify_schedule(optimum, schedule, clearance, limit, tolerance=tolerance, **finals)
        pilot = make_pilot_plan(optimum, schedule, verification, clearance, limit, reaction_delay=reaction_delay, min_burn=min_burn,
                                resolution=plan_resolution, tolerance=tolerance, final_bounds=final_bounds)
        burns = f"{schedule.describe()}, {schedule.fuel(scenario.burners):.4f} kg of propane"
        if verification.clears:
            message = (f"minimum release temperature {temperature:.3f} K ({celsius(temperature)}) with the burners "
                       f"({burns}); {verification.message}; {pilot.message}")
        else:
            status = OptimizationStatus.VERIFICATION_FAILED
            message = f"Ipopt converged to {temperature:.3f} K ({burns}) but the {verification.message}"
    else:
        diagnosis = verify_schedule(solved.hottest_scenario, solved.hottest, clearance, limit, tolerance=tolerance, **finals)
        if not diagnosis.clears:
            status = OptimizationStatus.INFEASIBLE
            message = diagnose_burning(diagnosis, limit, reaction_delay, flight_end_words(scenario),
                                       f"no release temperature up to {celsius(limit)} clears, whatever the burners do")
        else:
            message = (f"Ipopt stopped ({solved.solution.return_status}) although the flight released at {celsius(limit)} "
                       f"with full burners from {reaction_delay:g} s clears every constraint, so the problem is feasible: see solver_status")
    return OptimizationResult(
        task=Task.MIN_LAUNCH_TEMPERATURE, success=status.is_success, status=status, solver_status=solved.solution.return_status,
        message=message, objective=temperature if verification is not None else math.nan, launch_temperature=temperature,
        max_envelope_temperature=limit, clearance=clearance,
        collocation=collocation_trajectory(solved.problem, solved.plan, solved.solution.variables) if solved.finite else None,
        iterations=solved.solution.iterations, solve_time=solved.solution.solve_time, build_time=solved.build_time,
        verification=verification, diagnosis=diagnosis, intervals=solved.plan.intervals,
        extras={"phase_plan": solved.plan, "final_bounds": final_bounds}, schedule=schedule, pilot_plan=pilot,
        reaction_delay=reaction_delay,
    )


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
    burners_allowed: bool = False,
    reaction_delay: float = 0.0,
    fuel_weight: float = DEFAULT_FUEL_WEIGHT,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
    plan_resolution: float = DEFAULT_PLAN_RESOLUTION,
) -> OptimizationResult:
    """The least envelope temperature at release that clears the ground and every obstacle.

    Minimises T_g(0) over the horizon ``scenario.simulation.duration`` subject
    to the model, z >= 0 after release, z >= height + margin over each
    obstacle's span and ambient <= T_g <= ``max_envelope_temperature``. The
    rest of the release state is the scenario's; its own envelope
    temperature and burn schedule are ignored.

    Without burners (the default; frozen T_g is the paper's assumption)
    the release temperature is the only decision and the burners stay off.
    With ``burners_allowed`` (``open_envelope`` and installed burners) the burner
    fraction q(t) after ``reaction_delay`` is a decision too, as in
    :func:`launchopt.ocp.min_fuel`, and the objective is
    T_g(0) + ``fuel_weight`` * propane: the propane term only breaks the tie
    among the schedules that achieve the least release temperature (see
    :data:`launchopt.ocp.fuel.DEFAULT_FUEL_WEIGHT`). The result then also
    has the schedule, its fuel and a pilot plan.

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
        Extra Ipopt options (``{"ipopt.max_iter": 50}``), each overriding
        :data:`~launchopt.ocp.launch.DEFAULT_IPOPT_OPTIONS` (tolerance 1e-9,
        300 iterations, 60 s of wall-clock time); they are part of the
        cached solver's key.
    burners_allowed : bool
        Whether q(t) is a decision (the YAML's ``optimize.burners_allowed``,
        default false); it needs installed burners and the ``open_envelope``
        heat balance (ParameterError otherwise).
    reaction_delay : float
        With burners: burners unavailable before this time. [s]
    fuel_weight : float
        With burners: kelvin of release temperature one kilogram of propane counts for. [K/kg]
    min_final_height, min_final_climb_rate : float, optional
        With burners: terminal requirements at the horizon. [m], [m/s]
    min_burn, plan_resolution : float
        With burners: shortest burn and time grid of the pilot plan. [s]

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
    if scenario.simulation.auto:  # the flight ends at the last of the obstacles planned for
        scenario = replace(scenario, obstacles=clearance.obstacles) if clearance.obstacles else ground_only(scenario, flight_span(scenario, clearance))
    if max_envelope_temperature is None:
        max_envelope_temperature = scenario.thermal.never_exceed_temperature
    check_inputs(scenario, clearance, max_envelope_temperature, intervals)
    max_envelope_temperature = float(max_envelope_temperature)
    solver_options = tuple(sorted({**DEFAULT_IPOPT_OPTIONS, **dict(ipopt_options or {})}.items()))
    if not isinstance(burners_allowed, bool):
        raise ParameterError("burners_allowed", f"expected True or False, got {burners_allowed!r}")
    if burners_allowed:
        final_bounds = burner_inputs(scenario, reaction_delay, min_final_height, min_final_climb_rate, min_burn)
        if isinstance(fuel_weight, bool) or not isinstance(fuel_weight, (int, float)) or not 0.0 <= fuel_weight < 1.0:
            raise ParameterError("fuel_weight", f"expected a number in [0, 1) K/kg, got {fuel_weight!r}")
        solved = solve_with_burners(
            scenario, clearance, objective=LaunchObjective.RELEASE_TEMPERATURE, max_temperature=max_envelope_temperature,
            reaction_delay=float(reaction_delay), intervals=intervals, scheme=collocation_scheme(method, degree),
            smooth_abs=smooth_abs, solver_options=solver_options, final_bounds=final_bounds, fuel_weight=float(fuel_weight),
        )
        if isinstance(solved, str):
            span = flight_span(scenario, clearance)
            ground = min_launch_temperature(
                ground_only(scenario, span), ClearanceRequirement(margin=clearance.margin), max_envelope_temperature=max_envelope_temperature,
                intervals=flight_intervals(span, intervals, span.duration), method=method, degree=degree, smooth_abs=smooth_abs,
                tolerance=tolerance, ipopt_options=ipopt_options, burners_allowed=True, reaction_delay=reaction_delay,
                fuel_weight=fuel_weight, min_final_height=min_final_height, min_final_climb_rate=min_final_climb_rate,
                min_burn=min_burn, plan_resolution=plan_resolution)
            return not_reached_result(solved, ground, clearance)
        return _burning_result(scenario, clearance, max_envelope_temperature, float(reaction_delay), tolerance, solved,
                               final_bounds, min_burn, plan_resolution)
    if min_final_height is not None or min_final_climb_rate is not None:
        raise ParameterError("min_final_height", "terminal requirements need the burners (burners_allowed)")
    solved = _solve(scenario, clearance, max_envelope_temperature, intervals, collocation_scheme(method, degree), smooth_abs, solver_options)
    if isinstance(solved, str):  # not reached: answer what can be answered, the ground over the longest flight
        ground = min_launch_temperature(
            ground_only(scenario, flight_span(scenario, clearance)), ClearanceRequirement(margin=clearance.margin),
            max_envelope_temperature=max_envelope_temperature, intervals=flight_intervals(flight_span(scenario, clearance), intervals,
                                                                                          scenario.simulation.duration),
            method=method, degree=degree, smooth_abs=smooth_abs, tolerance=tolerance, ipopt_options=ipopt_options)
        return not_reached_result(solved, ground, clearance)
    problem, plan, solution, build_time = solved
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
        collocation=collocation_trajectory(problem, plan, solution.variables) if finite else None,
        iterations=solution.iterations,
        solve_time=solution.solve_time,
        build_time=build_time,
        verification=verification,
        diagnosis=diagnosis,
        intervals=plan.intervals,
        extras={"phase_plan": plan},
    )
