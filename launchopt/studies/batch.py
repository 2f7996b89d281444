"""``simulate_many``: many launches that differ only in parameters, in one vectorised call.

The fixed-step grid Function of :mod:`launchopt.simulate` (``(x0, U, p, h) -> X``)
is mapped over the points with ``Function.map``; the ground contact of every
point that touches down is located by the same Illinois iteration as
:func:`launchopt.simulate`, vectorised over the points. The columns carry the
flat-summary names of ``results.csv``. The points are views of the base
scenario, built and checked by :mod:`launchopt.studies.points`.

Accuracy (tests/test_studies_batch.py): with RK4, ``simulate_many`` equals N
separate ``simulate(..., method="rk4")`` calls to 1e-9 relative (measured: bit
for bit). Against cvodes (rtol = atol = 1e-9) at the scenario's 0.1 s step the
flight up to the first touchdown agrees to about 1e-6 (height, times,
distances; also the touchdown speed with ``after_contact: stop``); after a
touchdown with ``after_contact: continue`` the fixed step crosses the stiff
penalty ground model and differs by up to 0.2 m/s in the touchdown speed and
decimetres in the bounce.

Speed (case U, 60 s at 0.1 s, 10,000 points, 2-CPU virtual machine; see
BENCHMARKS.md): interpreted, about 0.4-0.8 ms a point, nearly all of it the
CasADi virtual machine running the RK4 steps. From :data:`AUTO_JIT_POINTS`
points on (or with ``jit=True``) the grid is compiled to C (bit for bit the
interpreted result) for packs of :data:`PACK` launches, with the parameters
that are 0 at every point folded in (case U: the distortion coefficients):
about 40-50 us a point of arithmetic on one thread. It runs in a background
thread (on one thread fewer than the CPUs) while this thread builds and
checks the next batch's points (only their changed sections, ~6-10 us a
point), computes their parameter vectors and release states (vectorised but
for the changed entries) and summarises the batch before (contacts and
summaries vectorised, ~10-15 us a point).
The samples come back through ``Function.buffer`` straight into numpy, each
state's samples of a point one contiguous row, and are summarised batch by
batch while they are in cache.
"""

from __future__ import annotations

import collections
import concurrent.futures
import dataclasses
import functools
import math
from typing import Any, Mapping

import casadi as ca
import numpy as np

from ..errors import ParameterError, ScenarioError, SolverError
from ..model import build_model, model_options
from ..params import AfterContact, Method, Scenario, ThermalModel
from ..params import require_scenario
from ..scenario import SCHEMA
from ..compiled import compiled, compiler_available, evaluate, jit_setting
from ..simulate import _fixed_step, ground_substeps, simulate, step_function
from ..trajectory import quadratic_peak
from .execute import available_cpus
from .keys import KeyKind, resolve_key
from .keys import check_overrides
from .points import Points, View, parameter_matrix, reads, recomputed_entries
from .results import flatten

__all__ = ["simulate_many", "BATCH_COLUMNS"]

_SECTIONS = ("balloon", "site", "wind", "thermal", "burners", "distortion", "ground", "launch")
_EVENT_TIME_TOLERANCE = 1e-9  # [s], as launchopt.simulate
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


#: Without ``jit`` and ``LAUNCHOPT_JIT``, simulate_many compiles its grid from this many points
#: on (when a C compiler is present): compiling costs 0.3-1 s once per machine, grid and set of
#: folded zero parameters (0.3-0.6 s measured for case U's 600 steps in packs of 4; the library
#: is cached on disk), the interpreted RK4 about 0.3-0.8 ms per point of case U, so compiling
#: pays from a few hundred to a few thousand points.
AUTO_JIT_POINTS = 1000


def _use_jit(jit: bool | None, count: int) -> bool:
    if jit is not None:
        return bool(jit)
    setting = jit_setting()
    if setting is not None:
        return setting
    return count >= AUTO_JIT_POINTS and compiler_available()


#: Launches integrated together in one grid Function. One launch's RK step is a chain of dependent
#: products and divisions (latency-bound: ~100 ns a step whatever the instruction count); the steps
#: of a pack are independent chains side by side, which the CPU overlaps. Measured for case U on one
#: thread: 58 us a launch alone, 39-41 with packs of 2 to 8 (8 was slower on some runs); bit for bit.
PACK = 4


