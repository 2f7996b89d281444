"""Unit strings at the edge: ``"11 kn"`` -> 5.658... (m/s), as pint reads them.

This is the one place units are parsed. A plain number is taken as SI
(temperatures in kelvin); a string is a number followed by a unit that pint
understands (``"950 hPa"``, ``"1773 ft"``, ``"108 degC"``, ``"3000 m^3"``).
Errors are :class:`ValueError` with a one-line message; the scenario layer
adds the file and key path.

The units scenarios use (:data:`_TABLE`: SI, knots, feet, hPa, inHg, degC, ...)
and products, quotients and whole powers of them are read here, with the
factors pint's default registry gives (the same floats, which
tests/test_units_table.py checks against pint); anything else, and every
error, goes to pint, whose registry (~0.3 s to import and build) is built
once per process, the first time such a unit is met.

What pint alone would get silently wrong is refused or converted here:

- a frequency (``Hz``, cycles per second) given as an angular frequency
  (``rad/s``, ``deg/s``, ``rpm``) is divided by 2 pi: 12.566 rad/s is 2 Hz
  (pint takes the radian as 1, so it would read 12.566 Hz); an angle unit
  anywhere else is refused;
- an absolute temperature is K, degC or degF: a difference (``delta_degC``)
  and other scales (Rankine, Reaumur, ...) are refused; a temperature
  *difference* (``difference=True``: a standard deviation, a width) in degC
  or degF is the size of that many degrees (2 degC is 2 K, not 275.15 K);
- numbers are decimal with ASCII digits: YAML 1.1 leftovers (``13:20``,
  ``0x1F``, ``017``, ``1_000``), non-ASCII digits and numbers of more than
  40 digits are refused with a message saying what they are.
"""

from __future__ import annotations

import functools
import math
import re

__all__ = ["to_si", "DIMENSION_NAMES", "ABSOLUTE_TEMPERATURE_UNITS"]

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
    "Hz": ("a frequency", "'2 Hz' or '12.57 rad/s'"),
    "1/s": ("a wind gradient", "'0.05 1/s' or '0.05 (m/s)/m'"),
}

#: pint's names of the scales accepted for an absolute temperature, and how they are written.
ABSOLUTE_TEMPERATURE_UNITS = {"kelvin": "K", "degree_Celsius": "degC", "degree_Fahrenheit": "degF"}
#: Kelvin per degree of the scales accepted for a temperature difference.
_DIFFERENCE_SCALES = {
    "kelvin": 1.0, "degree_Celsius": 1.0, "delta_degree_Celsius": 1.0,
    "degree_Fahrenheit": 5.0 / 9.0, "delta_degree_Fahrenheit": 5.0 / 9.0,
}
_MAX_DIGITS = 40

_NUMBER = re.compile(r"^\s*([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)\s*(.*?)\s*$")
_YAML11_FORMS = (  # (pattern of the number's start, what it is)
    (re.compile(r"^[+-]?0[xX]"), "a hexadecimal number (YAML 1.1)"),
    (re.compile(r"^[+-]?0[oObB]"), "an octal or binary number (YAML 1.1)"),
    (re.compile(r"^[+-]?[0-9][0-9_]*(?::[0-9_]+)+(?:\.[0-9_]*)?(?![0-9A-Za-z])"), "a base-60 number (YAML 1.1 reads 13:20 as 800)"),
    (re.compile(r"^[+-]?[0-9.]*[0-9]_"), "a number with underscores (YAML 1.1 reads 1_000 as 1000)"),
    (re.compile(r"^[+-]?0[0-9]+(?![0-9.eE])"), "an integer with a leading zero (YAML 1.1 reads 017 as octal 15)"),
)


