"""The launch as a multi-phase collocation NLP, with obstacle edges as phase boundaries.

The phases and their boundaries are :mod:`launchopt.ocp.phases`.

Structure and numbers
---------------------
The built solver depends only on the structure (:class:`FlightStructure` of
each flight: the model's options, the intervals per phase, which boundaries
have a fixed time, which phases have a sloped obstacle requirement, whether the
horizon is free; and the scheme, whether the controls are free, the
:class:`Objective`). Model parameters, the horizon, the fixed boundary times,
the sloped requirements, the fuel weight of the temperature objective and the
scaling are NLP parameters; initial state, obstacle distances and flat
requirements, the temperature limit, the control bounds and the terminal
requirements are bounds (:mod:`launchopt.ocp.values` sets them all).
:func:`launch_nlp` caches the built solver per structure.

Several flights
---------------
One NLP may hold several flights (the scenarios of a robust task), each with
its own model parameters, phases and grid. Their blocks are named with the
flight's prefix (:attr:`FlightNlp.prefix`: none for the first, ``flight1.``,
... after it); the states named ``shared`` start from the same release value in
every flight, and the objective reads the first flight. With free controls and
``shared_controls`` K > 0, q is one block ``Q`` (controls x K) that every
flight holds through its :attr:`FlightStructure.control_map` (the common grid of
:mod:`launchopt.ocp.shared`): one burn plan for every flight.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from typing import Any, Mapping

import casadi as ca
import numpy as np

from ..model import Model, ModelOptions, build_model
from .collocation import CollocationScheme, collocation_defects, collocation_scheme
from .nlp import BuiltNlp, NlpBuilder
from .objective import DEFAULT_IPOPT_OPTIONS, FINAL_FUEL, RELEASE_TEMPERATURE, Objective
from .phases import Boundary, Edge, PhasePlan, plan_phases

__all__ = [
    "DEFAULT_IPOPT_OPTIONS",
    "Edge",
    "Boundary",
    "PhasePlan",
    "plan_phases",
    "Objective",
    "RELEASE_TEMPERATURE",
    "FINAL_FUEL",
    "FlightStructure",
    "FlightNlp",
    "LaunchNlp",
    "launch_nlp",
]

@dataclass(frozen=True)
class FlightStructure:
    """What one flight's transcription is built from (hashable: part of the built solver's cache key)."""

    options: ModelOptions
    intervals: tuple[int, ...]  #: intervals in each phase (see :class:`PhasePlan`)
    fixed_boundaries: tuple[int, ...] = ()  #: boundaries whose time is an NLP parameter
    sloped_phases: tuple[int, ...] = ()  #: phases with a requirement z >= a + b x, b != 0 (linear constraints)
    free_horizon: bool = False  #: the flight ends a fixed tail after the last boundary (horizon: auto)
    control_map: tuple[int, ...] = ()  #: per interval, the column of the shared controls ``Q`` it holds (empty: its own ``U``)

    @classmethod
    def of(cls, options: ModelOptions, plan: PhasePlan, free_horizon: bool, control_map: tuple[int, ...] = ()) -> "FlightStructure":
        """The structure of a flight planned as ``plan``."""
        return cls(options, plan.intervals, plan.fixed_boundaries, plan.sloped_phases, free_horizon, tuple(control_map))


@dataclass(frozen=True, eq=False)
class FlightNlp:
    """One flight's part of a built launch NLP: what it was built for and the prefix of its blocks."""

    model: Model
    scheme: CollocationScheme
    structure: FlightStructure
    free_controls: bool
    prefix: str = ""

    @property
    def intervals(self) -> tuple[int, ...]:
        return self.structure.intervals

    @property
    def n_intervals(self) -> int:
        return sum(self.structure.intervals)

    @property
    def free_horizon(self) -> bool:
        return self.structure.free_horizon

    def key(self, name: str) -> str:
        """The NLP's name of this flight's block ``name``."""
        return self.prefix + name

    def own(self, blocks: Mapping[str, Any]) -> dict[str, Any]:
        """This flight's entries of a solution's blocks, by their unprefixed names (with shared controls, ``U`` from ``Q``)."""
        start = len(self.prefix)
        out = {name[start:]: value for name, value in blocks.items() if name.startswith(self.prefix) and "." not in name[start:]}
        if self.structure.control_map and "Q" in blocks:
            out["U"] = np.asarray(blocks["Q"])[:, list(self.structure.control_map)]
        return out


