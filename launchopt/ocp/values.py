"""The numbers of a built launch NLP: parameters, scaling, bounds and initial guess of each flight.

:func:`launch_values` fills, for one flight of a :class:`~launchopt.ocp.launch.LaunchNlp`,
everything :meth:`~launchopt.ocp.nlp.BuiltNlp.solve` takes: the ground and the
envelope temperature range on every node and collocation point, each obstacle
edge as the pinned x and the required z of its boundary node, each flat span as a
bound on z over its phase (sloped ones are constraints of the NLP, with their
intercepts and slopes as parameters here), the release state, the terminal
requirements, the burners' bounds, the scaling and the guess interpolated from
the guess flight. :func:`merge_values` joins several flights'.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..model import Model
from .launch import FlightNlp
from .phases import MIN_PHASE_DURATION, PhasePlan

__all__ = ["state_scaling", "launch_values", "merge_values"]

# Smallest scale of each state: below this, a state's range along the guess is no guide. [SI]
_SCALE_FLOOR = {"x": 1.0, "u": 0.1, "z": 1.0, "vz": 0.1, "Tg": 1.0, "fuel_mass": 0.1}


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


def _state_bounds(model: Model, plan: PhasePlan, d: int, initial_state, free_initial, temperature_range, final_bounds):
    """Lower and upper bounds of the node and collocation states: ground, T_g range, edges, flat spans, release, end."""
    n, offsets = plan.n_intervals, plan.node_offsets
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
        node_low[iz, j] = max(node_low[iz, j], boundary.required_height)  # the requirement at the edge
    for k, bound in enumerate(plan.bounds):
        if bound is not None and bound.flat:  # sloped ones are constraints (launch_nlp)
            first, last = offsets[k], offsets[k + 1]
            node_low[iz, first : last + 1] = np.maximum(node_low[iz, first : last + 1], bound.intercept)
            point_low[iz, first * d : last * d] = np.maximum(point_low[iz, first * d : last * d], bound.intercept)
    for i, name in enumerate(model.state_names):
        if name not in free_initial:
            node_low[i, 0] = node_high[i, 0] = initial_state[i]
    for name, (low, high) in (final_bounds or {}).items():
        i = model.state_index(name)
        node_low[i, n], node_high[i, n] = max(node_low[i, n], low), min(node_high[i, n], high)
    return (node_low, node_high), (point_low, point_high)


def _control_values(flight: FlightNlp, plan: PhasePlan, node_times, guess_t, guess_controls, burners_from: float):
    """Bounds (0 before ``burners_from``, else [0, 1]) and guess of the held controls."""
    model, n = flight.model, flight.n_intervals
    upper = np.ones((model.n_controls, n))
    if burners_from > 0.0:
        k = next((k for k, b in enumerate(plan.boundaries) if b.fixed_time and b.guess_time == burners_from), None)
        if k is None:
            raise ValueError(f"burners_from {burners_from:g} s is not a fixed-time boundary of the phase plan")
        upper[:, : plan.boundary_node(k)] = 0.0
    guess = np.zeros((model.n_controls, n))
    if guess_controls is not None:
        middles = 0.5 * (node_times[:-1] + node_times[1:])
        samples = np.clip(np.searchsorted(guess_t, middles, side="right") - 1, 0, len(guess_t) - 1)
        guess = np.asarray(guess_controls, dtype=float)[samples].T
    return (0.0, upper), np.minimum(guess, upper)


def launch_values(
    flight: FlightNlp,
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
    final_bounds: Mapping[str, tuple[float, float]] | None = None,
    fuel_weight: float = 0.0,
    tail: float = 0.0,
) -> dict[str, Any]:
    """Parameters, scaling, bounds and guess of one flight of a built launch NLP, as ``BuiltNlp.solve`` keywords.

    Parameters
    ----------
    flight : FlightNlp
        The flight's part of the built NLP (:attr:`LaunchNlp.flights`).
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
    final_bounds : mapping, optional
        ``{state: (lower, upper)}`` at the horizon (terminal requirements). [SI]
    fuel_weight : float
        Weight of the tie-break of the objective (the first flight's value counts). [objective unit/kg]
    tail : float
        With a free horizon: the flight after the last boundary (at least
        :data:`MIN_PHASE_DURATION`). [s]
    """
    model, scheme, key = flight.model, flight.scheme, flight.key
    tail = max(float(tail), MIN_PHASE_DURATION)
    guess_end = plan.boundaries[-1].guess_time + tail if flight.free_horizon else horizon
    boundary_times = np.array([0.0] + [b.guess_time for b in plan.boundaries] + [guess_end])
    durations = np.maximum(np.diff(boundary_times), MIN_PHASE_DURATION)
    lengths = np.concatenate([np.full(count, durations[k] / count) for k, count in enumerate(plan.intervals)])
    node_times = np.concatenate([[0.0], np.cumsum(lengths)])
    point_times = (node_times[:-1, None] + lengths[:, None] * scheme.tau[None, 1:]).ravel()
    nodes, points = _state_bounds(model, plan, scheme.degree, initial_state, free_initial, temperature_range, final_bounds)
    least_height = max([b.required_height for b in plan.boundaries], default=0.0)
    state_offsets, state_scales = state_scaling(model, guess_states, temperature_range, least_height)
    fixed = [b.guess_time for b in plan.boundaries if b.fixed_time]
    values: dict[str, Any] = {
        "parameters": {key("model"): parameters, key("horizon"): tail if flight.free_horizon else horizon,
                       key("boundary_times"): np.array(fixed)},
        "scaling": {key("state"): (state_offsets, state_scales), key("duration"): (0.0, guess_end), key("control"): (0.0, 1.0)},
        "bounds": {key("X"): nodes, key("Xc"): points, key("durations"): (MIN_PHASE_DURATION, horizon)},
        "guess": {key("X"): _interpolate(guess_t, guess_states, node_times), key("Xc"): _interpolate(guess_t, guess_states, point_times),
                  key("durations"): durations},
    }
    if not flight.prefix:
        values["parameters"]["fuel_weight"] = fuel_weight
    if flight.free_horizon:
        values["parameters"][key("max_horizon")] = horizon
    if plan.sloped_phases:
        sloped = [plan.bounds[k] for k in plan.sloped_phases]
        values["parameters"][key("slopes")] = np.array([[b.intercept for b in sloped], [b.slope for b in sloped]])
    if flight.free_controls and not flight.structure.control_map:  # shared controls: the caller sets Q
        values["bounds"][key("U")], values["guess"][key("U")] = _control_values(flight, plan, node_times, guess_t, guess_controls, burners_from)
    return values


def merge_values(values: list[dict[str, Any]]) -> dict[str, Any]:
    """The ``BuiltNlp.solve`` keywords of several flights' :func:`launch_values` together."""
    merged: dict[str, Any] = {}
    for part in values:
        for group, entries in part.items():
            merged.setdefault(group, {}).update(entries)
    return merged
