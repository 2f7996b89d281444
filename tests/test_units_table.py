"""launchopt.units reads the usual units without pint: the same SI values as pint's full registry.

The reference is pint's default registry itself (``pint.UnitRegistry()``, built here, not
launchopt's): every table unit, every unit string written in problems/*.yaml, README.md and
tests/, and random compound units from the table give the very float pint gives (compounds
within a few units in the last place, as pint multiplies the factors in another order); bad
unit strings give the messages they gave when pint read every string (December 2026).
"""

from __future__ import annotations

import functools
import math
import re
from pathlib import Path

import pint
import pytest
import yaml
from hypothesis import given, settings, strategies as st

from launchopt import units
from launchopt.units import DIMENSION_NAMES, to_si

ROOT = Path(__file__).resolve().parents[1]
REG = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
#: Compound units: pint and the table multiply the factors in another order, each product rounded
#: (a unit in the last place, 2.2e-16, each; powers multiply it): 1e-14 for up to ~10 factors.
COMPOUND_RTOL = 1e-14


def _si_unit(dimension: tuple[int, ...]) -> str:
    parts = [f"{name}**{power}" for name, power in zip(("m", "kg", "s", "K"), dimension) if power]
    return "*".join(parts) or "dimensionless"


def _pint_si(text: str, unit: str) -> float:
    """``text`` in ``unit`` by pint's full default registry (absolute temperatures for K)."""
    number, _, unit_text = text.strip().partition(" ")
    quantity = REG.Quantity(float(number), unit_text.strip())
    return float(quantity.to(unit or "dimensionless").magnitude)


@pytest.mark.parametrize("name", sorted(units._TABLE))
def test_every_table_unit_is_pints_float(name):
    factor, dimension = units._TABLE[name]
    quantity = REG.Quantity(1.0, name)
    assert "radian" not in dict(quantity.to_root_units().unit_items())  # angles must go through pint's rules
    assert all(REG._units[unit].is_multiplicative for unit in dict(quantity.unit_items()))
    assert quantity.to(_si_unit(dimension)).magnitude == factor  # exactly: the same float
    assert to_si(f"1773 {name}", _si_unit(dimension).replace("**", "^")) == REG.Quantity(1773.0, name).to(_si_unit(dimension)).magnitude


@pytest.mark.parametrize("alias", sorted(units._ABSOLUTE_SCALES))
@pytest.mark.parametrize("value", [108.0, 20.0, -40.0, 68.0, 0.1, 381.15, 1e-7])
def test_absolute_temperatures_are_pints_float(alias, value):
    name = units._ABSOLUTE_SCALES[alias][0]
    assert dict(REG.Quantity(1.0, alias).unit_items()) == {name: 1}
    assert to_si(f"{value!r} {alias}", "K") == REG.Quantity(value, alias).to("K").magnitude


@pytest.mark.parametrize("alias", sorted(units._DIFFERENCE_NAMES))
def test_difference_names_are_pints(alias):
    assert dict(REG.Quantity(1.0, alias).unit_items()) == {units._DIFFERENCE_NAMES[alias]: 1}


# --- every unit string the project writes ------------------------------------------------------

#: A number, one space or none, and a unit: names, digits, ^ * / ( ) . -, spaces only around * and /.
_CANDIDATE = re.compile(r"(?<![\w.])([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?) ?"
                        r"([A-Za-z°Δ_(1][\w°Δ^*/().-]*(?:\s*[*/]\s*[\w°Δ^*/().-]+)*)")


def _written_unit_strings(files) -> set[str]:
    """``"<number> <unit>"`` strings in ``files`` that pint reads as a quantity (prose too: "3 points" is 3 points)."""
    found = set()
    for path in files:
        for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
            for match in _CANDIDATE.finditer(line):
                number, candidate = match.group(1), match.group(2).rstrip(".,;:")  # a full stop is prose
                if candidate.startswith("1") and not candidate.startswith("1/"):
                    continue  # "1 1 * K" is prose; "1/s" a unit
                while candidate:  # the longest start pint reads (a full stop or a bracket may follow the unit)
                    if candidate.count("(") == candidate.count(")") and _pint_reads(candidate):
                        digits = sum(c.isdigit() for c in number.lower().partition("e")[0])
                        if units._refused_form(number) is None and digits <= units._MAX_DIGITS:  # 017, +06, 400 digits: refused before any unit is read
                            found.add(f"{number} {candidate}")
                        break
                    candidate = candidate[:-1]
    return found


