"""``simulate_many``: many launches that differ only in parameters, in one vectorised call.

The points go in batches through :mod:`launchopt.integrate`: the packed
fixed-step grid (:func:`~launchopt.integrate.mapped_grid`) mapped over the
points, ground contact located for every point that touches down at once
(:func:`~launchopt.integrate.locate_contacts`, the locator of
:func:`launchopt.simulate`), and the columns from
:func:`~launchopt.integrate.flight_summary` (that of ``Trajectory.summary``),
under the flat-summary names of ``results.csv``. The points are checked by
:mod:`launchopt.studies.points`, at once on arrays where a check has an array
twin (a point that does not pass there is built and checked alone, for its
message); their parameter vectors, release states and summaries are computed
once per batch on arrays.

With RK4, ``simulate_many`` equals separate ``simulate(..., method="rk4")``
calls (tests/test_studies_batch.py). From :data:`AUTO_JIT_POINTS` points on
(or with ``jit=True``) the grid is compiled to C, with the parameters that
are 0 at every point folded in, and it runs in a background thread while
this thread builds and checks the next batch's points and summarises the
batch before. Accuracy against cvodes and timings: BENCHMARKS.md.
"""

from __future__ import annotations

import collections
import collections.abc
import concurrent.futures
import dataclasses
import functools
import math
import time
from typing import Any, Mapping

import casadi as ca
import numpy as np

from ..compiled import compiled, compiler_available, evaluate, jit_setting
from ..errors import ParameterError, ScenarioError, SolverError
from ..integrate import PACK, contact_steps, flight_summary, ground_substeps, integrate_packs, integrator, locate_contacts
from ..integrate import mapped_grid as _mapped_grid
from ..integrate import sample_grid as _sample_grid  # noqa: F401 - launchopt.benchmarks compiles it ahead
from ..integrate import step_controls, step_function
from ..model import build_model, model_options
from ..params import AfterContact, Method, Scenario, ThermalModel
from ..params import require_scenario
from ..scenario import SCHEMA
from ..simulate import simulate
from .execute import available_cpus
from .keys import KeyKind, resolve_key
from .keys import check_overrides
from .points import Points, View, column_rule, parameter_matrix, recomputed_entries
from .results import flatten

__all__ = ["simulate_many", "BATCH_COLUMNS"]

_SECTIONS = ("balloon", "site", "wind", "thermal", "burners", "distortion", "ground", "launch")
_FLOAT_COLUMNS = (
    "wind_speed_m_s", "static_lift_N", "inert_weight_N", "initial_aero_lift_N", "envelope_temperature_K",
    "max_height_m", "time_of_max_height_s", "distance_at_max_height_m",
    "ground_contact_time_s", "ground_contact_distance_m", "ground_contact_vertical_speed_m_s",
    "max_ground_penetration_m", "fuel_kg", "max_envelope_temperature_K",
    "final_time_s", "final_distance_m", "final_height_m", "final_slip_speed_m_s", "final_vertical_speed_m_s",
    "final_envelope_temperature_K", "final_fuel_kg",
)
_BOOL_COLUMNS = ("success", "lifted_off", "launch_condition_met", "event_ground_contact", "never_exceed_exceeded")
#: Columns of :func:`simulate_many` besides the overridden keys (flat-summary names).
BATCH_COLUMNS = ("status", "message", *_BOOL_COLUMNS, "ground_contacts_count", *_FLOAT_COLUMNS)
#: Without ``jit`` and ``LAUNCHOPT_JIT``, simulate_many compiles its grid from this many points on (when a
#: C compiler is present): compiling costs well under a second once per machine, grid and set of folded
#: zero parameters (the library is cached on disk), which pays from a few hundred to a few thousand points.
AUTO_JIT_POINTS = 1000
#: The pipeline's background thread runs only numeric evaluations, while this thread builds
#: CasADi Functions (maps for new batch sizes); that needs CasADi's thread-safe reference counts.
PIPELINED = "CASADI_WITH_THREADSAFE_SYMBOLICS" in ca.CasadiMeta.compiler_flags()


