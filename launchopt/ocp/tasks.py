"""The optimisation tasks, each a specification run by the one driver, and the registry of them.

:func:`min_launch_temperature` (here) and :func:`~launchopt.ocp.fuel.min_fuel`
check their arguments and return a :class:`~launchopt.ocp.spec.Specification`
run by :func:`launchopt.ocp.driver.solve`. :data:`TASKS` maps each
:class:`~launchopt.settings.Task` to the run of its specification from a
scenario's ``optimize:`` settings, which :func:`launchopt.optimize` calls.

Adding a task: a member of :class:`~launchopt.settings.Task` (with its
description), and here its specification and its :data:`TASKS` entry. The
settings, the results, the study tasks and ``launchopt optimize --task``
follow from the enum.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable, Mapping

from ..errors import ParameterError
from ..obstacles import ClearanceRequirement
from ..params import Scenario
from ..settings import OptimizeSettings, RobustMethod, Task
from .collocation import CollocationMethod
from .fuel import DEFAULT_FUEL_WEIGHT, burner_inputs, fuel_task, min_fuel
from .horizon import planned_flight
from .objective import RELEASE_TEMPERATURE
from .plan import DEFAULT_MIN_BURN, DEFAULT_PLAN_RESOLUTION
from .result import OptimizationResult
from .solution import check_inputs
from .spec import DEFAULT_SMOOTH_ABS, Constraints, Controls, Diagnosis, Flight, SolveOptions, Specification, Words
from .verdicts import not_reached_result
from .verify import HEIGHT_TOLERANCE

__all__ = ["DEFAULT_SMOOTH_ABS", "TASKS", "min_launch_temperature", "release_temperature_task", "not_reached_result", "run_task"]

_RELEASE_WORDS = Words(answer="minimum release temperature {value:.3f} K ({celsius})", value="{value:.3f} K",
                       nothing="no release temperature up to {limit} clears")
_RELEASE_WITH_BURNERS_WORDS = Words(answer="minimum release temperature {value:.3f} K ({celsius}) with the burners", value="{value:.3f} K",
                                    nothing="no release temperature up to {limit} clears, whatever the burners do")


def release_temperature_task(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    max_envelope_temperature: float | None = None,
    intervals: int = 60,
    burners_allowed: bool = False,
    reaction_delay: float = 0.0,
    fuel_weight: float = DEFAULT_FUEL_WEIGHT,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
) -> Specification:
    """The specification of :func:`min_launch_temperature`, its arguments checked.

    Objective: T_g at release (+ ``fuel_weight`` * propane with burners). Free
    initial state: T_g, in [ambient, never-exceed]. Controls: the burners
    after ``reaction_delay`` when ``burners_allowed``. Constraints: the ground,
    the obstacles, the never-exceed temperature (and with burners the terminal
    requirements). Diagnosis: the flight released at the never-exceed
    temperature (with full burners, if allowed).

    Parameters
    ----------
    scenario : Scenario
        The launch; its envelope temperature and burn schedule are not used.
    clearance : ClearanceRequirement, optional
        Obstacles and margin; default none (ground only).
    max_envelope_temperature : float, optional
        Never-exceed envelope temperature; default the scenario's
        ``thermal.never_exceed_temperature`` (120 degC = 393.15 K unless set:
        coated nylon fabric loses strength fast above 120-125 degC, and T_g is
        the mean hot-air temperature, below the crown's; lower it for a margin). [K]
    intervals : int
        Collocation intervals (checked here, used by the driver).
    burners_allowed : bool
        Whether q(t) is a decision (``optimize.burners_allowed``); it needs
        burners and the ``open_envelope`` heat balance.
    reaction_delay : float
        With burners: burners unavailable before this time. [s]
    fuel_weight : float
        With burners: kelvin of release temperature one kilogram of propane counts for. [K/kg]
    min_final_height, min_final_climb_rate : float, optional
        With burners: terminal requirements at the end of the flight. [m], [m/s]
    min_burn : float
        With burners: shortest burn of the pilot plan. [s]

    Raises
    ------
    ParameterError
        Invalid inputs (never for an infeasible problem).
    """
    clearance = ClearanceRequirement() if clearance is None else clearance
    scenario = replace(scenario, burners=replace(scenario.burners, schedule=()))
    if isinstance(clearance, ClearanceRequirement):
        scenario = planned_flight(scenario, clearance)
    limit = scenario.thermal.never_exceed_temperature if max_envelope_temperature is None else max_envelope_temperature
    check_inputs(scenario, clearance, limit, intervals)
    limit = float(limit)
    if not isinstance(burners_allowed, bool):
        raise ParameterError("burners_allowed", f"expected True or False, got {burners_allowed!r}")
    controls, final, words, weight = None, (), _RELEASE_WORDS, 0.0
    if burners_allowed:
        bounds = burner_inputs(scenario, reaction_delay, min_final_height, min_final_climb_rate, min_burn)
        if isinstance(fuel_weight, bool) or not isinstance(fuel_weight, (int, float)) or not 0.0 <= fuel_weight < 1.0:
            raise ParameterError("fuel_weight", f"expected a number in [0, 1) K/kg, got {fuel_weight!r}")
        controls, words, weight = Controls(float(reaction_delay)), _RELEASE_WITH_BURNERS_WORDS, float(fuel_weight)
        final = tuple((name, low, high) for name, (low, high) in bounds.items())
    elif min_final_height is not None or min_final_climb_rate is not None:
        raise ParameterError("min_final_height", "terminal requirements need the burners (burners_allowed)")
    return Specification(
        Task.MIN_LAUNCH_TEMPERATURE, RELEASE_TEMPERATURE, (Flight(scenario, clearance),), Constraints(limit, final), words,
        free_initial=("Tg",), controls=controls, diagnosis=Diagnosis(release_temperature=limit), fuel_weight=weight,
    )


def min_launch_temperature(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    intervals: int = 60,
    method: CollocationMethod | str = CollocationMethod.LEGENDRE,
    degree: int = 3,
    smooth_abs: float = DEFAULT_SMOOTH_ABS,
    tolerance: float = HEIGHT_TOLERANCE,
    ipopt_options: Mapping[str, Any] | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
    plan_resolution: float = DEFAULT_PLAN_RESOLUTION,
    **arguments,
) -> OptimizationResult:
    """The least envelope temperature at release that clears the ground and every obstacle.

    Minimises T_g(0) over the planned flight subject to the model, z >= 0
    after release, each obstacle's requirement over its span and ambient <=
    T_g <= the never-exceed temperature; the rest of the release state is the
    scenario's. Without burners (the default; frozen T_g is the paper's
    assumption) the release temperature is the only decision. With
    ``burners_allowed`` the burner fraction q(t) after ``reaction_delay`` is a
    decision too, as in :func:`launchopt.ocp.min_fuel`, and the objective is
    T_g(0) + ``fuel_weight`` * propane: the propane term only breaks the tie
    among the schedules that achieve the least release temperature
    (:data:`launchopt.ocp.fuel.DEFAULT_FUEL_WEIGHT`); the result then has the
    schedule, its fuel and a pilot plan.

    Parameters
    ----------
    scenario, clearance
        The launch, and the obstacles and margin (default none: ground only).
    intervals, method, degree, smooth_abs, tolerance, ipopt_options, min_burn, plan_resolution
        How it is transcribed, solved and verified: :class:`~launchopt.ocp.spec.SolveOptions`
        (Ipopt's options override :data:`~launchopt.ocp.launch.DEFAULT_IPOPT_OPTIONS` and are
        part of the cached solver's key).
    **arguments
        The task's own: ``max_envelope_temperature``, ``burners_allowed``,
        ``reaction_delay``, ``fuel_weight``, ``min_final_height``,
        ``min_final_climb_rate`` (:func:`release_temperature_task`).

    Returns
    -------
    OptimizationResult
        ``success`` only if Ipopt converged and the re-simulation clears
        everything within ``tolerance``. When Ipopt fails, the flight at the
        never-exceed temperature (the best this balloon can do) is the
        diagnosis: if even it fails, INFEASIBLE, naming the constraint.
    """
    from .driver import solve  # the NLP machinery, loaded when a task is solved

    spec = release_temperature_task(scenario, clearance, intervals=intervals, min_burn=min_burn, **arguments)
    return solve(spec, SolveOptions(intervals, method, degree, smooth_abs, tolerance, ipopt_options, min_burn, plan_resolution))


def _task_arguments(settings: OptimizeSettings) -> dict[str, Any]:
    """The keyword arguments every task takes from the ``optimize:`` settings."""
    return {
        "max_envelope_temperature": settings.max_envelope_temperature,
        "intervals": settings.intervals,
        "reaction_delay": settings.reaction_delay,
        "min_final_height": settings.final_height_min,
        "min_final_climb_rate": settings.final_vertical_speed_min,
        "min_burn": settings.min_burn,
    }


def _run_min_launch_temperature(scenario: Scenario, settings: OptimizeSettings) -> OptimizationResult:
    if settings.robust is not None:
        return _robust(Task.MIN_LAUNCH_TEMPERATURE, scenario, settings)
    return min_launch_temperature(scenario, scenario.clearance, burners_allowed=settings.burners_allowed, **_task_arguments(settings))


def _run_min_fuel(scenario: Scenario, settings: OptimizeSettings) -> OptimizationResult:
    if settings.robust is not None:
        return _robust(Task.MIN_FUEL, scenario, settings)
    return min_fuel(scenario, scenario.clearance, **_task_arguments(settings))


def _robust(task: Task, scenario: Scenario, settings: OptimizeSettings) -> OptimizationResult:
    """The task over ``settings.uncertainty`` by ``settings.robust``'s method (:mod:`launchopt.ocp.robust`)."""
    from .chance import solve_chance  # the robust methods and the NLP machinery, loaded when used
    from .robust import RobustProblem
    from .worst_case import solve_worst_case

    arguments = _task_arguments(settings)
    intervals = arguments.pop("intervals")
    if task is Task.MIN_FUEL:
        def specify(one: Scenario, clearance: ClearanceRequirement) -> Specification:
            return fuel_task(one, clearance, intervals=intervals, **arguments)
    else:
        def specify(one: Scenario, clearance: ClearanceRequirement) -> Specification:
            return release_temperature_task(one, clearance, intervals=intervals, burners_allowed=settings.burners_allowed, **arguments)
    specify(scenario, scenario.clearance)  # the task's own checks, on the scenario's own values
    problem = RobustProblem(task, scenario, settings.uncertainty, settings.robust, specify,
                            SolveOptions(intervals=intervals, min_burn=settings.min_burn))
    method = solve_worst_case if settings.robust.method is RobustMethod.WORST_CASE else solve_chance
    return method(problem)


#: Each task's run from a scenario (over its planned flight) and its ``optimize:`` settings.
TASKS: dict[Task, Callable[[Scenario, OptimizeSettings], OptimizationResult]] = {
    Task.MIN_LAUNCH_TEMPERATURE: _run_min_launch_temperature,
    Task.MIN_FUEL: _run_min_fuel,
}


def run_task(scenario: Scenario, settings: OptimizeSettings) -> OptimizationResult:
    """Run ``settings.task`` on ``scenario`` (its obstacles and the settings' margin)."""
    return TASKS[settings.task](scenario, settings)
