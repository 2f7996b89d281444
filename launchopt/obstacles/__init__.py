"""Obstacles downwind of the launch field and the clearance they demand.

Every obstacle type follows one protocol (:class:`ClearanceObstacle`, see
:mod:`launchopt.obstacles.base`): it supplies its edges, its requirement over
each stretch between them, its clearance measure on a sampled flight, its
description and its drawing, and the optimal control (:mod:`launchopt.ocp`),
the verification, the results, the plots and the studies ask it instead of
knowing it. A :class:`ClearanceRequirement` is the ordered set of obstacles
and the margin the balloon must keep above each, besides z(t) >= 0 over the
whole flight after release.

Types, by their ``type:`` in a scenario file (:data:`OBSTACLE_TYPES`):

``block``    :class:`Obstacle`, the default: a line (width 0) or a wide obstacle of one height.
``terrain``  :class:`Terrain`: rising terrain, piecewise linear between its points.

A new type is a module here with its class, and its entry in :data:`OBSTACLE_TYPES`.
Everything here is plain floats and numpy, SI units.
"""

from __future__ import annotations

from .base import Bound, Clearance, ClearanceObstacle, ObstacleKey
from .block import Obstacle
from .requirement import ClearanceRequirement, achieved_clearance
from .terrain import Terrain

__all__ = [
    "Bound",
    "Clearance",
    "ClearanceObstacle",
    "ClearanceRequirement",
    "DEFAULT_TYPE",
    "OBSTACLE_TYPES",
    "Obstacle",
    "ObstacleKey",
    "Terrain",
    "achieved_clearance",
]

#: Each obstacle type by its ``type:`` key; the scenario reader and the file schema read the keys from here.
OBSTACLE_TYPES: dict[str, type[ClearanceObstacle]] = {cls.TYPE: cls for cls in (Obstacle, Terrain)}
DEFAULT_TYPE = Obstacle.TYPE  #: an obstacle without ``type:``
