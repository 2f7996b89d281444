"""Rising terrain downwind: a field that slopes up to a tree-lined ridge.

A clearance constraint like the other obstacles; the ground of the contact
model stays the flat launch field. The terrain's height is given at points
downwind and is linear in between; it is measured from the level of the launch
point (the launch field, z = 0). Over its span [first, last distance] the
balloon must keep z >= height(x) + margin; before the span the flat ground
applies (z >= 0, as everywhere), after it nothing more. A flight of
``horizon: auto`` lasts until the last point is passed.

In the optimal control each point the flight reaches is a phase boundary
(the requirement holds exactly there), and between two points the
requirement z >= a + b x is linear in the states: a linear constraint on every
node and collocation point of the phase (:func:`launchopt.ocp.launch.launch_nlp`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

from ..errors import ParameterError
from .base import MAX_HEIGHT, Clearance, ClearanceObstacle, ObstacleKey

__all__ = ["Terrain"]


@dataclass(frozen=True)
class Terrain(ClearanceObstacle):
    """Terrain rising downwind, piecewise linear between its points: ``type: terrain``.

    Attributes
    ----------
    name : str
        Name used in messages and summaries, e.g. ``"ridge"``.
    distances : tuple of float
        Downwind coordinates x of its points, strictly increasing, from the
        origin of x (the launch field); at least two. [m]
    heights : tuple of float
        Terrain height at each point above the level of the launch point. [m]
    """

    TYPE: ClassVar[str] = "terrain"
    KEYS: ClassVar[Mapping[str, ObstacleKey]] = {
        "name": ObstacleKey(unit=None, doc="name in messages and summaries"),
        "distances": ObstacleKey(many=True, doc="downwind distances of the terrain's points, increasing"),
        "heights": ObstacleKey(many=True, high=MAX_HEIGHT, doc="terrain height at each point above the launch point's level"),
    }

    name: str
    distances: tuple[float, ...]
    heights: tuple[float, ...]

    def __post_init__(self):
        for key in ("distances", "heights"):
            if isinstance(getattr(self, key), list):
                object.__setattr__(self, key, tuple(getattr(self, key)))
        self._check_keys()
        if len(self.heights) != len(self.distances):
            raise ParameterError("heights", f"expected one height per distance ({len(self.distances)}), got {len(self.heights)}")
        for index, (before, after) in enumerate(zip(self.distances, self.distances[1:]), start=1):
            if not after > before:
                raise ParameterError(f"distances[{index}]", f"expected distances increasing, got {after:g} m after {before:g} m")
        object.__setattr__(self, "distances", tuple(float(d) for d in self.distances))
        object.__setattr__(self, "heights", tuple(float(h) for h in self.heights))

    @property
    def distance(self) -> float:
        """Downwind coordinate of the first point. [m]"""
        return self.distances[0]

    @property
    def far_edge(self) -> float:
        """Downwind coordinate of the last point, where the terrain's requirement ends. [m]"""
        return self.distances[-1]

    @property
    def width(self) -> float:
        """Along-wind extent of the span. [m]"""
        return self.far_edge - self.distance

    @property
    def height(self) -> float:
        """Its highest point above the launch point's level. [m]"""
        return max(self.heights)

    def profile(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self.distances, self.heights

    def where(self, clearance: Clearance | None = None) -> str:
        span = f"{self.distance:g}-{self.far_edge:g} m"
        return f"at {span}" if clearance is None else f"at {clearance.distance:.0f} m (terrain {span})"

    def summary(self) -> dict[str, Any]:
        return {"type": self.TYPE, "distance_m": self.distance, "width_m": self.width, "height_m": self.height,
                "distances_m": list(self.distances), "heights_m": list(self.heights)}

    def draw(self, ax, margin: float = 0.0) -> None:
        ax.fill_between(self.distances, 0.0, self.heights, color="tab:brown", alpha=0.5, linewidth=0.0)
        ax.plot(self.distances, [h + margin for h in self.heights], color="tab:red", linestyle="--")
        top = self.heights.index(self.height)
        ax.annotate(self.name, (self.distances[top], self.height), textcoords="offset points", xytext=(3, 3), fontsize="small")
