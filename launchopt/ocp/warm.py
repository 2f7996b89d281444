"""Warm starts of many related NLPs: each starts from its nearest solved neighbour of the same structure.

A study solves one NLP per point, and neighbouring points have neighbouring
optima. :class:`WarmStarts` keeps, per NLP structure, the solutions
(:class:`~launchopt.ocp.nlp.NlpStart`) of the points solved so far in this
process with their coordinates (the values of the study's varied keys); a
point asks for the solution nearest to its own coordinates. The distance is
Euclidean over the coordinates, each numeric one divided by its span over the
study (so 1 kn of wind and 10 kg of mass weigh as their shares of the grid),
each other one (a choice, a flag) 0 when equal and 1 when not.

The driver (:func:`launchopt.ocp.driver.solve`) reaches a point's view of the
store, a :class:`PointStarts`, through :func:`starting_from` (a context
variable: the tasks between the study and the driver do not pass it on), and
records there which neighbour it started from and whether it solved again cold.
"""

from __future__ import annotations

import collections
import contextlib
import contextvars
import math
import threading
from dataclasses import dataclass
from typing import Any, Hashable, Iterator, Sequence

from .nlp import NlpStart

__all__ = ["MAX_KEPT", "WarmStarts", "PointStarts", "starting_from", "active"]

#: Solutions kept per structure (the most recent): a grid point's nearest neighbours were solved
#: shortly before it (the point before it, and the one a row of the grid back). About 50 kB each
#: for 100 intervals.
MAX_KEPT = 256

_ACTIVE: contextvars.ContextVar["PointStarts | None"] = contextvars.ContextVar("launchopt_warm_start", default=None)


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


class WarmStarts:
    """The solved points of one study in this process, per NLP structure (thread-safe).

    Parameters
    ----------
    spans : sequence of float or None
        Per coordinate, its span over the study (max - min) for a numeric
        one; None for a choice. A span of 0 (a key with one value) ignores
        the coordinate.
    """

    def __init__(self, spans: Sequence[float | None]):
        self.spans = tuple(None if s is None else float(s) for s in spans)
        self._kept: dict[Hashable, collections.deque] = {}
        self._lock = threading.Lock()

    def distance(self, a: Sequence[Any], b: Sequence[Any]) -> float:
        """Relative distance of two points' coordinates (see the module notes)."""
        if len(a) != len(self.spans) or len(b) != len(self.spans):
            raise ValueError(f"expected {len(self.spans)} coordinates, got {len(a)} and {len(b)}")
        total = 0.0
        for x, y, span in zip(a, b, self.spans):
            fx, fy = _number(x), _number(y)
            if span is not None and fx is not None and fy is not None:
                total += 0.0 if span <= 0.0 else ((fx - fy) / span) ** 2
            else:
                total += 0.0 if x == y else 1.0
        return math.sqrt(total)

    def nearest(self, key: Hashable, coordinates: Sequence[Any]) -> tuple[int, NlpStart] | None:
        """(point index, solution) of the solved point of structure ``key`` nearest to ``coordinates``; None if none.

        Ties go to the most recently solved.
        """
        with self._lock:
            kept = list(self._kept.get(key, ()))
        best, best_distance = None, math.inf
        for index, where, start in reversed(kept):
            d = self.distance(where, coordinates)
            if d < best_distance:
                best, best_distance = (index, start), d
        return best

    def add(self, key: Hashable, index: int, coordinates: Sequence[Any], start: NlpStart) -> None:
        """Keep point ``index``'s solution (the oldest of its structure goes beyond :data:`MAX_KEPT`)."""
        with self._lock:
            self._kept.setdefault(key, collections.deque(maxlen=MAX_KEPT)).append((index, tuple(coordinates), start))

    def point(self, index: int, coordinates: Sequence[Any]) -> "PointStarts":
        """The view of point ``index`` (at ``coordinates``) the driver uses."""
        return PointStarts(self, index, tuple(coordinates))


@dataclass
class PointStarts:
    """One point's view of a :class:`WarmStarts`: what it started from, and what it solved.

    Attributes
    ----------
    started_from : int or None
        Index of the neighbour the point's warm solve started from; None: it started cold.
    retried_cold : bool
        The warm solve failed (not proven infeasible) and the point was solved again cold: the answer is that solve's.
    discarded_iterations : int
        Ipopt iterations of that failed solve (the result's ``iterations`` are the cold solve's).
    """

    store: WarmStarts
    index: int
    coordinates: tuple
    started_from: int | None = None
    retried_cold: bool = False
    discarded_iterations: int = 0

    def nearest(self, key: Hashable) -> NlpStart | None:
        """The nearest solved neighbour's solution of structure ``key`` (noted in :attr:`started_from`), or None."""
        found = self.store.nearest(key, self.coordinates)
        self.started_from = None if found is None else found[0]
        return None if found is None else found[1]

    def add(self, key: Hashable, start: NlpStart) -> None:
        """Keep this point's solution of structure ``key`` for the points after it."""
        self.store.add(key, self.index, self.coordinates, start)


@contextlib.contextmanager
def starting_from(point: PointStarts | None) -> Iterator[PointStarts | None]:
    """Make ``point`` the view :func:`active` returns inside the block (None: no warm starts)."""
    token = _ACTIVE.set(point)
    try:
        yield point
    finally:
        _ACTIVE.reset(token)


def active() -> PointStarts | None:
    """The view set by the innermost :func:`starting_from`, or None."""
    return _ACTIVE.get()
