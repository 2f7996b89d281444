"""Uncertain values of a scenario: the ``uncertainty:`` block, its distributions, samples, bounds and scans.

::

    uncertainty:
      wind.speed: {interval: [9 kn, 13 kn]}              # worst_case: every value in it
      balloon.lift_coefficient: {normal: [0.25, 0.025]}  # chance: P(strike) over these
      balloon.drag_coefficient_lateral: {triangular: [0.56, 0.70, 0.84]}
      wind.speed: {normal: [0 kn, 1.5 kn], offset: true} # about the scenario's own wind.speed

Each entry is a dotted scenario key (a quantity, as a study varies, or one of a
list's entries: ``wind.gusts[0].amplitude``) and one
distribution in the syntax of ``study.monte_carlo.distributions`` —
``uniform: [low, high]``, ``triangular: [low, mode, high]``,
``normal: [mean, standard deviation]`` (a spread: ``"2 degC"`` is 2 K) — or
``interval: [low, high]``, a range with no probabilities (worst_case only).
``offset: true`` makes the values offsets from the scenario's own value, so a
study that varies that key moves the distribution with it.

Plain floats and numpy, SI inside. :func:`parse_distribution` is the one parser of
the distribution syntax (the study's Monte Carlo uses it too); the keys are
checked against the schema the caller passes (:data:`launchopt.schema.SCHEMA`).
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
import re
from dataclasses import dataclass
from enum import Enum
from statistics import NormalDist
from typing import Any, Mapping

import numpy as np

from .errors import ParameterError, ScenarioError, brief
from .units import to_si

__all__ = ["DistributionKind", "Distribution", "UncertainValue", "Uncertainty", "parse_distribution", "parse_uncertainty",
           "scenario_at", "STUDY_KINDS"]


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


_NUMBER_AND_UNIT = re.compile(r"^\s*[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\s*(.*?)\s*$")


def _unit_text(value: Any) -> str | None:
    """The unit part of ``"11 kn"`` (``"kn"``), or None for a plain number."""
    match = _NUMBER_AND_UNIT.match(value) if isinstance(value, str) else None
    return (match.group(1) or None) if match else None


def parse_distribution(raw: Any, unit: str, source: str | None, where: str, kinds=tuple(DistributionKind),
                       extra: tuple[str, ...] = ()) -> tuple[Distribution, str | None, dict]:
    """One distribution of the file syntax: ``{normal: [11 kn, 1.5 kn]}``, in SI.

    Parameters
    ----------
    raw : mapping
        One kind and its list of values (plus any of the ``extra`` keys).
    unit : str
        The key's SI unit.
    source, where : str
        File and key path named in errors.
    kinds : tuple of DistributionKind
        The kinds allowed here.
    extra : tuple of str
        Other keys the mapping may hold; returned as given.

    Returns
    -------
    (Distribution, unit text or None, extra keys)

    Raises
    ------
    ScenarioError
        Not one known kind, a wrong number of values, a value with a wrong unit, or values out of order.
    """
    valid = ", ".join(k.value for k in kinds)
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"expected one distribution such as {{uniform: [low, high]}} ({valid}), got {raw!r}", source, where)
    found = {k: v for k, v in raw.items() if k not in extra}
    others = {k: v for k, v in raw.items() if k in extra}
    if len(found) != 1:
        raise ScenarioError(f"expected one distribution such as {{uniform: [low, high]}} ({valid}), got {raw!r}", source, where)
    name, values = next(iter(found.items()))
    kind = next((k for k in kinds if k.value == name), None)
    if kind is None:
        close = difflib.get_close_matches(str(name), [k.value for k in kinds] + list(extra), n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ScenarioError(f"unknown distribution {name!r}; {hint}valid: {valid}", source, where)
    names = PARAMETER_NAMES[kind]
    where = f"{where}.{kind.value}"
    if not isinstance(values, list) or len(values) != len(names):
        raise ScenarioError(f"expected [{', '.join(names)}], got {values!r}", source, where)
    parameters = []
    for i, (label, value) in enumerate(zip(names, values)):
        try:
            parameters.append(to_si(value, unit, difference=label == "standard deviation"))
        except ValueError as exc:
            raise ScenarioError(str(exc), source, f"{where}[{i}]") from None
    if kind is DistributionKind.NORMAL and parameters[1] < 0.0:
        raise ScenarioError(f"expected a standard deviation >= 0, got {values[1]!r}", source, where)
    if kind in (DistributionKind.UNIFORM, DistributionKind.INTERVAL) and not parameters[0] < parameters[1]:
        raise ScenarioError(f"expected low < high, got {values!r}", source, where)
    if kind is DistributionKind.TRIANGULAR and not (parameters[0] <= parameters[1] <= parameters[2] and parameters[0] < parameters[2]):
        raise ScenarioError(f"expected low <= mode <= high and low < high, got {values!r}", source, where)
    distribution = Distribution(kind, tuple(parameters))
    return distribution, next((_unit_text(v) for v in values if _unit_text(v)), None), others


def _numeric_key(path: Any, schema: Mapping, lists: Mapping[str, Mapping], source: str | None, where: str) -> str:
    """The SI unit of a dotted quantity key of ``schema`` (or of an entry of one of ``lists``); ScenarioError otherwise."""
    known = [f"{s}.{k}" for s, keys in schema.items() if isinstance(keys, Mapping) for k in keys]
    known += [f"{name}[0].{k}" for name, keys in lists.items() for k in keys]
    try:
        section, name, index, entry = _parts(str(path))
    except ValueError:
        section = name = entry = ""
        index = None
    keys = schema.get(section) if index is None else lists.get(f"{section}.{name}")
    key = keys.get(name if index is None else entry) if isinstance(keys, Mapping) else None
    if key is None or isinstance(key, Mapping):
        close = difflib.get_close_matches(str(path), known, n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ScenarioError(f"unknown scenario key {brief(path)}; {hint}an uncertain value is a dotted key such as 'wind.speed'", source, where)
    if (key.unit is None or key.choices or getattr(key, "text", False) or getattr(key, "integer", False)
            or getattr(key, "boolean", False) or section in ("simulation", "optimize")):
        raise ScenarioError(f"{path!r} is not a quantity of the launch; uncertain values are quantities such as wind.speed", source, where)
    return key.unit or ""


def parse_uncertainty(raw: Any, schema: Mapping, source: str | None = None, where: str = "uncertainty",
                      lists: Mapping[str, Mapping] | None = None) -> Uncertainty:
    """The ``uncertainty:`` block (see the module notes), its keys checked against ``schema``.

    ``lists`` maps a list key (``"wind.gusts"``) to the keys of its entries, which ``wind.gusts[0].amplitude`` names.

    Raises
    ------
    ScenarioError
        Naming the key path: not a mapping, an unknown or non-numeric key, a bad distribution.
    """
    if not isinstance(raw, Mapping) or not raw:
        raise ScenarioError(f"expected a mapping of dotted keys to distributions such as {{wind.speed: {{interval: [9 kn, 13 kn]}}}}, "
                            f"got {brief(raw)}", source, where)
    values = []
    for path, entry in raw.items():
        at = f"{where}.{path}"
        unit = _numeric_key(path, schema, lists or {}, source, at)
        distribution, unit_text, extra = parse_distribution(entry, unit, source, at, extra=("offset",))
        offset = extra.get("offset", False)
        if not isinstance(offset, bool):
            raise ScenarioError(f"expected true or false, got {brief(offset)}", source, f"{at}.offset")
        if offset and unit == "K":  # offsets are differences: "2 degC" is 2 K, not 275.15 K
            distribution = _as_difference(entry, distribution, source, at)
        values.append(UncertainValue(str(path), distribution, offset, unit_text, unit))
    return Uncertainty(tuple(values))


def _as_difference(entry: Mapping, distribution: Distribution, source: str | None, where: str) -> Distribution:
    """A temperature distribution of offsets: every value a difference."""
    raw = next(v for k, v in entry.items() if k != "offset")
    try:
        return Distribution(distribution.kind, tuple(to_si(v, "K", difference=True) for v in raw))
    except (ValueError, ParameterError) as exc:
        raise ScenarioError(str(exc), source, where) from None