def _check_key(scenario: Scenario, path: str) -> str:
    key = resolve_key(path, None, path)
    section, name = key.section, key.name
    if section not in _SECTIONS or key.kind is not KeyKind.NUMBER:
        raise ScenarioError(f"simulate_many varies numeric parameters of one built integrator; {path!r} changes the model or its grid (use a study)", None, path)
    if name not in {f.name for f in dataclasses.fields(getattr(scenario, section))}:
        raise ScenarioError(f"simulate_many takes the SI fields of the scenario; {path!r} is converted by the scenario file (give site.pressure)", None, path)
    profiles = SCHEMA[section][name].profiles
    if profiles and scenario.wind.profile.value not in profiles:
        raise ScenarioError(f"only used by the {', '.join(profiles)} profile, not by {scenario.wind.profile.value}", None, path)
    return path


def _use_jit(jit: bool | None, count: int) -> bool:
    if jit is not None:
        return bool(jit)
    setting = jit_setting()
    if setting is not None:
        return setting
    return count >= AUTO_JIT_POINTS and compiler_available()


def default_threads() -> int:
    """Threads of the compiled grid by default: one fewer than this process's CPUs (at least 1)."""
    return max(1, available_cpus() - 1)


def _whole_number(value, name: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name}: expected a whole number >= 1, got {value!r}")


def _value_arrays(scenario: Scenario, overrides: Mapping[str, Any]) -> tuple[dict[str, np.ndarray], int]:
    """The checked keys' values, each broadcast to the number of points, and that number."""
    keys = [_check_key(scenario, path) for path in overrides]
    arrays = {key: np.atleast_1d(np.asarray(overrides[key], dtype=float)) for key in keys}
    count = max((a.size for a in arrays.values()), default=1)
    for key, values in arrays.items():
        if values.ndim != 1 or values.size not in (1, count):
            raise ScenarioError(f"expected {count} values (one per point) or one, got shape {values.shape}", None, key)
        arrays[key] = np.broadcast_to(values, (count,)).copy()
    return arrays, count


def simulate_many(scenario: Scenario, overrides: Mapping[str, Any], method: Method | str | None = None, *, batch_size: int = 256,
                  jit: bool | None = None, threads: int | None = None) -> dict[str, np.ndarray]:
    """Simulate one launch for many parameter values at once.

    Parameters
    ----------
    scenario : Scenario
        The base launch; its horizon and step are the grid of every point.
    overrides : mapping of str to array-like
        Dotted key -> SI values, one per point (all the same length; a scalar
        applies to every point), e.g. ``{"wind.speed": [0.0, 2.0, 4.0]}`` [m/s].
        Numeric fields of balloon, site, wind, thermal, burners, distortion,
        ground and launch; each point is validated by the parameter dataclasses.
    method : {"rk4", "rk2", "euler", "cvodes"}, optional
        Fixed-step methods run vectorised (``Function.map``); an adaptive one
        (``cvodes``) runs :func:`launchopt.simulate` point by point (the
        reference). Default rk4.
    batch_size : int
        Points per mapped call, integrated and summarised together (bounds
        the memory: batch x steps x states floats).
    jit : bool, optional
        Compile the grid to C (:mod:`launchopt.compiled`; the same
        arithmetic, equal to the interpreted batch to 1e-12 relative).
        Default: ``LAUNCHOPT_JIT`` when set (1 or 0), else compile from
        :data:`AUTO_JIT_POINTS` points on if a C compiler is present. Without
        a compiler: the interpreted map, with a notice.
    threads : int, optional
        Threads of the compiled mapped call (``Function.map(..., "thread",
        n)``); default one fewer than the CPUs this process may use (at
        least 1): the calling thread builds, checks and summarises the other
        batches meanwhile. Use 1 inside worker processes. The interpreted map
        runs in one thread.

    Returns
    -------
    dict of str to numpy.ndarray
        The overridden keys and :data:`BATCH_COLUMNS`, one entry per point, in
        order. An invalid point has ``success`` False, ``status``
        ``invalid_scenario`` and the reason in ``message``; NaN elsewhere.

    Raises
    ------
    ScenarioError
        Unknown key, a key that changes the model or its grid, or values of unequal length.
    TypeError
        ``scenario`` is not a Scenario, or a value is not a number (a bool is not).
    """
    require_scenario(scenario, "simulate_many")
    check_overrides(overrides, "simulate_many")
    method = Method.RK4 if method is None else Method.parse(method)
    _whole_number(batch_size, "batch_size")
    threads = default_threads() if threads is None else threads
    _whole_number(threads, "threads")
    arrays, count = _value_arrays(scenario, overrides)
    columns = _empty_columns(count, arrays)
    points = Points(scenario, list(arrays))
    rows = np.column_stack(list(arrays.values())).tolist() if arrays else [[]] * count
    if integrator(method).adaptive or scenario.simulation.auto:  # point by point (auto: each flight ends where it passes)
        _simulate_one_by_one(points, rows, method, columns)
        return columns
    compile_grid = _use_jit(jit, count)
    # The interpreted map gains little from threads; the compiled one runs on `threads` threads beside this one.
    plan = _Plan(scenario, set(points.sections), method, compile_grid, threads if compile_grid else 1)
    _simulate_vectorised(plan, points, rows, batch_size, columns)
    return columns


