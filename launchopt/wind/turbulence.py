"""Stochastic gusts for Monte Carlo: the Dryden longitudinal spectrum (MIL-HDBK-1797), sampled in time.

``wind.turbulence: {model: dryden, intensity, length_scale, seed, step}`` adds a
random gust time series u_g(t) to the wind at every height, drawn from the
seed: w(t, z) = profile(z) + gusts(t) + u_g(t).

The spectrum
------------
MIL-HDBK-1797 (and MIL-F-8785C before it) gives the Dryden longitudinal
gust velocity spectrum over the spatial frequency Omega [rad/m]::

    Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2),

with the intensity sigma_u (the RMS gust) and the length scale L_u. Taylor's
frozen-turbulence hypothesis turns it into a spectrum in time, omega = Omega V,
at the speed V with which the gust field passes the point of interest::

    Phi_u(omega) = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u omega / V)^2).

For guidance, the handbook's low-altitude values (below 1000 ft) are
L_u = h / (0.177 + 0.000823 h)^1.2 (h, L_u in ft) and
sigma_u = sigma_w / (0.177 + 0.000823 h)^0.4 with sigma_w = 0.1 W_20, the
wind at 20 ft: at 6 m, L_u ~ 45 m and sigma_u ~ 0.2 W_20.

The filter
----------
The spectrum is that of white noise of unit intensity through the forming
filter H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u / V) s): a first-order
Gauss-Markov (Ornstein-Uhlenbeck) process with time constant tau = L_u / V and
variance sigma_u^2. Sampled every ``step`` Delta, its exact discrete form is::

    u_{k+1} = a u_k + sigma_u sqrt(1 - a^2) e_k,   a = exp(-Delta / tau),  e_k ~ N(0, 1),

started in the stationary distribution, u_0 ~ N(0, sigma_u^2), so every knot
has the spectrum's variance and autocorrelation exp(-|t| / tau) whatever Delta.
The samples come from ``numpy.random.default_rng(seed)``: the same seed draws
the same series. V is ``wind.speed`` (floored at 1 m/s): the series as seen at
the launch site, the field carried past by the mean wind. A balloon drifting
with the wind sees the field pass more slowly than that; the fixed-point
series is the harsher one.

In the model
------------
The series enters as a function of time through the knots t_k = k Delta,
k = 0 .. n - 1: the natural cubic spline through the knot values (C2, exact at
every knot), written in CasADi math as a uniform cubic B-spline whose n + 2
coefficients are entries of the parameter vector (``wind_turbulence_0`` ...;
:func:`spline_coefficients` solves for them, :func:`turbulence_speed` evaluates
it). So w and dw/dt are continuous: dw/dt is never impulsive, and not even a
step. A piecewise-linear input was tried first: its dw/dt jumps at every knot,
and a fixed-step method whose stages sit on a knot takes the wrong side's
slope in one of them; RK4 at 0.1 s then missed the slip of an independent
DOP853 integration by about 0.05 m/s within 10 s (sigma_u = 1 m/s, case U),
where the spline's RK4 agrees to 3e-5 m/s and converges at fourth order
(tests/test_turbulence.py). The ends are held with ``if_else``, not
``fmin``/``fmax``, whose derivative at a tie is halved (at t = 0 that cost RK4
its order on the first step). The knots span
the scenario's longest flight; after the last one the series is held. Between
knots the spline is smoother than the process (whose paths have no
derivative); keep Delta a small part of tau (the default, the multiple of
``simulation.step`` at or above 0.25 s, against tau = 45 m / 5 m/s = 9 s).
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..registry import check_fields, choice, quantity, whole

__all__ = ["TurbulenceModel", "Turbulence", "turbulence_symbol", "knot_step", "turbulence_knots", "turbulence_series", "turbulence_speed",
           "spline_coefficients", "turbulence_coefficients", "spline_values", "MIN_CONVECTION_SPEED", "DEFAULT_KNOT_SPACING"]

#: The convection speed V is wind.speed, at least this (a still day still has its turbulence pass by). [m/s]
MIN_CONVECTION_SPEED = 1.0


class TurbulenceModel(str, enum.Enum):
    """Spectrum of the stochastic gusts."""

    DRYDEN = "dryden"  #: MIL-HDBK-1797 Dryden longitudinal spectrum


@dataclass(frozen=True)
class Turbulence:
    """Stochastic longitudinal gusts: the Dryden spectrum's intensity and length scale, and the seed of the draw."""

    intensity: float = quantity(unit="m/s", low=0.0, high=20.0, doc="sigma_u: RMS of the longitudinal gust.")
    length_scale: float = quantity(unit="m", low=1.0, high=5000.0, doc="L_u: the spectrum's length scale.")
    model: TurbulenceModel = choice(TurbulenceModel, TurbulenceModel.DRYDEN, doc="Spectrum: dryden (MIL-HDBK-1797, longitudinal).")
    seed: int = whole(0, 0, 2**63 - 1, what="seed", doc="Seed of the random series (the same seed: the same gusts).")
    step: float | None = quantity(None, "s", 0.01, 10.0, optional=True,
                                  doc="Time between the knots of the piecewise-linear series; default: the multiple of "
                                  "simulation.step nearest above 0.25 s, so every knot is a step boundary.")

    def __post_init__(self):
        check_fields(self)

    def time_constant(self, speed: float) -> float:
        """tau = L_u / V of the forming filter, V = max(speed, MIN_CONVECTION_SPEED). [s]"""
        return self.length_scale / max(float(speed), MIN_CONVECTION_SPEED)


