"""From a solved launch NLP to the pieces of a result: its trajectory and its burner schedule."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping

import numpy as np

from ..errors import ParameterError
from ..obstacles import ClearanceRequirement
from ..params import Scenario
from .result import CollocationTrajectory
from .schedule import BurnerSchedule

if TYPE_CHECKING:  # annotations only: the NLP machinery loads when a task is solved
    from .launch import FlightNlp, PhasePlan

__all__ = ["celsius", "check_inputs", "node_times", "collocation_trajectory", "burner_schedule"]


def celsius(kelvin: float) -> str:
    """``"120.00 degC"``."""
    return f"{kelvin - 273.15:.2f} degC"


def check_inputs(scenario: Scenario, clearance: ClearanceRequirement, max_temperature: float, intervals: int) -> None:
    """ParameterError unless the inputs every launch task shares are valid."""
    if not isinstance(clearance, ClearanceRequirement):
        raise ParameterError("clearance", f"expected a ClearanceRequirement, got {clearance!r}")
    if isinstance(max_temperature, bool) or not isinstance(max_temperature, (int, float)) or not math.isfinite(max_temperature):
        raise ParameterError("max_envelope_temperature", f"expected a finite number, got {max_temperature!r}")
    ambient = scenario.site.temperature
    if not ambient < max_temperature <= 600.0:
        raise ParameterError(
            "max_envelope_temperature", f"expected a value in ({ambient:.2f}, 600] K (above ambient), got {max_temperature:g} K"
        )
    if isinstance(intervals, bool) or not isinstance(intervals, int) or not 4 <= intervals <= 2000:
        raise ParameterError("intervals", f"expected an integer in [4, 2000], got {intervals!r}")
    for obstacle in clearance.obstacles:
        if obstacle.distance <= scenario.launch.distance:
            raise ParameterError(
                "obstacles", f"{obstacle.name!r} at {obstacle.distance:g} m is not downwind of the release point "
                f"({scenario.launch.distance:g} m)"
            )


def node_times(plan: PhasePlan, variables: Mapping[str, np.ndarray]) -> np.ndarray:
    """Times of the N + 1 nodes of a solution (phases of free duration, equal intervals within each). [s]"""
    durations = variables["durations"].ravel()
    lengths = np.concatenate([np.full(count, durations[k] / count) for k, count in enumerate(plan.intervals)])
    return np.concatenate([[0.0], np.cumsum(lengths)])


def collocation_trajectory(problem: FlightNlp, plan: PhasePlan, variables: Mapping[str, np.ndarray]) -> CollocationTrajectory:
    """The solution's states at nodes and collocation points, in time order."""
    model, scheme = problem.model, problem.scheme
    nodes = node_times(plan, variables)
    lengths = np.diff(nodes)
    point_times = (nodes[:-1, None] + lengths[:, None] * scheme.tau[None, 1:]).ravel()
    held = variables["U"] if problem.free_controls else np.zeros((model.n_controls, problem.n_intervals))
    node_controls = np.hstack([held, held[:, -1:]])
    point_controls = np.repeat(held, scheme.degree, axis=1)
    t = np.concatenate([nodes, point_times])
    order = np.argsort(t, kind="stable")
    states = np.hstack([variables["X"], variables["Xc"]]).T[order]
    controls = np.hstack([node_controls, point_controls]).T[order]
    is_node = np.concatenate([np.ones(nodes.size, bool), np.zeros(point_times.size, bool)])[order]
    boundary_times = tuple(float(nodes[plan.boundary_node(k)]) for k in range(len(plan.boundaries)))
    return CollocationTrajectory(t[order], states, controls, is_node, model.state_names, model.control_names, boundary_times)


def burner_schedule(problem: FlightNlp, plan: PhasePlan, variables: Mapping[str, np.ndarray], horizon: float) -> BurnerSchedule:
    """The solution's burner fraction, held over each collocation interval (the last edge set to a fixed horizon)."""
    edges = node_times(plan, variables)
    if not problem.free_horizon:
        edges[-1] = horizon  # the durations sum to the horizon to Ipopt's tolerance
    fractions = variables["U"][problem.model.control_names.index("burner_fraction")] if problem.free_controls else np.zeros(edges.size - 1)
    return BurnerSchedule(np.maximum.accumulate(edges), fractions)
