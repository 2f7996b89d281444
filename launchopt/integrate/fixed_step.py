"""Explicit Runge-Kutta steps from Butcher tableaus, with sub-steps through ground contact.

A method is data: its tableau (``A``, ``b``, ``c`` as in scipy's
``integrate/_ivp/rk.py``). :func:`rk_step` is one step of any tableau on
symbols or numbers; :func:`tableau_step` builds it as the Function
``x_{k+1} = Phi(x_k, u, p, h)`` on the model's ``rhs``.

The penalty ground (:class:`launchopt.params.Ground`) is stiff: its fastest
mode is ``lambda = omega0 (zeta + sqrt(zeta^2 - 1))`` (45 /s for the default
2 Hz, restitution 0.05), so a 0.1-s step of Euler, RK2 or RK4 is unstable or
grossly wrong while the basket touches the ground. With the ground model on,
the step therefore checks whether the start, any stage or the end of the plain
step lies below the ground; if so the step is taken instead as ``substeps``
steps of h / substeps of the same method (a short-circuit ``if_else``: the
sub-steps are evaluated only for those steps). Aloft, the arithmetic is the
plain method's, unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

__all__ = ["Tableau", "EULER", "MIDPOINT", "RK4", "rk_step", "tableau_step", "contact_parts", "contact_select", "contact_substeps"]

#: Resolve the ground's fastest mode with |lambda| h_sub <= this (RK4's error per sub-step ~ (0.1)^5 / 120).
_STIFF_STEP = 0.1
_MAX_SUBSTEPS = 4096


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge-Kutta method: stage coefficients A (lower triangular), weights b, nodes c."""

    A: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    c: tuple[float, ...]


#: Forward Euler.
EULER = Tableau(A=((),), b=(1.0,), c=(0.0,))
#: The paper's RK2: the midpoint rule (slope at the half step, applied from the start).
MIDPOINT = Tableau(A=((), (0.5,)), b=(0.0, 1.0), c=(0.0, 0.5))
#: The classical fourth-order Runge-Kutta method.
RK4 = Tableau(A=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), b=(1 / 6, 1 / 3, 1 / 3, 1 / 6), c=(0.0, 0.5, 0.5, 1.0))


def _stages(f, tableau: Tableau, x, h):
    """The stage states and the end state of one step of ``tableau``."""
    slopes, states = [], []
    for row in tableau.A:
        state = x
        for a, k in zip(row, slopes):
            if a != 0.0:
                state = state + (a * h) * k
        states.append(state)
        slopes.append(f(state))
    increment = 0.0
    for weight, k in zip(tableau.b, slopes):
        if weight != 0.0:
            increment = increment + weight * k
    return states, x + h * increment


def rk_step(rhs, tableau: Tableau, x, u, p, h):
    """One step of ``tableau`` on ``rhs(x, u, p)`` from ``x`` over ``h`` (CasADi symbols or numbers)."""
    return _stages(lambda state: rhs(state, u, p), tableau, x, h)[1]


def tableau_step(model, tableau: Tableau, name: str, zeros: tuple[int, ...] = (), substeps: int = 1) -> ca.Function:
    """One step ``(x0, u, p, h) -> xf`` of ``tableau`` on ``model.rhs``, named ``{name}_step``.

    Parameters
    ----------
    model : Model
        The built model; with ``model.options.ground`` the step sub-steps through contact.
    tableau : Tableau
        The method.
    name : str
        Prefix of the Function's name (the method's name).
    zeros : tuple of int
        Entries of ``p`` taken as the constant 0; the caller guarantees they are
        0, and the terms they multiply fold away (the same result for finite values).
    substeps : int
        Sub-steps of a step that touches the ground (``substeps > 1`` only
        matters with the ground model; see :func:`contact_substeps`).
    """
    plain, probe, sub = contact_parts(model, tableau, name, zeros, substeps)
    if probe is None:
        return plain
    X, U, P, H = ca.MX.sym("x", model.n_states), ca.MX.sym("u", model.n_controls), ca.MX.sym("p", model.n_parameters), ca.MX.sym("h")
    end, low = probe(X, U, P, H)
    return ca.Function(f"{name}_contact_step_{substeps}", [X, U, P, H], [contact_select(sub, substeps, X, U, P, H, end, low)],
                       ["x0", "u", "p", "h"], ["xf"])


def contact_parts(model, tableau: Tableau, name: str, zeros: tuple[int, ...] = (), substeps: int = 1):
    """``(plain, probe, sub)``: the plain step, and for a step through contact its probe and sub-steps.

    ``plain(x0, u, p, h) -> xf`` is the tableau's step (SX). With the ground
    model and ``substeps > 1``, ``probe(x0, u, p, h) -> (xf, lowest)`` is the same
    step with the lowest height of its start, stages and end, and
    ``sub`` is ``plain`` accumulated over ``substeps`` steps; otherwise both None.
    """
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_controls)
    p = ca.SX.sym("p", model.n_parameters)
    h = ca.SX.sym("h")
    used = ca.vertcat(*[ca.SX(0.0) if i in zeros else p[i] for i in range(model.n_parameters)]) if zeros else p
    states, x_next = _stages(lambda state: model.rhs(state, u, used), tableau, x, h)
    # Common subexpressions (densities, areas, weights) computed once per step: the same operations.
    plain = ca.Function(f"{name}_step", [x, u, p, h], [ca.cse(x_next)], ["x0", "u", "p", "h"], ["xf"])
    if not model.options.ground or substeps <= 1:
        return plain, None, None
    iz = model.state_index("z")
    lowest = ca.mmin(ca.vertcat(x[iz], x_next[iz], *[s[iz] for s in states[1:]]))
    probe = ca.Function(f"{name}_probe", [x, u, p, h], [ca.cse(x_next), lowest])
    return plain, probe, plain.mapaccum(substeps)


def contact_select(sub: ca.Function, substeps: int, X, U, P, H, end, low):
    """The plain step's ``end``, or where ``low`` < 0 the ``substeps`` sub-steps (evaluated only then). MX."""
    fine = sub(X, ca.repmat(U, 1, substeps), ca.repmat(P, 1, substeps), ca.repmat(H / substeps, 1, substeps))[:, -1]
    return ca.if_else(low < 0.0, fine, end, True)


def contact_substeps(step: float, ground_frequency: float, damping_ratio: float) -> int:
    """Sub-steps of a step of length ``step`` that touches the ground: |lambda| step / substeps <= 0.1.

    Rounded up to a power of two, at most 4096.

    ``lambda`` is the fastest mode of the ground's spring-damper (per unit
    mass), omega0 (zeta + sqrt(max(zeta^2 - 1, 0))), or omega0 when underdamped.
    """
    omega = 2.0 * math.pi * ground_frequency
    fastest = omega * (damping_ratio + math.sqrt(max(damping_ratio**2 - 1.0, 0.0))) if damping_ratio > 1.0 else omega
    needed = max(1, math.ceil(step * fastest / _STIFF_STEP))
    return int(min(_MAX_SUBSTEPS, 2 ** math.ceil(math.log2(needed))))  # a power of two: few distinct grids to build
