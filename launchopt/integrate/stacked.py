"""Many launches of one model in one cvodes run: their states stacked into one ODE.

A lone cvodes launch pays CasADi's per-step plumbing (a few microseconds a
step) for a right-hand side of a handful of states. Stacking N launches
(x = [x_1; ...; x_N], each with its own parameter vector) makes one ODE whose
right-hand side is the model's, mapped over the N columns: the plumbing is
paid once per step for all of them.

**Tolerances.** cvodes accepts a step when the weighted RMS norm of the
local error estimate over *all* components is at most 1. A launch's n
components then carry only n / (nN) of the mean square, so with the
tolerances given they could each err sqrt(N) times more than a lone launch.
The stacked ODE is therefore integrated at ``rtol / sqrt(N)`` and
``atol / sqrt(N)``: the accepted step's RMS over all nN components is at most
1 at those weights, so each launch's own RMS at the tolerances asked for is
at most 1 -- each launch's error test at least as strict as when it is
integrated alone. The step is the one the hardest launch needs.

**Samples.** cvodes reports the stacked state every ``STRIDE`` output steps
(an output costs about as much as ten internal steps at N = 200); the samples
in between are the cubic through the four nearest reported samples (error
h^4 |x''''| / 40 at most, h the reported spacing: ~1e-7 m of height for a
0.05-s spacing; tests/test_stacked.py measures it against cvodes sampled at
every step). Only the states a caller reads are resampled at once
(:func:`stacked_samples`); the others when first asked for, to the same numbers.

Controls are zero (no burner); each launch's flight is the model's ODE as
the optimisation sees it. cvodes runs its Adams method with functional
iteration, for a non-stiff ODE: ``options`` without the ground model.
"""

from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np

from ..compiled import evaluate
from ..model import ModelOptions, build_model
from .span import passing_end

__all__ = ["STRIDE", "STACK", "stacked_grid", "stacked_flights", "stacked_samples", "LaunchSamples", "cubic_resample"]

#: Output steps between two samples reported by cvodes (the rest are interpolated).
STRIDE = 5
#: Launches integrated together. Smaller stacks step less often (each at the pace of its own hardest
#: launch, at a tolerance scaled by 1/sqrt(STACK)), larger ones share the per-step plumbing: 200 launches
#: of the issue-17 envelope over 10 s took 0.013 s in stacks of 25 or 50, 0.015 s in stacks of 100 and
#: 0.021 s as one stack.
STACK = 32
#: Reported samples integrated per cvodes call (5 s): a stack's flights that end at a distance stop between calls.
_CHUNK = 100
_MAX_NUM_STEPS = 200000
#: Rows of one matrix product of the resampling: below the size at which the linear algebra library
#: shares a product among threads (which, on a loaded machine, took ten times longer at random).
_PRODUCT_ROWS = 8192


def _scaled(tolerance: float, count: int) -> float:
    return float(tolerance) / math.sqrt(count)


@functools.lru_cache(maxsize=16)
def stacked_grid(options: ModelOptions, count: int, n_samples: int, rtol: float, atol: float) -> ca.Function:
    """``(X0, P, h) -> X``: ``count`` launches at zero control, after each of ``n_samples`` steps of length h.

    ``X0`` is n_states x count, ``P`` n_parameters x count (a launch a
    column); ``X`` is (n_states * count) x n_samples, launch j's states in
    rows j * n_states ... One cvodes run of the stacked ODE at tolerances
    scaled by 1 / sqrt(count) (see the module notes).
    """
    if options.ground:
        raise ValueError("stacked_grid integrates the model without the ground (a non-stiff ODE)")
    model = build_model(options)
    nx, n_p = model.n_states, model.n_parameters
    x = ca.SX.sym("x", nx * count)
    p = ca.SX.sym("p", n_p * count)
    h = ca.SX.sym("h")
    xdot = model.rhs.map(count)(ca.reshape(x, nx, count), ca.SX.zeros(model.n_controls, count), ca.reshape(p, n_p, count))
    dae = {"x": x, "p": ca.vertcat(p, h), "ode": h * ca.vec(xdot)}
    # Adams with functional iteration: the ODE without the ground model is not stiff, and no Jacobian of
    # the stacked system is built (0.041 s against BDF's 0.064 s for 200 launches over 10 s, the states
    # within 1.4e-8 of each other).
    opts = {"abstol": _scaled(atol, count), "reltol": _scaled(rtol, count), "max_num_steps": _MAX_NUM_STEPS,
            "linear_multistep_method": "adams", "nonlinear_solver_iteration": "functional"}
    integrator = ca.integrator(f"stacked_{count}_{n_samples}", "cvodes", dae, 0.0, list(range(1, n_samples + 1)), opts)
    x0, p0, h0 = ca.MX.sym("X0", nx, count), ca.MX.sym("P", n_p, count), ca.MX.sym("h")
    states = integrator(x0=ca.vec(x0), p=ca.vertcat(ca.vec(p0), h0))["xf"]
    return ca.Function(f"stacked_grid_{count}_{n_samples}", [x0, p0, h0], [states], ["X0", "P", "h"], ["X"])


