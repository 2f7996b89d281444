"""Ground contact: the event z = 0 with z falling, found on a batch of flights (a launch is a batch of one).

As ``solve_ivp``'s events, the contact is bracketed on the output grid
(:func:`contact_steps`) and located inside its step (:func:`locate_contacts`)
by the Illinois method (modified regula falsi) on a step of variable length
from the last sample above ground, for every bracketed event at once: one
mapped call of the step per iteration.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..compiled import evaluate

__all__ = ["contact_steps", "locate_contacts", "EVENT_TIME_TOLERANCE"]

#: The located contact time is within this of the root. [s]
EVENT_TIME_TOLERANCE = 1e-9
_ITERATIONS = 200
_HALVINGS = 60


def contact_steps(z: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Steps that bring a flight from above the ground to on or below it: (flights, steps) booleans.

    ``z`` is the height of every sample, (flights, samples) with samples >= 2;
    ``held``: the flight sat on the ground at release (not lifting by
    itself). A flight that lifted off from the ground but is below it after
    its first step made a hop shorter than one step: that step counts too
    (Euler's first step from rest stays at exactly z = 0, not a contact).
    """
    crossing = (z[:, 1:] <= 0.0) & (z[:, :-1] > 0.0)
    crossing[:, 0] |= ~np.asarray(held, dtype=bool) & (z[:, 0] <= 0.0) & (z[:, 1] < 0.0)
    return crossing


@functools.lru_cache(maxsize=32)
def _mapped(step: ca.Function, count: int) -> ca.Function:
    return step.map(count) if count > 1 else step


def locate_contacts(step: ca.Function, before: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float,
                    z_index: int) -> tuple[np.ndarray, np.ndarray]:
    """Illinois root of z(before, tau) = 0 for tau in (0, h], for every event at once.

    Parameters
    ----------
    step : casadi.Function
        ``(x0, u, p, h) -> xf``, one step of variable length (:func:`launchopt.integrate.step_function`).
    before : numpy.ndarray
        The last sample before each contact, (events, n_states). [SI]
    controls, p : numpy.ndarray
        Each event's control over its step (events, n_controls) and parameter vector (events, n_parameters).
    h : float
        The step length: each contact lies in (0, h] after its sample. [s]
    z_index : int
        Index of the height among the states.

    Returns
    -------
    tau : numpy.ndarray
        Time from the sample to the contact, per event. [s]
    states : numpy.ndarray
        State at the contact, (events, n_states), with z = 0 (on the ground to the event tolerance). [SI]
    """
    count = before.shape[0]
    mapped = _mapped(step, count)
    x_before, u_before, p_before = before.T, controls.T, p.T

    def heights(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = evaluate(mapped, x_before, u_before, p_before, tau[None, :])[0].T
        return states[:, z_index].copy(), states

    a, fa = np.zeros(count), before[:, z_index].copy()
    b = np.full(count, float(h))
    fb, state_b = heights(b)
    active = _aloft_start(heights, a, fa, h)
    c, state_c = b.copy(), state_b.copy()
    side = np.zeros(count, int)
    for _ in range(_ITERATIONS):
        active &= (b - a) >= EVENT_TIME_TOLERANCE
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
    state_c[:, z_index] = 0.0
    return c, state_c


def _aloft_start(heights, a: np.ndarray, fa: np.ndarray, h: float) -> np.ndarray:
    """Events whose bracket has a start above the ground, moving ``a`` (and ``fa``) there where needed.

    An event whose last sample is on the ground (released on the ground and
    back down within the first step) starts from the first of h/2, h/4, ...
    that is aloft; one with none keeps the step's end as its contact.
    """
    low = fa <= 0.0
    if not low.any():
        return np.ones(a.size, bool)
    found = ~low
    for halvings in range(1, _HALVINGS):
        tau = np.full(a.size, h * 0.5**halvings)
        f_tau, _ = heights(tau)
        new = ~found & (f_tau > 0.0)
        a[new], fa[new] = tau[new], f_tau[new]
        found |= new
        if found.all():
            break
    return found