@dataclass(frozen=True, eq=False)
class LaunchNlp:
    """A built launch NLP and what it was built for."""

    nlp: BuiltNlp
    flights: tuple[FlightNlp, ...]
    objective: Objective
    shared: tuple[str, ...]  #: states whose release value every flight shares
    build_time: float  #: [s]


def _transcribe(nlp: NlpBuilder, flight: FlightNlp, first: bool, shared_controls=None) -> dict[str, Any]:
    """Declare one flight's parameters, variables and constraints; return the symbols the objective needs."""
    model, scheme, structure, key = flight.model, flight.scheme, flight.structure, flight.key
    nx, nu, d = model.n_states, model.n_controls, scheme.degree
    intervals, n = structure.intervals, flight.n_intervals
    p = nlp.parameter(key("model"), model.n_parameters)
    horizon = nlp.parameter(key("horizon"))
    boundary_times = nlp.parameter(key("boundary_times"), len(structure.fixed_boundaries))
    fuel_weight = nlp.parameter("fuel_weight") if first else None
    state_offset, state_scale = nlp.scaling(key("state"), nx)
    nlp.scaling(key("duration"), len(intervals))
    nlp.scaling(key("control"), nu)
    nodes = nlp.variable(key("X"), nx, n + 1, scaling=key("state"))
    points = nlp.variable(key("Xc"), nx, n * d, scaling=key("state"))
    durations = nlp.variable(key("durations"), len(intervals), 1, scaling=key("duration"))
    lengths = [durations[k] / count for k, count in enumerate(intervals) for _ in range(count)]
    if flight.free_controls and structure.control_map:
        controls = ca.horzcat(*[shared_controls[:, c] for c in structure.control_map for _ in range(d)])
    elif flight.free_controls:
        held = nlp.variable(key("U"), nu, n, scaling=key("control"))
        controls = ca.horzcat(*[held[:, j] for j in range(n) for _ in range(d)])
    else:
        controls = ca.SX.zeros(nu, n * d)
    collocation, continuity = collocation_defects(model.rhs, scheme, nodes, points, controls, lengths, p)
    nlp.constrain(key("collocation"), collocation, scale=ca.repmat(state_scale, 1, n * d))
    nlp.constrain(key("continuity"), continuity, scale=ca.repmat(state_scale, 1, n))
    if structure.free_horizon:
        max_horizon = nlp.parameter(key("max_horizon"))
        nlp.constrain(key("horizon"), durations[len(intervals) - 1] - horizon)
        nlp.constrain(key("max_horizon"), (ca.sum1(durations) - max_horizon) / max_horizon, lower=-np.inf, upper=0.0)
    else:
        nlp.constrain(key("horizon"), ca.sum1(durations) - horizon, scale=horizon)
    if structure.fixed_boundaries:
        elapsed = ca.vertcat(*[ca.sum1(durations[: k + 1]) for k in structure.fixed_boundaries])
        nlp.constrain(key("boundary_times"), elapsed - boundary_times, scale=horizon)
    if structure.sloped_phases:
        _sloped_requirements(nlp, flight, nodes, points, state_scale)
    return {"nodes": nodes, "offset": state_offset, "scale": state_scale, "fuel_weight": fuel_weight}


def _sloped_requirements(nlp: NlpBuilder, flight: FlightNlp, nodes, points, state_scale) -> None:
    """z - b x >= a on every collocation point of each sloped phase, and on its nodes whose x is not pinned.

    A boundary node at an obstacle edge has its x pinned to the edge (a bound), so there the
    requirement is the plain bound on z of :func:`~launchopt.ocp.values.launch_values`; a second, parallel
    constraint would only make the multipliers degenerate.
    """
    structure, d = flight.structure, flight.scheme.degree
    ix, iz = flight.model.state_index("x"), flight.model.state_index("z")
    offsets = np.concatenate([[0], np.cumsum(structure.intervals)]).astype(int)
    last_phase = len(structure.intervals) - 1
    slopes = nlp.parameter(flight.key("slopes"), 2, len(structure.sloped_phases))  # rows: intercept a, slope b
    rows = []
    for m, phase in enumerate(structure.sloped_phases):
        first = offsets[phase] + (1 if phase == 0 or phase - 1 not in structure.fixed_boundaries else 0)
        last = offsets[phase + 1] - (1 if phase < last_phase and phase not in structure.fixed_boundaries else 0)
        for column in [nodes[:, j] for j in range(first, last + 1)] + [points[:, j] for j in range(offsets[phase] * d, offsets[phase + 1] * d)]:
            rows.append(column[iz] - slopes[1, m] * column[ix] - slopes[0, m])
    nlp.constrain(flight.key("terrain"), ca.vertcat(*rows), lower=0.0, upper=np.inf, scale=state_scale[iz])