def _simulate_one_by_one(points: Points, rows: list, method: Method, columns: dict) -> None:
    for i, view in _views(points, rows, range(len(rows)), columns).items():
        try:
            _store(columns, i, _from_summary(simulate(points.scenario(view), method=method).summary()))
        except SolverError as exc:
            _store(columns, i, {"status": exc.status or "solver_error", "message": str(exc)})


def _views(points: Points, rows: list, indices, columns: dict, table: np.ndarray | None = None) -> _Views:
    """The valid points among ``indices`` as views; the invalid ones recorded in ``columns``.

    With ``table`` (``rows`` as an array), the points that pass every check judged on arrays at once
    (:meth:`Points.passing`) are built without checking each again; the others one by one.
    """
    views = _Views(points, rows)
    indices = np.asarray(indices, dtype=int)
    passing = points.passing(table[indices]) if table is not None and indices.size else np.zeros(indices.size, bool)
    views.trusted.update(dict.fromkeys(indices[passing].tolist()))
    for i in indices[~passing].tolist():
        try:
            views.checked[i] = points.point(rows[i])
        except ParameterError as exc:
            _store(columns, i, {"status": "invalid_scenario", "message": f"{exc.field}: {exc.message}"})
    return views


class _Views(collections.abc.Mapping):
    """The valid points of a batch by index: those checked one by one as views, those that passed on arrays
    (:meth:`Points.passing`) built as views (:meth:`Points.trusted`) only where one is read (the
    vectorised rules read the first and the last: :func:`~launchopt.studies.points.column_rule`)."""

    def __init__(self, points: Points, rows: list):
        self.points, self.rows, self.checked, self.trusted = points, rows, {}, {}

    def __getitem__(self, i: int) -> View:
        if i in self.checked:
            return self.checked[i]
        if i not in self.trusted:
            raise KeyError(i)
        view = self.trusted[i]
        if view is None:
            self.trusted[i] = view = self.points.trusted(self.rows[i])
        return view

    def __iter__(self):
        return iter(sorted({*self.checked, *self.trusted}))

    def __len__(self) -> int:
        return len(self.checked) + len(self.trusted)


class _Selected(collections.abc.Sequence):
    """``[views[i] for i in indices]`` without building the views until each is read."""

    def __init__(self, views: Mapping[int, View], indices: np.ndarray):
        self.views, self.indices = views, indices

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self.views[int(i)] for i in self.indices[k]]
        return self.views[int(self.indices[k])]

    def __len__(self) -> int:
        return len(self.indices)


