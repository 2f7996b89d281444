"""``table``: a measured profile (a mast or pilot-balloon reading), a monotone cubic through the points.

``wind: {profile: table, heights: [0 m, 10 m, 30 m], speeds: [2 m/s, 5 m/s, 6 m/s]}``.
The interpolant is the piecewise-cubic Hermite interpolant of Fritsch and
Carlson (1980) with the derivatives of Fritsch and Butland (1984), as
``scipy.interpolate.PchipInterpolator`` computes them, written in CasADi math
(``if_else``, ``fmin``/``fmax``) so that the model's Jacobians and the NLPs
differentiate it like any other profile:

- continuous with a continuous first derivative (C1) between the points;
- monotone on every interval: it never overshoots the data, so its extremes
  over a range of heights are at the range's ends or at tabulated points
  (:meth:`Table.breakpoints`), and a reading within the speed bounds stays
  within them at every height;
- exact on data that are linear in height (every secant equal, so every
  derivative is the slope and each cubic is the line itself);
- constant below the lowest and above the highest point (the height is clamped:
  the slope jumps to 0 there, a kink the NLPs see only when the flight crosses
  the table's top or bottom).

Each height and speed is an entry of the model's parameter vector
(``wind_table_height_0`` ..., ``wind_table_speed_0`` ...); the number of points
is structural. ``wind.speed`` shifts the whole table so that its lowest point
has that speed (default: the table's own first speed, i.e. the table as given),
so a study that varies ``wind.speed`` moves the measured shape up or down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import casadi as ca

from ..errors import ParameterError, ParameterTypeError, brief
from ..registry import structured
from .profile import MAX_WIND_SPEED, Profile

__all__ = ["Table", "pchip_slopes", "MAX_TABLE_POINTS"]

#: Most points a table may have (each is two entries of ``p`` and a segment of the interpolant).
MAX_TABLE_POINTS = 200
#: Highest height a table may give (the ceiling's range). [m]
MAX_TABLE_HEIGHT = 20000.0


def _sign(v):
    return ca.sign(v)


def _edge_slope(h0, h1, d0, d1):
    """The end slope of scipy's PchipInterpolator: a three-point estimate, kept monotone."""
    slope = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    slope = ca.if_else(_sign(slope) != _sign(d0), 0.0, slope)
    return ca.if_else(ca.logic_and(_sign(d0) != _sign(d1), ca.fabs(slope) > 3.0 * ca.fabs(d0)), 3.0 * d0, slope)


def pchip_slopes(heights, speeds) -> list:
    """The derivatives dw/dh at the points, Fritsch-Butland weighted harmonic means (as scipy's PCHIP). [1/s]

    ``heights`` strictly increasing, at least two; symbols or numbers.
    """
    n = len(heights)
    widths = [heights[k + 1] - heights[k] for k in range(n - 1)]
    secants = [(speeds[k + 1] - speeds[k]) / widths[k] for k in range(n - 1)]
    if n == 2:
        return [secants[0], secants[0]]
    slopes = [_edge_slope(widths[0], widths[1], secants[0], secants[1])]
    for k in range(1, n - 1):
        left, right = secants[k - 1], secants[k]
        w1, w2 = 2.0 * widths[k] + widths[k - 1], widths[k] + 2.0 * widths[k - 1]
        same = left * right > 0.0
        # (w1 + w2) / (w1 / left + w2 / right), multiplied through by left * right: no division by a zero secant
        denominator = ca.if_else(same, w1 * right + w2 * left, 1.0)
        slopes.append(ca.if_else(same, (w1 + w2) * left * right / denominator, 0.0))
    slopes.append(_edge_slope(widths[-1], widths[-2], secants[-1], secants[-2]))
    return slopes


def _hermite(h, h0, h1, y0, y1, m0, m1):
    width = h1 - h0
    s = (h - h0) / width
    s2, s3 = s * s, s * s * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * width * m0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * width * m1


