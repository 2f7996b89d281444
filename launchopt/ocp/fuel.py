"""The burner task: the least propane that clears everything, and the burner inputs both burner tasks check.

:func:`min_fuel` takes the release temperature as given and chooses the
burner fraction q(t) in [0, 1] of the installed power, held over each
collocation interval, after a reaction delay (before it q = 0: the delay's
end is a fixed-time phase boundary, see :mod:`launchopt.ocp.launch`). It
needs the ``open_envelope`` heat balance, dT_g/dt = (eta q P - losses) /
(m_g c_p): with the paper's frozen T_g a burn would only cost propane.

Its specification (:func:`fuel_task`) is run by :func:`launchopt.ocp.driver.solve`:
the optimum is judged by re-simulating its q(t)
(:func:`~launchopt.ocp.schedule.verify_schedule`) and then turned into a
pilot plan of whole burners (:mod:`launchopt.ocp.plan`), re-simulated on
its own. A failed solve is diagnosed on the hottest flight allowed
(:func:`~launchopt.ocp.schedule.hottest_schedule`): if even that one
violates a constraint, the problem is INFEASIBLE and the message says
which constraint, with its numbers. A release that does not lift is
INFEASIBLE before any solve.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Mapping

from ..checks import check_range
from ..errors import ParameterError
from ..obstacles import ClearanceRequirement
from ..params import Scenario, ThermalModel
from ..settings import Task
from .collocation import CollocationMethod
from .horizon import planned_flight
from .objective import FINAL_FUEL
from .plan import DEFAULT_MIN_BURN, DEFAULT_PLAN_RESOLUTION
from .result import OptimizationResult
from .solution import check_inputs
from .spec import Constraints, Controls, Diagnosis, Flight, SolveOptions, Specification, Words
from .verify import HEIGHT_TOLERANCE

__all__ = ["min_fuel", "fuel_task", "DEFAULT_FUEL_WEIGHT", "burner_inputs"]

#: Tie-break of min_launch_temperature with burners: the objective is T_g(0) + weight * propane. One
#: kelvin of release temperature is ~0.06 kg of propane's heat in the AX-9's 2,700 kg of hot air, so
#: 0.01 K/kg (one kelvin for 100 kg) never trades release temperature for propane unless a kelvin
#: would save more than 100 kg: the release temperature is the minimum, and the burns the least
#: propane that achieves it. [K/kg]
DEFAULT_FUEL_WEIGHT = 0.01

_FUEL_WORDS = Words(answer="minimum fuel {value:.4f} kg", value="{value:.4f} kg of propane", nothing="no burner schedule clears")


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


def fuel_task(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    release_temperature: float | None = None,
    max_envelope_temperature: float | None = None,
    reaction_delay: float = 0.0,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
    intervals: int = 100,
) -> Specification:
    """The specification of :func:`min_fuel`, its arguments checked.

    Objective: the propane at the end. No free initial state. Controls: the
    burners after ``reaction_delay``. Constraints: the ground, the obstacles,
    the never-exceed temperature along the whole flight and the terminal
    requirements. Diagnosis: the given release with the burners as hot as
    the never-exceed temperature allows.

    Parameters
    ----------
    scenario : Scenario
        The launch (``open_envelope`` heat balance, burners installed); its burn schedule is not used.
    clearance : ClearanceRequirement, optional
        Obstacles and margin; default none (ground only).
    release_temperature : float, optional
        Envelope temperature at release; default ``scenario.launch.envelope_temperature``. [K]
    max_envelope_temperature : float, optional
        Never-exceed envelope temperature; default ``scenario.thermal.never_exceed_temperature``. [K]
    reaction_delay : float
        Burners unavailable before this time after release. [s]
    min_final_height, min_final_climb_rate : float, optional
        Least height and vertical speed at the end of the flight. [m], [m/s]
    min_burn : float
        Shortest burn of the pilot plan. [s]
    intervals : int
        Collocation intervals (checked here, used by the driver).

    Raises
    ------
    ParameterError
        Invalid inputs (never for an infeasible problem).
    """
    clearance = ClearanceRequirement() if clearance is None else clearance
    limit = scenario.thermal.never_exceed_temperature if max_envelope_temperature is None else max_envelope_temperature
    check_inputs(scenario, clearance, limit, intervals)
    limit = float(limit)
    bounds = burner_inputs(scenario, reaction_delay, min_final_height, min_final_climb_rate, min_burn)
    release = scenario.launch.envelope_temperature if release_temperature is None else release_temperature
    release = _number("release_temperature", release, scenario.site.temperature, limit, "K (ambient to never-exceed)")
    scenario = replace(scenario, launch=replace(scenario.launch, envelope_temperature=release),
                       burners=replace(scenario.burners, schedule=()))
    final = tuple((name, low, high) for name, (low, high) in bounds.items())
    return Specification(Task.MIN_FUEL, FINAL_FUEL, (Flight(planned_flight(scenario, clearance), clearance),), Constraints(limit, final),
                         _FUEL_WORDS, controls=Controls(float(reaction_delay)), diagnosis=Diagnosis())


def min_fuel(
    scenario: Scenario,
    clearance: ClearanceRequirement | None = None,
    *,
    intervals: int = 100,
    method: CollocationMethod | str = CollocationMethod.LEGENDRE,
    degree: int = 3,
    smooth_abs: float = 1e-3,
    tolerance: float = HEIGHT_TOLERANCE,
    ipopt_options: Mapping[str, Any] | None = None,
    min_burn: float = DEFAULT_MIN_BURN,
    plan_resolution: float = DEFAULT_PLAN_RESOLUTION,
    **arguments,
) -> OptimizationResult:
    """The least propane after release that clears the ground, every obstacle and the terminal requirements.

    Minimises the burnt propane by the end of the planned flight over the
    burner fraction q in [0, 1] of the installed power, held over each
    collocation interval and 0 during the reaction delay, subject to the model
    (``open_envelope`` heat balance), z >= 0 after release, each obstacle's
    requirement over its span, ambient <= T_g <= the never-exceed temperature
    along the whole flight, and the terminal requirements if given.

    Parameters
    ----------
    scenario, clearance
        The launch, and the obstacles and margin (default none: ground only).
    intervals, method, degree, smooth_abs, tolerance, ipopt_options, min_burn, plan_resolution
        How it is transcribed, solved and verified: :class:`~launchopt.ocp.spec.SolveOptions`.
    **arguments
        The task's own: ``release_temperature``, ``max_envelope_temperature``,
        ``reaction_delay``, ``min_final_height``, ``min_final_climb_rate`` (:func:`fuel_task`).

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
    """
    spec = fuel_task(scenario, clearance, intervals=intervals, min_burn=min_burn, **arguments)
    from .driver import solve  # the NLP machinery, loaded when a task is solved

    return solve(spec, SolveOptions(intervals, method, degree, smooth_abs, tolerance, ipopt_options, min_burn, plan_resolution))
