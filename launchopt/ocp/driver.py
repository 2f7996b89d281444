"""The one driver of every task: guess -> phases -> build -> solve -> verify -> diagnose -> result.

:func:`solve` runs a :class:`~launchopt.ocp.spec.Specification`:

1. **guess**: each flight's diagnosis flight (:class:`~launchopt.ocp.spec.Diagnosis`),
   integrated without a ground: cvodes without controls, the hottest burner
   schedule with them. If it has not passed the last obstacle by the end of
   the longest flight, no other flight has: ``not_reached``, with the answer
   for the ground alone over that flight (:func:`not_reached_result`);
2. **phases**: the obstacle edges it crosses (and the reaction delay) as phase
   boundaries (:func:`~launchopt.ocp.phases.plan_phases`); several flights with
   controls share one burn plan on a common grid of fixed times, each a phase
   boundary of every flight (:mod:`launchopt.ocp.shared`);
3. **build**: the collocation NLP, once per structure (:func:`~launchopt.ocp.launch.launch_nlp`);
4. **solve**: one Ipopt call; from the guess, or, for a point of a study with warm
   starts (:mod:`launchopt.ocp.warm`), from its nearest solved neighbour of the same
   structure (primal and multipliers, with :data:`~launchopt.ocp.nlp.IPOPT_WARM_START`),
   solved again cold if that fails and the problem is not proven infeasible;
5. **verify**: a converged optimum is re-simulated and every constraint checked
   (:func:`~launchopt.ocp.verify.verify_launch`, or with controls
   :func:`~launchopt.ocp.schedule.verify_schedule` and the pilot's plan);
6. **diagnose**: after a failed solve, the diagnosis flight is checked; if even
   it fails a constraint the problem is infeasible, and the message names the
   constraint with its numbers;
7. **result**: an :class:`~launchopt.ocp.result.OptimizationResult`. With several
   flights, its verification (or diagnosis) is the first flight's that fails, else
   the first's; ``extras["flights"]`` holds each flight's (phase plan, verification or
   diagnosis).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError
from ..model import Model, ModelOptions, build_model, model_options
from ..integrate import crossing_time
from ..obstacles import ClearanceRequirement
from .flight import free_flight
from .horizon import Span, cut_guess, flight_end_words, flight_intervals, flight_span, ground_only, not_reached_message
from .launch import FlightNlp, FlightStructure, LaunchNlp, launch_nlp
from . import warm
from .nlp import IPOPT_WARM_START, NlpSolution
from .phases import PhasePlan, plan_phases
from .plan import PilotPlan, pilot_burns, verify_plan
from .result import OptimizationResult, OptimizationStatus, status_from_ipopt
from .schedule import BurnerSchedule, hottest_schedule, verify_schedule
from .shared import ControlGrid, control_grid
from .solution import burner_schedule, celsius, collocation_trajectory
from .spec import Flight, SolveOptions, Specification
from .values import launch_values, merge_values
from .verdicts import diagnose, not_reached_result
from .verify import Verification, verify_launch

__all__ = ["solve", "not_reached_result", "diagnose"]


@dataclass(frozen=True)
class _Planned:
    """One flight guessed and planned."""

    flight: Flight
    span: Span
    options: ModelOptions
    model: Model
    parameters: np.ndarray
    guess_t: np.ndarray
    guess_states: np.ndarray
    plan: PhasePlan | None  #: None until :func:`_plan`
    hottest: BurnerSchedule | None  #: the guess's burner fraction (with controls)

    @property
    def first_crossing(self) -> float:
        """When the guess first reaches an obstacle edge (its end without one). [s]"""
        x = self.guess_states[:, self.model.state_index("x")]
        times = [crossing_time(self.guess_t, x, edge) for o in self.flight.clearance.obstacles for edge in o.edges()]
        return min([t for t in times if t is not None], default=float(self.guess_t[-1]))


def _guess(spec: Specification, flight: Flight, options: SolveOptions) -> _Planned | str:
    """The diagnosis flight of ``flight`` cut at its end (not yet planned); a str (why) when it does not pass the last obstacle."""
    scenario, clearance, limit = flight.scenario, flight.clearance, spec.constraints.max_temperature
    model_opts = model_options(scenario, smooth_abs=options.smooth_abs)
    model = build_model(model_opts)
    p = model.parameters(scenario)
    span = flight_span(scenario, clearance)
    hot = spec.diagnosis.scenario(scenario)
    hottest = None
    if spec.controls is None:  # drifts furthest; feasible if anything is
        t, states = free_flight(model_opts, p, model.scenario_initial_state(hot), span.duration, span.duration / 1200.0)
    else:
        until = (span.end_distance, span.tail) if span.auto else None
        hottest, t, states = hottest_schedule(hot, limit, spec.reaction_delay, until=until)
    ix = model.state_index("x")
    cut = cut_guess(span, t, states, ix)
    if cut is None:
        end = states[-1]
        return not_reached_message(span, clearance, end[ix], end[model.state_index("z")], spec.flight_words())
    t, states = cut
    if span.auto and spec.reaction_delay > 0.0 and spec.reaction_delay >= t[-1] - 1e-6:
        raise ParameterError("reaction_delay", f"expected a reaction delay before the flight passes the last obstacle "
                             f"({t[-1]:.1f} s for the hottest flight), got {spec.reaction_delay:g} s")
    return _Planned(flight, span, model_opts, model, p, t, states, None, hottest)


def _shared_grid(spec: Specification, planned: list[_Planned]) -> ControlGrid | None:
    """With several flights and controls, the common grid of the one burn plan they share; else None."""
    if spec.controls is None or len(planned) < 2:
        return None
    return control_grid(spec.reaction_delay, min(f.first_crossing for f in planned))


def _plan(planned: _Planned, options: SolveOptions, delay: float, grid: ControlGrid | None) -> _Planned:
    """``planned`` with its phase plan: its obstacle edges and the fixed times (the delay, or the common grid)."""
    fixed = grid.times if grid is not None else ((delay,) if delay > 0.0 else ())
    intervals = flight_intervals(planned.span, options.intervals, float(planned.guess_t[-1]))
    if grid is not None:  # at least three intervals a phase
        edges = sum(len(o.edges()) for o in planned.flight.clearance.obstacles)
        intervals = max(intervals, 3 * (len(fixed) + edges + 1))
    x = planned.guess_states[:, planned.model.state_index("x")]
    return replace(planned, plan=plan_phases(planned.flight.clearance, planned.guess_t, x, intervals, fixed_times=fixed))


def _structure(spec: Specification, planned: list[_Planned], options: SolveOptions, grid: ControlGrid | None) -> tuple:
    """The arguments of :func:`~launchopt.ocp.launch.launch_nlp` but the warm-start options: the NLP's structure."""
    structures = tuple(FlightStructure.of(f.options, f.plan, f.span.auto, () if grid is None else grid.control_map(f.plan))
                       for f in planned)
    shared = spec.free_initial if len(planned) > 1 else ()
    return (structures, options.scheme.key, spec.controls is not None, spec.objective, options.solver_options, shared,
            0 if grid is None else grid.count)


