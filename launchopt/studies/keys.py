"""Dotted scenario keys (``wind.speed``, ``balloon.inert_mass``) that a study varies.

A study names the scenario keys it varies with the same dotted path a
:class:`~launchopt.errors.ScenarioError` uses. This module checks such a key
against :data:`launchopt.scenario.SCHEMA`, converts a value given with units to
SI (through :func:`launchopt.units.to_si`, the one place units are parsed) and
writes a point into a copy of the raw scenario document, so every point is
validated by :func:`launchopt.scenario.scenario_from_dict` exactly like a file.
"""

from __future__ import annotations

import copy
import difflib
import numbers
import re
from dataclasses import dataclass
from enum import Enum
from typing import Any, Mapping

import numpy as np

from ..errors import ScenarioError, brief
from ..scenario import SCHEMA
from ..units import to_si

__all__ = ["KeyKind", "StudyKey", "resolve_key", "value_to_si", "spread_to_si", "display_scale", "unit_text_of", "apply_inputs", "base_in_si", "all_dotted_keys", "check_overrides"]


class KeyKind(str, Enum):
    """What kind of value a study key takes."""

    NUMBER = "number"  #: a quantity, SI float inside
    INTEGER = "integer"  #: a whole number (burners.count)
    CHOICE = "choice"  #: one of a few names (wind.profile, thermal.model)
    BOOLEAN = "boolean"  #: true or false (optimize.burners_allowed)


@dataclass(frozen=True)
class StudyKey:
    """A validated dotted key.

    Attributes
    ----------
    path : str
        The dotted key, e.g. ``"wind.speed"``.
    unit : str
        Its SI unit (``""`` dimensionless or not a quantity), as in
        :data:`launchopt.scenario.SCHEMA`.
    kind : KeyKind
        Number, whole number or choice.
    choices : tuple of str
        Valid names of a choice key.
    """

    path: str
    unit: str
    kind: KeyKind
    choices: tuple[str, ...] = ()

    @property
    def section(self) -> str:
        return self.path.split(".", 1)[0]

    @property
    def name(self) -> str:
        return self.path.split(".", 1)[1]


def all_dotted_keys() -> list[str]:
    """Every dotted key of the scenario schema, e.g. ``["balloon.envelope_volume", ...]``."""
    keys = []
    for section, spec in SCHEMA.items():
        if isinstance(spec, Mapping):
            keys.extend(f"{section}.{key}" for key in spec)
    return keys


def resolve_key(path: Any, source: str | None = None, where: str | None = None) -> StudyKey:
    """Check a dotted key and return what it takes.

    Parameters
    ----------
    path : str
        ``section.key`` of a scenario file, e.g. ``"wind.speed"``.
    source : str, optional
        File named in errors.
    where : str, optional
        Key path of the study entry named in errors (default ``path``).

    Raises
    ------
    ScenarioError
        Unknown key (with the closest valid one), a whole section, or a key
        that cannot be varied (text or a structured value such as
        ``burners.schedule``).
    """
    where = where or str(path)
    if not isinstance(path, str) or path.count(".") != 1:
        close = difflib.get_close_matches(str(path), all_dotted_keys(), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(f"expected a dotted scenario key such as 'wind.speed', got {path!r}{hint}", source, where)
    section, name = path.split(".")
    schema = SCHEMA.get(section)
    if schema is not None and not isinstance(schema, Mapping):
        raise ScenarioError(f"{section!r} is not a section of single values; a study cannot vary {path!r} yet", source, where)
    spec = schema.get(name) if isinstance(schema, Mapping) else None
    if spec is None or isinstance(spec, Mapping):
        close = difflib.get_close_matches(path, all_dotted_keys(), n=3, cutoff=0.6)
        hint = f"did you mean {close[0]!r}? " if close else ""
        sections = ", ".join(s for s, v in SCHEMA.items() if isinstance(v, Mapping))
        raise ScenarioError(f"unknown scenario key {path!r}; {hint}sections: {sections}", source, where)
    if spec.unit is None or getattr(spec, "text", False):
        raise ScenarioError(f"{path!r} cannot be varied by a study (not a single value)", source, where)
    if getattr(spec, "boolean", False):
        return StudyKey(path, "", KeyKind.BOOLEAN)
    if spec.choices:
        return StudyKey(path, "", KeyKind.CHOICE, tuple(spec.choices))
    if spec.integer:
        return StudyKey(path, "", KeyKind.INTEGER)
    return StudyKey(path, spec.unit or "", KeyKind.NUMBER)


def value_to_si(key: StudyKey, value: Any, source: str | None, where: str) -> float | int | str:
    """One value of ``key`` (a number in SI, or a string with its unit) in SI.

    Raises
    ------
    ScenarioError
        Wrong unit, not a number, not a whole number, not a valid choice.
    """
    if key.kind is KeyKind.CHOICE:
        if not isinstance(value, str) or value.lower() not in key.choices:
            raise ScenarioError(f"expected one of {', '.join(key.choices)}, got {value!r}", source, where)
        return value.lower()
    if key.kind is KeyKind.BOOLEAN:
        if not isinstance(value, bool):
            raise ScenarioError(f"expected true or false, got {value!r}", source, where)
        return value
    if key.kind is KeyKind.INTEGER:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"expected a whole number, got {value!r}", source, where)
        return int(value)
    try:
        return to_si(value, key.unit)
    except ValueError as exc:
        raise ScenarioError(str(exc), source, where) from None


