"""The distributions of uncertain values: kinds, parameters, draws, quantiles and CDFs (plain floats and numpy, SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..errors import ParameterError

__all__ = ["DistributionKind", "Distribution", "PARAMETER_NAMES", "STUDY_KINDS"]


class DistributionKind(str, Enum):
    """How an uncertain value is distributed."""

    UNIFORM = "uniform"
    TRIANGULAR = "triangular"
    NORMAL = "normal"
    INTERVAL = "interval"  #: a range without probabilities: every value in it counts (worst_case)


#: The parameters of each kind, in the file's order.
PARAMETER_NAMES = {
    DistributionKind.NORMAL: ("mean", "standard deviation"),
    DistributionKind.UNIFORM: ("low", "high"),
    DistributionKind.TRIANGULAR: ("low", "mode", "high"),
    DistributionKind.INTERVAL: ("low", "high"),
}
#: The kinds ``study.monte_carlo.distributions`` takes (a sample needs probabilities).
STUDY_KINDS = (DistributionKind.NORMAL, DistributionKind.UNIFORM, DistributionKind.TRIANGULAR)


@dataclass(frozen=True)
class Distribution:
    """One uncertain value's distribution, SI.

    Attributes
    ----------
    kind : DistributionKind
        Its kind.
    parameters : tuple of float
        As :data:`PARAMETER_NAMES` lists them (mean and standard deviation, low and high, ...). [SI]
    """

    kind: DistributionKind
    parameters: tuple[float, ...]

    def __post_init__(self):
        names = PARAMETER_NAMES[self.kind]
        values = tuple(float(v) for v in self.parameters)
        if len(values) != len(names) or not all(math.isfinite(v) for v in values):
            raise ParameterError(self.kind.value, f"expected finite [{', '.join(names)}], got {list(self.parameters)!r}")
        if self.kind is DistributionKind.NORMAL and values[1] < 0.0:
            raise ParameterError(self.kind.value, f"expected a standard deviation >= 0, got {values[1]!r}")
        if self.kind in (DistributionKind.UNIFORM, DistributionKind.INTERVAL) and not values[0] < values[1]:
            raise ParameterError(self.kind.value, f"expected low < high, got {list(values)!r}")
        if self.kind is DistributionKind.TRIANGULAR and not (values[0] <= values[1] <= values[2] and values[0] < values[2]):
            raise ParameterError(self.kind.value, f"expected low <= mode <= high and low < high, got {list(values)!r}")
        object.__setattr__(self, "parameters", values)

    @property
    def bounded(self) -> bool:
        """Every value lies in :attr:`bounds` (not a normal distribution)."""
        return self.kind is not DistributionKind.NORMAL

    @property
    def probabilistic(self) -> bool:
        """It gives probabilities (not an interval)."""
        return self.kind is not DistributionKind.INTERVAL

    @property
    def bounds(self) -> tuple[float, float]:
        """Least and greatest value (a normal distribution: -inf, inf). [SI]"""
        if self.kind is DistributionKind.NORMAL:
            return -math.inf, math.inf
        return self.parameters[0], self.parameters[-1]

    @property
    def median(self) -> float:
        return self.quantile(0.5)

    def sample(self, rng: np.random.Generator, size: int) -> np.ndarray:
        """``size`` draws (numpy's Generator, as a study's Monte Carlo draws; an interval uniformly). [SI]"""
        kind = DistributionKind.UNIFORM if self.kind is DistributionKind.INTERVAL else self.kind
        return getattr(rng, kind.value)(*self.parameters, size=size)

    def quantile(self, probability):
        """The value below which ``probability`` of the draws lie (an interval: as uniform). [SI]"""
        q = np.asarray(probability, dtype=float)
        if np.any((q < 0.0) | (q > 1.0)):
            raise ValueError(f"expected probabilities in [0, 1], got {probability!r}")
        if self.kind is DistributionKind.NORMAL:
            mean, sd = self.parameters
            from statistics import NormalDist  # statistics, fractions, decimal: ~3 ms, loaded when a normal is evaluated

            out = np.array([mean + sd * NormalDist().inv_cdf(float(min(max(v, 1e-300), 1.0 - 1e-16))) for v in q.ravel()])
            out = out.reshape(q.shape)
        elif self.kind is DistributionKind.TRIANGULAR:
            low, mode, high = self.parameters
            split = (mode - low) / (high - low)
            out = np.where(q <= split, low + np.sqrt(q * (high - low) * (mode - low)),
                           high - np.sqrt((1.0 - q) * (high - low) * (high - mode)))
        else:
            low, high = self.parameters
            out = low + q * (high - low)
        return float(out) if np.ndim(out) == 0 else out

    def cdf(self, value):
        """P(draw <= value) (an interval: as uniform). [-]"""
        v = np.asarray(value, dtype=float)
        if self.kind is DistributionKind.NORMAL:
            mean, sd = self.parameters
            from statistics import NormalDist  # statistics, fractions, decimal: ~3 ms, loaded when a normal is evaluated

            out = np.array([NormalDist(mean, sd).cdf(float(x)) if sd > 0.0 else float(x >= mean) for x in v.ravel()]).reshape(v.shape)
        elif self.kind is DistributionKind.TRIANGULAR:
            low, mode, high = self.parameters
            rising = np.where(mode > low, (v - low) ** 2 / ((high - low) * max(mode - low, 1e-300)), 1.0)
            falling = np.where(high > mode, 1.0 - (high - v) ** 2 / ((high - low) * max(high - mode, 1e-300)), 1.0)
            out = np.clip(np.where(v <= mode, rising, falling), 0.0, 1.0)
            out = np.where(v < low, 0.0, np.where(v >= high, 1.0, out))
        else:
            low, high = self.parameters
            out = np.clip((v - low) / (high - low), 0.0, 1.0)
        return float(out) if np.ndim(out) == 0 else out

    def describe(self, unit_text: str | None = None, scale: float = 1.0, offset: float = 0.0) -> str:
        """``"normal(11 kn, 1.5 kn)"``, shown as ``(si - offset) / scale`` in ``unit_text``."""
        unit = f" {unit_text}" if unit_text else ""
        shown = [f"{(v - offset) / scale:g}{unit}" if i != 1 or self.kind is not DistributionKind.NORMAL else f"{v / scale:g}{unit}"
                 for i, v in enumerate(self.parameters)]
        return f"{self.kind.value}({', '.join(shown)})"
