"""A block across the wind: a powerline or a hedge (width 0), a stand of trees (a width), of one height."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

from .base import MAX_HEIGHT, ClearanceObstacle, ObstacleKey

__all__ = ["Obstacle"]


@dataclass(frozen=True)
class Obstacle(ClearanceObstacle):
    """A block across the wind, downwind of the release point: ``type: block``, the default.

    It occupies the along-wind span ``[distance, distance + width]`` of the
    downwind coordinate x (the model's state, from the same origin as
    ``Launch.distance``) up to ``height`` above the ground:
    z >= height + margin while distance <= x <= distance + width. A width of 0
    is a line across the wind, such as a powerline or a hedge, cleared at the
    instant x crosses it.

    Attributes
    ----------
    name : str
        Name used in messages and summaries, e.g. ``"powerline"``.
    distance : float
        Downwind coordinate x of the near (upwind) edge, from the origin of x
        (the launch field; ``Launch.distance`` is usually 0). [m]
    width : float
        Along-wind extent; 0 for a line. [m]
    height : float
        Height of its top above the ground. [m]
    """

    TYPE: ClassVar[str] = "block"
    KEYS: ClassVar[Mapping[str, ObstacleKey]] = {
        "name": ObstacleKey(unit=None, doc="name in messages and summaries"),
        "distance": ObstacleKey(doc="downwind distance of the near edge from the origin of x"),
        "width": ObstacleKey(required=False, default=0.0, doc="along-wind extent; 0 (the default): a line"),
        "height": ObstacleKey(high=MAX_HEIGHT, doc="height of the top above the ground"),
    }

    name: str
    distance: float
    width: float
    height: float

    def __post_init__(self):
        self._check_keys()

    @property
    def far_edge(self) -> float:
        """Downwind coordinate of the far (downwind) edge, distance + width. [m]"""
        return self.distance + self.width

    def profile(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        if self.width == 0.0:
            return (self.distance,), (self.height,)
        return (self.distance, self.far_edge), (self.height, self.height)

    def summary(self) -> dict[str, Any]:
        return {"type": self.TYPE, "distance_m": self.distance, "width_m": self.width, "height_m": self.height}

    def draw(self, ax, margin: float = 0.0) -> None:
        from matplotlib.patches import Rectangle

        required = self.height + margin
        if self.width > 0.0:
            ax.add_patch(Rectangle((self.distance, 0.0), self.width, self.height, color="tab:brown", alpha=0.5))
            ax.plot([self.distance, self.far_edge], [required] * 2, color="tab:red", linestyle="--")
        else:  # a line: mark the required height on it
            ax.plot([self.distance] * 2, [0.0, self.height], color="tab:brown", linewidth=3)
            ax.plot([self.distance], [required], color="tab:red", marker="_", markersize=24, markeredgewidth=2)
        ax.annotate(self.name, (self.distance, self.height), textcoords="offset points", xytext=(3, 3), fontsize="small")

