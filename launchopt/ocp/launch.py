"""The launch as a multi-phase collocation NLP, with obstacle edges as phase boundaries.

The phases and their boundaries are :mod:`launchopt.ocp.phases`.

Structure and numbers
---------------------
The built solver depends only on the structure: the model's options, the
scheme, the intervals per phase, whether the controls are free, which
boundaries have a fixed time and the objective. Model parameters, the
horizon, the fixed boundary times, the fuel weight of the temperature
objective and the scaling are NLP parameters; initial state, obstacle
distances and heights, the temperature limit, the control bounds and the
terminal requirements are bounds. :func:`launch_nlp` caches the built solver per structure.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from enum import Enum
from typing import Any

import casadi as ca
import numpy as np

from ..model import Model, ModelOptions, build_model
from .collocation import CollocationScheme, collocation_defects, collocation_scheme
from .nlp import BuiltNlp, NlpBuilder
from .phases import MIN_PHASE_DURATION, Boundary, Edge, PhasePlan, plan_phases

__all__ = [
    "DEFAULT_IPOPT_OPTIONS",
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

#: Ipopt options of the launch tasks, each overridden by an ``ipopt_options`` entry. ``max_wall_time``
#: [s] bounds one solve so that a sweep of thousands cannot stall on a point: Ipopt then returns
#: Maximum_WallTime_Exceeded, an ITERATION_LIMIT result with the raw status in ``solver_status``. It
#: is checked between iterations, not inside a factorisation (see
#: :data:`launchopt.ocp.nlp.IPOPT_LINEAR_SOLVER` for the one kind that took minutes). Measured on
#: case U with a powerline at 2,000 intervals (the most a scenario allows): 5 s for
#: min_launch_temperature, 7 s for min_fuel, so 60 s leaves a loaded machine ample room.
DEFAULT_IPOPT_OPTIONS: dict[str, Any] = {"ipopt.tol": 1e-9, "ipopt.max_iter": 300, "ipopt.max_wall_time": 60.0}

# Smallest scale of each state: below this, a state's range along the guess is no guide. [SI]
_SCALE_FLOOR = {"x": 1.0, "u": 0.1, "z": 1.0, "vz": 0.1, "Tg": 1.0, "fuel_mass": 0.1}


class LaunchObjective(str, Enum):
    """What the launch NLP minimises."""

    RELEASE_TEMPERATURE = "release_temperature"  #: T_g at t = 0 (+ fuel_weight * final fuel, a tie-break)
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
    fixed_boundaries: tuple[int, ...] = ()  #: boundaries whose time is an NLP parameter
    free_horizon: bool = False  #: the flight ends a fixed tail after the last boundary (horizon: auto)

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
    fixed_boundaries: tuple[int, ...] = (),
    free_horizon: bool = False,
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
    fixed_boundaries : tuple of int
        Boundaries (of the :class:`PhasePlan`) at a fixed time.
    free_horizon : bool
        The flight's length is free (``horizon: auto``): the last phase, after
        the last obstacle edge, lasts the NLP parameter ``horizon`` (the tail),
        and the whole flight at most the parameter ``max_horizon``.

    Notes
    -----
    NLP parameters: ``model`` (the model's p), ``horizon`` [s],
    ``boundary_times`` (one per fixed boundary) [s], ``fuel_weight`` (the
    RELEASE_TEMPERATURE objective is T_g(0) + fuel_weight * fuel(T), in
    kelvin per kilogram of propane: a tie-break among burn schedules) and the
    scaling groups ``state`` (per state row), ``duration`` (per phase) and
    ``control``. Variables: ``X`` (states at the N + 1 nodes), ``Xc`` (at the
    N d collocation points), ``durations`` (per phase) and, with free
    controls, ``U`` (per interval). Constraints: collocation and continuity
    defects divided by the state scale, the durations summing to the
    horizon and, per fixed boundary, the durations before it summing to its
    time.
    """
    started = time.perf_counter()
    model = build_model(options)
    scheme = collocation_scheme(*scheme_key)
    nx, nu, d = model.n_states, model.n_controls, scheme.degree
    n = sum(intervals)
    nlp = NlpBuilder("launch")
    p = nlp.parameter("model", model.n_parameters)
    horizon = nlp.parameter("horizon")
    boundary_times = nlp.parameter("boundary_times", len(fixed_boundaries))
    fuel_weight = nlp.parameter("fuel_weight")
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
    if free_horizon:
        max_horizon = nlp.parameter("max_horizon")
        nlp.constrain("horizon", durations[len(intervals) - 1] - horizon)
        nlp.constrain("max_horizon", (ca.sum1(durations) - max_horizon) / max_horizon, lower=-np.inf, upper=0.0)
    else:
        nlp.constrain("horizon", ca.sum1(durations) - horizon, scale=horizon)
    if fixed_boundaries:
        elapsed = ca.vertcat(*[ca.sum1(durations[: k + 1]) for k in fixed_boundaries])
        nlp.constrain("boundary_times", elapsed - boundary_times, scale=horizon)
    i = model.state_index("Tg")
    j = model.state_index("fuel_mass")
    if objective is LaunchObjective.RELEASE_TEMPERATURE:
        cost = (nodes[i, 0] + fuel_weight * nodes[j, n] - state_offset[i]) / state_scale[i]
    else:
        cost = (nodes[j, n] - state_offset[j]) / state_scale[j]
    built = nlp.build(cost, dict(ipopt_options))
    return LaunchNlp(built, model, scheme, tuple(intervals), free_controls, objective, time.perf_counter() - started,
                     tuple(fixed_boundaries), free_horizon)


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
    guess_controls: np.ndarray | None = None,
    burners_from: float = 0.0,
    final_bounds: dict[str, tuple[float, float]] | None = None,
    fuel_weight: float = 0.0,
    tail: float = 0.0,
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
        Duration after release; with a free horizon, the longest flight allowed. [s]
    initial_state : numpy.ndarray
        State at release; entries named in ``free_initial`` are decisions instead.
    free_initial : tuple of str
        States whose release value the NLP chooses (e.g. ``("Tg",)``).
    temperature_range : (float, float)
        Bounds of T_g over the whole flight: ambient and never-exceed. [K]
    guess_t, guess_states : numpy.ndarray
        A flight to start from (samples x states), over the horizon. [SI]
    guess_controls : numpy.ndarray, optional
        Its controls (samples x controls, each held from its sample on); default 0.
    burners_from : float
        The controls are held at 0 before this time, which must be 0 or a
        fixed-time boundary of the plan (the reaction delay). [s]
    final_bounds : dict, optional
        ``{state: (lower, upper)}`` at the horizon (terminal requirements). [SI]
    fuel_weight : float
        Weight of the final fuel in the RELEASE_TEMPERATURE objective. [K/kg]
    tail : float
        With a free horizon: the flight after the last boundary (at least
        :data:`MIN_PHASE_DURATION`). [s]
    """
    model, scheme = problem.model, problem.scheme
    d, n = scheme.degree, problem.n_intervals
    offsets = plan.node_offsets
    tail = max(float(tail), MIN_PHASE_DURATION)
    guess_end = plan.boundaries[-1].guess_time + tail if problem.free_horizon else horizon
    boundary_times = np.array([0.0] + [b.guess_time for b in plan.boundaries] + [guess_end])
    durations = np.maximum(np.diff(boundary_times), MIN_PHASE_DURATION)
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
        if boundary.fixed_time:  # its time is the constraint (see launch_nlp), not its place
            continue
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
    for name, (low, high) in (final_bounds or {}).items():
        i = model.state_index(name)
        node_low[i, n], node_high[i, n] = max(node_low[i, n], low), min(node_high[i, n], high)
    fixed = [b.guess_time for b in plan.boundaries if b.fixed_time]
    values: dict[str, Any] = {
        "parameters": {"model": parameters, "horizon": tail if problem.free_horizon else horizon, "boundary_times": np.array(fixed),
                       "fuel_weight": fuel_weight},
        "scaling": {"state": (state_offsets, state_scales), "duration": (0.0, guess_end), "control": (0.0, 1.0)},
        "bounds": {
            "X": (node_low, node_high),
            "Xc": (point_low, point_high),
            "durations": (MIN_PHASE_DURATION, horizon),
        },
        "guess": {"X": nodes_guess, "Xc": _interpolate(guess_t, guess_states, point_times), "durations": durations},
    }
    if problem.free_horizon:
        values["parameters"]["max_horizon"] = horizon
    if problem.free_controls:
        upper = np.ones((model.n_controls, n))
        if burners_from > 0.0:
            k = next((k for k, b in enumerate(plan.boundaries) if b.fixed_time and b.guess_time == burners_from), None)
            if k is None:
                raise ValueError(f"burners_from {burners_from:g} s is not a fixed-time boundary of the phase plan")
            upper[:, : plan.boundary_node(k)] = 0.0
        values["bounds"]["U"] = (0.0, upper)
        guess = np.zeros((model.n_controls, n))
        if guess_controls is not None:
            middles = 0.5 * (node_times[:-1] + node_times[1:])
            samples = np.clip(np.searchsorted(guess_t, middles, side="right") - 1, 0, len(guess_t) - 1)
            guess = np.asarray(guess_controls, dtype=float)[samples].T
        values["guess"]["U"] = np.minimum(guess, upper)
    return values
