"""The flight an optimisation plans: a fixed horizon, or ``auto`` (until the last obstacle is passed).

With ``optimize.horizon: auto`` (the default whenever there are obstacles)
the scenario reaching the tasks has ``simulation.auto`` set: its
``simulation.duration`` is the longest flight (``optimize.max_horizon``,
600 s by default) and ``simulation.tail`` the time flown after passing the
far edge of the last obstacle. The NLP's final time is then free: its last
phase boundary is that far edge, the phase after it lasts the tail
(:func:`launchopt.ocp.launch.launch_nlp` with ``free_horizon``), and the
ground is required over the whole flight. The re-simulations stop at the
same place (:func:`launchopt.integrate.passing_end`).

The initial guess is the hottest flight allowed, the one that drifts
furthest; if even it has not passed the last obstacle by the longest
flight, no cooler one does: the obstacle is ``not_reached``
(:func:`not_reached_message`).

Intervals: over a fixed horizon, ``intervals`` is the number of collocation
intervals. Over an auto flight it is the number per 60 s of the guess's
flight (at least ``intervals`` in all), in steps of a quarter of it, so a
150-s flight gets 150 one-second intervals at the default 60, not 60
intervals of 2.5 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..integrate import passing_end
from ..obstacles import ClearanceRequirement
from ..params import Scenario

__all__ = ["Span", "flight_span", "cut_guess", "flight_intervals", "not_reached_message", "ground_only", "flight_end_words", "planned_flight"]

_MAX_INTERVALS = 2000
_INTERVALS_PER = 60.0  #: [s] with an auto flight, ``intervals`` counts per this much flight


@dataclass(frozen=True)
class Span:
    """How long the planned flight is."""

    auto: bool  #: until the last obstacle is passed, plus ``tail``
    duration: float  #: the fixed horizon, or with ``auto`` the longest flight [s]
    tail: float  #: [s]
    end_distance: float | None  #: far edge of the last obstacle [m]


def flight_span(scenario: Scenario, clearance: ClearanceRequirement) -> Span:
    """The scenario's span; an auto flight ends at the last of ``clearance``'s obstacles."""
    settings = scenario.simulation
    end = max((o.far_edge for o in clearance.obstacles), default=None)
    return Span(bool(settings.auto and end is not None), float(settings.duration), float(settings.tail) if settings.auto else 0.0, end)


def cut_guess(span: Span, t: np.ndarray, states: np.ndarray, ix: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The guess flight up to its end (fixed: as it is); None when it never passes the last obstacle.

    Over a fixed horizon too, an obstacle the guess (the flight that drifts
    furthest) has not passed by the horizon is not reached: no cooler flight
    passes it, and a plan that left it out would ignore it.
    """
    if not span.auto:
        if span.end_distance is not None and not float(np.max(states[:, ix])) > span.end_distance:
            return None
        return t, states
    end = passing_end(t, states[:, ix], span.end_distance, span.tail)
    if end is None:
        return None
    return t[: end + 1], states[: end + 1]


def flight_intervals(span: Span, intervals: int, flight_time: float) -> int:
    """Collocation intervals for a flight of ``flight_time`` (see the module notes)."""
    if not span.auto:
        return intervals
    step = max(1, intervals // 4)
    wanted = math.ceil(intervals * flight_time / _INTERVALS_PER / step) * step
    return int(min(_MAX_INTERVALS, max(intervals, wanted)))


def flight_end_words(scenario: Scenario) -> str:
    """How the flight's end is named in messages."""
    if scenario.simulation.auto:
        return f"it passes the last obstacle (within {scenario.simulation.duration:g} s)"
    return f"the {scenario.simulation.duration:g} s horizon"


def not_reached_message(span: Span, clearance: ClearanceRequirement, x_end: float, z_end: float, what: str) -> str:
    """Where the hottest flight is at the longest flight, and what to change."""
    last = max(clearance.obstacles, key=lambda o: o.far_edge)
    where = f"at {z_end:.1f} m" if z_end >= 0.0 else "and sinking: it does not stay aloft that long"
    change = "raise optimize.max_horizon" if span.auto else "lengthen optimize.horizon (or use horizon: auto)"
    return (
        f"{last.name} (ending at {last.far_edge:g} m) is not reached within {span.duration:g} s: even {what} is only "
        f"{x_end:.1f} m downwind by then, {where}; {change}, or check the wind"
    )


def ground_only(scenario: Scenario, span: Span) -> Scenario:
    """The scenario over the longest flight with no obstacle: what can be answered when none is reached."""
    simulation = replace(scenario.simulation, auto=False, duration=span.duration, tail=0.0,
                         step=min(scenario.simulation.step, span.duration))
    return replace(scenario, obstacles=(), simulation=simulation)


def planned_flight(scenario: Scenario, clearance: ClearanceRequirement) -> Scenario:
    """The scenario a task flies: an auto flight ends at the last of the obstacles planned for (none: the longest flight)."""
    if not scenario.simulation.auto:
        return scenario
    if clearance.obstacles:
        return replace(scenario, obstacles=clearance.obstacles)
    return ground_only(scenario, flight_span(scenario, clearance))