def turbulence_symbol(index: int) -> str:
    """The model parameter of spline coefficient ``index`` (0 is c_{-1}): ``wind_turbulence_0``."""
    return f"wind_turbulence_{index}"


#: The default knot spacing is the multiple of the integration step nearest above this. [s]
DEFAULT_KNOT_SPACING = 0.25


def knot_step(turbulence: Turbulence, integration_step: float) -> float:
    """Time between knots: ``turbulence.step``, or the multiple of ``integration_step`` nearest at or above 0.25 s. [s]

    On the integration grid, every kink of the piecewise-linear series (a jump
    of dw/dt) falls on a step boundary, where the fixed-step methods keep their
    order; inside a step a jump costs RK4 its order on that step.
    """
    if turbulence.step is not None:
        return float(turbulence.step)
    return integration_step * max(1, math.ceil(DEFAULT_KNOT_SPACING / integration_step - 1e-9))


def turbulence_knots(turbulence: Turbulence, horizon: float, step: float) -> int:
    """Knots ``step`` apart covering [0, horizon] and one beyond: ceil(horizon / step) + 2.

    The knot after the horizon keeps the held end (where dw/dt drops to 0) out of every flight.
    """
    return math.ceil(horizon / step - 1e-9) + 2


@functools.lru_cache(maxsize=256)
def turbulence_series(turbulence: Turbulence, speed: float, knots: int, step: float) -> np.ndarray:
    """The gust at the knots t_k = k step, k < knots: the Dryden filter's exact samples (module docstring). [m/s]

    Cached per argument (read-only result): a batch's points that share the wind share the series.
    """
    rng = np.random.default_rng(turbulence.seed)
    noise = rng.standard_normal(knots)
    sigma = turbulence.intensity
    a = math.exp(-step / turbulence.time_constant(speed))
    gain = sigma * math.sqrt(max(0.0, 1.0 - a * a))
    series = np.empty(knots)
    series[0] = sigma * noise[0]
    for k in range(1, knots):
        series[k] = a * series[k - 1] + gain * noise[k]
    series.flags.writeable = False
    return series