@functools.lru_cache(maxsize=16)
def _sample_grid(options, method: Method, n_steps: int, jit: bool, zeros: tuple[int, ...] = (), pack: int = 1,
                 substeps: int = 1) -> ca.Function:
    """``(x0, U, p, h) -> S``: the samples of ``pack`` launches, S = [vec(x0), X]^T ((n_steps + 1) x (n_states pack)).

    ``x0`` is n_states x pack and ``p`` n_parameters x pack (a launch a
    column), ``U`` the common controls. Each launch's samples take n_states
    consecutive columns, so a map over packs lays every state's samples of
    a launch out as one contiguous row of the transposed buffer, with no
    copy. ``zeros``: parameters taken as 0 (:func:`launchopt.simulate._fixed_step`).
    Compiled to C with ``jit`` (once per model, method, steps, zeros and
    pack; cached on disk).
    """
    model = build_model(options)
    step = _fixed_step(model, method, zeros, substeps)
    sym = ca.SX if substeps <= 1 else ca.MX  # the contact step's short-circuit branch is an MX node
    x, u = sym.sym("x", model.n_states, pack), sym.sym("u", model.n_controls)
    p, h = sym.sym("p", model.n_parameters, pack), sym.sym("h")
    packed = ca.Function(f"{step.name()}_x{pack}", [x, u, p, h], [ca.horzcat(*[step(x[:, j], u, p[:, j], h) for j in range(pack)])])
    x0, controls = ca.MX.sym("x0", model.n_states, pack), ca.MX.sym("U", model.n_controls, n_steps)
    p0, h0 = ca.MX.sym("p", model.n_parameters, pack), ca.MX.sym("h")
    states = packed.mapaccum(n_steps)(x0, controls, ca.repmat(p0, 1, n_steps), ca.repmat(h0, 1, n_steps))  # n_states x (pack n_steps)
    samples = ca.horzcat(ca.vec(x0), ca.reshape(states, model.n_states * pack, n_steps)).T
    function = ca.Function(f"samples_{method.value}_grid_{n_steps}_x{pack}", [x0, controls, p0, h0], [samples], ["x0", "U", "p", "h"], ["S"])
    return compiled(function, enable=True) if jit else function


@functools.lru_cache(maxsize=32)
def _mapped_grid(options, method: Method, n_steps: int, packs: int, jit: bool, threads: int, zeros: tuple[int, ...] = (),
                 pack: int = 1, substeps: int = 1) -> ca.Function:
    """:func:`_sample_grid` mapped over ``packs`` packs, in ``threads`` threads.

    Every input is the map's own (U and h repeated per pack), so
    :func:`evaluate` fills numpy arrays without DM conversions or an MX
    wrapper's copies (measured: a wrapper's broadcast and copies cost a third
    of the compiled arithmetic).
    """
    grid = _sample_grid(options, method, n_steps, jit, zeros, pack, substeps)
    return grid.map(packs, "thread", threads) if threads > 1 else grid.map(packs)


def _integrate(grid: ca.Function, packs: int, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float) -> np.ndarray:
    """States at every sample, (points, n_states, n_steps + 1), from a :func:`_mapped_grid` of ``packs`` packs.

    Numeric evaluation only (it runs in the pipeline's background thread;
    the grid is built beforehand). Each state's samples of a point are one
    contiguous row (what the summaries read), straight from the Function's
    output buffer. The points go in packs of :data:`PACK`, the last one
    padded with copies of the last point, whose results are dropped.
    """
    count, n_states = x0.shape
    if packs * PACK > count:
        x0 = np.vstack([x0, np.repeat(x0[-1:], packs * PACK - count, axis=0)])
        p = np.vstack([p, np.repeat(p[-1:], packs * PACK - count, axis=0)])
    (samples,) = evaluate(grid, x0.T, np.tile(controls, (1, packs)), p.T, np.full((1, packs), h))  # (n_steps + 1) x (n_states * points)
    return samples.T.reshape(packs * PACK, n_states, controls.shape[1] + 1)[:count]