_LENGTH, _MASS, _TIME, _TEMPERATURE = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)
_SPEED, _PRESSURE, _FORCE, _ENERGY, _POWER, _FREQUENCY = (1, 0, -1, 0), (-1, 1, -2, 0), (1, 1, -2, 0), (2, 1, -2, 0), (2, 1, -3, 0), (0, 0, -1, 0)
#: (names, factor to SI, dimension as exponents of (m, kg, s, K)) of the multiplicative units read
#: without pint. Each factor is the float pint 0.25's default registry computes (so a foot is
#: 0.30479999999999996 m, not 0.3048 m): a value read here is the very float pint would give.
#: No angle (pint takes the radian as 1: rad/s, rpm and deg go to pint and the rules of _converted).
_TABLE_GROUPS = (
    (("m", "meter", "metre", "meters", "metres"), 1.0, _LENGTH),
    (("km", "kilometer", "kilometre"), 1000.0, _LENGTH),
    (("cm", "centimeter"), 0.01, _LENGTH),
    (("mm", "millimeter"), 0.001, _LENGTH),
    (("ft", "foot", "feet"), 0.30479999999999996, _LENGTH),
    (("in", "inch"), 0.0254, _LENGTH),
    (("yd", "yard"), 0.9144, _LENGTH),
    (("mi", "mile"), 1609.344, _LENGTH),
    (("nmi", "nautical_mile"), 1852.0, _LENGTH),
    (("kg", "kilogram"), 1.0, _MASS),
    (("g", "gram"), 0.001, _MASS),
    (("t", "tonne"), 1000.0, _MASS),
    (("lb", "lbs", "pound"), 0.4535923700000001, _MASS),
    (("s", "sec", "second", "seconds"), 1.0, _TIME),
    (("ms", "millisecond"), 0.001, _TIME),
    (("min", "minute", "minutes"), 60.0, _TIME),
    (("h", "hr", "hour", "hours"), 3600.0, _TIME),
    (("K", "kelvin"), 1.0, _TEMPERATURE),  # in a compound unit; alone, see _ABSOLUTE_SCALES
    (("kn", "kt", "knot", "knots"), 0.5144444444444445, _SPEED),
    (("mph",), 0.44704, _SPEED),
    (("kph",), 0.2777777777777778, _SPEED),
    (("Pa", "pascal"), 1.0, _PRESSURE),
    (("hPa", "hectopascal", "mbar", "millibar"), 100.0, _PRESSURE),
    (("kPa", "kilopascal"), 1000.0, _PRESSURE),
    (("MPa",), 1000000.0, _PRESSURE),
    (("bar",), 100000.0, _PRESSURE),
    (("atm",), 101325.0, _PRESSURE),
    (("inHg", "inch_Hg"), 3386.3886403409997, _PRESSURE),
    (("mmHg",), 133.322387415, _PRESSURE),
    (("torr",), 133.32236842105263, _PRESSURE),
    (("psi",), 6894.7572931683635, _PRESSURE),
    (("N", "newton"), 1.0, _FORCE),
    (("kN",), 1000.0, _FORCE),
    (("J", "joule"), 1.0, _ENERGY),
    (("kJ", "kilojoule"), 1000.0, _ENERGY),
    (("MJ", "megajoule"), 1000000.0, _ENERGY),
    (("W", "watt"), 1.0, _POWER),
    (("kW", "kilowatt"), 1000.0, _POWER),
    (("MW", "megawatt"), 1000000.0, _POWER),
    (("L", "l", "liter", "litre"), 0.0010000000000000002, (3, 0, 0, 0)),
    (("Hz", "hertz"), 1.0, _FREQUENCY),
)
_TABLE = {name: (factor, dimension) for names, factor, dimension in _TABLE_GROUPS for name in names}
#: An absolute temperature alone: pint's name of the scale, and K = value * scale + offset as pint computes it.
_ABSOLUTE_SCALES = {
    **dict.fromkeys(("K", "kelvin"), ("kelvin", 1.0, 0.0)),
    **dict.fromkeys(("degC", "°C", "celsius", "degreeC", "degree_Celsius"), ("degree_Celsius", 1, 273.15)),
    **dict.fromkeys(("degF", "°F", "fahrenheit", "degreeF", "degree_Fahrenheit"), ("degree_Fahrenheit", 0.5555555555555556, 255.37222222222223)),
}
#: A temperature difference alone: pint's name of the unit (a key of _DIFFERENCE_SCALES).
_DIFFERENCE_NAMES = {
    **{alias: name for alias, (name, _, _) in _ABSOLUTE_SCALES.items()},
    **dict.fromkeys(("delta_degC", "delta_degreeC", "delta_celsius", "delta_degree_Celsius"), "delta_degree_Celsius"),
    **dict.fromkeys(("delta_degF", "delta_degreeF", "delta_fahrenheit", "delta_degree_Fahrenheit"), "delta_degree_Fahrenheit"),
}
_TOKEN = re.compile(r"[A-Za-z_]+|[0-9]+|\*\*|[*/^()-]")


