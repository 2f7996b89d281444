"""The integrators, one entry per :class:`launchopt.params.Method`.

:data:`METHODS` maps each method to its builder: a :class:`FixedStep` (an
explicit Runge-Kutta tableau) or an :class:`~launchopt.integrate.adaptive.Adaptive`
SUNDIALS integrator. Every builder makes the same two Functions on a model,
``step`` ``(x0, u, p, h) -> xf`` (one step of variable length, what the event
locator calls) and ``grid`` ``(x0, U, p, h) -> X`` (``n_steps`` steps of length
h). A fixed-step grid takes a control per step (U is n_controls x n_steps); an
adaptive one holds one control (U is n_controls x 1) and its caller restarts
it at every change (:func:`launchopt.integrate.integrate`).

A new integrator is one entry here (and its member of ``Method``): a new
tableau, ``FixedStep(Tableau(...))``, or another SUNDIALS plugin,
``Adaptive("idas")``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from ..params import Method
from .adaptive import Adaptive
from .fixed_step import EULER, MIDPOINT, RK4, Tableau, tableau_step

__all__ = ["FixedStep", "METHODS", "integrator"]


@dataclass(frozen=True)
class FixedStep:
    """An explicit Runge-Kutta method of fixed step, from its tableau, sub-stepping through ground contact."""

    tableau: Tableau
    #: Takes a control per step; runs vectorised over many launches (packs, maps).
    adaptive: ClassVar[bool] = False

    def step(self, model, name: str, *, rtol: float | None = None, atol: float | None = None, zeros: tuple[int, ...] = (),
             substeps: int = 1) -> ca.Function:
        """``(x0, u, p, h) -> xf`` (:func:`~launchopt.integrate.fixed_step.tableau_step`; no tolerances)."""
        return tableau_step(model, self.tableau, name, zeros, substeps)

    def grid(self, model, name: str, n_steps: int, *, rtol: float | None = None, atol: float | None = None,
             substeps: int = 1) -> ca.Function:
        """``(x0, U, p, h) -> X``: ``n_steps`` steps of length h, the control U[:, k] held over step k."""
        one_step = self.step(model, name, substeps=substeps).mapaccum(n_steps)
        x0 = ca.MX.sym("x0", model.n_states)
        controls = ca.MX.sym("U", model.n_controls, n_steps)
        p = ca.MX.sym("p", model.n_parameters)
        h = ca.MX.sym("h")
        states = one_step(x0, controls, ca.repmat(p, 1, n_steps), ca.repmat(h, 1, n_steps))
        return ca.Function(f"{name}_grid_{n_steps}", [x0, controls, p, h], [states], ["x0", "U", "p", "h"], ["X"])


METHODS: dict[Method, FixedStep | Adaptive] = {
    Method.CVODES: Adaptive("cvodes"),
    Method.RK4: FixedStep(RK4),
    Method.RK2: FixedStep(MIDPOINT),
    Method.EULER: FixedStep(EULER),
}


def integrator(method: Method | str) -> FixedStep | Adaptive:
    """The builder of ``method``; ValueError (listing the methods) for one without an integrator."""
    method = Method.parse(method)
    try:
        return METHODS[method]
    except KeyError:
        raise ValueError(f"no integrator for method {method.value!r}; expected one of {', '.join(m.value for m in METHODS)}") from None
