"""Obstacles downwind of the launch field and the clearance they demand.

An :class:`Obstacle` occupies the along-wind span ``[distance, distance + width]``
of the downwind coordinate ``x`` (the model's state, measured from the same
origin as ``Launch.distance``) up to ``height`` above the ground. A width of 0
is a line across the wind, such as a powerline or a hedge. A
:class:`ClearanceRequirement` is the ordered set of obstacles and the margin
the balloon must keep above each:

    z(t) >= height + margin   while   distance <= x(t) <= distance + width,

besides z(t) >= 0 over the whole horizon after release.

:func:`achieved_clearance` measures a sampled flight against one obstacle;
the optimal-control verification (:mod:`launchopt.ocp.verify`) uses it.
Everything here is plain floats and numpy, SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError

__all__ = ["Obstacle", "ClearanceRequirement", "achieved_clearance"]

_MAX_DISTANCE = 1.0e5  # [m] the same bound as Launch.distance
_MAX_HEIGHT = 1.0e4  # [m]


def _check(name: str, value: float, low: float, high: float, unit: str) -> None:
    """Raise ParameterError unless ``value`` is a finite number in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, f"expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(name, f"expected a finite number, got {value!r}")
    if value < low or value > high:
        raise ParameterError(name, f"expected a value in [{low:g}, {high:g}] {unit}, got {value:g} {unit}")


@dataclass(frozen=True)
class Obstacle:
    """An obstacle across the wind, downwind of the release point.

    Attributes
    ----------
    name : str
        Name used in messages and summaries, e.g. ``"powerline"``.
    distance : float
        Downwind coordinate x of the obstacle's near (upwind) edge, from the
        origin of x (the launch field; ``Launch.distance`` is usually 0). [m]
    width : float
        Along-wind extent; 0 for a line such as a powerline. [m]
    height : float
        Height of the obstacle's top above the ground. [m]
    """

    name: str
    distance: float
    width: float
    height: float

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ParameterError("name", f"expected a non-empty text, got {self.name!r}")
        _check("distance", self.distance, 0.0, _MAX_DISTANCE, "m")
        _check("width", self.width, 0.0, _MAX_DISTANCE, "m")
        _check("height", self.height, 0.0, _MAX_HEIGHT, "m")

    @property
    def far_edge(self) -> float:
        """Downwind coordinate of the far (downwind) edge, distance + width. [m]"""
        return self.distance + self.width

    @property
    def is_line(self) -> bool:
        """True for a zero-width obstacle (crossed at a single instant)."""
        return self.width == 0.0

    def required_height(self, margin: float) -> float:
        """Least height over the obstacle's span: height + margin. [m]"""
        return self.height + margin


@dataclass(frozen=True)
class ClearanceRequirement:
    """Obstacles in downwind order and the margin to keep above each.

    Attributes
    ----------
    obstacles : tuple of Obstacle
        Sorted by ``distance``, with disjoint spans (each obstacle's near edge
        strictly beyond the previous one's far edge) and distinct names. Two
        obstacles that touch or overlap are one obstacle: merge them.
    margin : float
        Clearance above every obstacle's top. [m]

    Raises
    ------
    ParameterError
        ``field`` is ``"obstacles"`` or ``"margin"``.
    """

    obstacles: tuple[Obstacle, ...] = ()
    margin: float = 0.0

    def __post_init__(self):
        if isinstance(self.obstacles, Obstacle) or not isinstance(self.obstacles, (tuple, list)):
            raise ParameterError("obstacles", f"expected a sequence of Obstacle, got {self.obstacles!r}")
        obstacles = tuple(self.obstacles)
        object.__setattr__(self, "obstacles", obstacles)
        _check("margin", self.margin, 0.0, _MAX_HEIGHT, "m")
        for index, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Obstacle):
                raise ParameterError("obstacles", f"entry {index}: expected an Obstacle, got {obstacle!r}")
        names = [o.name for o in obstacles]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ParameterError("obstacles", f"expected distinct names, got {', '.join(duplicates)} more than once")
        for before, after in zip(obstacles, obstacles[1:]):
            if after.distance < before.distance:
                raise ParameterError(
                    "obstacles",
                    f"expected obstacles sorted by distance, got {after.name!r} at {after.distance:g} m "
                    f"after {before.name!r} at {before.distance:g} m",
                )
            if after.distance <= before.far_edge:
                raise ParameterError(
                    "obstacles",
                    f"expected disjoint spans, got {after.name!r} starting at {after.distance:g} m "
                    f"within {before.name!r} ({before.distance:g}-{before.far_edge:g} m); merge them into one obstacle",
                )

    def __len__(self) -> int:
        return len(self.obstacles)

    def required_heights(self) -> tuple[float, ...]:
        """height + margin of each obstacle, in order. [m]"""
        return tuple(o.required_height(self.margin) for o in self.obstacles)


def achieved_clearance(obstacle: Obstacle, x: np.ndarray, z: np.ndarray) -> float | None:
    """Least height of a sampled flight over an obstacle's span.

    Parameters
    ----------
    obstacle : Obstacle
        The obstacle.
    x, z : numpy.ndarray
        Downwind distance and height at successive samples of one flight. [m]

    Returns
    -------
    float or None
        The minimum of z over the samples inside the span and over the points
        where the flight crosses either edge (linear interpolation between
        the two samples around the crossing); None when the flight never
        reaches the span. [m]

    Notes
    -----
    x need not be monotonic: every crossing of either edge counts. With
    samples a few centimetres apart the linear interpolation of z at an edge
    is exact to far below a millimetre.
    """
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    low, high = obstacle.distance, obstacle.far_edge
    heights = list(z[(x >= low) & (x <= high)])
    for edge in {low, high}:
        side = x - edge
        crossing = np.nonzero(side[:-1] * side[1:] < 0.0)[0]
        for k in crossing:
            fraction = side[k] / (side[k] - side[k + 1])
            heights.append(z[k] + fraction * (z[k + 1] - z[k]))
    return float(min(heights)) if heights else None