@functools.lru_cache(maxsize=1)
def _registry():
    import pint  # imported lazily: building the registry takes a moment

    registry = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    return registry


def to_si(value, unit: str, difference: bool = False) -> float:
    """Convert a scenario value to a float in the SI unit ``unit``.

    Parameters
    ----------
    value : int, float or str
        A plain number (already SI) or ``"<number> <unit>"``.
    unit : str
        The SI unit expected, a key of :data:`DIMENSION_NAMES`, or ``""``
        for a dimensionless number.
    difference : bool
        The value is a difference (a standard deviation, a width): a
        temperature in degC or degF counts degrees, without the offset.

    Raises
    ------
    ValueError
        Not a number, unknown unit, wrong dimension, a scale or form refused
        (see the module docstring), or not finite.
    """
    what, example = DIMENSION_NAMES.get(unit, ("a number", "0.25"))
    if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
        raise ValueError(f"expected {what} ({example}), got {_describe(value)}")
    if isinstance(value, int):
        try:
            number = float(value)
        except OverflowError:
            raise ValueError(f"expected {what} ({example}), got a {len(str(abs(value)))}-digit number") from None
    elif isinstance(value, float):
        number = value
    elif isinstance(value, str):
        number = _parse_string(value, unit, what, example, difference)
    else:
        raise ValueError(f"expected {what} ({example}), got {_describe(value)}")
    if not math.isfinite(number):
        raise ValueError(f"expected a finite number, got {_describe(value)}")
    return number


@functools.lru_cache(maxsize=4096)
def _parse_string(text: str, unit: str, what: str, example: str, difference: bool) -> float:
    """``text`` in ``unit``; cached, as a study parses the same strings for every point (a failure is not cached)."""
    shown = _describe(text)
    refused = _refused_form(text)
    if refused:
        raise ValueError(f"expected {what} such as {example}, got {shown}: {refused}")
    match = _NUMBER.match(text)
    if match is None:
        raise ValueError(f"expected {what} such as {example}, got {shown}")
    digits = sum(c.isdigit() for c in match.group(1).partition("e")[0].partition("E")[0])
    if digits > _MAX_DIGITS:
        raise ValueError(f"expected {what} such as {example}, got a {digits}-digit number")
    magnitude, unit_text = float(match.group(1)), match.group(2)
    if not unit_text:
        if unit:
            raise ValueError(f"expected {what} with its unit, such as {example}, got {shown} (a plain number, unquoted, is SI: {unit})")
        return magnitude
    known = _from_table(magnitude, unit_text, unit, difference)
    if known is not None:
        return known
    import pint

    try:
        quantity = _registry().Quantity(magnitude, unit_text)
    except Exception as exc:  # noqa: BLE001 - pint's parser raises many types (even AssertionError) on bad text
        raise ValueError(f"unknown unit {unit_text!r} in {shown}; expected {what} such as {example}") from exc
    try:
        if unit == "K":
            return _temperature(quantity, difference, shown)
        return _converted(quantity, unit, shown)
    except pint.DimensionalityError as exc:
        raise ValueError(f"expected {what} such as {example}, got {shown} ({quantity.dimensionality})") from exc
    except OverflowError as exc:  # a huge power of a unit ("1 km^99999"): no float holds it
        raise ValueError(f"expected {what} such as {example}, got {shown}: too large to be a number") from exc


def _from_table(magnitude: float, unit_text: str, unit: str, difference: bool) -> float | None:
    """``magnitude`` ``unit_text`` in ``unit`` if the table reads it and it is of the dimension asked for, else None (pint decides)."""
    if unit == "K":
        if difference:
            name = _DIFFERENCE_NAMES.get(unit_text)
            return None if name is None else magnitude * _DIFFERENCE_SCALES[name]
        scale = _ABSOLUTE_SCALES.get(unit_text)
        if scale is None:
            return None
        return magnitude if scale[0] == "kelvin" else magnitude * scale[1] + scale[2]
    given, wanted = _table_unit(unit_text), _table_unit(unit) if unit else (1.0, (0, 0, 0, 0))
    if given is None or wanted is None or given[1] != wanted[1]:
        return None
    return magnitude * (given[0] / wanted[0])


