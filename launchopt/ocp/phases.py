"""Phases of a launch: obstacle edges crossed and fixed times (the reaction delay) as boundaries.

Obstacle spans
--------------
The downwind distance x is a state, so "z >= h(x) + margin while x is over the
span" is a constraint on an unknown stretch of time. We make that stretch
exact: every edge of an obstacle (:meth:`~launchopt.obstacles.ClearanceObstacle.edges`:
a line's one, a block's two, every breakpoint of a terrain) that the flight
reaches is a *phase boundary* whose time is free, and the boundary node's x is
pinned to the edge's distance. Then

- each edge is the lower bound z >= its required height on one node, and
- between two edges the obstacle's requirement is linear in x
  (:meth:`~launchopt.obstacles.ClearanceObstacle.bounds`: z >= a + b x), and it holds
  on every node and collocation point of the phase between them: a plain bound
  on z when b = 0, a linear constraint z - b x >= a otherwise
  (:func:`launchopt.ocp.launch.launch_nlp`),

and the phase durations sum to the horizon. Every obstacle constraint is a
variable bound or a linear constraint (so Ipopt never linearises an indicator,
and changing a distance or a height changes numbers, not the built solver). This assumes x
increases with time, which holds for a balloon released from rest or moving
downwind (v_x = w - u > 0 after release); the verification re-simulates and
checks the spans on the integrator's samples whatever x does.

An edge the flight does not reach within the horizon is not a boundary: the
obstacle (or the rest of a wide one) lies beyond the horizon. The plan is
made on the initial-guess flight at the never-exceed temperature, the one
that drifts furthest (least inertial mass, Eq. 4), so an optimum cannot
reach an edge the plan left out. The converse is a known limit: an edge the
guess crosses only in the last moments may be out of reach of a cooler
optimum, and the pinned crossing then forces a hotter (safe-side) answer or
an infeasible NLP. Moving the horizon a few seconds settles such a case.

A *fixed-time* boundary (the end of the burners' reaction delay) is a
phase boundary too, but its time is pinned, not its distance: the
durations of the phases before it sum to the given time (a linear
constraint), so the controls of the intervals before it can be held at 0
by their bounds. The boundaries are ordered by their times along the guess;
as the guess is the flight that drifts furthest, an obstacle it crosses
after the delay is crossed after the delay by every other flight.

Intervals are shared among the phases in proportion to the guess's phase
durations (at least two each), so the structure, and with it the cached
solver, changes only when that rounding does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..errors import ParameterError
from ..obstacles import Bound, ClearanceRequirement

__all__ = ["MIN_PHASE_DURATION", "Edge", "Boundary", "PhasePlan", "plan_phases"]

MIN_PHASE_DURATION = 1e-3  #: [s] keeps every interval length positive


class Edge(str, Enum):
    """Which edge of an obstacle a phase boundary is."""

    LINE = "line"  #: the single crossing of a zero-width obstacle
    NEAR = "near"  #: entering a wide obstacle's span
    BREAK = "break"  #: inside a span, where its requirement changes slope (a terrain's breakpoint)
    FAR = "far"  #: leaving it
    TIME = "time"  #: not an edge: a boundary at a fixed time (the burners' reaction delay)


@dataclass(frozen=True)
class Boundary:
    """A phase boundary: the flight crosses ``distance`` (an edge of obstacle ``obstacle``),
    or, for ``Edge.TIME``, the clock reaches ``guess_time`` (fixed; obstacle None, distance NaN)."""

    obstacle: int | None  #: index into ClearanceRequirement.obstacles (None for a fixed time)
    edge: Edge
    distance: float  #: [m]
    required_height: float  #: the obstacle's requirement at this edge, margin included (0 for a fixed time) [m]
    guess_time: float  #: crossing time along the initial guess; the time itself for Edge.TIME [s]
    bound_after: Bound | None = None  #: the obstacle's requirement from this edge to its next one (None after the last)

    @property
    def fixed_time(self) -> bool:
        return self.edge is Edge.TIME


@dataclass(frozen=True)
class PhasePlan:
    """Phases between the reached obstacle edges, and the intervals of each.

    Phase k runs from boundary k - 1 (or release) to boundary k (or the
    horizon); ``bounds[k]`` is the requirement over it, z >= a + b x, when it
    flies over an obstacle's span.
    """

    boundaries: tuple[Boundary, ...]
    intervals: tuple[int, ...]
    bounds: tuple[Bound | None, ...]

    @property
    def n_intervals(self) -> int:
        return sum(self.intervals)

    @property
    def node_offsets(self) -> tuple[int, ...]:
        """Index of each phase's first node (and, last, of the final node)."""
        return tuple(int(v) for v in np.concatenate([[0], np.cumsum(self.intervals)]))

    def boundary_node(self, k: int) -> int:
        """Node index of boundary k (the end of phase k)."""
        return self.node_offsets[k + 1]

    @property
    def fixed_boundaries(self) -> tuple[int, ...]:
        """Indices of the boundaries at a fixed time."""
        return tuple(k for k, b in enumerate(self.boundaries) if b.fixed_time)

    @property
    def sloped_phases(self) -> tuple[int, ...]:
        """Indices of the phases whose requirement is sloped (a linear constraint of z and x)."""
        return tuple(k for k, b in enumerate(self.bounds) if b is not None and not b.flat)


