"""A small, named NLP builder over CasADi ``nlpsol`` (Ipopt) with scaled variables.

Variables are declared in blocks with a name and a shape, and optionally a
*scaling group*: a pair of NLP parameters (offset o, scale s, one per row) so
that the physical value is ``o + s w`` for the decision variable w the solver
sees. Because offsets and scales are parameters, not constants, one built
solver serves every scenario of a sweep with scaling fitted to each. Bounds,
initial guesses and parameter values are given per block, in physical units,
at solve time; everything a problem varies without changing its structure
enters that way, so :meth:`BuiltNlp.solve` never rebuilds.

Symbols are ``casadi.SX``: the problems here are small and SX gives the
fastest derivatives.

A solve may start from another solve of the same structure (:class:`NlpStart`,
from :meth:`NlpSolution.start`): its primal point and multipliers. Ipopt
uses the multipliers only when the solver was built with
``warm_start_init_point`` (:data:`IPOPT_WARM_START`).

Every solver is built with :data:`IPOPT_LINEAR_SOLVER` (MUMPS scaled by its
iterative row and column equilibration, not by the MC64 matching) unless the
caller's options say otherwise; see there for why.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

import casadi as ca
import numpy as np

__all__ = ["IPOPT_LINEAR_SOLVER", "IPOPT_QUIET", "IPOPT_WARM_START", "NlpBuilder", "BuiltNlp", "NlpSolution", "NlpStart"]

#: Ipopt options that silence the console (banner, iterations, timing).
IPOPT_QUIET: dict[str, Any] = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False}

#: How MUMPS scales the KKT systems: no MC64 matching (ICNTL(6) = 0) and the iterative row and
#: column equilibration (ICNTL(8) = 7). Ipopt's default lets MUMPS choose (ICNTL(6) = 7, ICNTL(8) =
#: 77), and it chooses the matching's own scaling, which on our collocation KKT matrices (a zero
#: diagonal for every unbounded state) comes out graded geometrically along the time grid, about
#: a factor 100 an interval: case U with a powerline has a smallest pivot of
#: 1e-39, 1e-89, 1e-190 and 1e-300 at 25, 50, 100 and 158 intervals. Past ~156 intervals it
#: underflows: MUMPS then calls a regular matrix (SuperLU solves it to a 1e-8 residual) singular
#: for every inertia correction, or delays its pivots until the fronts are dense and one
#: factorisation takes minutes; Ipopt stops with Restoration_Failed after one iteration. With
#: these two settings the smallest pivot stays ~1e-7 at any grid. Options given to
#: :meth:`NlpBuilder.build` override them; another ``linear_solver`` ignores them.
IPOPT_LINEAR_SOLVER: dict[str, Any] = {"ipopt.mumps_permuting_scaling": 0, "ipopt.mumps_scaling": 7}

#: Ipopt options of a solver that starts from a neighbour's solution (:class:`NlpStart`): take the given
#: multipliers (``warm_start_init_point``), start the barrier small (``mu_init``: the default 0.1 pushes a
#: good point back into the interior) and move the start only 1e-6 off its bounds. Measured on min_fuel
#: studies in BENCHMARKS.md (issue 17, "min_fuel studies: ... warm starts adopted").
IPOPT_WARM_START: dict[str, Any] = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-3,
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
}


def _flat(values, rows: int, cols: int, what: str) -> np.ndarray:
    """Broadcast ``values`` to rows x cols and flatten column-major (CasADi's ``vec``).

    A scalar fills the block; a 1-D array of ``rows`` entries is one value per
    row (a 1-D array of ``cols`` entries, for a single-row block, one per
    column); a 2-D array is broadcast as numpy does.
    """
    array = np.asarray(values, dtype=float)
    if array.ndim == 1:
        if array.size == rows:
            array = array[:, None]
        elif rows == 1 and array.size == cols:
            array = array[None, :]
    try:
        array = np.broadcast_to(array, (rows, cols))
    except ValueError:
        raise ValueError(f"{what}: expected a shape broadcastable to ({rows}, {cols}), got {np.shape(values)}") from None
    return array.reshape(-1, order="F")


def _by_block(blocks: Mapping[str, "_Block"], values: Mapping[str, Any] | None, what: str) -> np.ndarray:
    """One vector from values given by block name (0 where not given); an unknown name is a ValueError."""
    vector = np.zeros(sum(b.size for b in blocks.values()))
    for name, value in (values or {}).items():
        block = blocks.get(name)
        if block is None:
            raise ValueError(f"{what}: no block {name!r}; blocks: {', '.join(blocks)}")
        vector[block.slice] = _flat(value, block.rows, block.cols, f"{what} {name}")
    return vector


@dataclass(frozen=True)
class _Block:
    name: str
    rows: int
    cols: int
    start: int
    scaling: str | None = None

    @property
    def size(self) -> int:
        return self.rows * self.cols

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.size)


class NlpBuilder:
    """Collects named variables, parameters and constraints of one NLP."""

    def __init__(self, name: str):
        self.name = name
        self._w: list[ca.SX] = []
        self._p: list[ca.SX] = []
        self._g: list[ca.SX] = []
        self._lbg: list[np.ndarray] = []
        self._ubg: list[np.ndarray] = []
        self.variables: dict[str, _Block] = {}
        self.parameters: dict[str, _Block] = {}
        self.constraints: dict[str, _Block] = {}
        self._n = {"w": 0, "p": 0, "g": 0}

    def parameter(self, name: str, rows: int = 1, cols: int = 1) -> ca.SX:
        """Declare an NLP parameter block; returns its symbol (rows x cols)."""
        self._unique(name, self.parameters)
        symbol = ca.SX.sym(name, rows, cols)
        self.parameters[name] = _Block(name, rows, cols, self._n["p"])
        self._n["p"] += rows * cols
        self._p.append(ca.vec(symbol))
        return symbol

    def scaling(self, name: str, rows: int) -> tuple[ca.SX, ca.SX]:
        """Declare a scaling group: parameters ``name.offset`` and ``name.scale``, rows x 1 each."""
        return self.parameter(f"{name}.offset", rows), self.parameter(f"{name}.scale", rows)

    def variable(self, name: str, rows: int = 1, cols: int = 1, scaling: str | None = None) -> ca.SX:
        """Declare a decision-variable block; returns its *physical* expression (rows x cols).

        With ``scaling``, the solver's variable w is ``(physical - offset) / scale``
        row by row, the group being declared with :meth:`scaling` for ``rows`` rows.
        """
        self._unique(name, self.variables)
        scaled = ca.SX.sym(name, rows, cols)
        physical = scaled
        if scaling is not None:
            offset_block = self.parameters.get(f"{scaling}.offset")
            if offset_block is None or offset_block.rows != rows:
                raise ValueError(f"variable {name}: no scaling group {scaling!r} of {rows} rows")
            offset, scale = self._symbol(f"{scaling}.offset"), self._symbol(f"{scaling}.scale")
            physical = ca.repmat(offset, 1, cols) + ca.repmat(scale, 1, cols) * scaled
        self.variables[name] = _Block(name, rows, cols, self._n["w"], scaling)
        self._n["w"] += rows * cols
        self._w.append(ca.vec(scaled))
        return physical

    def constrain(self, name: str, expression, lower=0.0, upper=0.0, scale=1.0) -> None:
        """Add ``lower <= expression / scale <= upper`` (bounds fixed when built; scale may be symbolic)."""
        self._unique(name, self.constraints)
        expression = ca.SX(expression)
        rows, cols = expression.shape
        self.constraints[name] = _Block(name, rows, cols, self._n["g"])
        self._n["g"] += rows * cols
        self._g.append(ca.vec(expression / scale))
        self._lbg.append(_flat(lower, rows, cols, f"constraint {name} lower bound"))
        self._ubg.append(_flat(upper, rows, cols, f"constraint {name} upper bound"))

    def build(self, objective, options: Mapping[str, Any] | None = None) -> "BuiltNlp":
        """Build the Ipopt solver (the expensive step; do it once per structure).

        ``options`` are CasADi ``nlpsol`` options (Ipopt's prefixed ``ipopt.``);
        they override :data:`IPOPT_QUIET` and :data:`IPOPT_LINEAR_SOLVER`.
        """
        nlp = {"x": ca.vertcat(*self._w), "p": ca.vertcat(*self._p), "f": objective, "g": ca.vertcat(*self._g)}
        solver = ca.nlpsol(self.name, "ipopt", nlp, {**IPOPT_QUIET, **IPOPT_LINEAR_SOLVER, **dict(options or {})})
        return BuiltNlp(
            solver=solver,
            variables=dict(self.variables),
            parameters=dict(self.parameters),
            constraints=dict(self.constraints),
            lbg=np.concatenate(self._lbg) if self._lbg else np.zeros(0),
            ubg=np.concatenate(self._ubg) if self._ubg else np.zeros(0),
        )

    def _symbol(self, name: str) -> ca.SX:
        block = self.parameters[name]
        return ca.reshape(ca.vertcat(*self._p)[block.slice], block.rows, block.cols)

    @staticmethod
    def _unique(name: str, table: Mapping[str, Any]) -> None:
        if name in table:
            raise ValueError(f"duplicate NLP entry name {name!r}")


@dataclass(frozen=True)
class NlpStart:
    """Where a solve starts: another solve's primal point and multipliers, by block.

    The multipliers are the solver's own (of the scaled problem): a neighbour
    whose scaling differs a little gives a start that differs as little.
    """

    variables: dict[str, np.ndarray]  #: physical values by variable block
    bound_multipliers: dict[str, np.ndarray]  #: multipliers of the variable bounds, by variable block
    constraint_multipliers: dict[str, np.ndarray]  #: multipliers of the constraints, by constraint block


@dataclass(frozen=True)
class NlpSolution:
    """What Ipopt returned, unpacked by block, in physical units."""

    variables: dict[str, np.ndarray]  #: physical values by block name (rows x cols)
    constraint_multipliers: dict[str, np.ndarray]  #: Lagrange multipliers of the constraints, by block
    bound_multipliers: dict[str, np.ndarray]  #: multipliers of the variable bounds (scaled variables), by block
    objective: float  #: objective as the solver saw it
    return_status: str  #: Ipopt's raw return_status
    converged: bool  #: Ipopt's own success flag
    iterations: int
    solve_time: float  #: wall-clock time of the solve call [s]
    stats: dict[str, Any] = field(repr=False, default_factory=dict)

    def start(self) -> NlpStart:
        """This solution as the start of another solve of the same structure."""
        return NlpStart(dict(self.variables), dict(self.bound_multipliers), dict(self.constraint_multipliers))


@dataclass(frozen=True)
class BuiltNlp:
    """A built Ipopt solver and the layout of its vectors."""

    solver: ca.Function
    variables: dict[str, _Block]
    parameters: dict[str, _Block]
    constraints: dict[str, _Block]
    lbg: np.ndarray
    ubg: np.ndarray

    def solve(
        self,
        parameters: Mapping[str, Any],
        scaling: Mapping[str, tuple[Any, Any]] | None = None,
        bounds: Mapping[str, tuple[Any, Any]] | None = None,
        guess: Mapping[str, Any] | None = None,
        lam_x0: Mapping[str, Any] | None = None,
        lam_g0: Mapping[str, Any] | None = None,
    ) -> NlpSolution:
        """Solve for these values, all physical.

        Parameters
        ----------
        parameters : mapping
            Value of every parameter block that is not a scaling offset/scale.
        scaling : mapping
            ``{group: (offset, scale)}``, one value per row (or a scalar); scale > 0.
        bounds : mapping
            ``{variable: (lower, upper)}``, broadcast to the block; default unbounded.
        guess : mapping
            ``{variable: value}``, broadcast to the block; default the offset.
        lam_x0, lam_g0 : mapping
            Initial multipliers ``{variable: value}`` of the bounds (of the scaled
            variables, as :attr:`NlpSolution.bound_multipliers`) and ``{constraint:
            value}`` of the constraints, broadcast to the block; default 0. Ipopt
            reads them only with ``warm_start_init_point`` (:data:`IPOPT_WARM_START`).
        """
        scaling = dict(scaling or {})
        bounds = dict(bounds or {})
        guess = dict(guess or {})
        p = np.zeros(sum(b.size for b in self.parameters.values()))
        for group, (offset, scale) in scaling.items():
            if np.any(np.asarray(scale, dtype=float) <= 0.0):
                raise ValueError(f"scaling {group}: expected positive scales, got {scale!r}")
            parameters = {**parameters, f"{group}.offset": offset, f"{group}.scale": scale}
        for name, block in self.parameters.items():
            if name not in parameters:
                raise ValueError(f"no value for NLP parameter {name!r}")
            p[block.slice] = _flat(parameters[name], block.rows, block.cols, f"parameter {name}")
        n = sum(b.size for b in self.variables.values())
        lbx, ubx, x0 = np.full(n, -np.inf), np.full(n, np.inf), np.zeros(n)
        offsets, scales = np.zeros(n), np.ones(n)
        for name, block in self.variables.items():
            if block.scaling is not None:
                offset, scale = scaling[block.scaling]
                offsets[block.slice] = _flat(offset, block.rows, block.cols, f"{name} offset")
                scales[block.slice] = _flat(scale, block.rows, block.cols, f"{name} scale")
            lower, upper = bounds.get(name, (-np.inf, np.inf))
            lbx[block.slice] = _flat(lower, block.rows, block.cols, f"{name} lower bound")
            ubx[block.slice] = _flat(upper, block.rows, block.cols, f"{name} upper bound")
            x0[block.slice] = _flat(guess[name], block.rows, block.cols, f"{name} guess") if name in guess else offsets[block.slice]
        if np.any(lbx > ubx):
            first = int(np.argmax(lbx > ubx))
            culprit = next(b.name for b in self.variables.values() if b.start <= first < b.start + b.size)
            raise ValueError(f"variable {culprit}: lower bound above upper bound")
        to_scaled = lambda v: (v - offsets) / scales  # noqa: E731 - numeric, elementwise
        lam_x = _by_block(self.variables, lam_x0, "lam_x0")
        lam_g = _by_block(self.constraints, lam_g0, "lam_g0")
        started = time.perf_counter()
        result = self.solver(x0=to_scaled(np.clip(x0, lbx, ubx)), p=p, lbx=to_scaled(lbx), ubx=to_scaled(ubx), lbg=self.lbg, ubg=self.ubg,
                             lam_x0=lam_x, lam_g0=lam_g)
        elapsed = time.perf_counter() - started
        stats = dict(self.solver.stats())
        w = offsets + scales * np.asarray(result["x"]).ravel()
        lam_g = np.asarray(result["lam_g"]).ravel()
        lam_x = np.asarray(result["lam_x"]).ravel()
        unpack = lambda vec, b: vec[b.slice].reshape((b.rows, b.cols), order="F")  # noqa: E731
        objective = float(result["f"])
        return NlpSolution(
            variables={name: unpack(w, b) for name, b in self.variables.items()},
            constraint_multipliers={name: unpack(lam_g, b) for name, b in self.constraints.items()},
            bound_multipliers={name: unpack(lam_x, b) for name, b in self.variables.items()},
            objective=objective if math.isfinite(objective) else math.nan,
            return_status=str(stats.get("return_status", "unknown")),
            converged=bool(stats.get("success", False)),
            iterations=int(stats.get("iter_count", -1)),
            solve_time=elapsed,
            stats=stats,
        )
