"""The obstacles of a flight in downwind order, and the margin to keep above each."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import check_range
from ..errors import ParameterError
from .base import MAX_HEIGHT, ClearanceObstacle

__all__ = ["ClearanceRequirement", "achieved_clearance"]


@dataclass(frozen=True)
class ClearanceRequirement:
    """Obstacles in downwind order and the margin to keep above each.

    Attributes
    ----------
    obstacles : tuple of ClearanceObstacle
        Sorted by ``distance``, with disjoint spans (each obstacle's near edge
        strictly beyond the previous one's far edge) and distinct names. Two
        obstacles that touch or overlap are one obstacle: merge them.
    margin : float
        Clearance above every obstacle's requirement. [m]

    Raises
    ------
    ParameterError
        ``field`` is ``"obstacles"`` or ``"margin"``.
    """

    obstacles: tuple[ClearanceObstacle, ...] = ()
    margin: float = 0.0

    def __post_init__(self):
        if isinstance(self.obstacles, ClearanceObstacle) or not isinstance(self.obstacles, (tuple, list)):
            raise ParameterError("obstacles", f"expected a sequence of Obstacle, got {self.obstacles!r}")
        obstacles = tuple(self.obstacles)
        object.__setattr__(self, "obstacles", obstacles)
        check_range("margin", self.margin, 0.0, MAX_HEIGHT, "m")
        for index, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, ClearanceObstacle):
                raise ParameterError("obstacles", f"entry {index}: expected an Obstacle, got {obstacle!r}")
        names = [o.name for o in obstacles]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ParameterError("obstacles", f"expected distinct names, got {', '.join(duplicates)} more than once")
        for before, after in zip(obstacles, obstacles[1:]):
            _check_order(before, after)

    def __len__(self) -> int:
        return len(self.obstacles)

    def required_heights(self) -> tuple[float, ...]:
        """The highest requirement of each obstacle (height + margin for a block), in order. [m]"""
        return tuple(o.required_height(self.margin) for o in self.obstacles)


def _check_order(before: ClearanceObstacle, after: ClearanceObstacle) -> None:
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


def achieved_clearance(obstacle: ClearanceObstacle, x: np.ndarray, z: np.ndarray) -> float | None:
    """The flight's height at its tightest point over an obstacle (:meth:`ClearanceObstacle.clearance`).

    For a block, the least height of the flight over its span. None when the
    flight never reaches the span. [m]
    """
    clearance = obstacle.clearance(x, z)
    return None if clearance is None else clearance.achieved