@functools.lru_cache(maxsize=None)
def _pint_reads(unit_text: str) -> bool:
    try:
        REG.Quantity(1.0, unit_text)
    except Exception:  # noqa: BLE001 - pint raises many types on text that is not a unit
        return False
    return True


def _si_key(text: str) -> str | None:
    """The DIMENSION_NAMES key of ``text``'s dimension, or None (another dimension, an angle)."""
    try:
        quantity = REG.Quantity(1.0, text.partition(" ")[2])
        quantity.to_root_units()
    except (ArithmeticError, ValueError):  # e^-20 (pint: the elementary charge) overflows
        return None
    if "radian" in dict(quantity.to_root_units().unit_items()) or "steradian" in dict(quantity.to_root_units().unit_items()):
        return None
    for key in DIMENSION_NAMES:
        if quantity.dimensionality == REG.get_dimensionality(key):
            return key
    return "" if quantity.dimensionless else None


def _example_values(node):
    """Every string value (not a comment) of a parsed YAML document."""
    if isinstance(node, dict):
        for value in node.values():
            yield from _example_values(value)
    elif isinstance(node, list):
        for value in node:
            yield from _example_values(value)
    elif isinstance(node, str):
        yield node


EXAMPLES = sorted({" ".join(text.split(None, 1)) for path in ROOT.glob("problems/*.yaml") for text in _example_values(yaml.safe_load(path.read_text()))
                   if units._NUMBER.match(text) and units._NUMBER.match(text).group(2)})


_PROJECT_FILES = [*ROOT.glob("problems/*.yaml"), ROOT / "README.md", *ROOT.glob("tests/**/*.py"), *ROOT.glob("tests/**/*.yaml")]
#: Angles and prose that pint reads as units ("3 points") left out.
WRITTEN = sorted(text for text in _written_unit_strings(_PROJECT_FILES) if _si_key(text) is not None)


def test_the_project_writes_many_unit_strings():
    assert len(WRITTEN) > 100  # the extraction works (about 780 when written)
    for text in ("11 kn", "950 hPa", "1773 ft", "108 degC", "3000 m^3", "2 W/(m^2*K)/(m/s)"):
        assert text in WRITTEN


@pytest.mark.parametrize("text", WRITTEN)
def test_every_written_unit_string_is_pints_value(text):
    key = _si_key(text)
    unit_text = text.partition(" ")[2]
    if key == "K" and units._ABSOLUTE_SCALES.get(unit_text) is None and unit_text not in ("K", "kelvin"):
        with pytest.raises(ValueError):  # delta_degC, degR, mK ...: refused as an absolute temperature, as before
            to_si(text, "K")
        return
    expected = _pint_si(text, key)
    if not math.isfinite(expected):
        with pytest.raises(ValueError, match="finite"):
            to_si(text, key)
        return
    ours = to_si(text, key)
    single = unit_text in units._TABLE or unit_text in units._ABSOLUTE_SCALES
    if not single and units._table_unit(unit_text) is not None:  # a compound of table units
        assert ours == pytest.approx(expected, rel=COMPOUND_RTOL, abs=0.0)
    else:  # one table unit, or a unit read by pint: the same float
        assert ours == expected


def test_every_unit_of_the_examples_is_in_the_table():
    # an angle (rad/s) would be pint's; the examples have none (tests/test_startup.py: they load without pint)
    assert len(EXAMPLES) > 40
    unit_texts = {units._NUMBER.match(text).group(2) for text in EXAMPLES}
    read_here = {u for u in unit_texts if units._table_unit(u) is not None or u in units._ABSOLUTE_SCALES}
    assert read_here == unit_texts


# --- random compound units of the table --------------------------------------------------------

_NAMES = st.sampled_from(sorted(units._TABLE))


@st.composite
def _compound(draw, depth=0):
    parts = [draw(_NAMES) if depth > 1 or draw(st.booleans()) else f"({draw(_compound(depth=depth + 1))})"
             for _ in range(draw(st.integers(1, 3)))]
    text = parts[0]
    for part in parts[1:]:
        exponent = draw(st.sampled_from(["", "", "^2", "^3", "**2", "^-1", "**-2"]))
        text = f"{text}{draw(st.sampled_from(['*', '/', ' / ', ' * ']))}{part}{exponent}"
    return text