def _build(spec: Specification, planned: list[_Planned], options: SolveOptions,
           grid: ControlGrid | None = None, warm_start: bool = False) -> tuple[LaunchNlp, float, dict]:
    """The built NLP (cached per structure; with ``warm_start`` the solver of :data:`IPOPT_WARM_START`), its build time and its solve keywords."""
    structures, scheme, free_controls, objective, ipopt, shared, count = _structure(spec, planned, options, grid)
    if warm_start:
        ipopt = tuple(sorted({**IPOPT_WARM_START, **dict(ipopt)}.items()))
    started = time.perf_counter()
    problem = launch_nlp(structures, scheme, free_controls, objective, ipopt, shared, count)
    build_time = time.perf_counter() - started
    values = []
    for view, f in zip(problem.flights, planned):
        scenario = f.flight.scenario
        values.append(launch_values(
            view, f.plan, parameters=f.parameters, horizon=f.span.duration, initial_state=f.model.scenario_initial_state(scenario),
            free_initial=spec.free_initial, temperature_range=(scenario.site.temperature, spec.constraints.max_temperature),
            guess_t=f.guess_t, guess_states=f.guess_states, tail=f.span.tail, final_bounds=spec.constraints.final_bounds,
            fuel_weight=spec.fuel_weight, guess_controls=None if f.hottest is None else f.hottest.at(f.guess_t)[:, None],
            burners_from=spec.reaction_delay,
        ))
    merged = merge_values(values)
    if grid is not None:  # the one burn plan: bounds, guess (the first flight's hottest burns) and scaling of Q
        upper = grid.upper(planned[0].model.n_controls)
        merged["bounds"]["Q"] = (0.0, upper)
        merged["guess"]["Q"] = np.minimum(grid.guess(planned[0].hottest, float(planned[0].guess_t[-1])), upper)
        merged["scaling"]["shared_control"] = (0.0, 1.0)
    return problem, build_time, merged