@functools.lru_cache(maxsize=256)
def _table_unit(text: str) -> tuple[float, tuple[int, ...]] | None:
    """(factor to SI, dimension) of a product, quotient and whole powers of table units, or None.

    The grammar is pint's for these strings: ``*`` and ``/`` from left to right (``J/kg/K`` is
    J/(kg K)), ``^`` or ``**`` with a whole exponent binding tighter, parentheses, ``1/s``.
    Anything else (implicit products ``kg m``, other numbers, unknown names) is None.
    """
    tokens = _TOKEN.findall(text)
    if "".join(tokens) != "".join(text.split()):  # a character that is no token (linear: no regex backtracking)
        return None
    try:
        value, rest = _product(tokens)
    except (IndexError, KeyError, ValueError, OverflowError):  # out of tokens, a name not in the table, a bad or huge exponent
        return None
    return None if rest else value


def _product(tokens: list[str]):
    """``power (('*' | '/') power)*`` -> ((factor, dimension), the tokens after it)."""
    (factor, dimension), tokens = _power(tokens)
    while tokens and tokens[0] in ("*", "/"):
        divide = tokens[0] == "/"
        (other, other_dimension), tokens = _power(tokens[1:])
        factor = factor / other if divide else factor * other
        dimension = tuple(a - b if divide else a + b for a, b in zip(dimension, other_dimension))
    return (factor, dimension), tokens


def _power(tokens: list[str]):
    """``(name | '1' | '(' product ')') [('^' | '**') ['-'] digits]`` -> ((factor, dimension), the tokens after it)."""
    head, tokens = tokens[0], tokens[1:]
    if head == "(":
        (factor, dimension), tokens = _product(tokens)
        if tokens[0] != ")":
            raise ValueError("unbalanced parenthesis")
        tokens = tokens[1:]
    else:
        factor, dimension = (1.0, (0, 0, 0, 0)) if head == "1" else _TABLE[head]
    if tokens and tokens[0] in ("^", "**"):
        negative = tokens[1] == "-"
        digits, tokens = tokens[1 + negative], tokens[2 + negative:]
        if not digits.isdigit():
            raise ValueError("expected a whole exponent")
        exponent = -int(digits) if negative else int(digits)
        factor, dimension = factor**exponent, tuple(exponent * d for d in dimension)
    return (factor, dimension), tokens


def _refused_form(text: str) -> str | None:
    """What is wrong with the number at the start of ``text``, if it is a form we refuse."""
    stripped = text.strip()
    start = re.match(r"[+\-.\d]*", stripped).group(0)  # \d: any script's decimal digits
    if not start.isascii():
        return "digits must be ASCII 0-9"
    for pattern, name in _YAML11_FORMS:
        if pattern.match(stripped):
            return f"{name}, not accepted: write the decimal value"
    return None


def _temperature(quantity, difference: bool, shown: str) -> float:
    """An absolute temperature (or a difference) in K, from K, degC or degF only."""
    items = dict(quantity.unit_items())
    name = next(iter(items)) if len(items) == 1 and next(iter(items.values())) == 1 else None
    if difference:
        if name not in _DIFFERENCE_SCALES:
            quantity.to("K")  # a DimensionalityError if not a temperature at all
            raise ValueError(f"expected a temperature difference in K, degC, degF, delta_degC or delta_degF, got {shown} (other scales are not accepted)")
        return float(quantity.magnitude) * _DIFFERENCE_SCALES[name]
    if name in ABSOLUTE_TEMPERATURE_UNITS:
        return float(quantity.to("K").magnitude)
    quantity.to("K")
    if name is not None and name.startswith("delta_"):
        raise ValueError(f"expected an absolute temperature in K, degC or degF, got {shown}, a temperature difference")
    raise ValueError(f"expected a temperature in K, degC or degF, got {shown} (other scales are not accepted)")


def _converted(quantity, unit: str, shown: str) -> float:
    """``quantity`` in ``unit``; angles are part of a frequency only (by 2 pi), nowhere else."""
    root = quantity.to_root_units()
    angle = dict(root.unit_items()).get("radian", 0)
    if unit == "Hz" and angle == 1:  # an angular frequency: rad/s -> cycles per second
        return float(quantity.to("radian / second").magnitude) / (2.0 * math.pi)
    if angle:
        raise ValueError(f"{shown} has an angle in its unit; expected {DIMENSION_NAMES.get(unit, ('a number',))[0]} without one")
    return float(quantity.to(unit or "dimensionless").magnitude)


def _describe(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:40]}... ({len(str(value))} characters)"