@functools.lru_cache(maxsize=32)
def launch_nlp(
    flights: tuple[FlightStructure, ...],
    scheme_key: tuple[str, int],
    free_controls: bool,
    objective: Objective,
    ipopt_options: tuple[tuple[str, Any], ...] = (),
    shared: tuple[str, ...] = (),
    shared_controls: int = 0,
) -> LaunchNlp:
    """Build (once per structure) the collocation NLP of a launch.

    Parameters
    ----------
    flights : tuple of FlightStructure
        Each flight's model and phase structure (usually one).
    scheme_key : (str, int)
        Collocation method and degree, e.g. ``("legendre", 3)``.
    free_controls : bool
        Controls are decision variables held over each interval, in [0, 1]
        by bounds; otherwise they are 0 (burners off).
    objective : Objective
        What to minimise (on the first flight).
    ipopt_options : tuple of (name, value)
        Extra solver options (hashable form).
    shared : tuple of str
        States whose release value every flight shares (with several flights).
    shared_controls : int
        With free controls, K > 0: one block ``Q`` of K held values (scaling
        group ``shared_control``) for every flight whose structure has a
        ``control_map``.

    Notes
    -----
    Per flight (its blocks named with :attr:`FlightNlp.prefix`), NLP parameters:
    ``model`` (the model's p), ``horizon`` [s] (with a free horizon, the tail,
    and ``max_horizon`` the longest flight), ``boundary_times`` (one per fixed
    boundary) [s], ``slopes`` (intercept and slope of each sloped phase) and
    the scaling groups ``state`` (per state row), ``duration`` (per phase) and
    ``control``; once, ``fuel_weight`` (the tie-break of the objective, in its
    unit per kilogram of propane). Variables: ``X`` (states at the N + 1
    nodes), ``Xc`` (at the N d collocation points), ``durations`` (per phase)
    and, with free controls, ``U`` (per interval). Constraints: collocation
    and continuity defects divided by the state scale, the durations summing
    to the horizon, per fixed boundary the durations before it summing to its
    time, and the sloped obstacle requirements (``terrain``).
    """
    started = time.perf_counter()
    scheme = collocation_scheme(*scheme_key)
    nlp = NlpBuilder("launch")
    common = None
    if free_controls and shared_controls:
        n_controls = build_model(flights[0].options).n_controls
        nlp.scaling("shared_control", n_controls)
        common = nlp.variable("Q", n_controls, shared_controls, scaling="shared_control")
    parts, views = [], []
    for index, structure in enumerate(flights):
        view = FlightNlp(build_model(structure.options), scheme, structure, free_controls, "" if index == 0 else f"flight{index}.")
        parts.append(_transcribe(nlp, view, index == 0, common))
        views.append(view)
    first = parts[0]
    model = views[0].model
    for index, part in enumerate(parts[1:], start=1):
        for name in shared:
            i = model.state_index(name)
            nlp.constrain(views[index].key(f"shared_{name}"), part["nodes"][i, 0] - first["nodes"][i, 0], scale=first["scale"][i])
    nodes, n = first["nodes"], views[0].n_intervals
    i = model.state_index(objective.state)
    cost = nodes[i, n if objective.at_end else 0]
    if objective.tie_break is not None:
        cost = cost + first["fuel_weight"] * nodes[model.state_index(objective.tie_break), n]
    built = nlp.build((cost - first["offset"][i]) / first["scale"][i], dict(ipopt_options))
    return LaunchNlp(built, tuple(views), objective, tuple(shared), time.perf_counter() - started)