def _no_liftoff(spec: Specification) -> OptimizationResult | None:
    """INFEASIBLE when the release is given (not a decision), on the ground, and does not lift at once; else None."""
    if "Tg" in spec.free_initial:
        return None
    for flight in spec.flights:
        scenario, launch = flight.scenario, flight.scenario.launch
        if launch.height > 0.0 or launch.vertical_speed > 0.0:
            continue
        model = build_model(model_options(scenario))
        p = model.parameters(scenario)
        x0 = model.scenario_initial_state(scenario)
        accel = float(model.rhs(x0, 0.0, p)[model.state_index("vz")])
        if accel > 0.0:
            continue
        mass = float(model.outputs(x0, 0.0, p)[model.output_names.index("inertial_mass")])
        message = (
            f"the balloon does not lift off at release at {celsius(launch.envelope_temperature)}: net vertical force "
            f"{accel * mass:.0f} N <= 0 (Eq. 5 not met); {spec.task.value} starts from a release that lifts (the burners' heat "
            f"changes no force at the instant of release), so raise the release temperature"
        )
        return OptimizationResult(
            task=spec.task, success=False, status=OptimizationStatus.INFEASIBLE, solver_status="not_solved", message=message,
            objective=math.nan, launch_temperature=launch.envelope_temperature, max_envelope_temperature=spec.constraints.max_temperature,
            clearance=flight.clearance, collocation=None, iterations=0, solve_time=0.0, reaction_delay=spec.reaction_delay,
            minimised=spec.objective.state,
        )
    return None


def _ground_only(spec: Specification, options: SolveOptions) -> tuple[Specification, SolveOptions]:
    """The same task over each flight's longest flight with no obstacle: what can be answered when one is not reached."""
    flights, intervals = [], options.intervals
    for flight in spec.flights:
        span = flight_span(flight.scenario, flight.clearance)
        flights.append(Flight(ground_only(flight.scenario, span), ClearanceRequirement(margin=flight.clearance.margin)))
        intervals = max(intervals, flight_intervals(span, options.intervals, span.duration))
    return replace(spec, flights=tuple(flights)), replace(options, intervals=intervals)


def solve(spec: Specification, options: SolveOptions | None = None, starts: warm.PointStarts | None = None) -> OptimizationResult:
    """Run a task: guess, phases, build, solve, verify or diagnose, result (see the module notes).

    Parameters
    ----------
    spec, options
        The task and how it is transcribed and solved.
    starts : PointStarts, optional
        A study point's warm starts (:mod:`launchopt.ocp.warm`); default the
        one :func:`launchopt.ocp.warm.starting_from` set, if any. Used for a
        task of one flight (a robust task's several flights solve cold).

    Returns
    -------
    OptimizationResult
        ``success`` only if Ipopt converged and every flight's re-simulation
        clears every constraint within ``options.tolerance``.

    Raises
    ------
    ParameterError
        A reaction delay past the end of the flight.
    SolverError
        The guess flight could not be integrated.
    """
    options = SolveOptions() if options is None else options
    refused = _no_liftoff(spec)
    if refused is not None:
        return refused
    planned = [_guess(spec, flight, options) for flight in spec.flights]
    why = next((p for p in planned if isinstance(p, str)), None)
    if why is not None:  # not reached: answer what can be answered, the ground over the longest flight
        return not_reached_result(why, solve(*_ground_only(spec, options)), spec.flights[0].clearance)
    grid = _shared_grid(spec, planned)
    planned = [_plan(p, options, spec.reaction_delay, grid) for p in planned]
    starts = warm.active() if starts is None else starts
    if len(planned) > 1 or grid is not None:
        starts = None
    if starts is None:
        problem, build_time, values = _build(spec, planned, options, grid)
        solution = problem.nlp.solve(**values)
        result = _result(spec, options, problem, planned, solution, build_time)
    else:
        result = _warm_solve(spec, options, planned, starts)
    if grid is not None:
        result.extras["control_grid"] = grid
    return result


