"""Many launches on one fixed-step grid: packs of launches in one Function, mapped over the packs.

One launch's Runge-Kutta step is a chain of dependent products and
divisions (latency-bound); the steps of a pack of :data:`PACK` launches are
independent chains side by side, which the CPU overlaps. The packs are
mapped with ``Function.map`` (in threads when compiled), and the samples come
back through ``Function.buffer`` straight into numpy, each state's samples
of a launch one contiguous row. Timings: BENCHMARKS.md.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
from pathlib import Path

import casadi as ca
import numpy as np

from ..compiled import compiled, compiled_as, evaluate
from ..model import build_model
from ..params import Method
from .fixed_step import contact_parts, contact_select
from .methods import integrator

__all__ = ["PACK", "sample_grid", "mapped_grid", "compiled_mapped_grid", "integrate_packs", "available_cpus", "thread_budget"]

#: Launches integrated together in one grid Function.
PACK = 4


def available_cpus() -> int:
    """CPUs this process may run on (its affinity), else the machine's count."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


def thread_budget(reserve: int = 0) -> int:
    """Threads a batch may use: this process's CPUs less ``reserve`` (at least 1); 1 in a study's worker
    process (``OMP_NUM_THREADS=1`` there: the workers share the CPUs)."""
    if os.environ.get("OMP_NUM_THREADS", "").strip() == "1":
        return 1
    return max(1, available_cpus() - reserve)


@functools.lru_cache(maxsize=16)
def sample_grid(options, method: Method, n_steps: int, jit: bool, zeros: tuple[int, ...] = (), pack: int = 1,
                substeps: int = 1) -> ca.Function:
    """``(x0, U, p, h) -> S``: the samples of ``pack`` launches, S = [vec(x0), X]^T ((n_steps + 1) x (n_states pack)).

    ``x0`` is n_states x pack and ``p`` n_parameters x pack (a launch a
    column), ``U`` the common controls (n_controls x n_steps). Each launch's
    samples take n_states consecutive columns, so a map over packs lays every
    state's samples of a launch out as one contiguous row of the transposed
    buffer, with no copy. ``zeros``: parameters taken as 0
    (:func:`~launchopt.integrate.fixed_step.tableau_step`). A fixed-step
    method only. Compiled to C with ``jit`` (once per model, method, steps,
    zeros and pack; cached on disk).
    """
    model = build_model(options)
    packed = _packed_step(model, method, zeros, pack, substeps)
    x0, controls = ca.MX.sym("x0", model.n_states, pack), ca.MX.sym("U", model.n_controls, n_steps)
    p0, h0 = ca.MX.sym("p", model.n_parameters, pack), ca.MX.sym("h")
    states = packed.mapaccum(n_steps)(x0, controls, ca.repmat(p0, 1, n_steps), ca.repmat(h0, 1, n_steps))  # n_states x (pack n_steps)
    samples = ca.horzcat(ca.vec(x0), ca.reshape(states, model.n_states * pack, n_steps)).T
    function = ca.Function(f"samples_{method.value}_grid_{n_steps}_x{pack}", [x0, controls, p0, h0], [samples], ["x0", "U", "p", "h"], ["S"])
    return compiled(function, enable=True) if jit else function


def _packed_step(model, method: Method, zeros: tuple[int, ...], pack: int, substeps: int) -> ca.Function:
    """One step of ``pack`` launches, ``(x (n_states x pack), u, p (n_parameters x pack), h) -> x_next``.

    The plain steps of the pack are one SX expression (independent chains the
    CPU overlaps). Through ground contact (``substeps > 1`` with the ground
    model), one test per pack: only if some launch's start, stages or end
    lie below the ground are the sub-steps taken, and then for those launches
    alone (:func:`~launchopt.integrate.fixed_step.contact_select`, as a single
    launch's step does), so each launch's result is its own step's.
    """
    plain, probe, sub = contact_parts(model, integrator(method).tableau, method.value, zeros, substeps)
    x, u = ca.SX.sym("x", model.n_states, pack), ca.SX.sym("u", model.n_controls)
    p, h = ca.SX.sym("p", model.n_parameters, pack), ca.SX.sym("h")
    if probe is None:
        return ca.Function(f"{plain.name()}_x{pack}", [x, u, p, h], [ca.horzcat(*[plain(x[:, j], u, p[:, j], h) for j in range(pack)])])
    pieces = [probe(x[:, j], u, p[:, j], h) for j in range(pack)]
    probes = ca.Function(f"{method.value}_probe_x{pack}", [x, u, p, h], [ca.horzcat(*[e for e, _ in pieces]), ca.horzcat(*[w for _, w in pieces])])
    X, U = ca.MX.sym("x", model.n_states, pack), ca.MX.sym("u", model.n_controls)
    P, H = ca.MX.sym("p", model.n_parameters, pack), ca.MX.sym("h")
    ends, lows = probes(X, U, P, H)
    fine = ca.horzcat(*[contact_select(sub, substeps, X[:, j], U, P[:, j], H, ends[:, j], lows[j]) for j in range(pack)])
    step = ca.if_else(ca.mmin(lows) < 0.0, fine, ends, True)
    return ca.Function(f"{method.value}_contact_step_{substeps}_x{pack}", [X, U, P, H], [step])