def _weights(positions: np.ndarray) -> np.ndarray:
    """Lagrange weights of the nodes 0, 1, 2, 3 at ``positions`` (len(positions) x 4)."""
    u = positions[:, None]
    nodes = np.arange(4.0)
    weights = np.ones((positions.size, 4))
    for i in range(4):
        for j in range(4):
            if i != j:
                weights[:, i] *= (u[:, 0] - nodes[j]) / (nodes[i] - nodes[j])
    return weights


def cubic_resample(coarse: np.ndarray, stride: int) -> np.ndarray:
    """Samples ``stride`` times denser: the cubic through the four nearest coarse samples (the ends one-sided).

    ``coarse`` is (..., K + 1, states), K >= 3 intervals (leading axes: launches);
    the result (..., K * stride + 1, states) holds the coarse samples exactly at
    every ``stride``-th place.
    """
    if stride == 1:
        return coarse.copy()
    return np.swapaxes(cubic_rows(np.swapaxes(coarse, -1, -2), stride), -1, -2)


def cubic_rows(coarse: np.ndarray, stride: int, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`cubic_resample` along the last axis: (..., K + 1) -> (..., K * stride + 1), K >= 3; into ``out`` if given.

    Each fine sample is one 4-term product of its stencil with its 4 reports, computed by matrix
    products of a whole row of windows each (a product per launch and report, numpy's batched
    product, pays its per-call plumbing thousands of times): the same product, element by element,
    whatever the leading axes, so that resampling some states, or one launch, gives the numbers of
    resampling all at once. ``out``'s rows (its last axis) must be contiguous.
    """
    *lead, samples = coarse.shape
    intervals = samples - 1
    if intervals < 3:
        raise ValueError(f"cubic_resample needs at least 3 intervals, got {intervals}")
    weights = _stencils(stride)  # 3 x stride x 4: the first interval, the inner ones, the last
    windows = np.lib.stride_tricks.sliding_window_view(coarse, 4, axis=-1)  # (..., K - 2, 4): nodes w ... w + 3
    fine = np.empty((*lead, intervals * stride + 1)) if out is None else out
    # interval k uses the nodes k - 1 ... k + 2 (window k - 1), shifted inwards at the two ends
    rows, inner = fine.reshape(-1, fine.shape[-1]), windows.reshape(-1, intervals - 2, 4)
    if not np.may_share_memory(rows, fine):
        raise ValueError("cubic_rows: out's rows must be contiguous (written in place)")
    for row in range(len(rows)):  # straight into the fine samples, a row (a state of a launch) at a time
        _products(inner[row], weights[1], out=rows[row, stride : (intervals - 1) * stride].reshape(intervals - 2, stride))
    fine[..., :stride] = _products(windows[..., 0, :], weights[0]).reshape(*lead, stride)
    fine[..., (intervals - 1) * stride : intervals * stride] = _products(windows[..., -1, :], weights[2]).reshape(*lead, stride)
    fine[..., -1] = coarse[..., -1]
    return fine


def _products(windows: np.ndarray, weights: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Each window (..., 4) times each stencil (stride x 4): rows x stride, by matrix products.

    A product of one row is a vector product, whose sums round differently: a single window is
    padded with a second row so that every sample is computed alike. Products of at most
    :data:`_PRODUCT_ROWS` rows, each into ``out`` if given.
    """
    rows = windows.reshape(-1, 4)
    if out is None:
        out = np.empty((len(rows), len(weights)))
    for start in range(0, len(rows), _PRODUCT_ROWS):
        block = np.ascontiguousarray(rows[start : start + _PRODUCT_ROWS])
        if len(block) < 2:
            out[start : start + 1] = (np.vstack([block, np.zeros((1, 4))]) @ weights.T)[:1]
        else:
            np.matmul(block, weights.T, out=out[start : start + _PRODUCT_ROWS])
    return out


@functools.lru_cache(maxsize=8)
def _stencils(stride: int) -> np.ndarray:
    fractions = np.arange(stride) / stride
    return np.stack([_weights(fractions), _weights(1.0 + fractions), _weights(2.0 + fractions)])


def _cut(coarse: np.ndarray, last: int) -> np.ndarray:
    """The reports ``cubic_resample`` needs for the fine samples up to report ``last``: every fine sample the same.

    The interval k >= 1 reads the reports k - 1 ... k + 2 (one-sided stencils only in the first and
    the last interval), so reports up to ``last + 2`` give the samples up to ``stride * last`` of the
    whole array, bit for bit (the interval ``last`` stays an inner one).
    """
    keep = max(last + 2, 3) + 1
    return coarse if keep >= coarse.shape[-2] else coarse[..., :keep, :]


class _Stack:
    """A stack's fine samples, launches x states x samples: the states a verification reads
    resampled at once, the others on the first request (for the whole stack).

    ``coarse`` is launches x reports x states; the samples are :func:`cubic_resample`'s up to the
    report ``last`` (then ``rest``, a fixed horizon's last few steps at the fine step, launches x
    steps x states, or None). A launch's states are a view of its block, transposed (samples x
    states): no copy is made to hand them out.
    """

    def __init__(self, coarse: np.ndarray, stride: int, last: int, rest: np.ndarray | None, eager: tuple[int, ...]):
        self.coarse, self.stride, self.last, self.rest = coarse, stride, last, rest
        count, reports, n_states = coarse.shape
        self.reported = stride * last + 1  # the samples from the reports
        self.used = _cut(coarse, last) if stride > 1 and reports > 3 else coarse
        width = max(stride * (self.used.shape[1] - 1) + 1, self.reported + (0 if rest is None else rest.shape[1]))
        self.samples = np.empty((count, n_states, width))
        if rest is not None:  # after every state's reported samples (a stack with rest has a launch flown to its last report: not cut)
            self.samples[:, :, self.reported : self.reported + rest.shape[1]] = np.swapaxes(rest, -1, -2)
        self.done = np.zeros(n_states, bool)
        self.resample(eager)

    def resample(self, states) -> None:
        """Resample these states of every launch (the others stay as they are)."""
        for i in states:
            if self.done[i]:
                continue
            fine = self.samples[:, i, : _fine_width(self.used.shape[1], self.stride)]
            column = np.ascontiguousarray(self.used[:, :, i])  # launches x reports
            if self.stride > 1 and column.shape[1] > 3:
                cubic_rows(column, self.stride, out=fine)
            else:
                fine[...] = column
            self.done[i] = True

    def launch(self, row: int, count: int) -> np.ndarray:
        """Launch ``row``'s first ``count`` samples of every state, count x n_states (a read-only view)."""
        self.resample(np.nonzero(~self.done)[0])
        states = self.samples[row, :, :count].T
        states.setflags(write=False)
        return states


def _frozen(array: np.ndarray) -> np.ndarray:
    """A pickled LaunchSamples unpickled: its states, read-only as they were."""
    array.setflags(write=False)
    return array


def _fine_width(reports: int, stride: int) -> int:
    """Fine samples of ``reports`` reports ``stride`` fine steps apart."""
    return stride * (reports - 1) + 1


class LaunchSamples:
    """One launch's flight on the fine grid: the states a verification reads resampled, the rest when read.

    The fine samples are :func:`cubic_resample`'s of the launch's cvodes reports (followed by a fixed
    horizon's last few steps, integrated at the fine step), cut to ``count`` samples. The columns a
    verification reads are resampled with the whole stack (:func:`_stack`); the others when some
    launch's whole states are first read (:meth:`states`), for the whole stack at once, by the same
    products: the same numbers as resampling everything at once.
    """

    def __init__(self, stack: _Stack, row: int, count: int, finite: bool | None):
        """Launch ``row`` of ``stack``, its first ``count`` samples. ``finite``: whether every kept sample is
        finite, or None if unknown without resampling (see :func:`_finite`)."""
        self.stack, self.row, self.count, self.judged = stack, row, count, finite

    def column(self, index: int) -> np.ndarray:
        """The fine samples of state ``index`` (read-only, contiguous)."""
        self.stack.resample([index])
        column = self.stack.samples[self.row, index, : self.count]
        column.setflags(write=False)
        return column

    def states(self) -> np.ndarray:
        """All the fine samples, count x n_states (read-only): :func:`cubic_resample`'s, as if resampled at once."""
        return self.stack.launch(self.row, self.count)

    __call__ = states  # a Trajectory's lazy ``states``

    def __reduce__(self):
        """Pickled as its samples (count x n_states), not as the whole stack they are a view of."""
        return _frozen, (np.ascontiguousarray(self.states()),)

    def finite(self) -> bool:
        """Every kept sample of every state finite (:func:`_finite` judged it for the whole stack, or look now)."""
        if self.judged is not None:
            return self.judged
        return bool(np.all(np.isfinite(self.states())))


def stacked_flights(options: ModelOptions, x0: np.ndarray, p: np.ndarray, h: float, n_steps: int, *, rtol: float, atol: float,
                    until: tuple[np.ndarray, float] | None = None, ix: int = 0) -> tuple[list[np.ndarray], np.ndarray]:
    """The flights of ``len(x0)`` launches sampled every ``h`` from release: (samples, passed).

    ``x0`` is launches x n_states, ``p`` launches x n_parameters.
    ``samples[j]`` is launch j's (m_j + 1) x n_states on the grid t = h k,
    from release to ``n_steps`` or, with ``until = (distances, tail)``, to
    :func:`~launchopt.integrate.span.passing_end` of its distance (x the state
    ``ix``); the integration stops once every launch has ended or the
    ``n_steps`` are flown (``passed[j]`` False for a launch that had not
    passed by then). CasADi's RuntimeError passes through.

    The launches are integrated in stacks of at most :data:`STACK`
    neighbours in input order, of one size (the last one padded with copies
    of its last launch: one built integrator), each stack until its own
    launches have ended. :func:`stacked_samples` gives the same samples
    with only some states resampled at once.
    """
    found, passed = stacked_samples(options, x0, p, h, n_steps, rtol=rtol, atol=atol, until=until, ix=ix)
    return [samples.states() for samples in found], passed


def stacked_samples(options: ModelOptions, x0: np.ndarray, p: np.ndarray, h: float, n_steps: int, *, rtol: float, atol: float,
                    until: tuple[np.ndarray, float] | None = None, ix: int = 0,
                    columns: tuple[int, ...] | None = None) -> tuple[list[LaunchSamples], np.ndarray]:
    """:func:`stacked_flights`, each launch's samples a :class:`LaunchSamples`: ``columns`` (all by default) resampled now.

    ``ix`` is resampled now in any case (an ``until`` flight ends by it).
    """
    x0, p = np.asarray(x0, dtype=float), np.asarray(p, dtype=float)
    count = len(x0)
    n_states = x0.shape[1]
    eager = tuple(range(n_states)) if columns is None else tuple(sorted(set(columns) | {ix}))
    size = -(-count // -(-count // STACK))  # stacks of at most STACK, as equal as they go
    samples: list[LaunchSamples] = []
    passed = np.ones(count, bool)
    for start in range(0, count, size):
        rows = np.minimum(np.arange(start, start + size), count - 1)  # the last stack padded with its last launch
        distances = None if until is None else (np.asarray(until[0], dtype=float)[rows], until[1])
        found, ok = _stack(options, x0[rows], p[rows], h, n_steps, rtol, atol, distances, ix, eager)
        kept = min(size, count - start)
        samples.extend(found[:kept])
        passed[start : start + kept] = ok[:kept]
    return samples, passed


def _stack(options, x0, p, h, n_steps, rtol, atol, until, ix, eager) -> tuple[list[LaunchSamples], np.ndarray]:
    """:func:`stacked_samples` of one stack, in one cvodes run (restarted every :data:`_CHUNK` reports)."""
    count = len(x0)
    stride = STRIDE if n_steps >= 3 * STRIDE else 1
    coarse_steps = n_steps // stride
    pieces, state, done = [x0[:, None, :]], x0, 0
    coarse_ends = np.full(count, -1)
    reach = x0[:, ix].copy()  # the farthest report of each launch so far
    while done < coarse_steps:
        n = min(_CHUNK, coarse_steps - done)
        (flat,) = evaluate(stacked_grid(options, count, n, rtol, atol), state.T, p.T, h * stride)
        pieces.append(flat.reshape(count, -1, n).transpose(0, 2, 1))  # launches x n x states
        state, done = pieces[-1][:, -1, :], done + n
        if until is not None:
            np.maximum(reach, np.max(pieces[-1][:, :, ix], axis=1), out=reach)
            # a launch no report of which is beyond its distance has not passed (passing_end: None)
            candidates = np.nonzero((coarse_ends < 0) & (reach > until[0]))[0]
            if candidates.size:
                x = np.concatenate([piece[candidates, :, ix] for piece in pieces], axis=1)
                t = h * stride * np.arange(done + 1)
                for row, j in enumerate(candidates):
                    end = passing_end(t, x[row], until[0][j], until[1])
                    coarse_ends[j] = -1 if end is None else end
            if np.all(coarse_ends >= 0):
                break
    coarse = np.concatenate(pieces, axis=1)
    remainder = n_steps - coarse_steps * stride if done == coarse_steps else 0  # a fixed horizon's last few steps
    rest = None
    if remainder:
        (flat,) = evaluate(stacked_grid(options, count, remainder, rtol, atol), state.T, p.T, h)
        rest = flat.reshape(count, -1, remainder).transpose(0, 2, 1)
        rest = rest if np.any(coarse_ends < 0) else None  # flown on by the launches that have not ended only
    lasts = np.where(coarse_ends < 0, coarse.shape[1] - 1, coarse_ends)
    stack = _Stack(coarse, stride, int(np.max(lasts)), rest, eager)
    reported = stride * lasts + 1
    kept = np.where(coarse_ends < 0, reported + remainder if rest is not None else reported, reported)
    passed = np.ones(count, bool)
    if until is not None:
        t = h * np.arange(int(np.max(kept)))
        for j in range(count):
            end = passing_end(t[: kept[j]], stack.samples[j, ix, : kept[j]], until[0][j], until[1])
            passed[j] = end is not None
            kept[j] = kept[j] if end is None else end + 1
    finite = _finite(stack, kept, reported)
    return [LaunchSamples(stack, j, int(kept[j]), finite[j]) for j in range(count)], passed


def _finite(stack: _Stack, kept: np.ndarray, reported: np.ndarray) -> list[bool | None]:
    """Whether each launch's kept fine samples are all finite, judged for the whole stack at once.

    The resampled states by their samples; the others by the reports their kept samples interpolate
    (:func:`_cut`): finite reports below 1e300 give finite cubics (4 weights each below 2 in size).
    None where such a report is not (its cubics may or may not be finite: look at the samples).
    """
    count, reports, n_states = stack.coarse.shape
    eager = np.nonzero(stack.done)[0]
    lazy = np.nonzero(~stack.done)[0]
    width = int(np.max(kept))
    # a finite sum has no inf or nan among its terms: each launch's eager samples summed (rest included);
    # a launch whose sum is not finite (a term or an overflow) is looked at sample by sample
    with np.errstate(over="ignore", invalid="ignore"):
        sums = sum(np.sum(stack.samples[:, i, :width], axis=1) for i in eager)
    unsure = ~np.isfinite(sums)
    if lazy.size:
        coarse = stack.coarse[:, :, lazy]
        wrong = ~np.all(np.isfinite(coarse) & (np.abs(coarse) < 1e300), axis=2)  # launches x reports
        first_wrong = np.where(wrong.any(axis=1), np.argmax(wrong, axis=1), reports)
    judged: list[bool | None] = []
    for j in range(count):
        if unsure[j] and not np.all(np.isfinite(stack.samples[j, eager, : kept[j]])):
            judged.append(False)
        elif kept[j] > reported[j] and not np.all(np.isfinite(stack.rest[j, : kept[j] - reported[j]])):
            judged.append(False)
        elif lazy.size and first_wrong[j] <= max(-(-(min(kept[j], reported[j]) - 1) // stack.stride) + 2, 3):
            judged.append(None)  # a report _cut keeps for the kept samples
        else:
            judged.append(True)
    return judged