def _warm_solve(spec: Specification, options: SolveOptions, planned: list[_Planned], starts: warm.PointStarts) -> OptimizationResult:
    """Solve from the nearest solved neighbour (cold on the warm-start solver without one); cold again if that fails.

    A failed warm solve is solved again cold, with the default options, unless
    the diagnosis proved the problem infeasible: the answer does not depend on
    where the solve started. A successful point is kept for the next ones.
    """
    key = _structure(spec, planned, options, None)
    problem, build_time, values = _build(spec, planned, options, warm_start=True)
    start = starts.nearest(key)
    if start is not None:
        values = {**values, "guess": start.variables, "lam_x0": start.bound_multipliers, "lam_g0": start.constraint_multipliers}
    solution = problem.nlp.solve(**values)
    result = _result(spec, options, problem, planned, solution, build_time)
    if not result.success and (result.diagnosis is None or result.diagnosis.clears):
        starts.retried_cold, starts.discarded_iterations = True, starts.discarded_iterations + solution.iterations
        problem, cold_build, values = _build(spec, planned, options)
        solution = problem.nlp.solve(**values)
        result = _result(spec, options, problem, planned, solution, build_time + cold_build)
    if result.success:
        starts.add(key, solution.start())
    return result


def _result(spec: Specification, options: SolveOptions, problem: LaunchNlp, planned: list[_Planned], solution: NlpSolution,
            build_time: float) -> OptimizationResult:
    """Verify a converged optimum or diagnose a failed solve, and assemble the result."""
    first, view = planned[0], problem.flights[0]
    variables = view.own(solution.variables)
    finite = all(np.all(np.isfinite(v)) for v in solution.variables.values())
    status = status_from_ipopt(solution.return_status) if finite else OptimizationStatus.INVALID_NUMBER
    value = spec.objective.value(view.model, variables["X"]) if finite else math.nan
    release = first.flight.scenario.launch.envelope_temperature
    if "Tg" in spec.free_initial:
        release = float(variables["X"][view.model.state_index("Tg"), 0]) if finite else math.nan
    verification = diagnosis = schedule = pilot = None
    if status.is_success:
        checked = [_verify(spec, options, v, f, v.own(solution.variables), release) for v, f in zip(problem.flights, planned)]
        verification, schedule, pilot = next((c for c in checked if not c[0].clears), checked[0])
        status, message = _verdict(spec, status, value, verification, schedule, pilot, first.flight.scenario)
        judged = tuple(c[0] for c in checked)
    else:
        judged = tuple(_diagnosis(spec, options, f) for f in planned)
        diagnosis = next((d for d in judged if not d.clears), judged[0])
        if not diagnosis.clears:
            status = OptimizationStatus.INFEASIBLE
            message = diagnose(diagnosis, spec.effort_words(), flight_end_words(first.flight.scenario),
                               spec.words.nothing.format(limit=celsius(spec.constraints.max_temperature)))
        else:
            message = (f"Ipopt stopped ({solution.return_status}) although {spec.flight_words()} clears every constraint, "
                       f"so the problem is feasible: see solver_status")
    return OptimizationResult(
        task=spec.task, success=status.is_success, status=status, solver_status=solution.return_status, message=message,
        objective=value if verification is not None else math.nan, launch_temperature=release,
        max_envelope_temperature=spec.constraints.max_temperature, clearance=first.flight.clearance,
        collocation=collocation_trajectory(view, first.plan, variables) if finite else None, iterations=solution.iterations,
        solve_time=solution.solve_time, build_time=build_time, verification=verification, diagnosis=diagnosis,
        intervals=first.plan.intervals, extras={"phase_plan": first.plan, "final_bounds": spec.constraints.final_bounds,
                                                "flights": tuple(zip((f.plan for f in planned), judged))},
        schedule=schedule, pilot_plan=pilot, reaction_delay=spec.reaction_delay, minimised=spec.objective.state,
    )


