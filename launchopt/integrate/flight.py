"""Built integrators by method, and a flight over a grid of steps with piecewise-constant controls.

Every method integrates the same ``rhs`` Function of :mod:`launchopt.model`,
through its entry in :data:`~launchopt.integrate.methods.METHODS`. The built
Functions are cached per (model, method, number of steps, tolerances,
sub-steps); the step length h is an input, so one serves every step length
and every parameter vector.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..compiled import compiled, evaluate
from ..model import ModelOptions, build_model
from ..params import Method
from .fixed_step import contact_substeps
from .methods import integrator
from .span import passing_end

__all__ = ["step_function", "interpreted_grid", "grid_function", "integrate", "flight", "step_controls", "ground_substeps"]

#: Steps integrated at a time by a flight that ends where it passes a distance, before it looks whether it has.
CHUNK_STEPS = 600


def _tolerances(method: Method, rtol: float, atol: float) -> tuple[float | None, float | None]:
    """The tolerances that make a different Function: none for a fixed step (one cache entry whatever is asked)."""
    return (float(rtol), float(atol)) if integrator(method).adaptive else (None, None)


def step_function(options: ModelOptions, method: Method, rtol: float = 1e-9, atol: float = 1e-9, substeps: int = 1,
                  zeros: tuple[int, ...] = ()) -> ca.Function:
    """Built Function ``(x0, u, p, h) -> xf``: one step of variable length h.

    ``substeps``: sub-steps of a fixed step through ground contact
    (:func:`ground_substeps`); ``zeros``: entries of p taken as the constant 0
    by a fixed step (:func:`~launchopt.integrate.fixed_step.tableau_step`).
    """
    method = Method.parse(method)
    return _step(options, method, *_tolerances(method, rtol, atol), substeps, tuple(zeros))


@functools.lru_cache(maxsize=64)
def _step(options, method, rtol, atol, substeps, zeros) -> ca.Function:
    return integrator(method).step(build_model(options), method.value, rtol=rtol, atol=atol, zeros=zeros, substeps=substeps)


def interpreted_grid(options: ModelOptions, method: Method, n_steps: int, substeps: int = 1, rtol: float = 1e-9,
                     atol: float = 1e-9) -> ca.Function:
    """The grid ``(x0, U, p, h) -> X`` of ``n_steps`` steps as a CasADi Function, never compiled.

    ``U`` is n_controls x n_steps for a fixed step (control held over each
    step), n_controls x 1 for an adaptive method (one control throughout);
    ``X`` is n_states x n_steps.
    """
    method = Method.parse(method)
    return _grid(options, method, n_steps, substeps, *_tolerances(method, rtol, atol))


@functools.lru_cache(maxsize=64)
def _grid(options, method, n_steps, substeps, rtol, atol) -> ca.Function:
    return integrator(method).grid(build_model(options), method.value, n_steps, rtol=rtol, atol=atol, substeps=substeps)


@functools.lru_cache(maxsize=64)
def grid_function(options: ModelOptions, method: Method, n_steps: int, substeps: int = 1, rtol: float = 1e-9,
                  atol: float = 1e-9) -> ca.Function:
    """:func:`interpreted_grid`, compiled to C with ``LAUNCHOPT_JIT=1`` (fixed steps; :mod:`launchopt.compiled`).

    The compiled grid is a loop over the step, not an unrolled expression:
    the same operations, equal to the interpreted grid to 1e-12 relative
    (tests/test_compiled.py).
    """
    grid = interpreted_grid(options, method, n_steps, substeps, rtol, atol)
    return grid if integrator(method).adaptive else compiled(grid)


def _runs(controls: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of each run of steps with equal controls (controls n_controls x n_steps)."""
    changes = np.nonzero(np.any(np.diff(controls, axis=1) != 0.0, axis=0))[0] + 1
    edges = [0, *changes.tolist(), controls.shape[1]]
    return list(zip(edges[:-1], edges[1:]))


def integrate(options: ModelOptions, method: Method, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float,
              rtol: float = 1e-9, atol: float = 1e-9, substeps: int = 1) -> np.ndarray:
    """States after each step of length h: n_steps x n_states, for controls n_controls x n_steps.

    A fixed-step method runs the whole grid in one call; an adaptive one
    restarts at every change of the controls (one call per run of equal
    controls). ``substeps``: sub-steps of a fixed step that touches the
    ground (:func:`ground_substeps`). CasADi's RuntimeError passes through.
    """
    method = Method.parse(method)
    n_steps = controls.shape[1]
    if not integrator(method).adaptive:
        return evaluate(grid_function(options, method, n_steps, substeps), x0, controls, p, h)[0].T
    pieces, state = [], np.asarray(x0, dtype=float)
    for k0, k1 in _runs(controls):
        piece = evaluate(grid_function(options, method, k1 - k0, rtol=rtol, atol=atol), state, controls[:, k0], p, h)[0].T
        pieces.append(piece)
        state = piece[-1]
    return np.vstack(pieces)


def flight(options: ModelOptions, method: Method, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float, *,
           rtol: float = 1e-9, atol: float = 1e-9, substeps: int = 1,
           until: tuple[float, float] | None = None) -> tuple[np.ndarray, bool]:
    """Samples from release, (1 + steps) x n_states, and whether the flight passed ``until``.

    Without ``until`` the whole grid is one :func:`integrate` call (and
    "passed" is True). With ``until = (distance, tail)`` the flight is
    integrated in chunks of :data:`CHUNK_STEPS` steps and cut at
    :func:`~launchopt.integrate.span.passing_end`; it stops at the grid's end
    if it has not passed by then (and "passed" is False).
    """
    start = np.asarray(x0, dtype=float)[None, :]
    if until is None:
        return np.vstack([start, integrate(options, method, x0, controls, p, h, rtol, atol, substeps)]), True
    ix = build_model(options).state_index("x")
    n_steps = controls.shape[1]
    t = h * np.arange(n_steps + 1)
    pieces, state, k0 = [start], start[0], 0
    while k0 < n_steps:
        k1 = min(n_steps, k0 + CHUNK_STEPS)
        piece = integrate(options, method, state, controls[:, k0:k1], p, h, rtol, atol, substeps)
        pieces.append(piece)
        state, k0 = piece[-1], k1
        states = np.vstack(pieces)
        end = passing_end(t[: len(states)], states[:, ix], *until)
        if end is not None:
            return states[: end + 1], True
    return np.vstack(pieces), False


def step_controls(burners, t: np.ndarray) -> np.ndarray:
    """``burners.fraction(t[k], t[k + 1])`` for every step, vectorised (same arithmetic, same order). [-]"""
    t0, t1 = t[:-1], t[1:]
    if burners.count == 0:
        return np.zeros(t0.size)
    burning = np.zeros(t0.size)
    for b in burners.schedule:
        burning = burning + b.burners * np.maximum(0.0, np.minimum(b.end, t1) - np.maximum(b.start, t0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t1 > t0, burning / (burners.count * (t1 - t0)), 0.0)


def ground_substeps(options: ModelOptions, method: Method, step: float, grounds) -> int:
    """Sub-steps of a fixed step through ground contact, for the stiffest of ``grounds``; 1 without the ground model.

    ``grounds``: objects with ``natural_frequency`` [Hz] and ``damping_ratio`` [-] (``params.Ground``).
    """
    if integrator(method).adaptive or not options.ground:
        return 1
    return max(contact_substeps(step, g.natural_frequency, g.damping_ratio) for g in grounds)
