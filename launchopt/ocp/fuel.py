"""Burner tasks: the least propane that clears everything, and the burner part of the release task.

:func:`min_fuel` takes the release temperature as given and chooses the
burner fraction q(t) in [0, 1] of the installed power, held over each
collocation interval, after a reaction delay (before it q = 0: the delay's
end is a fixed-time phase boundary, see :mod:`launchopt.ocp.launch`). It
needs the ``open_envelope`` heat balance, dT_g/dt = (eta q P - losses) /
(m_g c_p): with the paper's frozen T_g a burn would only cost propane.

:func:`solve_with_burners` is the transcription both burner tasks share;
:func:`launchopt.ocp.min_launch_temperature` calls it when burners are
allowed, with the release temperature free as well.

Every optimum is judged by re-simulating its q(t)
(:func:`~launchopt.ocp.schedule.verify_schedule`) and then turned into a
pilot plan of whole burners (:mod:`launchopt.ocp.plan`), re-simulated on
its own. A failed solve is diagnosed on the hottest flight allowed
(:func:`~launchopt.ocp.schedule.hottest_schedule`): if even that one
violates a constraint, the problem is INFEASIBLE and the message says
which constraint, with its numbers.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np

from ..checks import check_range
from ..errors import ParameterError
from ..model import build_model, model_options
from ..obstacles import ClearanceRequirement
from ..params import Scenario, ThermalModel
from .collocation import CollocationMethod, CollocationScheme, collocation_scheme
from .horizon import cut_guess, flight_end_words, flight_intervals, flight_span, ground_only, not_reached_message
from .launch import DEFAULT_IPOPT_OPTIONS, LaunchNlp, LaunchObjective, PhasePlan, launch_nlp, launch_values, plan_phases
from .nlp import NlpSolution
from .plan import DEFAULT_MIN_BURN, DEFAULT_PLAN_RESOLUTION, PilotPlan, pilot_burns, verify_plan
from .result import OptimizationResult, OptimizationStatus, Task, status_from_ipopt
from .schedule import BurnerSchedule, hottest_schedule, verify_schedule
from .solution import burner_schedule, celsius, check_inputs, collocation_trajectory
from .verify import HEIGHT_TOLERANCE, CheckKind, Verification

__all__ = ["min_fuel", "solve_with_burners", "BurnerSolve", "DEFAULT_FUEL_WEIGHT", "burner_inputs"]

#: Tie-break of min_launch_temperature with burners: the objective is T_g(0) + weight * propane. One
#: kelvin of release temperature is ~0.06 kg of propane's heat in the AX-9's 2,700 kg of hot air, so
#: 0.01 K/kg (one kelvin for 100 kg) never trades release temperature for propane unless a kelvin
#: would save more than 100 kg: the release temperature is the minimum, and the burns the least
#: propane that achieves it. [K/kg]
DEFAULT_FUEL_WEIGHT = 0.01


def _number(name: str, value, low: float, high: float, unit: str) -> float:
    return check_range(name, value, low, high, unit)


def burner_inputs(scenario: Scenario, reaction_delay, min_final_height, min_final_climb_rate, min_burn) -> dict[str, tuple[float, float]]:
    """Check the burner inputs (ParameterError); return the terminal bounds ``{state: (low, high)}``."""
    if scenario.thermal.model is not ThermalModel.OPEN_ENVELOPE:
        raise ParameterError("thermal.model", f"burner tasks need the open_envelope heat balance, got {scenario.thermal.model.value} "
                             "(a frozen T_g does not respond to the burners)")
    if scenario.burners.count < 1:
        raise ParameterError("burners.count", "burner tasks need at least one installed burner, got 0")
    horizon = scenario.simulation.duration
    _number("reaction_delay", reaction_delay, 0.0, horizon - 1e-3, "s")
    _number("min_burn", min_burn, 0.0, horizon, "s")
    bounds = {}
    if min_final_height is not None:
        bounds["z"] = (_number("min_final_height", min_final_height, 0.0, 1.0e4, "m"), math.inf)
    if min_final_climb_rate is not None:
        bounds["vz"] = (_number("min_final_climb_rate", min_final_climb_rate, -20.0, 20.0, "m/s"), math.inf)
    return bounds


@dataclass(frozen=True)
class BurnerSolve:
    """One burner NLP solved: what it was, what Ipopt returned, and the guess flight."""

    problem: LaunchNlp
    plan: PhasePlan
    solution: NlpSolution
    build_time: float  #: [s]
    hottest: BurnerSchedule  #: the guess's (and diagnosis's) burner fraction
    hottest_scenario: Scenario  #: the guess's release

    @property
    def finite(self) -> bool:
        return all(np.all(np.isfinite(v)) for v in self.solution.variables.values())

    @property
    def status(self) -> OptimizationStatus:
        return status_from_ipopt(self.solution.return_status) if self.finite else OptimizationStatus.INVALID_NUMBER

    def state(self, name: str, node: int) -> float:
        return float(self.solution.variables["X"][self.problem.model.state_index(name), node])


def solve_with_burners(
    scenario: Scenario,
    clearance: ClearanceRequirement,
    *,
    objective: LaunchObjective,
    max_temperature: float,
    reaction_delay: float,
    intervals: int,
    scheme: CollocationScheme,
    smooth_abs: float,
    solver_options: tuple[tuple[str, Any], ...],
    final_bounds: Mapping[str, tuple[float, float]],
    fuel_weight: float = 0.0,
) -> BurnerSolve:
    """Guess (the hottest flight), phase plan, cached built NLP and one Ipopt solve.

    With ``objective`` RELEASE_TEMPERATURE the release T_g is free (the
    guess is released at ``max_temperature``); with FINAL_FUEL it is the
    scenario's.
    """
    free_release = objective is LaunchObjective.RELEASE_TEMPERATURE
    options = model_options(scenario, smooth_abs=smooth_abs)
    model = build_model(options)
    p = model.parameters(scenario)
    span = flight_span(scenario, clearance)
    horizon = span.duration
    hot = replace(scenario, launch=replace(scenario.launch, envelope_temperature=max_temperature)) if free_release else scenario
    until = (span.end_distance, span.tail) if span.auto else None
    hottest, guess_t, guess_states = hottest_schedule(hot, max_temperature, reaction_delay, until=until)
    ix = model.state_index("x")
    cut = cut_guess(span, guess_t, guess_states, ix)
    if cut is None:
        end = guess_states[-1]
        what = f"the flight {'released at ' + celsius(max_temperature) + ' ' if free_release else ''}with full burners from {reaction_delay:g} s"
        return not_reached_message(span, clearance, end[ix], end[model.state_index("z")], what)
    guess_t, guess_states = cut
    fixed = (reaction_delay,) if reaction_delay > 0.0 else ()
    if span.auto and fixed and reaction_delay >= guess_t[-1] - 1e-6:
        raise ParameterError("reaction_delay", f"expected a reaction delay before the flight passes the last obstacle "
                             f"({guess_t[-1]:.1f} s for the hottest flight), got {reaction_delay:g} s")
    n = flight_intervals(span, intervals, float(guess_t[-1]))
    plan = plan_phases(clearance, guess_t, guess_states[:, ix], n, fixed_times=fixed)
    started = time.perf_counter()
    problem = launch_nlp(options, scheme.key, plan.intervals, True, objective, solver_options, plan.fixed_boundaries, span.auto)
    build_time = time.perf_counter() - started
    values = launch_values(
        problem, plan, parameters=p, horizon=horizon, initial_state=model.scenario_initial_state(scenario),
        free_initial=("Tg",) if free_release else (), temperature_range=(scenario.site.temperature, max_temperature),
        guess_t=guess_t, guess_states=guess_states, guess_controls=hottest.at(guess_t)[:, None],
        burners_from=reaction_delay, final_bounds=dict(final_bounds), fuel_weight=fuel_weight, tail=span.tail,
    )
    return BurnerSolve(problem, plan, problem.nlp.solve(**values), build_time, hottest, hot)


def diagnose_burning(diagnosis: Verification, max_temperature: float, reaction_delay: float, horizon, prefix: str) -> str:
    """Plain words for why even the hottest flight allowed fails; ``horizon`` a number [s] or the words for the flight's end."""
    if not isinstance(horizon, str):
        horizon = f"the {horizon:g} s horizon"
    how = f"with full burners from {reaction_delay:g} s and T_g held at {celsius(max_temperature)}"
    if diagnosis.trajectory is None:
        return f"{prefix}: even the flight {how} could not be simulated: {diagnosis.message}"
    reasons = []
    for check in diagnosis.failures:
        if check.kind is CheckKind.GROUND:
            reasons.append(f"the balloon is back on the ground before {horizon} even {how}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved is None:
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; the balloon does not get there {how}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved is not None and check.achieved <= 0.0:
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; the balloon is back on the ground before it gets there")
        elif check.kind is CheckKind.OBSTACLE and check.achieved is not None:
            reasons.append(f"{check.name} {check.where} needs {check.required:.2f} m; the best reachable height there is "
                           f"{check.achieved:.2f} m {how}")
        else:
            reasons.append(f"{check.describe()} even {how}")
    return f"{prefix}: " + "; ".join(reasons)


def make_pilot_plan(scenario, schedule, verification, clearance, max_temperature, *, reaction_delay, min_burn, resolution,
                    tolerance, final_bounds) -> PilotPlan:
    """Whole-burner plan of a verified (or not) optimum, re-simulated."""
    burns = pilot_burns(schedule, scenario.burners.count, min_burn=min_burn, resolution=resolution, burners_from=reaction_delay)
    return verify_plan(
        scenario, burns, clearance, max_temperature, min_burn=min_burn, resolution=resolution,
        continuous_fuel=schedule.fuel(scenario.burners), continuous_clears=verification.clears, tolerance=tolerance,
        min_final_height=final_bounds.get("z", (None,))[0], min_final_climb_rate=final_bounds.get("vz", (None,))[0],
    )


def _no_liftoff(scenario: Scenario, clearance, max_temperature, reaction_delay) -> OptimizationResult | None:
    """An INFEASIBLE result if the balloon, released on the ground, does not lift at once; else None."""
    launch = scenario.launch
    if launch.height > 0.0 or launch.vertical_speed > 0.0:
        return None
    model = build_model(model_options(scenario))
    p = model.parameters(scenario)
    x0 = model.scenario_initial_state(scenario)
    accel = float(model.rhs(x0, 0.0, p)[model.state_index("vz")])
    if accel > 0.0:
        return None
    mass = float(model.outputs(x0, 0.0, p)[model.output_names.index("inertial_mass")])
    message = (
        f"the balloon does not lift off at release at {celsius(launch.envelope_temperature)}: net vertical force "
        f"{accel * mass:.0f} N <= 0 (Eq. 5 not met); min_fuel starts from a release that lifts (the burners' heat "
        f"changes no force at the instant of release), so raise the release temperature"
    )
    return OptimizationResult(
        task=Task.MIN_FUEL, success=False, status=OptimizationStatus.INFEASIBLE, solver_status="not_solved", message=message,
        objective=math.nan, launch_temperature=launch.envelope_temperature, max_envelope_temperature=max_temperature,
        clearance=clearance, collocation=None, iterations=0, solve_time=0.0, reaction_delay=reaction_delay,
    )


def min_fuel(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    release_temperature: float | None = None,
    max_envelope_temperature: float | None = None,
    reaction_delay: float = 0.0,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
    plan_resolution: float = DEFAULT_PLAN_RESOLUTION,
    intervals: int = 100,
    method: CollocationMethod | str = CollocationMethod.LEGENDRE,
    degree: int = 3,
    smooth_abs: float = 1e-3,
    tolerance: float = HEIGHT_TOLERANCE,
    ipopt_options: Mapping[str, Any] | None = None,
) -> OptimizationResult:
    """The least propane after release that clears the ground, every obstacle and the terminal requirements.

    Minimises the burnt propane at the horizon ``scenario.simulation.duration``
    over the burner fraction q in [0, 1] of the installed power, held over
    each collocation interval and 0 during the reaction delay, subject to the
    model (``open_envelope`` heat balance), z >= 0 after release, z >= height
    + margin over each obstacle's span, ambient <= T_g <= the never-exceed
    temperature along the whole flight, and z(T) >= ``min_final_height``,
    v_z(T) >= ``min_final_climb_rate`` if given.

    Parameters
    ----------
    scenario : Scenario
        The launch; its burn schedule is ignored.
    clearance : ClearanceRequirement, optional
        Obstacles and margin; default none (ground only).
    release_temperature : float, optional
        Envelope temperature at release; default ``scenario.launch.envelope_temperature``. [K]
    max_envelope_temperature : float, optional
        Never-exceed envelope temperature; default ``scenario.thermal.never_exceed_temperature``. [K]
    reaction_delay : float
        Burners unavailable before this time after release. [s]
    min_final_height : float, optional
        Least height at the horizon. [m]
    min_final_climb_rate : float, optional
        Least vertical speed at the horizon. [m/s]
    min_burn, plan_resolution : float
        Shortest burn and time grid of the pilot plan (:mod:`launchopt.ocp.plan`). [s]
    intervals, method, degree, smooth_abs, tolerance, ipopt_options
        As for :func:`launchopt.ocp.min_launch_temperature`.

    Returns
    -------
    OptimizationResult
        ``objective`` and ``fuel`` in kg; ``schedule`` the optimal q(t);
        ``pilot_plan`` its whole-burner plan with its own re-simulation.
        ``success`` only if Ipopt converged and the re-simulation of q(t)
        clears everything within ``tolerance`` (the pilot plan's verdict is
        its own and is stated in the message). A release that does not lift,
        or a problem even the hottest flight allowed cannot meet, is
        INFEASIBLE with the constraint named.

    Raises
    ------
    ParameterError
        Invalid inputs (never for an infeasible problem).
    SolverError
        The initial-guess flight could not be integrated.
    """
    clearance = ClearanceRequirement() if clearance is None else clearance
    limit = scenario.thermal.never_exceed_temperature if max_envelope_temperature is None else max_envelope_temperature
    check_inputs(scenario, clearance, limit, intervals)
    limit = float(limit)
    final_bounds = burner_inputs(scenario, reaction_delay, min_final_height, min_final_climb_rate, min_burn)
    release = scenario.launch.envelope_temperature if release_temperature is None else release_temperature
    release = _number("release_temperature", release, scenario.site.temperature, limit, "K (ambient to never-exceed)")
    scenario = replace(scenario, launch=replace(scenario.launch, envelope_temperature=release),
                       burners=replace(scenario.burners, schedule=()))
    if scenario.simulation.auto:  # the flight ends at the last of the obstacles planned for
        scenario = replace(scenario, obstacles=clearance.obstacles) if clearance.obstacles else ground_only(scenario, flight_span(scenario, clearance))
    reaction_delay = float(reaction_delay)
    grounded = _no_liftoff(scenario, clearance, limit, reaction_delay)
    if grounded is not None:
        return grounded
    solver_options = tuple(sorted({**DEFAULT_IPOPT_OPTIONS, **dict(ipopt_options or {})}.items()))
    solved = solve_with_burners(
        scenario, clearance, objective=LaunchObjective.FINAL_FUEL, max_temperature=limit, reaction_delay=reaction_delay,
        intervals=intervals, scheme=collocation_scheme(method, degree), smooth_abs=smooth_abs, solver_options=solver_options,
        final_bounds=final_bounds,
    )
    if isinstance(solved, str):  # not reached: the least propane that keeps it off the ground over the longest flight
        from .tasks import not_reached_result

        span = flight_span(scenario, clearance)
        ground = min_fuel(ground_only(scenario, span), ClearanceRequirement(margin=clearance.margin), max_envelope_temperature=limit,
                          reaction_delay=reaction_delay, min_final_height=min_final_height, min_final_climb_rate=min_final_climb_rate,
                          min_burn=min_burn, plan_resolution=plan_resolution, intervals=flight_intervals(span, intervals, span.duration),
                          method=method, degree=degree, smooth_abs=smooth_abs, tolerance=tolerance, ipopt_options=ipopt_options)
        return not_reached_result(solved, ground, clearance)
    status, horizon = solved.status, scenario.simulation.duration
    finals = {"min_final_height": min_final_height, "min_final_climb_rate": min_final_climb_rate}
    verification = diagnosis = schedule = pilot = None
    if status.is_success:
        schedule = burner_schedule(solved.problem, solved.plan, solved.solution.variables, horizon)
        verification = verify_schedule(scenario, schedule, clearance, limit, tolerance=tolerance, **finals)
        fuel = schedule.fuel(scenario.burners)
        pilot = make_pilot_plan(scenario, schedule, verification, clearance, limit, reaction_delay=reaction_delay, min_burn=min_burn,
                                resolution=plan_resolution, tolerance=tolerance, final_bounds=final_bounds)
        if verification.clears:
            message = f"minimum fuel {fuel:.4f} kg ({schedule.describe()}); {verification.message}; {pilot.message}"
        else:
            status = OptimizationStatus.VERIFICATION_FAILED
            message = f"Ipopt converged to {fuel:.4f} kg of propane but the {verification.message}"
    else:
        diagnosis = verify_schedule(scenario, solved.hottest, clearance, limit, tolerance=tolerance, **finals)
        if not diagnosis.clears:
            status = OptimizationStatus.INFEASIBLE
            message = diagnose_burning(diagnosis, limit, reaction_delay, flight_end_words(scenario), "no burner schedule clears")
        else:
            message = (f"Ipopt stopped ({solved.solution.return_status}) although the flight with full burners from "
                       f"{reaction_delay:g} s clears every constraint, so the problem is feasible: see solver_status")
    fuel_optimum = solved.state("fuel_mass", solved.problem.n_intervals) if solved.finite else math.nan
    return OptimizationResult(
        task=Task.MIN_FUEL,
        success=status.is_success,
        status=status,
        solver_status=solved.solution.return_status,
        message=message,
        objective=fuel_optimum if verification is not None else math.nan,
        launch_temperature=release,
        max_envelope_temperature=limit,
        clearance=clearance,
        collocation=collocation_trajectory(solved.problem, solved.plan, solved.solution.variables) if solved.finite else None,
        iterations=solved.solution.iterations,
        solve_time=solved.solution.solve_time,
        build_time=solved.build_time,
        verification=verification,
        diagnosis=diagnosis,
        intervals=solved.plan.intervals,
        extras={"phase_plan": solved.plan, "final_bounds": final_bounds},
        schedule=schedule,
        pilot_plan=pilot,
        reaction_delay=reaction_delay,
    )