def _verify(spec: Specification, options: SolveOptions, view: FlightNlp, planned: _Planned, variables: dict, release: float):
    """Re-simulate one flight's optimum: (verification, burner schedule or None, pilot plan or None)."""
    scenario, clearance, limit = planned.flight.scenario, planned.flight.clearance, spec.constraints.max_temperature
    optimum = scenario
    if "Tg" in spec.free_initial:
        optimum = replace(scenario, launch=replace(scenario.launch, envelope_temperature=min(release, limit)))
    finals = spec.constraints
    if spec.controls is None:
        return verify_launch(optimum, clearance, limit, tolerance=options.tolerance), None, None
    schedule = burner_schedule(view, planned.plan, variables, scenario.simulation.duration)
    until = (planned.span.end_distance, planned.span.tail) if planned.span.auto else None
    verification = verify_schedule(optimum, schedule, clearance, limit, tolerance=options.tolerance,
                                   min_final_height=finals.final_minimum("z"), min_final_climb_rate=finals.final_minimum("vz"), until=until)
    return verification, schedule, _pilot_plan(spec, options, optimum, schedule, verification, clearance)


def _pilot_plan(spec: Specification, options: SolveOptions, scenario, schedule: BurnerSchedule, verification: Verification,
                clearance: ClearanceRequirement) -> PilotPlan:
    """Whole-burner plan of a verified (or not) optimum, re-simulated."""
    burns = pilot_burns(schedule, scenario.burners.count, min_burn=options.min_burn, resolution=options.plan_resolution,
                        burners_from=spec.reaction_delay)
    return verify_plan(
        scenario, burns, clearance, spec.constraints.max_temperature, min_burn=options.min_burn, resolution=options.plan_resolution,
        continuous_fuel=schedule.fuel(scenario.burners), continuous_clears=verification.clears, tolerance=options.tolerance,
        min_final_height=spec.constraints.final_minimum("z"), min_final_climb_rate=spec.constraints.final_minimum("vz"),
    )


def _verdict(spec: Specification, status: OptimizationStatus, value: float, verification: Verification,
             schedule: BurnerSchedule | None, pilot: PilotPlan | None, scenario) -> tuple[OptimizationStatus, str]:
    """The status and message of a converged optimum after its re-simulation."""
    burns = ""
    if schedule is not None:
        burns = schedule.describe()
        if spec.objective.state != "fuel_mass":
            burns += f", {schedule.fuel(scenario.burners):.4f} kg of propane"
        burns = f" ({burns})"
    if verification.clears:
        plan = "" if pilot is None else f"; {pilot.message}"
        return status, f"{spec.words.of(spec.words.answer, value)}{burns}; {verification.message}{plan}"
    return OptimizationStatus.VERIFICATION_FAILED, f"Ipopt converged to {spec.words.of(spec.words.value, value)}{burns} but the {verification.message}"


def _diagnosis(spec: Specification, options: SolveOptions, planned: _Planned) -> Verification:
    """The diagnosis flight of one flight, checked against its constraints."""
    scenario, clearance, limit = planned.flight.scenario, planned.flight.clearance, spec.constraints.max_temperature
    hot = spec.diagnosis.scenario(scenario)
    if planned.hottest is None:
        return verify_launch(hot, clearance, limit, tolerance=options.tolerance)
    return verify_schedule(hot, planned.hottest, clearance, limit, tolerance=options.tolerance,
                           min_final_height=spec.constraints.final_minimum("z"), min_final_climb_rate=spec.constraints.final_minimum("vz"))