@settings(max_examples=300, deadline=None)
@given(unit_text=_compound(), magnitude=st.floats(-1e6, 1e6, allow_nan=False).filter(lambda x: abs(x) > 1e-6))
def test_compound_table_units_are_pints_value(unit_text, magnitude):
    factor, dimension = units._table_unit(unit_text)  # the table reads every such string
    expected = REG.Quantity(magnitude, unit_text).to(_si_unit(dimension)).magnitude
    assert REG.Quantity(1.0, unit_text).dimensionality == REG.Quantity(1.0, _si_unit(dimension)).dimensionality
    assert magnitude * factor == pytest.approx(expected, rel=COMPOUND_RTOL, abs=0.0)


@pytest.mark.parametrize("text", ["kg m", "k g", "m2", "2/s", "km^99999", "a" * 5000 + "!", "m^x", "m^2.5", "(m", "m)", "m//s", "kg*", "", "Kg", "KN", "°C", "rad/s", "deg*m", "rpm", "degC*m"])
def test_the_table_leaves_to_pint_what_it_does_not_read(text):
    assert units._table_unit(text) is None


# --- errors: the messages of the pint-only reader ------------------------------------------------

# Written down by running launchopt.units before the table existed (pint read every string).
OLD_MESSAGES = [
    (("11 knots/s", "m/s"), "expected a speed such as '11 kn' or '5.7 m/s', got '11 knots/s' ([length] / [time] ** 2)"),
    (("11 kn", "m"), "expected a length such as '18 m' or '60 ft', got '11 kn' ([length] / [time])"),
    (("3 foo", "kg"), "unknown unit 'foo' in '3 foo'; expected a mass such as '800 kg' or '1760 lb'"),
    (("20 degRe", "K"), "expected a temperature in K, degC or degF, got '20 degRe' (other scales are not accepted)"),
    (("293 delta_degC", "K"), "expected an absolute temperature in K, degC or degF, got '293 delta_degC', a temperature difference"),
    (("16 degRe", "K", True), "expected a temperature difference in K, degC, degF, delta_degC or delta_degF, got '16 degRe' (other scales are not accepted)"),
    (("2 m", "K"), "expected a temperature such as '108 degC' or '381.15 K', got '2 m' ([length])"),
    (("0.25 rad", ""), "'0.25 rad' has an angle in its unit; expected a number without one"),
    (("0.05 rad/s", "1/s"), "'0.05 rad/s' has an angle in its unit; expected a wind gradient without one"),
    (("950 hPa/", "Pa"), "unknown unit 'hPa/' in '950 hPa/'; expected a pressure such as '950 hPa' or '28.05 inHg'"),
    (("950 (hPa", "Pa"), "unknown unit '(hPa' in '950 (hPa'; expected a pressure such as '950 hPa' or '28.05 inHg'"),
    (("1 kg*", "kg"), "unknown unit 'kg*' in '1 kg*'; expected a mass such as '800 kg' or '1760 lb'"),
    (("5 m^x", "m"), "unknown unit 'm^x' in '5 m^x'; expected a length such as '18 m' or '60 ft'"),
    (("1e400 m", "m"), "expected a finite number, got '1e400 m'"),
    (("1e308 km", "m"), "expected a finite number, got '1e308 km'"),
    (("11 KN", "m/s"), "unknown unit 'KN' in '11 KN'; expected a speed such as '11 kn' or '5.7 m/s'"),
    (("800", "kg"), "expected a mass with its unit, such as '800 kg' or '1760 lb', got '800' (a plain number, unquoted, is SI: kg)"),
    (("2 m/s", "Hz"), "expected a frequency such as '2 Hz' or '12.57 rad/s', got '2 m/s' ([length] / [time])"),
    (("108 degC", "m/s"), "expected a speed such as '11 kn' or '5.7 m/s', got '108 degC' ([temperature])"),
    (("20 K", "Pa"), "expected a pressure such as '950 hPa' or '28.05 inHg', got '20 K' ([temperature])"),
]


@pytest.mark.parametrize("arguments, message", OLD_MESSAGES, ids=[" ".join(map(str, a)) for a, _ in OLD_MESSAGES])
def test_bad_units_give_the_same_message_as_before(arguments, message):
    with pytest.raises(ValueError) as info:
        to_si(*arguments)
    assert str(info.value) == message


def test_a_unit_only_pint_knows_is_still_accepted():
    assert to_si("11 furlongs", "m") == 2212.852425704851  # the value pint gave before the table (11 x 201.168 m)
    assert to_si("1 furlong/fortnight", "m/s") == REG.Quantity(1.0, "furlong/fortnight").to("m/s").magnitude
