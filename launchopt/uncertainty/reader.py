"""The ``uncertainty:`` block and the distribution syntax of a file, in SI: the one parser of both."""

from __future__ import annotations

import difflib
import re
from typing import Any, Mapping

from ..errors import ParameterError, ScenarioError, brief
from ..units import to_si
from .distributions import PARAMETER_NAMES, Distribution, DistributionKind
from .values import UncertainValue, Uncertainty, _parts

__all__ = ["parse_distribution", "parse_uncertainty"]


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
