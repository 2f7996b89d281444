"""1-cosine gusts: wind that varies in time, added to the profile at every height.

A gust (``wind.gusts: [{start, duration, amplitude}]``) is the certification
shape (e.g. CS-25.341, 14 CFR 25.341)::

    g(t) = A/2 (1 - cos(2 pi (t - t0) / d))   for t0 <= t <= t0 + d, else 0,

and the wind is w(t, z) = profile(z) + sum of the gusts. A negative amplitude
A is a lull. g and dg/dt = A pi / d sin(2 pi (t - t0) / d) are continuous (both
vanish at the ends), so the slip equation's dw/dt term has no jump.

Every gust's start, duration and amplitude are entries of the model's
parameter vector (``wind_gust_0_start``, ``wind_gust_0_duration``,
``wind_gust_0_amplitude``, ...): one built integrator or NLP serves every
amplitude and timing; the number of gusts is structural.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..registry import check_fields, quantity
from .profile import MAX_WIND_SPEED

__all__ = ["Gust", "GUST_FIELDS", "gust_symbol", "gust_speed", "gust_values", "gust_range"]

#: The fields of a gust, in the order of their entries of ``p``.
GUST_FIELDS = ("start", "duration", "amplitude")


@dataclass(frozen=True)
class Gust:
    """One 1-cosine gust, A/2 (1 - cos(2 pi (t - start) / duration)) over [start, start + duration]."""

    start: float = quantity(unit="s", low=0.0, high=3600.0, doc="Time after release at which the gust begins.")
    duration: float = quantity(unit="s", low=0.0, high=3600.0, low_open=True, doc="Length of the gust (the 1-cosine's period).")
    amplitude: float = quantity(unit="m/s", low=-MAX_WIND_SPEED, high=MAX_WIND_SPEED,
                                doc="Peak change of the wind speed, at mid-gust; negative: a lull.")

    def __post_init__(self):
        check_fields(self)

    @property
    def peak_time(self) -> float:
        """Time of the gust's peak, start + duration / 2. [s]"""
        return self.start + 0.5 * self.duration


def gust_symbol(index: int, name: str) -> str:
    """The model parameter of field ``name`` of gust ``index``: ``wind_gust_0_amplitude``."""
    return f"wind_gust_{index}_{name}"


def _one(t, start, duration, amplitude):
    phase = (t - start) / duration
    inside = ca.logic_and(t >= start, t <= start + duration)
    return ca.if_else(inside, 0.5 * amplitude * (1.0 - ca.cos(2.0 * math.pi * phase)), 0.0)


def gust_speed(t, gusts) -> object:
    """Sum of the 1-cosine gusts at time ``t`` (CasADi math: symbols or numbers). [m/s]

    Parameters
    ----------
    t : casadi.SX or float
        Time after release. [s]
    gusts : sequence of (start, duration, amplitude)
        Each gust's values (symbols or numbers). [s], [s], [m/s]
    """
    total = 0.0 * t
    for start, duration, amplitude in gusts:
        total = total + _one(t, start, duration, amplitude)
    return total


def gust_values(gusts: tuple[Gust, ...], t) -> np.ndarray:
    """The gusts' sum at the times ``t`` (numbers), in numpy. [m/s]"""
    t = np.asarray(t, dtype=float)
    total = np.zeros_like(t)
    for g in gusts:
        inside = (t >= g.start) & (t <= g.start + g.duration)
        total += np.where(inside, 0.5 * g.amplitude * (1.0 - np.cos(2.0 * np.pi * (t - g.start) / g.duration)), 0.0)
    return total


def gust_range(gusts: tuple[Gust, ...]) -> tuple[float, float]:
    """(least, greatest) of the gusts' sum over all time. [m/s]

    0 is among them (before the first gust). Exact for gusts that do not
    overlap (each peak is sampled); overlapping gusts are sampled every
    1/512 of each gust's duration, which is within A (pi/512)^2 / 4 of the
    extreme.
    """
    if not gusts:
        return 0.0, 0.0
    times = [np.linspace(g.start, g.start + g.duration, 513) for g in gusts]
    values = gust_values(gusts, np.concatenate([*times, [g.peak_time for g in gusts]]))
    return min(0.0, float(values.min())), max(0.0, float(values.max()))
