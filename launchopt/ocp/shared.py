"""One burn plan for several flights: the burner fraction q(t) on a common fixed time grid.

A robust task flies one plan in every scenario (non-anticipative, open loop:
the pilot cannot know which wind it is). Each flight of the NLP has its own
phases, whose boundaries at the obstacle edges have free times that differ
from flight to flight, so per-interval controls would not line up. Instead q
is one value per interval of a :class:`ControlGrid` of fixed times shared by
every flight: each grid time is a fixed-time phase boundary of every flight
(like the reaction delay), so each collocation interval lies inside one grid
interval and holds its value (:meth:`ControlGrid.control_map`).

The grid runs from the reaction delay, in steps of about
:data:`CONTROL_STEP`, to just before the first obstacle edge the earliest of
the flights' guesses (each the hottest flight allowed, which drifts furthest)
reaches; after that time one value is held to the end. Every flight crosses
its edges no earlier than its guess does, so each crossing stays after the
last grid time, as its phase order says. Holding one value over the crossing
is the cost of a common grid: the optimum burns early (heat turns into height
only over time), so for a line to clear it is rarely a loss.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .phases import PhasePlan
from .schedule import BurnerSchedule

__all__ = ["CONTROL_STEP", "MAX_GRID_INTERVALS", "ControlGrid", "control_grid"]

CONTROL_STEP = 1.0  #: [s] about this long each interval of the common grid
MAX_GRID_INTERVALS = 40  #: at most this many grid intervals before the last grid time
_BEFORE_FIRST_EDGE = 0.9  #: the last grid time, as a share of the earliest guess's first crossing


@dataclass(frozen=True)
class ControlGrid:
    """q held over [0, t_1), [t_1, t_2), ..., [t_{K-1}, end): K values, the first 0 during the reaction delay.

    Attributes
    ----------
    times : tuple of float
        The interior times t_1 < ... < t_{K-1}, fixed-time boundaries of every flight. [s]
    available_from : float
        The reaction delay (0 or ``times[0]``): q = 0 before it. [s]
    """

    times: tuple[float, ...]
    available_from: float = 0.0

    @property
    def count(self) -> int:
        """K, the number of held values."""
        return len(self.times) + 1

    def control_map(self, plan: PhasePlan) -> tuple[int, ...]:
        """For each collocation interval of ``plan``, the index of the grid value it holds.

        A phase holds the value of the grid interval it starts in: the number of
        fixed-time boundaries before it.
        """
        fixed = [b.fixed_time for b in plan.boundaries]
        out = []
        for k, count in enumerate(plan.intervals):
            out += [sum(fixed[:k])] * count
        return tuple(out)

    def upper(self, controls: int) -> np.ndarray:
        """Upper bounds of the held values (controls x K): 0 during the reaction delay, else 1."""
        upper = np.ones((controls, self.count))
        if self.available_from > 0.0:
            upper[:, 0] = 0.0
        return upper

    def guess(self, schedule: BurnerSchedule, end: float) -> np.ndarray:
        """Each grid interval's mean of ``schedule`` up to ``end`` (1 x K). [-]"""
        edges = np.array([0.0, *self.times, max(end, self.times[-1] + 1e-3 if self.times else end)])
        burnt = np.interp(edges, schedule.edges, schedule.cumulative())
        return (np.diff(burnt) / np.maximum(np.diff(edges), 1e-9))[None, :]

    def schedule(self, fractions: np.ndarray, end: float) -> BurnerSchedule:
        """The held values as a :class:`BurnerSchedule` from release to ``end`` (the last one held to it)."""
        edges = np.array([0.0, *self.times, max(end, self.times[-1] if self.times else end)])
        return BurnerSchedule(edges, np.clip(np.asarray(fractions, dtype=float).ravel(), 0.0, 1.0))


def control_grid(available_from: float, first_crossing: float, step: float = CONTROL_STEP) -> ControlGrid:
    """The grid from the reaction delay to just before ``first_crossing`` (see the module notes).

    Parameters
    ----------
    available_from : float
        The reaction delay. [s]
    first_crossing : float
        The earliest time any flight's guess reaches an obstacle edge (or its end without one). [s]
    step : float
        About the length of a grid interval. [s]
    """
    last = _BEFORE_FIRST_EDGE * first_crossing
    start = available_from
    if last <= start + 1e-3:  # no room before the first edge: the delay alone (if any)
        return ControlGrid((start,) if start > 0.0 else (), available_from)
    count = min(MAX_GRID_INTERVALS, max(1, math.ceil((last - start) / step - 1e-9)))
    times = [start + (last - start) * i / count for i in range(count + 1)]
    if start <= 0.0:
        times = times[1:]
    return ControlGrid(tuple(float(t) for t in times), available_from)