@functools.lru_cache(maxsize=32)
def mapped_grid(options, method: Method, n_steps: int, packs: int, jit: bool, threads: int, zeros: tuple[int, ...] = (),
                pack: int = 1, substeps: int = 1) -> ca.Function:
    """:func:`sample_grid` mapped over ``packs`` packs, in ``threads`` threads.

    Every input is the map's own (U and h repeated per pack), so
    :func:`~launchopt.compiled.evaluate` fills numpy arrays without DM
    conversions or an MX wrapper's copies.
    """
    grid = sample_grid(options, method, n_steps, jit, zeros, pack, substeps)
    return grid.map(packs, "thread", threads) if threads > 1 else grid.map(packs)


@functools.lru_cache(maxsize=32)
def compiled_mapped_grid(options, method: Method, n_steps: int, packs: int, zeros: tuple[int, ...] = (), pack: int = 1) -> ca.Function:
    """:func:`mapped_grid` of ``packs`` packs compiled with its map, in one thread.

    One compiled library (:func:`~launchopt.compiled.compiled_as`, named by the
    serialisation of the step and this layout, so nothing is built or serialised
    when it is on disk). Building a map of a compiled grid costs CasADi ~0.23 ms
    a pack (64 packs: ~15 ms; over two threads ~37 ms) and serialising the grid
    for its cache key ~6 ms, in every process: a study of a few hundred points
    paid ~50 ms for them. The price is a compilation per map size, once per
    machine (~0.3 s for 200 RK4 steps), so it suits short grids: the shooting's chunks.
    """
    name = f"samples_{method.value}_grid_{n_steps}_x{pack}_map{packs}"

    def build() -> ca.Function:
        mapped = sample_grid(options, method, n_steps, False, zeros, pack).map(packs)
        inputs = mapped.mx_in()
        return ca.Function(name, inputs, mapped.call(inputs), mapped.name_in(), mapped.name_out())

    return compiled_as(name, f"{_grid_identity(options, method, zeros)} steps {n_steps} pack {pack} map {packs}", build, enable=True)


@functools.lru_cache(maxsize=8)
def _grid_identity(options, method: Method, zeros: tuple[int, ...]) -> str:
    """What determines :func:`sample_grid`'s Function (no ground contact) but its sizes: the serialised step, and the layout
    around it (this module's source and fixed_step's, hashed)."""
    plain, _, _ = contact_parts(build_model(options), integrator(method).tableau, method.value, zeros, 1)
    return f"sample_grid {method.value} zeros {zeros} layout {_layout()}\n{plain.serialize()}"


@functools.lru_cache(maxsize=1)
def _layout() -> str:
    """A hash of the code that lays the steps out into a grid (this module and fixed_step); the version where the
    source is not installed (only the bytecode)."""
    here = Path(__file__).parent
    try:
        return hashlib.sha256(b"".join((here / module).read_bytes() for module in ("packed.py", "fixed_step.py"))).hexdigest()
    except OSError:
        return f"launchopt {sys.modules[__name__.split('.')[0]].__version__}"  # the package, imported before its modules


def integrate_packs(grid: ca.Function, packs: int, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float,
                    pack: int = PACK) -> np.ndarray:
    """States at every sample, (launches, n_states, n_steps + 1), from a :func:`mapped_grid` of ``packs`` packs.

    Numeric evaluation only (it may run in a background thread; the grid is
    built beforehand). ``x0`` and ``p`` have a launch a row. The launches go
    in packs of ``pack``, the last one padded with copies of the last launch,
    whose results are dropped.
    """
    count, n_states = x0.shape
    if packs * pack > count:
        x0 = np.vstack([x0, np.repeat(x0[-1:], packs * pack - count, axis=0)])
        p = np.vstack([p, np.repeat(p[-1:], packs * pack - count, axis=0)])
    (samples,) = evaluate(grid, x0.T, np.tile(controls, (1, packs)), p.T, np.full((1, packs), h))  # (n_steps + 1) x (n_states * launches)
    return samples.T.reshape(packs * pack, n_states, controls.shape[1] + 1)[:count]