@functools.lru_cache(maxsize=16)
def _stepper(options, method: Method, jit: bool, substeps: int = 1) -> ca.Function:
    """The variable-length step of the contact search (compiled with ``jit``: the same arithmetic)."""
    step = step_function(options, method, substeps=substeps)
    return compiled(step, enable=True) if jit else step


@functools.lru_cache(maxsize=32)
def _mapped_step(step: ca.Function, count: int) -> ca.Function:
    return step.map(count)


def _locate_contacts(step: ca.Function, before: np.ndarray, control: np.ndarray, p: np.ndarray, h: float, z: int):
    """Illinois root of z = 0 in (0, h] from ``before`` (points x states), vectorised over the points."""
    count = before.shape[0]
    mapped = _mapped_step(step, count)
    x_before, u_before, p_before = before.T, control[None, :], p.T

    def heights(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = evaluate(mapped, x_before, u_before, p_before, tau[None, :])[0].T
        return states[:, z].copy(), states

    a, fa = np.zeros(count), before[:, z].copy()
    b = np.full(count, h)
    fb, state_b = heights(b)
    active = np.ones(count, bool)
    low = fa <= 0.0
    if low.any():  # released on the ground and back down within the first step: find a point aloft
        found = ~low
        for halvings in range(1, 60):
            tau = np.full(count, h * 0.5**halvings)
            f_tau, _ = heights(tau)
            new = ~found & (f_tau > 0.0)
            a[new], fa[new] = tau[new], f_tau[new]
            found |= new
            if found.all():
                break
        active &= found
    c, state_c, side = b.copy(), state_b.copy(), np.zeros(count, int)
    for _ in range(200):
        active &= (b - a) >= _EVENT_TIME_TOLERANCE
        if not active.any():
            break
        c = np.where(active, (a * fb - b * fa) / np.where(active, fb - fa, 1.0), c)
        fc, states = heights(c)
        state_c[active] = states[active]
        active &= fc != 0.0
        right = active & (fc * fb > 0.0)
        left = active & ~right
        b[right], fb[right] = c[right], fc[right]
        fa[right & (side == -1)] /= 2.0
        side[right] = -1
        a[left], fa[left] = c[left], fc[left]
        fb[left & (side == 1)] /= 2.0
        side[left] = 1
    return c, state_c


def _point_columns(scenario: Scenario, t: np.ndarray, states: np.ndarray, names: tuple, status: str, contacts: int, contact) -> dict:
    """Summary fields of one point from its samples (as Trajectory.summary)."""
    ix, iu, iz, ivz, itg, ifuel = (names.index(n) for n in ("x", "u", "z", "vz", "Tg", "fuel_mass"))
    if contact is not None and scenario.ground.after_contact is AfterContact.STOP:
        k, time_c, state_c = contact
        t, states = np.append(t[: k + 1], time_c), np.vstack([states[: k + 1], state_c])
    z = states[:, iz]
    t_peak, z_peak = quadratic_peak(t, z, int(np.argmax(z)))
    tg = states[:, itg]
    values = {
        "status": status, "success": True, "lifted_off": status != "no_liftoff", "event_ground_contact": contact is not None,
        "ground_contacts_count": contacts, "max_height_m": z_peak, "time_of_max_height_s": t_peak,
        "distance_at_max_height_m": float(np.interp(t_peak, t, states[:, ix])),
        "max_ground_penetration_m": float(max(0.0, -float(np.min(z)))), "fuel_kg": float(states[-1, ifuel]),
        "max_envelope_temperature_K": float(np.max(tg)), "never_exceed_exceeded": bool(np.max(tg) > scenario.thermal.never_exceed_temperature),
        "final_time_s": float(t[-1]), "final_distance_m": float(states[-1, ix]), "final_height_m": float(states[-1, iz]),
        "final_slip_speed_m_s": float(states[-1, iu]), "final_vertical_speed_m_s": float(states[-1, ivz]),
        "final_envelope_temperature_K": float(tg[-1]), "final_fuel_kg": float(states[-1, ifuel]),
    }
    if contact is not None:
        k, time_c, state_c = contact
        values.update(ground_contact_time_s=float(time_c), ground_contact_distance_m=float(state_c[ix]), ground_contact_vertical_speed_m_s=float(state_c[ivz]))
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


def default_threads() -> int:
    """Threads of the compiled grid by default: one fewer than this process's CPUs (at least 1)."""
    return max(1, available_cpus() - 1)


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
        Fixed-step methods run vectorised (``Function.map``); ``cvodes`` runs
        :func:`launchopt.simulate` point by point (the reference). Default rk4.
    batch_size : int
        Points per mapped call, integrated and summarised together (bounds
        the memory: batch x steps x states floats).
    jit : bool, optional
        Compile the grid to C (:mod:`launchopt.compiled`; the same
        arithmetic, equal to the interpreted batch to 1e-12 relative, measured
        bit for bit). Default: ``LAUNCHOPT_JIT`` when set (1 or 0), else
        compile from :data:`AUTO_JIT_POINTS` points on if a C compiler is
        present. Without a compiler: the interpreted map, with a notice.
    threads : int, optional
        Threads of the compiled mapped call (``Function.map(..., "thread",
        n)``); default one fewer than the CPUs this process may use (at
        least 1): the calling thread builds, checks and summarises the other
        batches meanwhile (measured on 2 CPUs: 1 + 1 about 1.3x faster than
        2 compiled threads and nothing beside them). Use 1 inside worker
        processes. The interpreted map runs in one thread (more were
        measured no faster).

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
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size: expected a whole number >= 1, got {batch_size!r}")
    if threads is None:
        threads = default_threads()
    elif isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads: expected a whole number >= 1, got {threads!r}")
    keys = [_check_key(scenario, path) for path in overrides]
    arrays = {key: np.atleast_1d(np.asarray(overrides[key], dtype=float)) for key in keys}
    count = max((a.size for a in arrays.values()), default=1)
    for key, values in arrays.items():
        if values.ndim != 1 or values.size not in (1, count):
            raise ScenarioError(f"expected {count} values (one per point) or one, got shape {values.shape}", None, key)
        arrays[key] = np.broadcast_to(values, (count,)).copy()
    columns = _empty_columns(count, arrays)
    points = Points(scenario, keys)
    rows = np.column_stack([arrays[key] for key in keys]).tolist() if keys else [[]] * count
    if method is Method.CVODES or scenario.simulation.auto:  # point by point (auto: each flight ends where it passes)
        for i, view in _views(points, rows, range(count), columns).items():
            try:
                _store(columns, i, _from_summary(simulate(points.scenario(view), method=method).summary()))
            except SolverError as exc:
                _store(columns, i, {"status": exc.status or "solver_error", "message": str(exc)})
        return columns
    compile_grid = _use_jit(jit, count)
    # The interpreted map gains little from threads (measured 1.08x with 2); the compiled one runs on
    # `threads` threads beside this one (see the docstring).
    _simulate_vectorised(_Plan(scenario, set(points.sections), method, compile_grid, threads if compile_grid else 1), points, rows,
                         batch_size, columns)
    return columns


def _views(points: Points, rows: list, indices, columns: dict) -> dict[int, View]:
    """The valid points among ``indices`` as views; the invalid ones recorded in ``columns``."""
    views: dict[int, View] = {}
    for i in indices:
        try:
            views[i] = points.point(rows[i])
        except ParameterError as exc:
            _store(columns, i, {"status": "invalid_scenario", "message": f"{exc.field}: {exc.message}"})
    return views


def _from_summary(summary: Mapping[str, Any]) -> dict[str, Any]:
    flat = flatten(summary)
    values = {name: flat[name] for name in BATCH_COLUMNS if name in flat}
    values.update(success=True, event_ground_contact=summary["ground_contact"] is not None, ground_contacts_count=len(summary["ground_contacts"]))
    return values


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
        self.controls = np.array([[base.burners.fraction(self.t[k], self.t[k + 1]) for k in range(self.n_steps)]])
        self.release_control = base.burners.fraction(0.0, settings.step)
        self.continues = base.ground.after_contact is AfterContact.CONTINUE
        self.burner_heats = base.thermal.model is ThermalModel.OPEN_ENVELOPE and any(b.burners for b in base.burners.schedule)
        self.free = build_model(model_options(base))
        # Parameters 0 in the base whose rules read no changed section are 0 at every point (case U:
        # the distortion coefficients, the unused heat-loss and burner entries, the wind's height offset):
        # folded into the grid as constants: 234 -> 147 instructions a step, the same result bit for bit.
        self.base_p = self.free.parameters(base)
        self.recomputed = recomputed_entries(self.free, base, changed)
        self.zeros = tuple(j for j in range(self.base_p.size) if self.base_p[j] == 0.0 and j not in self.recomputed)

    def prepare(self, views: Mapping[int, View], columns: dict) -> list[_Work]:
        """Release quantities of the valid points; the ones held on the ground recorded; the rest as work."""
        if not views:
            return []
        base, free, changed = self.base, self.free, self.changed
        indices = np.array(sorted(views), dtype=int)
        points = [views[i] for i in indices]
        p = parameter_matrix(free, self.base_p, self.recomputed, points)
        launches = [point.launch for point in points] if "launch" in changed else None
        x0 = _initial_states(free, base.launch, launches, p)
        release_control = np.full((free.n_controls, indices.size), self.release_control)
        accel = evaluate(_mapped_rhs(free, indices.size), x0.T, release_control, p.T)[0][free.state_index("vz")]
        on_ground = (x0[:, free.state_index("z")] <= 0.0) & (x0[:, free.state_index("vz")] <= 0.0)
        limits = (np.array([point.thermal.never_exceed_temperature for point in points]) if "thermal" in changed
                  else np.full(indices.size, base.thermal.never_exceed_temperature))
        held = on_ground & (accel <= 0.0)
        ground = self.continues | (held & self.burner_heats)
        works = []
        for uses_ground in (False, True):
            group = (ground == uses_ground) & ~(held & (not self.burner_heats))
            still = (ground == uses_ground) & held & (not self.burner_heats)
            options = model_options(base, ground=uses_ground)
            model = build_model(options)
            _release_outputs(model, columns, indices[group | still], x0[group | still], self.controls[:, 0], p[group | still])
            for j in np.nonzero(still)[0]:
                _store(columns, indices[j], _point_columns(points[j], self.t[:1], x0[j : j + 1], model.state_names, "no_liftoff", 0, None))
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

    def finish(self, work: _Work, states: np.ndarray, columns: dict) -> None:
        stepper = _stepper(work.options, self.method, self.jit, self.substeps(work))
        _finish_group(self.base, work.indices, states, work.held, self.t, self.controls, work.p, self.h, work.limits, stepper, work.model,
                      columns)


#: The pipeline's background thread runs only numeric evaluations, while this thread builds
#: CasADi Functions (maps for new batch sizes); that needs CasADi's thread-safe reference counts.
PIPELINED = "CASADI_WITH_THREADSAFE_SYMBOLICS" in ca.CasadiMeta.compiler_flags()


def _submit(pool, function, *args) -> concurrent.futures.Future:
    """``pool.submit``, or without a pool the call now, as a finished future."""
    if pool is not None:
        return pool.submit(function, *args)
    future: concurrent.futures.Future = concurrent.futures.Future()
    future.set_result(function(*args))
    return future


def _simulate_vectorised(plan: _Plan, points: Points, rows: list, batch_size: int, columns: dict) -> None:
    """Batches of ``batch_size`` points: validated, integrated and summarised, pipelined.

    The compiled grid runs without Python's lock (measured: a Python loop
    beside it ran nearly undisturbed), so a background thread integrates one
    batch (numeric evaluation only: its grid is built here first) while this
    thread builds and checks the points of the next and summarises the one
    before (each batch's samples stay in cache while they are summarised).
    Results do not depend on the overlap: each batch's columns are its own.
    Without :data:`PIPELINED` the batches run one after the other.
    """
    count = len(rows)
    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="launchopt-batch") if PIPELINED else None
    try:
        pending: collections.deque = collections.deque()
        for start in range(0, count, batch_size):
            for work in plan.prepare(_views(points, rows, range(start, min(count, start + batch_size)), columns), columns):
                grid, packs = plan.grid(work)
                pending.append((work, _submit(pool, _integrate, grid, packs, work.x0, plan.controls, work.p, plan.h)))
            while len(pending) > 1:  # one batch stays in flight while the next is prepared
                work, future = pending.popleft()
                plan.finish(work, future.result(), columns)
        while pending:
            work, future = pending.popleft()
            plan.finish(work, future.result(), columns)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)  # after an error: drop what is queued, wait for the one running