def _from_summary(summary: Mapping[str, Any]) -> dict[str, Any]:
    flat = flatten(summary)
    values = {name: flat[name] for name in BATCH_COLUMNS if name in flat}
    values.update(success=True, event_ground_contact=summary["ground_contact"] is not None, ground_contacts_count=len(summary["ground_contacts"]))
    return values


def _empty_columns(count: int, overrides: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    columns: dict[str, np.ndarray] = {key: np.array(values, dtype=float) for key, values in overrides.items()}
    columns.update({name: np.full(count, np.nan) for name in _FLOAT_COLUMNS})
    columns.update({name: np.zeros(count, bool) for name in _BOOL_COLUMNS})
    columns["ground_contacts_count"] = np.zeros(count, int)
    columns["status"] = np.full(count, "", dtype=object)
    columns["message"] = np.full(count, "", dtype=object)
    return columns


def _store(columns: dict, i: int, values: Mapping[str, Any]) -> None:
    for name, value in values.items():
        if name in columns:
            columns[name][i] = value


def _store_rows(columns: dict, rows: np.ndarray, values: Mapping[str, np.ndarray]) -> None:
    for name, value in values.items():
        columns[name][rows] = value


@dataclasses.dataclass(frozen=True)
class _Work:
    """Valid points of one batch that share a model (with or without the ground model), ready to integrate."""

    options: Any
    model: Any
    indices: np.ndarray
    x0: np.ndarray
    p: np.ndarray
    held: np.ndarray
    limits: np.ndarray


@dataclasses.dataclass(frozen=True)
class _GroundModes:
    natural_frequency: float
    damping_ratio: float


class _Plan:
    """What every batch of one simulate_many call shares: the grid, controls, models and folded zeros."""

    def __init__(self, base: Scenario, changed: set[str], method: Method, jit: bool, threads: int):
        settings = base.simulation
        self.base, self.changed, self.method, self.jit, self.threads = base, changed, method, jit, threads
        self.n_steps = max(1, math.ceil(settings.duration / settings.step - 1e-9))
        self.h = settings.duration / self.n_steps
        self.t = self.h * np.arange(self.n_steps + 1)
        self.controls = step_controls(base.burners, self.t)[None, :]
        self.release_control = base.burners.fraction(0.0, settings.step)
        self.continues = base.ground.after_contact is AfterContact.CONTINUE
        self.stops = not self.continues
        self.burner_heats = base.thermal.model is ThermalModel.OPEN_ENVELOPE and any(b.burners for b in base.burners.schedule)
        self.free = build_model(model_options(base))
        self.models = {uses_ground: (options, build_model(options)) for uses_ground in (False, True)
                       for options in [model_options(base, ground=uses_ground)]}  # without and with the ground model
        # Parameters 0 in the base whose rules read no changed section are 0 at every point (case U:
        # the distortion coefficients, the unused heat-loss and burner entries, the wind's height offset):
        # folded into the grid as constants: the same result (tests/test_compiled.py).
        self.base_p = self.free.parameters(base)
        self.recomputed = recomputed_entries(self.free, base, changed)
        self.zeros = tuple(j for j in range(self.base_p.size) if self.base_p[j] == 0.0 and j not in self.recomputed)

    def release(self, points: list, values: View) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Parameter vectors, release states, whether held on the ground, never-exceed limits: one row a point.

        ``values``: the same points as one view of arrays (:meth:`Points.columns`): the rules run once on it.
        """
        base, free, changed, count = self.base, self.free, self.changed, len(points)
        p = parameter_matrix(free, self.base_p, self.recomputed, points, values)
        x0 = _initial_states(free, values.launch if "launch" in changed else base.launch, p)
        release_control = np.full((free.n_controls, count), self.release_control)
        accel = evaluate(_mapped_rhs(free, count), x0.T, release_control, p.T)[0][free.state_index("vz")]
        on_ground = (x0[:, free.state_index("z")] <= 0.0) & (x0[:, free.state_index("vz")] <= 0.0)
        limits = (column_rule(_never_exceed, points, values) if "thermal" in changed
                  else np.full(count, base.thermal.never_exceed_temperature))
        return p, x0, on_ground & (accel <= 0.0), limits

    def prepare(self, points: Mapping[int, Any], columns: dict, values) -> list[_Work]:
        """Release quantities of the valid points; the ones held on the ground recorded; the rest as work.

        ``values(indices)``: those points as one view of arrays (:meth:`Points.columns`).
        """
        if not points:
            return []
        indices = np.array(sorted(points), dtype=int)
        p, x0, held, limits = self.release(_Selected(points, indices), values(indices))
        ground = self.continues | (held & self.burner_heats)
        still_all = held & (not self.burner_heats)
        works = []
        for uses_ground in (False, True):
            group = (ground == uses_ground) & ~still_all
            still = (ground == uses_ground) & still_all
            options, model = self.models[uses_ground]
            if not (group | still).any():
                continue
            _release_outputs(model, columns, indices[group | still], x0[group | still], self.controls[:, 0], p[group | still])
            if still.any():  # no lift-off: the summary of the one sample at release
                _store_rows(columns, indices[still], {"status": "no_liftoff", "success": True, "lifted_off": False,
                                                      **flight_summary(self.t[:1], x0[still][:, :, None], model.state_names, limits[still])})
            rows = np.nonzero(group)[0]
            if rows.size:
                works.append(_Work(options, model, indices[rows], x0[rows], p[rows], held[rows], limits[rows]))
        return works

    def grid(self, work: _Work) -> tuple[ca.Function, int]:
        """The mapped grid for the work's points and its number of packs (built, and compiled, here)."""
        packs = -(-work.indices.size // PACK)
        grid = _mapped_grid(work.options, self.method, self.n_steps, packs, self.jit, min(self.threads, packs), self.zeros, PACK,
                            self.substeps(work))
        return grid, packs

    def substeps(self, work: _Work) -> int:
        """Sub-steps through ground contact for the stiffest ground of the work's points (simulate's rule)."""
        if "ground" not in self.changed:
            return ground_substeps(work.options, self.method, self.h, [self.base.ground])
        frequency = work.p[:, work.model.parameter_index("ground_frequency")]
        damping = work.p[:, work.model.parameter_index("ground_damping_ratio")]
        return ground_substeps(work.options, self.method, self.h, [_GroundModes(f, z) for f, z in zip(frequency, damping)])

    def stepper(self, work: _Work) -> ca.Function:
        """The contact search's step for the work's points (built, and compiled, here)."""
        return _stepper(work.options, self.method, self.jit, self.substeps(work))

    def finish(self, work: _Work, states: np.ndarray, columns: dict) -> None:
        """Contacts and summary columns of the work's integrated points (``states`` as :func:`integrate_packs` gives them)."""
        _finish_group(self, work, states, self.stepper(work), columns)


@functools.lru_cache(maxsize=16)
def _stepper(options, method: Method, jit: bool, substeps: int = 1) -> ca.Function:
    """The variable-length step of the contact search (compiled with ``jit``: the same arithmetic)."""
    step = step_function(options, method, substeps=substeps)
    return compiled(step, enable=True) if jit else step


def _integrate(grid: ca.Function, packs: int, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float) -> np.ndarray:
    """:func:`launchopt.integrate.integrate_packs` (what the pipeline's background thread runs)."""
    return integrate_packs(grid, packs, x0, controls, p, h, PACK)


class _Balance:
    """Thread times [s] of one simulate_many call's parts, to choose where each batch is summarised.

    This thread builds, checks and prepares the batches (``prepare``); the
    background thread integrates them (``grid``); the summaries (contacts,
    columns: numpy, mostly without Python's lock) run in either
    (``finish_here``, ``finish_there``). When the background's share, with
    every summary, is the smaller (a cheap grid: RK2, a large step), the
    next batch is summarised there, beside this thread's preparing of the
    one after; else here. The columns are the same either way.
    """

    def __init__(self):
        self.prepare = self.grid = self.finish_here = self.finish_there = 0.0

    def summarise_there(self) -> bool:
        return self.grid + self.finish_here + self.finish_there < self.prepare


def _run_batch(plan: _Plan, work: _Work, grid: ca.Function, packs: int, stepper: ca.Function, columns: dict | None,
               balance: _Balance) -> np.ndarray | None:
    """The background thread's part of a batch: integrate it (numeric only: the grid and stepper are built
    beforehand) and, given ``columns``, summarise it there too (then None); else return its states."""
    start = time.thread_time()
    states = _integrate(grid, packs, work.x0, plan.controls, work.p, plan.h)
    balance.grid += time.thread_time() - start
    if columns is None:
        return states
    start = time.thread_time()
    _finish_group(plan, work, states, stepper, columns)
    balance.finish_there += time.thread_time() - start
    return None


def _submit(pool, function, *args) -> concurrent.futures.Future:
    """``pool.submit``, or without a pool the call now, as a finished future."""
    if pool is not None:
        return pool.submit(function, *args)
    future: concurrent.futures.Future = concurrent.futures.Future()
    future.set_result(function(*args))
    return future


def _simulate_vectorised(plan: _Plan, points: Points, rows: list, batch_size: int, columns: dict) -> None:
    """Batches of ``batch_size`` points: validated, integrated and summarised, pipelined.

    The compiled grid runs without Python's lock, so a background thread
    integrates one batch (numeric evaluation only: its grid is built here
    first) while this thread builds and checks the points of the next and
    summarises the one before, or, when the grid is the cheaper side, the
    background thread summarises it too (:class:`_Balance`). Results do not
    depend on the overlap: each batch's columns are its own. Without
    :data:`PIPELINED` the batches run one after the other.
    """
    count = len(rows)
    table = np.array(rows, dtype=float).reshape(count, len(points.fields))
    values = lambda indices: points.columns(table[indices])  # noqa: E731
    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="launchopt-batch") if PIPELINED else None
    balance = _Balance()

    def collect(pending: collections.deque) -> None:
        work, stepper, here, future = pending.popleft()
        states = future.result()
        if here:
            start = time.thread_time()
            _finish_group(plan, work, states, stepper, columns)
            balance.finish_here += time.thread_time() - start

    try:
        pending: collections.deque = collections.deque()
        for start in range(0, count, batch_size):
            began = time.thread_time()
            works = [(work, *plan.grid(work), plan.stepper(work))
                     for work in plan.prepare(_views(points, rows, range(start, min(count, start + batch_size)), columns, table), columns, values)]
            balance.prepare += time.thread_time() - began
            for work, grid, packs, stepper in works:
                here = pool is None or not balance.summarise_there()
                pending.append((work, stepper, here, _submit(pool, _run_batch, plan, work, grid, packs, stepper, None if here else columns, balance)))
            while len(pending) > 1:  # one batch stays in flight while the next is prepared
                collect(pending)
        while pending:
            collect(pending)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)  # after an error: drop what is queued, wait for the one running


