"""The launch as a multi-phase collocation NLP, with obstacle edges as phase boundaries.

Obstacle spans
--------------
The downwind distance x is a state, so "z >= h + margin while x is over the
span" is a constraint on an unknown stretch of time. We make that stretch
exact: every obstacle edge the flight reaches is a *phase boundary* whose
time is free, and the boundary node's x is pinned to the edge's distance
(a line obstacle has one boundary, a wide one two). Then

- a line obstacle is the lower bound z >= h + margin on one node, and
- a wide obstacle is the lower bound z >= h + margin on every node and
  collocation point of the phase between its two edges,

and the phase durations sum to the horizon. Every obstacle constraint is a
plain variable bound (so Ipopt never linearises an indicator, and changing a
distance or a height changes numbers, not the built solver). This assumes x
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

Intervals are shared among the phases in proportion to the guess's phase
durations (at least two each), so the structure, and with it the cached
solver, changes only when that rounding does.

Structure and numbers
---------------------
The built solver depends only on the structure: the model's options, the
scheme, the intervals per phase, whether the controls are free and the
objective. Model parameters, the horizon and the scaling are NLP parameters;
initial state, obstacle distances and heights and the temperature limit are
bounds. :func:`launch_nlp` caches the built solver per structure.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from enum import Enum
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ParameterError
from ..model import Model, ModelOptions, build_model
from ..obstacles import ClearanceRequirement
from .collocation import CollocationScheme, collocation_defects, collocation_scheme
from .nlp import BuiltNlp, NlpBuilder

__all__ = [
    "Edge",
    "Boundary",
    "PhasePlan",
    "plan_phases",
    "LaunchObjective",
    "LaunchNlp",
    "launch_nlp",
    "state_scaling",
    "launch_values",
]

# Smallest scale of each state: below this, a state's range along the guess is no guide. [SI]
_SCALE_FLOOR = {"x": 1.0, "u": 0.1, "z": 1.0, "vz": 0.1, "Tg": 1.0, "fuel_mass": 0.1}
_MIN_PHASE_DURATION = 1e-3  # [s] keeps every interval length positive


class Edge(str, Enum):
    """Which edge of an obstacle a phase boundary is."""

    LINE = "line"  #: the single crossing of a zero-width obstacle
    NEAR = "near"  #: entering a wide obstacle's span
    FAR = "far"  #: leaving it


@dataclass(frozen=True)
class Boundary:
    """A phase boundary: the flight crosses ``distance`` (an edge of obstacle ``obstacle``)."""

    obstacle: int  #: index into ClearanceRequirement.obstacles
    edge: Edge
    distance: float  #: [m]
    required_height: float  #: height + margin of the obstacle [m]
    guess_time: float  #: crossing time along the initial guess [s]


@dataclass(frozen=True)
class PhasePlan:
    """Phases between the reached obstacle edges, and the intervals of each.

    Phase k runs from boundary k - 1 (or release) to boundary k (or the
    horizon); ``span[k]`` is the obstacle it flies over, if any.
    """

    boundaries: tuple[Boundary, ...]
    intervals: tuple[int, ...]
    span: tuple[int | None, ...]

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


def plan_phases(clearance: ClearanceRequirement, t: np.ndarray, x: np.ndarray, n_intervals: int, min_intervals: int = 2) -> PhasePlan:
    """Phase boundaries at the obstacle edges reached along a guess flight, and intervals per phase.

    Parameters
    ----------
    clearance : ClearanceRequirement
        Obstacles and margin.
    t, x : numpy.ndarray
        Guess flight: times and downwind distances, x increasing. [s], [m]
    n_intervals : int
        Total collocation intervals, shared out in proportion to the guess's phase durations.
    min_intervals : int
        Fewest intervals in any phase.
    """
    horizon = float(t[-1])
    boundaries = []
    for index, (obstacle, required) in enumerate(zip(clearance.obstacles, clearance.required_heights())):
        edges = [(Edge.LINE, obstacle.distance)] if obstacle.is_line else [(Edge.NEAR, obstacle.distance), (Edge.FAR, obstacle.far_edge)]
        for edge, distance in edges:
            if x[-1] > distance:
                k = int(np.argmax(x > distance))  # first sample beyond the edge (x[0] < distance is checked by the caller)
                crossing = t[k - 1] + (t[k] - t[k - 1]) * (distance - x[k - 1]) / (x[k] - x[k - 1])
                boundaries.append(Boundary(index, edge, float(distance), float(required), float(crossing)))
    times = np.array([0.0] + [b.guess_time for b in boundaries] + [horizon])
    durations = np.maximum(np.diff(times), _MIN_PHASE_DURATION)
    n_phases = len(durations)
    if n_intervals < min_intervals * n_phases:
        raise ParameterError("intervals", f"expected at least {min_intervals * n_phases} for {n_phases} phases, got {n_intervals}")
    share = n_intervals * durations / durations.sum()
    counts = np.maximum(min_intervals, np.floor(share)).astype(int)
    while counts.sum() < n_intervals:  # largest remainder first
        counts[int(np.argmax(share - counts))] += 1
    while counts.sum() > n_intervals:
        counts[int(np.argmax(np.where(counts > min_intervals, counts - share, -np.inf)))] -= 1
    span = [None] * n_phases
    for k, boundary in enumerate(boundaries):
        if boundary.edge is Edge.NEAR:
            span[k + 1] = boundary.obstacle
    return PhasePlan(tuple(boundaries), tuple(int(c) for c in counts), tuple(span))


class LaunchObjective(str, Enum):
    """What the launch NLP minimises."""

    RELEASE_TEMPERATURE = "release_temperature"  #: T_g at t = 0
    FINAL_FUEL = "final_fuel"  #: fuel_mass at the horizon


@dataclass(frozen=True, eq=False)
class LaunchNlp:
    """A built launch NLP and what it was built for."""

    nlp: BuiltNlp
    model: Model
    scheme: CollocationScheme
    intervals: tuple[int, ...]
    free_controls: bool
    objective: LaunchObjective
    build_time: float  #: [s]

    @property
    def n_intervals(self) -> int:
        return sum(self.intervals)


@functools.lru_cache(maxsize=32)
def launch_nlp(
    options: ModelOptions,
    scheme_key: tuple[str, int],
    intervals: tuple[int, ...],
    free_controls: bool,
    objective: LaunchObjective,
    ipopt_options: tuple[tuple[str, Any], ...] = (),
) -> LaunchNlp:
    """Build (once per structure) the collocation NLP of a launch.

    Parameters
    ----------
    options : ModelOptions
        The model; its ``rhs`` is the dynamics.
    scheme_key : (str, int)
        Collocation method and degree, e.g. ``("legendre", 3)``.
    intervals : tuple of int
        Intervals in each phase (see :class:`PhasePlan`).
    free_controls : bool
        Controls are decision variables held over each interval, in [0, 1]
        by bounds; otherwise they are 0 (burners off).
    objective : LaunchObjective
        What to minimise.
    ipopt_options : tuple of (name, value)
        Extra solver options (hashable form).

    Notes
    -----
    NLP parameters: ``model`` (the model's p), ``horizon`` [s], and the
    scaling groups ``state`` (per state row), ``duration`` (per phase) and
    ``control``. Variables: ``X`` (states at the N + 1 nodes), ``Xc`` (at the
    N d collocation points), ``durations`` (per phase) and, with free
    controls, ``U`` (per interval). Constraints: collocation and continuity
    defects divided by the state scale, and the durations summing to the
    horizon.
    """
    started = time.perf_counter()
    model = build_model(options)
    scheme = collocation_scheme(*scheme_key)
    nx, nu, d = model.n_states, model.n_controls, scheme.degree
    n = sum(intervals)
    nlp = NlpBuilder("launch")
    p = nlp.parameter("model", model.n_parameters)
    horizon = nlp.parameter("horizon")
    state_offset, state_scale = nlp.scaling("state", nx)
    nlp.scaling("duration", len(intervals))
    nlp.scaling("control", nu)
    nodes = nlp.variable("X", nx, n + 1, scaling="state")
    points = nlp.variable("Xc", nx, n * d, scaling="state")
    durations = nlp.variable("durations", len(intervals), 1, scaling="duration")
    lengths = [durations[k] / count for k, count in enumerate(intervals) for _ in range(count)]
    if free_controls:
        held = nlp.variable("U", nu, n, scaling="control")
        controls = ca.horzcat(*[held[:, j] for j in range(n) for _ in range(d)])
    else:
        controls = ca.SX.zeros(nu, n * d)
    collocation, continuity = collocation_defects(model.rhs, scheme, nodes, points, controls, lengths, p)
    nlp.constrain("collocation", collocation, scale=ca.repmat(state_scale, 1, n * d))
    nlp.constrain("continuity", continuity, scale=ca.repmat(state_scale, 1, n))
    nlp.constrain("horizon", ca.sum1(durations) - horizon, scale=horizon)
    if objective is LaunchObjective.RELEASE_TEMPERATURE:
        i = model.state_index("Tg")
        cost = (nodes[i, 0] - state_offset[i]) / state_scale[i]
    else:
        i = model.state_index("fuel_mass")
        cost = (nodes[i, n] - state_offset[i]) / state_scale[i]
    built = nlp.build(cost, dict(ipopt_options))
    return LaunchNlp(built, model, scheme, tuple(intervals), free_controls, objective, time.perf_counter() - started)


def state_scaling(model: Model, guess_states: np.ndarray, temperature_range: tuple[float, float], least_height: float):
    """Offsets and scales of the states from physical reference values.

    Each state's scale is its largest magnitude along the guess, floored at a
    physical minimum (1 m, 0.1 m/s, ...); the height's at least the highest
    obstacle requirement. T_g is centred on the allowed range and scaled by
    its half width, so the release temperature the solver sees lies in [-1, 1].
    """
    offsets = np.zeros(model.n_states)
    scales = np.ones(model.n_states)
    for i, name in enumerate(model.state_names):
        scales[i] = max(float(np.max(np.abs(guess_states[:, i]))), _SCALE_FLOOR.get(name, 1.0))
    low, high = temperature_range
    i = model.state_index("Tg")
    offsets[i] = 0.5 * (low + high)
    scales[i] = max(0.5 * (high - low), _SCALE_FLOOR["Tg"])
    i = model.state_index("z")
    scales[i] = max(scales[i], least_height)
    return offsets, scales


def _interpolate(t: np.ndarray, states: np.ndarray, times: np.ndarray) -> np.ndarray:
    """States (rows: samples) at ``times``, linearly interpolated, as n_states x len(times)."""
    return np.vstack([np.interp(times, t, states[:, i]) for i in range(states.shape[1])])


def launch_values(
    problem: LaunchNlp,
    plan: PhasePlan,
    *,
    parameters: np.ndarray,
    horizon: float,
    initial_state: np.ndarray,
    free_initial: tuple[str, ...],
    temperature_range: tuple[float, float],
    guess_t: np.ndarray,
    guess_states: np.ndarray,
) -> dict[str, Any]:
    """Parameters, scaling, bounds and guess of a built launch NLP, as ``BuiltNlp.solve`` keywords.

    Parameters
    ----------
    problem : LaunchNlp
        The built NLP.
    plan : PhasePlan
        Its phases (made on the same guess).
    parameters : numpy.ndarray
        The model's parameter vector p. [SI]
    horizon : float
        Duration after release. [s]
    initial_state : numpy.ndarray
        State at release; entries named in ``free_initial`` are decisions instead.
    free_initial : tuple of str
        States whose release value the NLP chooses (e.g. ``("Tg",)``).
    temperature_range : (float, float)
        Bounds of T_g over the whole flight: ambient and never-exceed. [K]
    guess_t, guess_states : numpy.ndarray
        A flight to start from (samples x states), over the horizon. [SI]
    """
    model, scheme = problem.model, problem.scheme
    d, n = scheme.degree, problem.n_intervals
    offsets = plan.node_offsets
    boundary_times = np.array([0.0] + [b.guess_time for b in plan.boundaries] + [horizon])
    durations = np.maximum(np.diff(boundary_times), _MIN_PHASE_DURATION)
    lengths = np.concatenate([np.full(count, durations[k] / count) for k, count in enumerate(plan.intervals)])
    node_times = np.concatenate([[0.0], np.cumsum(lengths)])
    point_times = (node_times[:-1, None] + lengths[:, None] * scheme.tau[None, 1:]).ravel()

    ix, iz, it = (model.state_index(name) for name in ("x", "z", "Tg"))
    node_low, node_high = np.full((model.n_states, n + 1), -np.inf), np.full((model.n_states, n + 1), np.inf)
    point_low, point_high = np.full((model.n_states, n * d), -np.inf), np.full((model.n_states, n * d), np.inf)
    for low, high in ((node_low, node_high), (point_low, point_high)):
        low[iz, :] = 0.0  # on or above the ground
        low[it, :], high[it, :] = temperature_range  # ambient <= T_g <= never-exceed
    for k, boundary in enumerate(plan.boundaries):
        j = plan.boundary_node(k)
        node_low[ix, j] = node_high[ix, j] = boundary.distance  # the crossing: x(t_k) = edge
        if boundary.edge is Edge.LINE:  # a line is cleared at its crossing
            node_low[iz, j] = max(node_low[iz, j], boundary.required_height)
    for k, obstacle in enumerate(plan.span):
        if obstacle is not None:
            required = next(b.required_height for b in plan.boundaries if b.obstacle == obstacle)
            first, last = offsets[k], offsets[k + 1]
            node_low[iz, first : last + 1] = np.maximum(node_low[iz, first : last + 1], required)
            point_low[iz, first * d : last * d] = np.maximum(point_low[iz, first * d : last * d], required)
    for i, name in enumerate(model.state_names):
        if name not in free_initial:
            node_low[i, 0] = node_high[i, 0] = initial_state[i]

    nodes_guess = _interpolate(guess_t, guess_states, node_times)
    least_height = max([b.required_height for b in plan.boundaries], default=0.0)
    state_offsets, state_scales = state_scaling(model, guess_states, temperature_range, least_height)
    values: dict[str, Any] = {
        "parameters": {"model": parameters, "horizon": horizon},
        "scaling": {"state": (state_offsets, state_scales), "duration": (0.0, horizon), "control": (0.0, 1.0)},
        "bounds": {
            "X": (node_low, node_high),
            "Xc": (point_low, point_high),
            "durations": (_MIN_PHASE_DURATION, horizon),
        },
        "guess": {"X": nodes_guess, "Xc": _interpolate(guess_t, guess_states, point_times), "durations": durations},
    }
    if problem.free_controls:
        values["bounds"]["U"] = (0.0, 1.0)
        values["guess"]["U"] = 0.0
    return values
