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
every step).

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

__all__ = ["STRIDE", "STACK", "stacked_grid", "stacked_flights", "cubic_resample"]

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
    *lead, samples, states = coarse.shape
    intervals = samples - 1
    if stride == 1:
        return coarse.copy()
    if intervals < 3:
        raise ValueError(f"cubic_resample needs at least 3 intervals, got {intervals}")
    weights = _stencils(stride)  # 3 x stride x 4: the first interval, the inner ones, the last
    windows = np.lib.stride_tricks.sliding_window_view(coarse, 4, axis=-2)  # (..., K - 2, states, 4): nodes w ... w + 3
    fine = np.empty((*lead, intervals * stride + 1, states))
    # interval k uses the nodes k - 1 ... k + 2 (window k - 1), shifted inwards at the two ends
    inner = np.matmul(windows, weights[1].T)  # (..., K - 2, states, stride)
    fine[..., stride : (intervals - 1) * stride, :] = np.swapaxes(inner, -1, -2).reshape(*lead, -1, states)
    fine[..., :stride, :] = np.swapaxes(windows[..., 0, :, :] @ weights[0].T, -1, -2)
    fine[..., (intervals - 1) * stride : intervals * stride, :] = np.swapaxes(windows[..., -1, :, :] @ weights[2].T, -1, -2)
    fine[..., -1, :] = coarse[..., -1, :]
    return fine


@functools.lru_cache(maxsize=8)
def _stencils(stride: int) -> np.ndarray:
    fractions = np.arange(stride) / stride
    return np.stack([_weights(fractions), _weights(1.0 + fractions), _weights(2.0 + fractions)])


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
    launches have ended.
    """
    x0, p = np.asarray(x0, dtype=float), np.asarray(p, dtype=float)
    count = len(x0)
    size = -(-count // -(-count // STACK))  # stacks of at most STACK, as equal as they go
    samples: list[np.ndarray] = []
    passed = np.ones(count, bool)
    for start in range(0, count, size):
        rows = np.minimum(np.arange(start, start + size), count - 1)  # the last stack padded with its last launch
        distances = None if until is None else (np.asarray(until[0], dtype=float)[rows], until[1])
        found, ok = _stack(options, x0[rows], p[rows], h, n_steps, rtol, atol, distances, ix)
        kept = min(size, count - start)
        samples.extend(found[:kept])
        passed[start : start + kept] = ok[:kept]
    return samples, passed


def _stack(options, x0, p, h, n_steps, rtol, atol, until, ix) -> tuple[list[np.ndarray], np.ndarray]:
    """:func:`stacked_flights` of one stack, in one cvodes run (restarted every :data:`_CHUNK` reports)."""
    count = len(x0)
    stride = STRIDE if n_steps >= 3 * STRIDE else 1
    coarse_steps = n_steps // stride
    pieces, state, done = [x0[:, None, :]], x0, 0
    coarse_ends = np.full(count, -1)
    while done < coarse_steps:
        n = min(_CHUNK, coarse_steps - done)
        (flat,) = evaluate(stacked_grid(options, count, n, rtol, atol), state.T, p.T, h * stride)
        pieces.append(flat.reshape(count, -1, n).transpose(0, 2, 1))  # launches x n x states
        state, done = pieces[-1][:, -1, :], done + n
        if until is not None:
            coarse = np.concatenate(pieces, axis=1)
            t = h * stride * np.arange(done + 1)
            for j in np.nonzero(coarse_ends < 0)[0]:
                end = passing_end(t, coarse[j, :, ix], until[0][j], until[1])
                coarse_ends[j] = -1 if end is None else end
            if np.all(coarse_ends >= 0):
                break
    coarse = np.concatenate(pieces, axis=1)
    remainder = n_steps - coarse_steps * stride if done == coarse_steps else 0  # a fixed horizon's last few steps
    if remainder:
        (flat,) = evaluate(stacked_grid(options, count, remainder, rtol, atol), state.T, p.T, h)
        rest = flat.reshape(count, -1, remainder).transpose(0, 2, 1)
    samples, passed = [], np.ones(count, bool)
    dense = cubic_resample(coarse, stride) if coarse.shape[1] > 3 else coarse  # the stack at once
    for j in range(count):
        last = coarse.shape[1] - 1 if coarse_ends[j] < 0 else int(coarse_ends[j])
        fine = dense[j, : stride * last + 1]
        if remainder and coarse_ends[j] < 0:
            fine = np.vstack([fine, rest[j]])
        if until is not None:
            end = passing_end(h * np.arange(len(fine)), fine[:, ix], until[0][j], until[1])
            passed[j] = end is not None
            fine = fine if end is None else fine[: end + 1]
        samples.append(fine)
    return samples, passed