def _initial_states(model, launch, launches: list | None, p: np.ndarray) -> np.ndarray:
    """``model.scenario_initial_state`` of every point, the wind at release from one mapped call.

    ``launches``: each point's launch section, or None when all are ``launch``.
    """
    count = p.shape[0]
    probe = np.zeros((count, model.n_states))
    probe[:, model.state_index("z")] = [s.height for s in launches] if launches is not None else launch.height
    probe[:, model.state_index("Tg")] = 373.15  # as Model.wind_speed: w does not depend on it
    (outputs,) = evaluate(_mapped_outputs(model, count), probe.T, np.zeros((model.n_controls, count)), p.T)
    wind = outputs[model.output_names.index("wind_speed")]
    if launches is None:
        return model.initial_state(launch, wind)
    return np.array([model.initial_state(s, float(w)) for s, w in zip(launches, wind)])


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


def _finish_group(base, indices, states, held, t, controls, p, h, limits, stepper, model, columns) -> None:
    """Contacts (vectorised Illinois) and summary columns of the integrated points.

    ``states`` is (points, n_states, samples), as :func:`_integrate` returns
    it; it is modified (a point that stops at a contact gets the
    contact as its next sample).
    """
    iz = model.state_index("z")
    # A NaN or an infinity anywhere in a point's samples makes their sum non-finite (one fast
    # reduction instead of a boolean copy of every sample); so would finite values past 1e304, as
    # wrong as NaN for a balloon.
    finite = np.isfinite(states.sum(axis=(1, 2)))
    z = states[:, iz]
    crossing = (z[:, 1:] <= 0.0) & (z[:, :-1] > 0.0)
    crossing[:, 0] |= ~held & (z[:, 0] <= 0.0) & (z[:, 1] < 0.0)
    stuck = held & ~np.any(z > 0.0, axis=1)  # burning on the ground, never lifted within the horizon
    touches = finite & ~stuck & crossing.any(axis=1)
    first = np.argmax(crossing, axis=1)
    located: dict[int, tuple[int, float, np.ndarray]] = {}
    if touches.any():
        rows = np.nonzero(touches)[0]
        k = first[rows]
        tau, state_c = _locate_contacts(stepper, states[rows, :, k], controls[0, k], p[rows], h, iz)
        state_c[:, iz] = 0.0
        located = {int(r): (int(k[j]), float(t[k[j]] + tau[j]), state_c[j]) for j, r in enumerate(rows)}
    stops = touches & (base.ground.after_contact is AfterContact.STOP)
    ok = np.nonzero(finite)[0]
    bad = indices[~finite]
    columns["status"][bad] = "non_finite"
    columns["message"][bad] = "the integration produced non-finite values"
    if ok.size == 0:
        return
    values = _summary_columns(t, states[ok] if ok.size < finite.size else states, model.state_names, stops[ok], located, ok, limits[ok])
    rows = indices[ok]
    status = np.where(stuck[ok], "no_liftoff", np.where(touches[ok], "ground_contact", "completed"))
    columns["status"][rows] = status
    columns["success"][rows] = True
    columns["lifted_off"][rows] = status != "no_liftoff"
    columns["event_ground_contact"][rows] = touches[ok]
    columns["ground_contacts_count"][rows] = np.where(touches[ok], np.where(stops[ok], 1, crossing[ok].sum(axis=1)), 0)
    for name, value in values.items():
        columns[name][rows] = value


