"""Unit strings at the edge: ``"11 kn"`` -> 5.658... (m/s), with pint.

This is the one place units are parsed. A plain number is taken as SI
(temperatures in kelvin); a string is a number followed by a unit that pint
understands (``"950 hPa"``, ``"1773 ft"``, ``"108 degC"``, ``"3000 m^3"``).
Errors are :class:`ValueError` with a one-line message; the scenario layer
adds the file and key path.
"""

from __future__ import annotations

import functools
import math
import re

__all__ = ["to_si", "DIMENSION_NAMES"]

#: Human name and an example for each SI unit a scenario key may ask for.
DIMENSION_NAMES = {
    "m^3": ("a volume", "'3000 m^3'"),
    "m^2": ("an area", "'1400 m^2'"),
    "kg": ("a mass", "'800 kg' or '1760 lb'"),
    "m": ("a length", "'18 m' or '60 ft'"),
    "Pa": ("a pressure", "'950 hPa' or '28.05 inHg'"),
    "K": ("a temperature", "'108 degC' or '381.15 K'"),
    "m/s": ("a speed", "'11 kn' or '5.7 m/s'"),
    "s": ("a time", "'60 s' or '1 min'"),
    "m/s^2": ("an acceleration", "'9.80665 m/s^2'"),
    "W": ("a power", "'3 MW'"),
    "J/kg": ("a specific energy", "'46.42 MJ/kg'"),
    "W/(m^2*K)": ("a heat-transfer coefficient", "'10 W/(m^2*K)'"),
    "J/(kg*K)": ("a specific heat", "'1005 J/(kg*K)'"),
    "J/(m^3*K)": ("a heat-transfer coefficient per slip speed", "'2 W/(m^2*K)/(m/s)'"),
    "s/m": ("a change per slip speed", "'0.02 s/m' or '0.02 / (m/s)'"),
    "Hz": ("a frequency", "'2 Hz'"),
    "1/s": ("a wind gradient", "'0.05 1/s' or '0.05 (m/s)/m'"),
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


@functools.lru_cache(maxsize=1)
def _registry():
    import pint  # imported lazily: building the registry takes a moment

    registry = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    return registry


def to_si(value, unit: str) -> float:
    """Convert a scenario value to a float in the SI unit ``unit``.

    Parameters
    ----------
    value : int, float or str
        A plain number (already SI) or ``"<number> <unit>"``.
    unit : str
        The SI unit expected, a key of :data:`DIMENSION_NAMES`, or ``""``
        for a dimensionless number.

    Raises
    ------
    ValueError
        Not a number, unknown unit, wrong dimension, or not finite.
    """
    what, example = DIMENSION_NAMES.get(unit, ("a number", "0.25"))
    if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
        raise ValueError(f"expected {what} ({example}), got {_describe(value)}")
    if isinstance(value, (int, float)):
        number = float(value)
    elif isinstance(value, str):
        number = _parse_string(value, unit, what, example)
    else:
        raise ValueError(f"expected {what} ({example}), got {_describe(value)}")
    if not math.isfinite(number):
        raise ValueError(f"expected a finite number, got {value!r}")
    return number


@functools.lru_cache(maxsize=4096)
def _parse_string(text: str, unit: str, what: str, example: str) -> float:
    """``text`` in ``unit``; cached, as a study parses the same strings for every point (a failure is not cached)."""
    match = _NUMBER.match(text)
    if match is None:
        raise ValueError(f"expected {what} such as {example}, got {text!r}")
    magnitude, unit_text = float(match.group(1)), match.group(2)
    if not unit_text:
        if unit:
            raise ValueError(f"expected {what} with its unit, such as {example}, got {text!r} (a plain number, unquoted, is SI: {unit})")
        return magnitude
    import pint

    registry = _registry()
    try:
        quantity = registry.Quantity(magnitude, unit_text)
    except Exception as exc:  # noqa: BLE001 - pint's parser raises many types (even AssertionError) on bad text
        raise ValueError(f"unknown unit {unit_text!r} in {text!r}; expected {what} such as {example}") from exc
    try:
        return float(quantity.to(unit or "dimensionless").magnitude)
    except pint.DimensionalityError as exc:
        raise ValueError(f"expected {what} such as {example}, got {text!r} ({quantity.dimensionality})") from exc


def _describe(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)
