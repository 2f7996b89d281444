"""The obstacle protocol: what every type of obstacle supplies to the rest of launchopt.

An obstacle type is a frozen dataclass deriving from :class:`ClearanceObstacle`.
It declares its YAML keys (:attr:`ClearanceObstacle.KEYS`, the one place its
keys, units and ranges are written) and its *profile*: the downwind distances
x_0 < ... < x_n at which the required height changes, and the height h_i to
clear at each, the requirement being linear in between::

    z(t) >= h(x(t)) + margin   while   x_0 <= x(t) <= x_n.

From the profile come the defaults of everything the other layers ask:

- :meth:`~ClearanceObstacle.edges`: the distances that are phase boundaries of the
  optimal-control transcription (a line has one);
- :meth:`~ClearanceObstacle.edge_heights` and :meth:`~ClearanceObstacle.bounds`: the
  requirement at each edge and, over each stretch between two edges, as a
  :class:`Bound` z >= a + b x (linear in the states, so the transcription states it
  exactly on every node and collocation point of the phase);
- :meth:`~ClearanceObstacle.clearance`: the tightest point of a sampled flight
  (verification, results, studies);
- :meth:`~ClearanceObstacle.where` and :meth:`~ClearanceObstacle.summary`: its
  description in messages and in ``summary.json``.

Each type draws itself (:meth:`~ClearanceObstacle.draw`, on a matplotlib Axes it is
given; nothing here imports matplotlib at import time). Plain floats and numpy, SI.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

import numpy as np

from ..checks import check_range, interval_text
from ..errors import ParameterError

__all__ = ["MAX_DISTANCE", "MAX_HEIGHT", "ObstacleKey", "Bound", "Clearance", "ClearanceObstacle", "check_name"]

MAX_DISTANCE = 1.0e5  #: [m] the same bound as Launch.distance
MAX_HEIGHT = 1.0e4  #: [m]


@dataclass(frozen=True)
class ObstacleKey:
    """One key of an obstacle type's YAML mapping.

    Attributes
    ----------
    unit : str or None
        SI unit of the number (``"m"``); None: a text (the name, the type).
    low, high : float
        Range of each number. [unit]
    required : bool
        The key must be given.
    many : bool
        A list of numbers (at least two), each in ``unit`` and the range.
    default : float or None
        Value of an optional number that is not given.
    doc : str
        What it is, in one line.
    """

    unit: str | None = "m"
    low: float = 0.0
    high: float = MAX_DISTANCE
    required: bool = True
    many: bool = False
    default: float | None = None
    doc: str = ""

    @property
    def interval(self) -> str:
        """The range as messages write it: ``[0, 10000] m``."""
        return interval_text(self.low, self.high, self.unit or "")

    def check(self, name: str, value) -> None:
        """ParameterError naming ``name`` unless ``value`` is valid for this key."""
        if self.unit is None:
            return
        if not self.many:
            check_range(name, value, self.low, self.high, self.unit)
            return
        if not isinstance(value, (tuple, list)) or len(value) < 2:
            raise ParameterError(name, f"expected a list of at least two numbers, got {value!r}")
        for index, item in enumerate(value):
            check_range(f"{name}[{index}]", item, self.low, self.high, self.unit)


@dataclass(frozen=True)
class Bound:
    """A requirement linear in the downwind distance: z >= intercept + slope x. [m], [-]"""

    intercept: float
    slope: float = 0.0

    @property
    def flat(self) -> bool:
        """The same height all along (a plain bound on z in the transcription)."""
        return self.slope == 0.0

    def at(self, x):
        """The required height at downwind distance(s) ``x``. [m]"""
        return self.intercept + self.slope * x


@dataclass(frozen=True)
class Clearance:
    """The tightest point of a flight over an obstacle: where it is closest to (or furthest below) the requirement."""

    required: float  #: height required there, margin included [m]
    achieved: float  #: the flight's height there [m]
    distance: float  #: its downwind distance [m]

    @property
    def slack(self) -> float:
        """achieved - required: negative when the flight is below the requirement. [m]"""
        return self.achieved - self.required


def check_name(name) -> None:
    """ParameterError unless ``name`` is a non-empty text."""
    if not isinstance(name, str) or not name.strip():
        raise ParameterError("name", f"expected a non-empty text, got {name!r}")


def _crossings(x: np.ndarray, z: np.ndarray, edge: float) -> np.ndarray:
    """Heights where the flight crosses ``edge`` (linear interpolation between the two samples around it)."""
    side = x - edge
    k = np.nonzero(side[:-1] * side[1:] < 0.0)[0]
    fraction = side[k] / (side[k] - side[k + 1])
    return z[k] + fraction * (z[k + 1] - z[k])


class ClearanceObstacle(ABC):
    """An obstacle the flight must clear. Subclasses are frozen dataclasses with a ``name`` field.

    Every type has ``name``, ``distance`` (near edge), ``far_edge``, ``width``
    (far_edge - distance) and ``height`` (its top above the ground) [m], and
    supplies :meth:`profile`, :meth:`draw` and :meth:`summary`; the rest
    follows from the profile unless a type overrides it.
    """

    TYPE: ClassVar[str]  #: its ``type:`` in a scenario file
    KEYS: ClassVar[Mapping[str, ObstacleKey]]  #: its YAML keys, besides ``type``
    name: str

    @abstractmethod
    def profile(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Increasing downwind distances [m] and the height to clear at each [m] (linear in between)."""

    @abstractmethod
    def draw(self, ax, margin: float = 0.0) -> None:
        """Draw the obstacle and its required height (dashed, ``margin`` above it) on the matplotlib Axes ``ax``."""

    @abstractmethod
    def summary(self) -> dict[str, Any]:
        """Its figures for ``summary.json`` (``type``, ``distance_m`` and the type's own, SI)."""

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> "ClearanceObstacle":
        """The obstacle from its YAML keys in SI (``type`` left out); optional keys take their declared defaults."""
        defaults = {key: spec.default for key, spec in cls.KEYS.items() if not spec.required}
        return cls(**{**defaults, **values})

    def _check_keys(self) -> None:
        """Check every declared key's value (for ``__post_init__``)."""
        check_name(self.name)
        for key, spec in self.KEYS.items():
            spec.check(key, getattr(self, key))

    @property
    def is_line(self) -> bool:
        """A single edge: crossed at one instant."""
        return len(self.edges()) == 1

    def edges(self) -> tuple[float, ...]:
        """Downwind distances at which the requirement starts, changes or ends: phase boundaries. [m]"""
        return self.profile()[0]

    def edge_heights(self, margin: float = 0.0) -> tuple[float, ...]:
        """Required height at each edge, margin included. [m]"""
        return tuple(h + margin for h in self.profile()[1])

    def bounds(self, margin: float = 0.0) -> tuple[Bound, ...]:
        """The requirement over each stretch between two consecutive edges (one fewer than the edges)."""
        distances, heights = self.profile()
        bounds = []
        for (x0, h0), (x1, h1) in zip(zip(distances, heights), zip(distances[1:], heights[1:])):
            slope = (h1 - h0) / (x1 - x0)
            bounds.append(Bound(h0 + margin - slope * x0, slope) if slope else Bound(h0 + margin))
        return tuple(bounds)

    def required_height(self, margin: float = 0.0) -> float:
        """The highest requirement over the obstacle, margin included. [m]"""
        return max(self.edge_heights(margin))

    def clearance(self, x, z, margin: float = 0.0) -> Clearance | None:
        """The tightest point of a sampled flight over the span [first, last edge].

        Parameters
        ----------
        x, z : numpy.ndarray
            Downwind distance and height at successive samples of one flight. [m]
        margin : float
            Added to the required height. [m]

        Returns
        -------
        Clearance or None
            The point of least z - h(x) among the samples inside the span and the
            points where the flight crosses an edge (z interpolated linearly between
            the two samples around the crossing); None when the flight never
            reaches the span.

        Notes
        -----
        x need not be monotonic: every crossing of every edge counts. Between two
        edges h is linear, so with samples a few centimetres apart the least
        z - h(x) is found to far below a millimetre.
        """
        x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
        distances, heights = self.profile()
        inside = (x >= distances[0]) & (x <= distances[-1])
        points = [(x[inside], z[inside])]
        for edge in sorted(set(distances)):
            heights_there = _crossings(x, z, edge)
            points.append((np.full(heights_there.size, edge), heights_there))
        at = np.concatenate([p[0] for p in points])
        flown = np.concatenate([p[1] for p in points])
        if at.size == 0:
            return None
        required = np.interp(at, distances, heights) + margin
        k = int(np.argmin(flown - required))
        return Clearance(float(required[k]), float(flown[k]), float(at[k]))

    def where(self, clearance: Clearance | None = None) -> str:
        """Where it applies, in words (``"at 150 m"``, ``"at 100-130 m"``); a type may name the tightest point."""
        if self.is_line:
            return f"at {self.distance:g} m"
        return f"at {self.distance:g}-{self.far_edge:g} m"