def _summary_columns(t, states, names, stops, located, rows, limits) -> dict[str, np.ndarray]:
    """Summary fields of many points from their samples, vectorised (as :func:`_point_columns`).

    ``states`` is (points, n_states, samples) and is modified: a
    point that stops at ground contact ends with the contact sample after
    sample k; its later samples are masked out.
    """
    ix, iu, iz, ivz, itg, ifuel = (names.index(n) for n in ("x", "u", "z", "vz", "Tg", "fuel_mass"))
    count, n_states, samples = states.shape
    last = np.full(count, samples - 1)
    contact = np.zeros(count, bool)
    contact_time, contact_state = np.full(count, np.nan), np.full((count, n_states), np.nan)
    position = {int(r): j for j, r in enumerate(rows)} if len(located) else {}
    touched = [(position[r], located[r]) for r in located if r in position]
    stopped = any(stops[j] for j, _ in touched)
    times = np.tile(t, (count, 1)) if stopped else np.broadcast_to(t, (count, samples))
    for j, (k, time_c, state_c) in touched:
        contact[j], contact_time[j], contact_state[j] = True, time_c, state_c
        if stops[j]:
            states[j, :, k + 1], times[j, k + 1], last[j] = state_c, time_c, k + 1
    point = np.arange(count)
    if stopped:
        valid = np.arange(samples)[None, :] <= last[:, None]
        z, z_low = np.where(valid, states[:, iz], -np.inf), np.where(valid, states[:, iz], np.inf)
        tg = np.where(valid, states[:, itg], -np.inf)
    else:
        z = z_low = states[:, iz]
        tg = states[:, itg]
    t_peak, z_peak = _quadratic_peaks(times, z, last)
    peak = np.argmax(z, axis=1)
    segment = np.clip(np.where(t_peak < times[point, peak], peak - 1, peak), 0, np.maximum(last - 1, 0))
    t_a, t_b = times[point, segment], times[point, np.minimum(segment + 1, last)]
    x_a, x_b = states[point, ix, segment], states[point, ix, np.minimum(segment + 1, last)]
    span = np.where(t_b > t_a, t_b - t_a, 1.0)
    distance = np.where(t_b > t_a, x_a + (t_peak - t_a) / span * (x_b - x_a), x_a)
    final = states[point, :, last].T
    tg_max = np.max(tg, axis=1)
    values = {
        "max_height_m": z_peak, "time_of_max_height_s": t_peak, "distance_at_max_height_m": distance,
        "max_ground_penetration_m": np.maximum(0.0, -np.min(z_low, axis=1)),
        "fuel_kg": final[ifuel], "max_envelope_temperature_K": tg_max, "never_exceed_exceeded": tg_max > limits,
        "final_time_s": times[point, last], "final_distance_m": final[ix], "final_height_m": final[iz],
        "final_slip_speed_m_s": final[iu], "final_vertical_speed_m_s": final[ivz],
        "final_envelope_temperature_K": final[itg], "final_fuel_kg": final[ifuel],
        "ground_contact_time_s": np.where(contact, contact_time, np.nan),
        "ground_contact_distance_m": np.where(contact, contact_state[:, ix], np.nan),
        "ground_contact_vertical_speed_m_s": np.where(contact, contact_state[:, ivz], np.nan),
    }
    return values


def _quadratic_peaks(times: np.ndarray, y: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`launchopt.trajectory.quadratic_peak` of every row (samples after ``last`` are -inf)."""
    point = np.arange(y.shape[0])
    k = np.argmax(y, axis=1)
    inner = (k > 0) & (k < last)
    km, kp = np.clip(k - 1, 0, None), np.minimum(k + 1, last)
    t0, t1, t2 = times[point, km], times[point, k], times[point, kp]
    y0, y1, y2 = y[point, km], y[point, k], y[point, kp]
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = np.where(inner, (t0 - t1) * (t0 - t2) * (t1 - t2), 1.0)
        a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / denom
        b = (t2**2 * (y0 - y1) + t1**2 * (y2 - y0) + t0**2 * (y1 - y2)) / denom
        vertex = inner & (a < 0.0)
        tv = np.where(vertex, -b / (2.0 * np.where(vertex, a, 1.0)), t1)
        c = y1 - a * t1**2 - b * t1
        yv = np.where(vertex, a * tv**2 + b * tv + c, y1)
    return tv, yv