def spread_to_si(key: StudyKey, value: Any, source: str | None, where: str) -> float:
    """A difference of ``key`` (a standard deviation) in SI.

    A temperature spread counts degrees: ``"2 degC"`` is 2 K, not the
    absolute 275.15 K (:func:`launchopt.units.to_si` with ``difference=True``).
    """
    if key.kind is not KeyKind.NUMBER:
        return float(value_to_si(key, value, source, where))
    try:
        return to_si(value, key.unit, difference=True)
    except ValueError as exc:
        raise ScenarioError(str(exc), source, where) from None


def display_scale(key: StudyKey, unit_text: str | None) -> tuple[float, float, str]:
    """Offset, scale and label to show SI values of ``key`` in ``unit_text``.

    ``shown = (si - offset) / scale``. ``unit_text`` is the unit the study file
    used for the key (e.g. ``"kn"``, ``"degC"``); None or empty shows SI.
    """
    if key.kind is not KeyKind.NUMBER or not unit_text:
        return 0.0, 1.0, key.unit
    try:
        offset = to_si(f"0 {unit_text}", key.unit)
        scale = to_si(f"1 {unit_text}", key.unit) - offset
    except ValueError:
        return 0.0, 1.0, key.unit
    if scale == 0.0:
        return 0.0, 1.0, key.unit
    return offset, scale, unit_text


def unit_text_of(value: Any) -> str | None:
    """The unit part of ``"16 kn"`` (``"kn"``), or None for a plain number."""
    if not isinstance(value, str):
        return None
    match = re.match(r"^\s*[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\s*(.*?)\s*$", value)
    if match is None:
        return None
    return match.group(1) or None


def apply_inputs(base: Mapping[str, Any], inputs: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of the raw scenario document ``base`` with the dotted ``inputs`` set.

    Values are SI numbers (a plain number in a scenario file is SI) or choice
    names, so :func:`launchopt.scenario.scenario_from_dict` validates the
    result exactly like a file.
    """
    data = copy.deepcopy(dict(base))
    for path, value in inputs.items():
        section, name = path.split(".")
        part = data.get(section)
        if not isinstance(part, dict):
            part = {}
            data[section] = part
        part[name] = value
    return data


def base_in_si(base: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a raw scenario document with every single quantity converted to an SI float.

    A plain number in a scenario file is SI, so the copy builds the same
    scenario, bit for bit, without parsing the unit strings again at every
    point (pint takes milliseconds). Structured values (burn schedules,
    obstacles), choices and values that do not convert are left as written,
    for :func:`launchopt.scenario.scenario_from_dict` to judge.
    """
    data = copy.deepcopy(dict(base))
    for section, part in data.items():
        schema = SCHEMA.get(section)
        if not isinstance(part, dict) or not isinstance(schema, Mapping):
            continue
        for name, value in part.items():
            spec = schema.get(name)
            if not isinstance(value, str) or spec is None or isinstance(spec, Mapping) or spec.unit is None:
                continue
            if spec.choices or getattr(spec, "text", False) or getattr(spec, "integer", False) or getattr(spec, "boolean", False):
                continue
            try:
                part[name] = to_si(value, spec.unit)
            except ValueError:
                pass  # left as written: the scenario reader reports it with its key path
    return data


def check_overrides(overrides: Any, function: str) -> None:
    """Raise TypeError unless ``overrides`` maps dotted keys to real numbers (one, or a sequence of them).

    A bool is not a number (True would run at 1 m/s), nor is a text ("5"
    would convert), None or a complex number.
    """
    if not isinstance(overrides, Mapping):
        raise TypeError(f"{function}: expected a mapping of dotted keys to values as 'overrides', such as "
                        f"{{'wind.speed': [2.0, 4.0]}}, got {type(overrides).__name__} {brief(overrides)}")
    for key, values in overrides.items():
        array = values if isinstance(values, np.ndarray) else np.asarray(values, dtype=object)
        if array.dtype.kind in "iuf":
            continue
        flat = array.ravel()
        if array.dtype != object:  # bool, text, complex, datetime arrays
            bad = list(flat[:1])
        else:
            bad = [v for v in flat if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real)][:1]
        if bad:
            raise TypeError(f"{function}: expected numbers (SI) for {brief(key)}, got {type(bad[0]).__name__} {brief(bad[0])}")
