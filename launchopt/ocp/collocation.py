"""Direct collocation: Lagrange-polynomial schemes and the defect equations.

Nothing here knows about balloons. A problem hands over its dynamics as a
CasADi Function ``f(x, u, p) -> xdot`` (for launchopt, the model's ``rhs``:
the same Function the integrators use, so there is no second copy of the
equations) and symbolic node states, collocation states, controls and
interval lengths; :func:`collocation_defects` returns the equations that make
the state polynomials satisfy the ODE. Bounds, objective and the phase
structure are the caller's (see :mod:`launchopt.ocp.launch` and the
brachistochrone in ``tests/test_ocp.py``).

On each interval j of length h_j the state is the degree-d polynomial through
the node state X_j (at tau = 0) and the d collocation states X_{j,1..d} (at
the roots tau_1..tau_d of the scheme, tau in [0, 1]):

    sum_k C[k, r] X_{j,k} = h_j f(X_{j,r}, U_{j,r}, p),   r = 1..d   (collocation)
    X_{j+1} = sum_k D[k] X_{j,k}                                     (continuity)

Gauss-Legendre roots give order 2d at the nodes, Radau IIA order 2d - 1.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from enum import Enum

import casadi as ca
import numpy as np

__all__ = ["CollocationMethod", "CollocationScheme", "collocation_scheme", "collocation_defects", "interval_times"]


class CollocationMethod(str, Enum):
    """Family of collocation roots."""

    LEGENDRE = "legendre"  #: Gauss-Legendre roots (interior points), order 2d at the nodes
    RADAU = "radau"  #: Radau IIA roots (the last at tau = 1), order 2d - 1, stiffly accurate

    @classmethod
    def parse(cls, value: "str | CollocationMethod") -> "CollocationMethod":
        """Return the method named ``value``; ValueError lists the valid names."""
        if isinstance(value, CollocationMethod):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            valid = ", ".join(m.value for m in cls)
            raise ValueError(f"collocation method: expected one of {valid}, got {value!r}") from None


@dataclass(frozen=True, eq=False)
class CollocationScheme:
    """Roots and coefficient matrices of one collocation scheme.

    Attributes
    ----------
    method : CollocationMethod
        Family of roots.
    degree : int
        Number of collocation points per interval, d.
    tau : numpy.ndarray
        The d + 1 points in [0, 1]: 0, then the collocation roots. [-]
    derivative : numpy.ndarray
        C, (d + 1) x (d + 1): C[k, r] is the derivative at tau_r of the k-th
        Lagrange basis polynomial. [-]
    continuity : numpy.ndarray
        D, (d + 1,): the basis polynomials at tau = 1 (state at the interval's end). [-]
    quadrature : numpy.ndarray
        B, (d + 1,): integrals of the basis polynomials over [0, 1]. [-]
    """

    method: CollocationMethod
    degree: int
    tau: np.ndarray
    derivative: np.ndarray
    continuity: np.ndarray
    quadrature: np.ndarray

    @property
    def key(self) -> tuple[str, int]:
        """Hashable identity of the scheme (for caches of built solvers)."""
        return (self.method.value, self.degree)


@functools.lru_cache(maxsize=None)
def _scheme(method: CollocationMethod, degree: int) -> CollocationScheme:
    tau = np.array([0.0] + list(ca.collocation_points(degree, method.value)))
    n = degree + 1
    derivative = np.zeros((n, n))
    continuity = np.zeros(n)
    quadrature = np.zeros(n)
    for k in range(n):
        basis = np.poly1d([1.0])
        for r in range(n):
            if r != k:
                basis *= np.poly1d([1.0, -tau[r]]) / (tau[k] - tau[r])
        continuity[k] = basis(1.0)
        slope = np.polyder(basis)
        derivative[k, :] = slope(tau)
        quadrature[k] = np.polyint(basis)(1.0)
    return CollocationScheme(method, degree, tau, derivative, continuity, quadrature)


def collocation_scheme(method: "CollocationMethod | str" = CollocationMethod.LEGENDRE, degree: int = 3) -> CollocationScheme:
    """The collocation scheme of a family and degree (cached).

    Parameters
    ----------
    method : {"legendre", "radau"}
        Family of roots.
    degree : int
        Collocation points per interval, 1 to 9.
    """
    method = CollocationMethod.parse(method)
    if isinstance(degree, bool) or not isinstance(degree, int) or not 1 <= degree <= 9:
        raise ValueError(f"collocation degree: expected an integer in [1, 9], got {degree!r}")
    return _scheme(method, degree)


def collocation_defects(dynamics: ca.Function, scheme: CollocationScheme, nodes, points, controls, lengths, parameters):
    """Collocation and continuity defects of a transcribed ODE.

    Parameters
    ----------
    dynamics : casadi.Function
        ``f(x, u, p) -> xdot`` (e.g. ``Model.rhs``).
    scheme : CollocationScheme
        Roots and coefficients.
    nodes : casadi.SX or MX
        Node states, n_x x (N + 1): column j is the state at the start of interval j.
    points : casadi.SX or MX
        Collocation states, n_x x (N d): columns j d .. j d + d - 1 belong to interval j.
    controls : casadi.SX or MX
        Controls at the collocation points, n_u x (N d) (repeat a column d
        times for a control held over the interval).
    lengths : sequence of casadi.SX or MX, or float
        Interval lengths h_j, N of them (or one for all). [s]
    parameters : casadi.SX or MX or numpy.ndarray
        Parameter vector p of ``dynamics``.

    Returns
    -------
    collocation : casadi.SX or MX
        n_x x (N d): polynomial slope minus h_j f at every collocation point.
    continuity : casadi.SX or MX
        n_x x N: next node state minus the polynomial's value at the interval's end.
    """
    d = scheme.degree
    n_intervals = nodes.shape[1] - 1
    if points.shape[1] != n_intervals * d or controls.shape[1] != n_intervals * d:
        raise ValueError(
            f"expected {n_intervals * d} collocation columns for {n_intervals} intervals of degree {d}, "
            f"got {points.shape[1]} states and {controls.shape[1]} controls"
        )
    if not isinstance(lengths, (list, tuple)):
        lengths = [lengths] * n_intervals
    slope = ca.DM(scheme.derivative[:, 1:])
    end = ca.DM(scheme.continuity)
    collocation, continuity = [], []
    for j in range(n_intervals):
        block = ca.horzcat(nodes[:, j], points[:, j * d : (j + 1) * d])
        rates = ca.horzcat(*[dynamics(points[:, j * d + r], controls[:, j * d + r], parameters) for r in range(d)])
        collocation.append(ca.mtimes(block, slope) - lengths[j] * rates)
        continuity.append(nodes[:, j + 1] - ca.mtimes(block, end))
    return ca.horzcat(*collocation), ca.horzcat(*continuity)


def interval_times(scheme: CollocationScheme, lengths: np.ndarray, start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Numeric times of the nodes and of the collocation points.

    Parameters
    ----------
    scheme : CollocationScheme
        Roots.
    lengths : numpy.ndarray
        Interval lengths h_j. [s]
    start : float
        Time of the first node. [s]

    Returns
    -------
    node_times : numpy.ndarray
        N + 1 times. [s]
    point_times : numpy.ndarray
        N d times, interval by interval. [s]
    """
    lengths = np.asarray(lengths, dtype=float)
    node_times = start + np.concatenate([[0.0], np.cumsum(lengths)])
    point_times = (node_times[:-1, None] + lengths[:, None] * scheme.tau[None, 1:]).ravel()
    return node_times, point_times