def _speeds_field(doc: str):
    return structured((), doc=doc)


@dataclass(frozen=True)
class Table(Profile, name="table"):
    """w = speed - speeds[0] + PCHIP(heights, speeds)(h): a measured profile, constant beyond its ends."""

    heights: tuple = _speeds_field("table: heights of the readings, increasing, at least two (above the ground). [m]")
    speeds: tuple = _speeds_field("table: wind speed at each height. [m/s]")

    speed_optional = True

    @property
    def points(self) -> int:
        return len(self.heights)

    def default_speed(self) -> float | None:
        return float(self.speeds[0]) if self.speeds else None

    def check(self) -> None:
        heights, speeds = self.heights, self.speeds
        for name, values in (("heights", heights), ("speeds", speeds)):
            if not isinstance(values, tuple):
                raise ParameterTypeError(name, f"expected a tuple of numbers, got {type(values).__name__} {brief(values)}")
            for i, value in enumerate(values):
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                    raise ParameterTypeError(f"{name}[{i}]", f"expected a finite number, got {brief(value)}")
        if len(heights) < 2:
            raise ParameterError("heights", f"expected at least 2 points of a measured profile, got {len(heights)}")
        if len(heights) > MAX_TABLE_POINTS:
            raise ParameterError("heights", f"expected at most {MAX_TABLE_POINTS} points, got {len(heights)}")
        if len(speeds) != len(heights):
            raise ParameterError("speeds", f"expected one speed per height ({len(heights)}), got {len(speeds)}")
        for i, height in enumerate(heights):
            if not 0.0 <= height <= MAX_TABLE_HEIGHT:
                raise ParameterError(f"heights[{i}]", f"expected a height in [0, {MAX_TABLE_HEIGHT:g}] m, got {height:g} m")
            if i and height <= heights[i - 1]:
                raise ParameterError(f"heights[{i}]", f"expected heights in increasing order, got {height:g} m after {heights[i - 1]:g} m")
        for i, speed in enumerate(speeds):
            if not 0.0 <= speed <= MAX_WIND_SPEED:
                raise ParameterError(f"speeds[{i}]", f"expected a speed in [0, {MAX_WIND_SPEED:g}] m/s, got {speed:g} m/s")

    def speed(self, w, h):
        heights, speeds = list(self.heights), list(self.speeds)
        slopes = pchip_slopes(heights, speeds)
        # if_else, not fmin/fmax: at a point exactly on an end the slope is the table's (fmax's derivative would be halved)
        clamped = ca.if_else(h < heights[0], heights[0], ca.if_else(h > heights[-1], heights[-1], h))
        value = _hermite(clamped, heights[-2], heights[-1], speeds[-2], speeds[-1], slopes[-2], slopes[-1])
        for k in range(len(heights) - 3, -1, -1):  # the segment [h_k, h_k+1) holds h below h_k+1
            segment = _hermite(clamped, heights[k], heights[k + 1], speeds[k], speeds[k + 1], slopes[k], slopes[k + 1])
            value = ca.if_else(clamped < heights[k + 1], segment, value)
        return w - speeds[0] + value

    @classmethod
    def symbol_names(cls, points: int = 0) -> tuple[str, ...]:
        return (*(f"wind_table_height_{k}" for k in range(points)), *(f"wind_table_speed_{k}" for k in range(points)))

    @classmethod
    def from_symbols(cls, symbols: Mapping[str, object], points: int = 0) -> "Table":
        return cls(heights=tuple(symbols[f"wind_table_height_{k}"] for k in range(points)),
                   speeds=tuple(symbols[f"wind_table_speed_{k}"] for k in range(points)))

    def symbol_values(self) -> dict[str, float]:
        names = self.symbol_names(self.points)
        return dict(zip(names, (*self.heights, *self.speeds)))

    def breakpoints(self) -> tuple[float, ...]:
        return tuple(self.heights)