def spline_coefficients(values: np.ndarray) -> np.ndarray:
    """The n + 2 uniform cubic B-spline coefficients of the natural cubic spline through ``values`` (n >= 2).

    At knot k the spline is (c_{k-1} + 4 c_k + c_{k+1}) / 6 = v_k, and a natural
    end (s'' = 0) makes c_{-1} = 2 c_0 - c_1, so c_0 = v_0 and c_{n-1} = v_{n-1}
    and the rest solve a (1, 4, 1) tridiagonal system (the Thomas algorithm).
    Returned as c_{-1}, c_0, ..., c_n.
    """
    v = np.asarray(values, dtype=float)
    n = v.size
    c = np.empty(n)
    c[0], c[-1] = v[0], v[-1]
    inner = n - 2
    if inner > 0:
        rhs = 6.0 * v[1:-1]
        rhs[0] -= c[0]
        rhs[-1] -= c[-1]
        diagonal, solved = np.empty(inner), np.empty(inner)
        diagonal[0], solved[0] = 4.0, rhs[0]
        for k in range(1, inner):
            factor = 1.0 / diagonal[k - 1]
            diagonal[k] = 4.0 - factor
            solved[k] = rhs[k] - factor * solved[k - 1]
        x = np.empty(inner)
        x[-1] = solved[-1] / diagonal[-1]
        for k in range(inner - 2, -1, -1):
            x[k] = (solved[k] - x[k + 1]) / diagonal[k]
        c[1:-1] = x
    return np.concatenate([[2.0 * c[0] - c[1]], c, [2.0 * c[-1] - c[-2]]])


@functools.lru_cache(maxsize=256)
def turbulence_coefficients(turbulence: Turbulence, speed: float, knots: int, step: float) -> np.ndarray:
    """The model's entries of the series: the spline coefficients of :func:`turbulence_series` (read-only). [m/s]"""
    coefficients = spline_coefficients(turbulence_series(turbulence, speed, knots, step))
    coefficients.flags.writeable = False
    return coefficients


def _basis(s):
    """The four uniform cubic B-spline weights at the local coordinate s in [0, 1] (numbers or symbols)."""
    return ((1.0 - s) ** 3 / 6.0, (3.0 * s**3 - 6.0 * s**2 + 4.0) / 6.0, (-3.0 * s**3 + 3.0 * s**2 + 3.0 * s + 1.0) / 6.0, s**3 / 6.0)


def spline_values(coefficients: np.ndarray, step: float, t) -> np.ndarray:
    """The spline of ``coefficients`` (c_{-1} .. c_n) at the times ``t``, held beyond its knots, in numpy. [m/s]"""
    c = np.asarray(coefficients, dtype=float)
    knots = c.size - 2
    held = np.minimum(np.asarray(t, dtype=float), step * (knots - 1))
    k = np.clip(np.floor(held / step), 0, knots - 2).astype(int)
    s = held / step - k
    return sum(weight * c[k + j] for j, weight in enumerate(_basis(s)))


@functools.lru_cache(maxsize=32)
def _lookup(size: int) -> ca.Function:
    """A linear interpolant over the indices 0 .. size - 1: at a whole index, exactly that entry."""
    return ca.interpolant(f"turbulence_lookup_{size}", "linear", [list(range(size))], 1)


def turbulence_speed(t, coefficients, step: float):
    """The spline of ``coefficients`` (c_{-1} .. c_n, symbols) at time ``t``, held beyond the knots (CasADi math). [m/s]

    The knot interval k = floor(t / step) picks the four coefficients by a
    lookup at whole indices (its derivative in t is 0); the weights are the
    uniform B-spline's in s = t / step - k, so d/dt is the spline's derivative.

    Parameters
    ----------
    t : casadi.SX
        Time after release. [s]
    coefficients : sequence
        The n + 2 coefficients (e.g. the model's parameters). [m/s]
    step : float
        Time between knots. [s]
    """
    size = len(coefficients)
    knots = size - 2
    end = step * (knots - 1)
    held = ca.if_else(t > end, end, t)  # not fmin: at a tie its derivative would be halved
    k = ca.fmin(ca.fmax(ca.floor(held / step), 0.0), knots - 2)  # before 0 (never flown): the first piece continued
    s = held / step - k
    values = ca.vertcat(*coefficients)
    lookup = _lookup(size)
    return sum(weight * lookup(k + j, values) for j, weight in enumerate(_basis(s)))