def _never_exceed(point) -> float:
    return point.thermal.never_exceed_temperature


def _initial_states(model, launch, p: np.ndarray) -> np.ndarray:
    """``model.scenario_initial_state`` of every point, the wind at release from one mapped call.

    ``launch``: the points' launch section, its fields numbers or arrays (one entry a point).
    """
    return model.initial_state(launch, model.release_wind_speeds(launch.height, p))


@functools.lru_cache(maxsize=32)
def _mapped_rhs(model, count: int) -> ca.Function:
    return model.rhs.map(count)


@functools.lru_cache(maxsize=32)
def _mapped_outputs(model, count: int) -> ca.Function:
    return model.outputs.map(count)


def _release_outputs(model, columns: dict, indices: np.ndarray, x0: np.ndarray, control: np.ndarray, p: np.ndarray) -> None:
    if indices.size == 0:
        return
    (y,) = evaluate(_mapped_outputs(model, indices.size), x0.T, np.tile(control[:, None], (1, indices.size)), p.T)
    out = {name: y[model.output_names.index(name)] for name in ("wind_speed", "static_lift", "inert_weight", "aero_lift", "excess_lift")}
    columns["wind_speed_m_s"][indices] = out["wind_speed"]
    columns["static_lift_N"][indices] = out["static_lift"]
    columns["inert_weight_N"][indices] = out["inert_weight"]
    columns["initial_aero_lift_N"][indices] = out["aero_lift"]
    columns["launch_condition_met"][indices] = out["excess_lift"] > 0.0
    columns["envelope_temperature_K"][indices] = x0[:, model.state_index("Tg")]


