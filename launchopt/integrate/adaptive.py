"""Adaptive integrators of SUNDIALS through ``casadi.integrator`` (cvodes), at a constant control.

Time is scaled, tau = t / h, so the step length h is an input: one built
integrator serves every step length and every parameter vector. The control
is a parameter, constant over a call: a run of steps with piecewise-constant
controls is integrated as one call per run of equal controls (see
:func:`launchopt.integrate.integrate`), so the integrator restarts at every
switch while keeping its step size and order within a run. A single
multi-point call with piecewise controls fails its error test at the jumps
(casadi issue #3189).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

__all__ = ["Adaptive"]

#: cvodes' limit on internal steps per output interval (the stiff ground contact needs many).
_MAX_NUM_STEPS = 200000


@dataclass(frozen=True)
class Adaptive:
    """A SUNDIALS integrator (``plugin``, e.g. ``"cvodes"``) with tolerances ``rtol``, ``atol`` per call."""

    plugin: str
    #: Holds the control over a call: the caller splits a grid at control changes; never mapped in packs.
    adaptive: ClassVar[bool] = True

    def grid(self, model, name: str, n_steps: int, *, rtol: float, atol: float, substeps: int = 1) -> ca.Function:
        """``(x0, u, p, h) -> X``: the states after each of ``n_steps`` steps of length h at the constant control u.

        ``X`` is n_states x n_steps. ``substeps`` is ignored (the adaptive step resolves the ground itself).
        """
        x = ca.SX.sym("x", model.n_states)
        u = ca.SX.sym("u", model.n_controls)
        p = ca.SX.sym("p", model.n_parameters)
        h = ca.SX.sym("h")
        dae = {"x": x, "p": ca.vertcat(p, u, h), "ode": h * model.rhs(x, u, p)}
        opts = {"abstol": atol, "reltol": rtol, "max_num_steps": _MAX_NUM_STEPS}
        integrator = ca.integrator(f"{name}_{n_steps}", self.plugin, dae, 0.0, list(range(1, n_steps + 1)), opts)
        x0, u0 = ca.MX.sym("x0", model.n_states), ca.MX.sym("u", model.n_controls)
        p0, h0 = ca.MX.sym("p", model.n_parameters), ca.MX.sym("h")
        states = integrator(x0=x0, p=ca.vertcat(p0, u0, h0))["xf"]
        return ca.Function(f"{name}_grid_{n_steps}", [x0, u0, p0, h0], [states], ["x0", "u", "p", "h"], ["X"])

    def step(self, model, name: str, *, rtol: float, atol: float, zeros: tuple[int, ...] = (), substeps: int = 1) -> ca.Function:
        """``(x0, u, p, h) -> xf``: one step of variable length h (``zeros`` and ``substeps`` are ignored)."""
        return self.grid(model, name, 1, rtol=rtol, atol=atol)
