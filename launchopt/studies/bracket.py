"""Vectorised bracketing root-finding: many roots of one-dimensional functions, one trial each per iteration.

Each bracket holds an end where the function fails (``f < 0``) and an end
where it holds (``f >= 0``); :meth:`Brackets.trials` proposes one point inside
every open bracket, the caller evaluates all of them together (one batch
call) and :meth:`Brackets.update` narrows each bracket. The trial is the ITP
method's (Oliveira and Takahashi 2020, "An enhancement of the bisection method
average performance preserving minmax optimality", ACM TOMS 47(1) 5): the
regula falsi point, truncated towards the midpoint and projected into a
shrinking interval around it. It converges superlinearly on a smooth function
and never needs more than one trial beyond bisection's ceil(log2(w0 / tol)),
whatever the function (a step, a kink, an end that fails with -inf).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Brackets"]

_KAPPA2 = 2.0  #: ITP's truncation exponent
_SLACK = 1  #: ITP's n0: trials allowed beyond bisection's count


class Brackets:
    """Open brackets [fails, holds] of many roots, narrowed together.

    Parameters
    ----------
    fails, holds : array-like
        For each root, a point where ``f < 0`` and one where ``f >= 0`` (either may be the larger).
    f_fails, f_holds : array-like
        ``f`` there (``-inf`` allowed at ``fails``).
    tolerance : float
        A bracket is closed when ``|holds - fails| <= tolerance``; then the root
        lies between the two and ``holds`` is within ``tolerance`` of it.

    Attributes
    ----------
    iterations : numpy.ndarray
        Trials evaluated for each bracket.
    """

    def __init__(self, fails, holds, f_fails, f_holds, tolerance: float):
        self.fails, self.holds = np.array(fails, dtype=float), np.array(holds, dtype=float)
        self.f_fails, self.f_holds = np.array(f_fails, dtype=float), np.array(f_holds, dtype=float)
        self.tolerance = float(tolerance)
        self.iterations = np.zeros(self.fails.size, dtype=int)
        width = np.maximum(self.width, self.tolerance)
        self._kappa1 = 0.2 / width
        self._most = np.ceil(np.log2(width / self.tolerance)) + _SLACK  # ITP's n_max for a half-width of tolerance / 2

    @property
    def width(self) -> np.ndarray:
        return np.abs(self.holds - self.fails)

    @property
    def open(self) -> np.ndarray:
        """Brackets still wider than the tolerance (and its rounding: ITP's projections make widths of 2^k tolerance)."""
        return self.width > self.tolerance * (1.0 + 1e-9)

    def trials(self) -> np.ndarray:
        """One point inside every open bracket (a closed one: its ``holds`` end)."""
        a, b, fa, fb = self.fails, self.holds, self.f_fails, self.f_holds
        half_width = 0.5 * self.width
        middle = 0.5 * (a + b)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            falsi = (b * fa - a * fb) / (fa - fb)
        falsi = np.where(np.isfinite(falsi), falsi, middle)
        toward = np.sign(middle - falsi)
        delta = self._kappa1 * (2.0 * half_width) ** _KAPPA2
        truncated = np.where(delta <= np.abs(middle - falsi), falsi + toward * delta, middle)
        radius = np.maximum(0.0, 0.5 * self.tolerance * 2.0 ** (self._most - self.iterations) - half_width)
        trial = np.where(np.abs(truncated - middle) <= radius, truncated, middle - toward * radius)
        return np.where(self.open, trial, b)

    def update(self, trial: np.ndarray, value: np.ndarray) -> None:
        """Narrow the open brackets with ``value = f(trial)`` (NaN counts as failing)."""
        active = self.open
        self.iterations += active
        value = np.where(np.isnan(value), -math.inf, value)
        holds = active & (value >= 0.0)
        fails = active & ~holds
        self.holds[holds], self.f_holds[holds] = trial[holds], value[holds]
        self.fails[fails], self.f_fails[fails] = trial[fails], value[fails]

    def slope(self) -> np.ndarray:
        """(f_holds - f_fails) / (holds - fails): df/dx over each bracket (NaN where not finite)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = (self.f_holds - self.f_fails) / (self.holds - self.fails)
        return np.where(np.isfinite(slope), slope, np.nan)