def _finish_group(plan: _Plan, work: _Work, states: np.ndarray, stepper: ca.Function, columns: dict) -> None:
    """Contacts (:func:`~launchopt.integrate.locate_contacts`) and summary columns of the integrated points.

    ``states`` is (points, n_states, samples), as :func:`_integrate` returns
    it; it is modified (a point that stops at a contact gets the contact as
    its next sample).
    """
    model, iz = work.model, work.model.state_index("z")
    # A NaN or an infinity anywhere in a point's samples makes their sum non-finite (one fast
    # reduction instead of a boolean copy of every sample); so would finite values past 1e304, as
    # wrong as NaN for a balloon.
    finite = np.isfinite(states.sum(axis=(1, 2)))
    bad = work.indices[~finite]
    columns["status"][bad] = "non_finite"
    columns["message"][bad] = "the integration produced non-finite values"
    if not finite.all():
        states, held, p, limits = states[finite], work.held[finite], work.p[finite], work.limits[finite]
    else:
        held, p, limits = work.held, work.p, work.limits
    if states.shape[0] == 0:
        return
    z = states[:, iz]
    crossing = contact_steps(z, held)
    stuck = held.copy()  # burning on the ground, never lifted within the horizon (only a held point can be)
    if stuck.any():
        stuck[stuck] = ~np.any(z[stuck] > 0.0, axis=1)
    touches = ~stuck & crossing.any(axis=1)
    times, last, contact = _contacts(plan, states, touches, np.argmax(crossing, axis=1), p, stepper, model)
    rows = work.indices[finite]
    status = np.where(stuck, "no_liftoff", np.where(touches, "ground_contact", "completed"))
    _store_rows(columns, rows, {
        "status": status, "success": True, "lifted_off": status != "no_liftoff", "event_ground_contact": touches,
        "ground_contacts_count": np.where(touches, 1 if plan.stops else crossing.sum(axis=1), 0),
        **flight_summary(times, states, model.state_names, limits, last), **contact,
    })


def _contacts(plan: _Plan, states, touches, first, p, stepper, model):
    """Locate the first contact of every point that touches down; with ``stop``, make it the point's last sample.

    Returns the sample times (points x samples, or the shared row), each
    point's last sample, and the contact columns (NaN without contact).
    """
    count, n_states, samples = states.shape
    times, last = plan.t, np.full(count, samples - 1)
    contact_time, contact_state = np.full(count, np.nan), np.full((count, n_states), np.nan)
    if touches.any():
        rows = np.nonzero(touches)[0]
        k = first[rows]
        tau, located = locate_contacts(stepper, states[rows, :, k], plan.controls[:, k].T, p[rows], plan.h, model.state_index("z"))
        contact_time[rows], contact_state[rows] = plan.t[k] + tau, located
        if plan.stops:
            times = np.tile(plan.t, (count, 1))
            states[rows, :, k + 1], times[rows, k + 1], last[rows] = located, contact_time[rows], k + 1
    ix, ivz = model.state_index("x"), model.state_index("vz")
    return times, last, {"ground_contact_time_s": contact_time, "ground_contact_distance_m": contact_state[:, ix],
                         "ground_contact_vertical_speed_m_s": contact_state[:, ivz]}