#: Intervals are shared out among the phases in steps of n_intervals // INTERVAL_QUANTA (at least
#: 1). Each different split is a different NLP structure, built once (about 0.3 s at 60
#: intervals, in every worker process); shared out one by one, the 992-point launch envelope of
#: problems/ met 24 different splits, in steps of 1/12 of the intervals 6 (at most ~12 per plan shape).
INTERVAL_QUANTA = 12


def _largest_remainder(share: np.ndarray, total: int, least: int) -> np.ndarray:
    """Whole counts, each >= least, summing to total, nearest to share (largest remainder first)."""
    counts = np.maximum(least, np.floor(share)).astype(int)
    while counts.sum() < total:
        counts[int(np.argmax(share - counts))] += 1
    while counts.sum() > total:
        counts[int(np.argmax(np.where(counts > least, counts - share, -np.inf)))] -= 1
    return counts


def _share_intervals(durations: np.ndarray, n_intervals: int, min_intervals: int) -> np.ndarray:
    """Intervals per phase in proportion to the durations, the part above the minimum in steps.

    Every phase first gets ``min_intervals``; what the durations ask beyond
    that is shared out in steps of ``n_intervals // INTERVAL_QUANTA`` (largest
    remainder), and the intervals the steps leave over go to the longest
    phase. A phase never gets a whole step it does not need: short phases
    keep the minimum, and the long ones keep their share to within a step.
    With fewer than two steps per phase to share, one interval at a time.
    """
    share = n_intervals * durations / durations.sum()
    step = max(1, n_intervals // INTERVAL_QUANTA)
    if step == 1:
        return _largest_remainder(share, n_intervals, min_intervals)
    spare = n_intervals - min_intervals * len(durations)
    extra = np.maximum(share - min_intervals, 0.0)
    units = spare // step
    if units < 2 * len(durations) or extra.sum() <= 0.0:  # too few steps to share among these phases
        return _largest_remainder(share, n_intervals, min_intervals)
    counts = min_intervals + step * _largest_remainder(units * extra / extra.sum(), units, 0)
    counts[int(np.argmax(durations))] += n_intervals - counts.sum()  # the intervals left over by the steps
    return counts


def _edge_boundaries(clearance: ClearanceRequirement, t: np.ndarray, x: np.ndarray) -> list[Boundary]:
    """A boundary at every obstacle edge the guess flight crosses, with the obstacle's requirement there and after it."""
    boundaries = []
    for index, obstacle in enumerate(clearance.obstacles):
        edges, heights = obstacle.edges(), obstacle.edge_heights(clearance.margin)
        after = obstacle.bounds(clearance.margin) + (None,)
        kinds = [Edge.LINE] if len(edges) == 1 else [Edge.NEAR] + [Edge.BREAK] * (len(edges) - 2) + [Edge.FAR]
        for edge, distance, required, bound in zip(kinds, edges, heights, after):
            if x[-1] > distance:
                k = int(np.argmax(x > distance))  # first sample beyond the edge (x[0] < distance is checked by the caller)
                crossing = t[k - 1] + (t[k] - t[k - 1]) * (distance - x[k - 1]) / (x[k] - x[k - 1])
                boundaries.append(Boundary(index, edge, float(distance), float(required), float(crossing), bound))
    return boundaries


def plan_phases(
    clearance: ClearanceRequirement, t: np.ndarray, x: np.ndarray, n_intervals: int, min_intervals: int = 2,
    fixed_times: tuple[float, ...] = (),
) -> PhasePlan:
    """Phase boundaries at the obstacle edges reached along a guess flight, and intervals per phase.

    Parameters
    ----------
    clearance : ClearanceRequirement
        Obstacles and margin.
    t, x : numpy.ndarray
        Guess flight: times and downwind distances, x increasing. [s], [m]
    n_intervals : int
        Total collocation intervals, shared out in proportion to the guess's phase durations
        (in steps of ``n_intervals // INTERVAL_QUANTA``, so that nearby guesses share one built NLP).
    min_intervals : int
        Fewest intervals in any phase.
    fixed_times : tuple of float
        Times in (0, horizon) that are phase boundaries too (Edge.TIME). [s]
    """
    horizon = float(t[-1])
    boundaries = _edge_boundaries(clearance, t, x)
    for time_ in fixed_times:
        if not 0.0 < time_ < horizon:
            raise ParameterError("fixed_times", f"expected times in (0, {horizon:g}) s, got {time_:g} s")
        boundaries.append(Boundary(None, Edge.TIME, math.nan, 0.0, float(time_)))
    boundaries.sort(key=lambda b: b.guess_time)  # stable: a fixed time after an edge it coincides with
    times = np.array([0.0] + [b.guess_time for b in boundaries] + [horizon])
    durations = np.maximum(np.diff(times), MIN_PHASE_DURATION)
    n_phases = len(durations)
    if n_intervals < min_intervals * n_phases:
        raise ParameterError("intervals", f"expected at least {min_intervals * n_phases} for {n_phases} phases, got {n_intervals}")
    counts = _share_intervals(durations, n_intervals, min_intervals)
    bounds, inside = [None] * n_phases, None
    for k, boundary in enumerate(boundaries):  # a fixed time inside a span keeps its requirement
        if not boundary.fixed_time:
            inside = boundary.bound_after
        bounds[k + 1] = inside
    return PhasePlan(tuple(boundaries), tuple(int(c) for c in counts), tuple(bounds))
