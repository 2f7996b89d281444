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
The series enters as a piecewise-linear function of time through the knots
t_k = k Delta, k = 0 .. n - 1 (a CasADi ``linear`` interpolant whose values are
entries of the parameter vector, ``wind_turbulence_0`` ...): w is continuous
and dw/dt piecewise constant, bounded, never impulsive. The knots span the
scenario's longest flight; after the last one the series is held. Between
knots the straight line has less variance than the process (at mid-interval
by a factor 1 - Delta / (2 tau) for Delta << tau); keep Delta a small part of
tau (the default 0.25 s against tau = 45 m / 5 m/s = 9 s).
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..registry import check_fields, choice, quantity, whole

__all__ = ["TurbulenceModel", "Turbulence", "turbulence_symbol", "turbulence_knots", "turbulence_series", "turbulence_speed",
           "MIN_CONVECTION_SPEED"]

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
    step: float = quantity(0.25, "s", 0.01, 10.0, doc="Time between the knots of the piecewise-linear series.")

    def __post_init__(self):
        check_fields(self)

    def time_constant(self, speed: float) -> float:
        """tau = L_u / V of the forming filter, V = max(speed, MIN_CONVECTION_SPEED). [s]"""
        return self.length_scale / max(float(speed), MIN_CONVECTION_SPEED)


def turbulence_symbol(index: int) -> str:
    """The model parameter of knot ``index``: ``wind_turbulence_0``."""
    return f"wind_turbulence_{index}"


def turbulence_knots(turbulence: Turbulence, horizon: float) -> int:
    """Knots of a series covering [0, horizon]: ceil(horizon / step) + 1 (at least 2)."""
    return max(2, math.ceil(horizon / turbulence.step - 1e-9) + 1)


@functools.lru_cache(maxsize=256)
def turbulence_series(turbulence: Turbulence, speed: float, knots: int) -> np.ndarray:
    """The gust at the knots t_k = k step, k < knots: the Dryden filter's exact samples (module docstring). [m/s]

    Cached per argument (read-only result): a batch's points that share the wind share the series.
    """
    rng = np.random.default_rng(turbulence.seed)
    noise = rng.standard_normal(knots)
    sigma = turbulence.intensity
    a = math.exp(-turbulence.step / turbulence.time_constant(speed))
    gain = sigma * math.sqrt(max(0.0, 1.0 - a * a))
    series = np.empty(knots)
    series[0] = sigma * noise[0]
    for k in range(1, knots):
        series[k] = a * series[k - 1] + gain * noise[k]
    series.flags.writeable = False
    return series


@functools.lru_cache(maxsize=32)
def _interpolant(knots: int, step: float) -> ca.Function:
    return ca.interpolant(f"turbulence_{knots}", "linear", [list(step * np.arange(knots))], 1)


def turbulence_speed(t, values, step: float):
    """The piecewise-linear series through ``values`` at the knots k ``step``, held after the last (CasADi math). [m/s]

    Parameters
    ----------
    t : casadi.SX
        Time after release. [s]
    values : sequence
        The series at the knots (symbols, e.g. the model's parameters). [m/s]
    step : float
        Time between knots. [s]
    """
    knots = len(values)
    held = ca.fmin(ca.fmax(t, 0.0), step * (knots - 1))
    return _interpolant(knots, float(step))(held, ca.vertcat(*values))
