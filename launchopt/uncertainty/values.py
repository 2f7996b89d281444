"""The uncertain values of a scenario: each a dotted key and its distribution; their bounds, vertices, scans and draws."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..errors import ParameterError
from ..units import to_si
from .distributions import Distribution

__all__ = ["UncertainValue", "Uncertainty", "scenario_at"]


@dataclass(frozen=True)
class UncertainValue:
    """One entry of the ``uncertainty:`` block.

    Attributes
    ----------
    path : str
        The dotted scenario key (``"wind.speed"``).
    distribution : Distribution
        Its values (offsets from the scenario's own value with ``offset``). [SI]
    offset : bool
        The distribution is about the scenario's own value.
    unit_text : str or None
        The unit the file wrote it in (``"kn"``), for people.
    unit : str
        The key's SI unit (``"m/s"``).
    """

    path: str
    distribution: Distribution
    offset: bool = False
    unit_text: str | None = None
    unit: str = ""

    def nominal(self, scenario) -> float:
        """The scenario's own value of the key. [SI]"""
        section, name, index, entry = _parts(self.path)
        value = getattr(getattr(scenario, section), name)
        return float(value if index is None else getattr(value[index], entry))

    def shift(self, scenario) -> float:
        """What is added to a draw of :attr:`distribution` for ``scenario``: its own value with ``offset``, else 0. [SI]"""
        return self.nominal(scenario) if self.offset else 0.0


@dataclass(frozen=True)
class Uncertainty:
    """The uncertain values of a scenario (the ``uncertainty:`` block), each a key and its distribution."""

    values: tuple[UncertainValue, ...]

    def __post_init__(self):
        if not self.values:
            raise ParameterError("uncertainty", "expected at least one uncertain value")
        paths = [v.path for v in self.values]
        if len(set(paths)) != len(paths):
            raise ParameterError("uncertainty", f"each key at most once, got {paths}")

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(v.path for v in self.values)

    @property
    def bounded(self) -> bool:
        return all(v.distribution.bounded for v in self.values)

    @property
    def probabilistic(self) -> bool:
        return all(v.distribution.probabilistic for v in self.values)

    def sample(self, scenario, rng: np.random.Generator, size: int) -> dict[str, np.ndarray]:
        """``size`` draws of every value for ``scenario``, key by key in order. [SI]"""
        return {v.path: v.shift(scenario) + v.distribution.sample(rng, size) for v in self.values}

    def bounds(self, scenario) -> dict[str, tuple[float, float]]:
        """Each value's least and greatest for ``scenario``. [SI]"""
        out = {}
        for v in self.values:
            low, high = v.distribution.bounds
            out[v.path] = (v.shift(scenario) + low, v.shift(scenario) + high)
        return out

    def quantile(self, scenario, path: str, probability: float) -> float:
        """The ``probability`` quantile of the value ``path`` for ``scenario``. [SI]"""
        value = self._value(path)
        return value.shift(scenario) + float(value.distribution.quantile(probability))

    def cdf(self, scenario, path: str, x):
        """P(value ``path`` <= x) for ``scenario``. [-]"""
        value = self._value(path)
        return value.distribution.cdf(np.asarray(x, dtype=float) - value.shift(scenario))

    def vertices(self, scenario) -> list[dict[str, float]]:
        """Every corner of the box of the values' bounds (2^d of them); the values must be bounded. [SI]"""
        bounds = self.bounds(scenario)
        return [dict(zip(bounds, corner)) for corner in itertools.product(*bounds.values())]

    def scan(self, scenario, points: int, coverage: float = 1e-4) -> dict[str, np.ndarray]:
        """A grid over the values: at least ``points`` in all, the same count on every axis. [SI]

        A bounded value is scanned from its least to its greatest value; a
        normal one between its ``coverage`` and ``1 - coverage`` quantiles.
        """
        count = max(3, math.ceil(points ** (1.0 / len(self.values)) - 1e-9))
        axes = []
        for v in self.values:
            low, high = v.distribution.bounds
            if not v.distribution.bounded:
                low, high = v.distribution.quantile(coverage), v.distribution.quantile(1.0 - coverage)
            axes.append(v.shift(scenario) + np.linspace(low, high, count))
        grid = np.meshgrid(*axes, indexing="ij")
        return {v.path: g.ravel() for v, g in zip(self.values, grid)}

    def describe(self) -> str:
        """``"wind.speed interval(9 kn, 13 kn)"``, one entry after another (in SI unless a unit was written)."""
        parts = []
        for v in self.values:
            scale, offset = _display(v)
            parts.append(f"{v.path} {'+ ' if v.offset else ''}{v.distribution.describe(v.unit_text, scale, 0.0 if v.offset else offset)}")
        return "; ".join(parts)

    def shown(self, path: str, value: float) -> str:
        """A value of ``path`` in the unit the file used: ``"8.00 kn"``."""
        entry = self._value(path)
        scale, offset = _display(entry)
        return f"{(value - offset) / scale:.4g} {entry.unit_text}" if entry.unit_text else f"{value:.4g}"

    def _value(self, path: str) -> UncertainValue:
        for value in self.values:
            if value.path == path:
                return value
        raise KeyError(path)


def _display(value: UncertainValue) -> tuple[float, float]:
    """Scale and offset that show an SI value of ``value`` in the unit the file used (1, 0: SI)."""
    if not value.unit_text:
        return 1.0, 0.0
    try:
        offset = to_si(f"0 {value.unit_text}", value.unit)
        return to_si(f"1 {value.unit_text}", value.unit) - offset, offset
    except ValueError:
        return 1.0, 0.0


_PATH = re.compile(r"^([A-Za-z_]\w*)\.([A-Za-z_]\w*)(?:\[(\d+)\]\.([A-Za-z_]\w*))?$")


def _parts(path: str) -> tuple[str, str, int | None, str | None]:
    """``"wind.speed"`` -> (wind, speed, None, None); ``"wind.gusts[0].amplitude"`` -> (wind, gusts, 0, amplitude)."""
    match = _PATH.match(path)
    if match is None:
        raise ValueError(f"expected a dotted key such as 'wind.speed' or 'wind.gusts[0].amplitude', got {path!r}")
    section, name, index, entry = match.groups()
    return section, name, None if index is None else int(index), entry


def scenario_at(scenario, values: Mapping[str, float]):
    """``scenario`` with the dotted keys set to SI ``values`` (each section rebuilt, so validated by its dataclass).

    Raises
    ------
    ParameterError
        A value out of its key's range.
    IndexError
        A list entry the scenario does not have (``wind.gusts[2]`` of one gust).
    """
    sections: dict[str, dict[str, Any]] = {}
    for path, value in values.items():
        section, name, index, entry = _parts(path)
        fields = sections.setdefault(section, {})
        if index is None:
            fields[name] = float(value)
            continue
        items = list(fields.get(name, getattr(getattr(scenario, section), name)))
        items[index] = dataclasses.replace(items[index], **{entry: float(value)})
        fields[name] = tuple(items)
    changed = {section: dataclasses.replace(getattr(scenario, section), **fields) for section, fields in sections.items()}
    return dataclasses.replace(scenario, **changed)
