"""Scenario files: units at the edge, and every bad input a one-line ScenarioError."""

from __future__ import annotations

import math
import textwrap

import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.constants import KNOT, ZERO_CELSIUS

VALID = textwrap.dedent(
    """\
    name: test balloon
    balloon:
      envelope_volume: 3000 m^3
      inert_mass: 800 kg
      envelope_diameter: 18 m
      lift_coefficient: 0.25
      drag_coefficient_lateral: 0.7
      drag_coefficient_vertical: 0.5
      virtual_mass_coefficient: 0.25
    site:
      pressure: 950 hPa
      temperature: 20 degC
    wind:
      profile: uniform
      speed: 11 kn
    launch:
      envelope_temperature: 108 degC
    simulation:
      duration: 60 s
      step: 0.1 s
    """
)


def write(tmp_path, text, name="scenario.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_case_u_file_is_read_in_si(case_u):
    # Inputs of REFERENCE.md, converted by hand: 11 kn = 11 * 1852 / 3600 m/s, 108 degC = 381.15 K.
    assert case_u.balloon.envelope_volume == 3000.0
    assert case_u.site.pressure == 95000.0
    assert case_u.site.temperature == pytest.approx(20.0 + ZERO_CELSIUS, abs=1e-12)
    assert case_u.wind.speed == pytest.approx(11 * 1852 / 3600, rel=1e-15)
    assert case_u.launch.envelope_temperature == pytest.approx(381.15, abs=1e-12)
    assert case_u.simulation.duration == 60.0


def test_units_in_other_systems(tmp_path):
    text = VALID.replace("3000 m^3", "105944 ft^3").replace("800 kg", "1763.7 lb").replace("11 kn", "12.66 mph")
    scenario = launchopt.load_scenario(write(tmp_path, text))
    # Hand conversions: 1 ft^3 = 0.0283168 m^3, 1 lb = 0.45359237 kg, 1 mph = 0.44704 m/s.
    assert scenario.balloon.envelope_volume == pytest.approx(105944 * 0.3048**3, rel=1e-12)
    assert scenario.balloon.inert_mass == pytest.approx(1763.7 * 0.45359237, rel=1e-12)
    assert scenario.wind.speed == pytest.approx(12.66 * 0.44704, rel=1e-12)


def test_plain_numbers_are_si(tmp_path):
    text = VALID.replace("11 kn", "5.5").replace("108 degC", "381.15")
    scenario = launchopt.load_scenario(write(tmp_path, text))
    assert scenario.wind.speed == 5.5
    assert scenario.launch.envelope_temperature == 381.15


def test_pressure_altitude_gives_isa_pressure_and_temperature(tmp_path):
    text = VALID.replace("  pressure: 950 hPa\n  temperature: 20 degC\n", "  pressure_altitude: 1773 ft\n")
    scenario = launchopt.load_scenario(write(tmp_path, text))
    # The paper: ISA standard pressure at 540 m (1,773 ft) is 950 hPa; ISA T = 288.15 - 0.0065 h.
    assert scenario.site.pressure == pytest.approx(95000.0, abs=50.0)
    assert scenario.site.temperature == pytest.approx(288.15 - 0.0065 * 1773 * 0.3048, abs=1e-9)


def test_name_defaults_to_file_stem(tmp_path):
    scenario = launchopt.load_scenario(write(tmp_path, VALID.replace("name: test balloon\n", ""), "my_launch.yaml"))
    assert scenario.name == "my_launch"


BAD = [
    # (what it breaks, replacement (old, new) or full text, key path expected, words expected)
    ("yaml syntax", ("  inert_mass: 800 kg\n", "  inert_mass: [800 kg\n"), None, "YAML syntax error at line"),
    ("unknown key", ("lift_coefficient", "lift_coeficient"), "balloon.lift_coeficient", "did you mean 'lift_coefficient'"),
    ("unknown section", ("simulation:", "simulaton:"), "simulaton", "did you mean 'simulation'"),
    ("missing required key", ("  inert_mass: 800 kg\n", ""), "balloon.inert_mass", "missing required key"),
    ("missing section", ("launch:\n  envelope_temperature: 108 degC\n", ""), "launch", "missing required section"),
    ("wrong unit", ("11 kn", "11 kg"), "wind.speed", "expected a speed"),
    ("unknown unit", ("11 kn", "11 knotz"), "wind.speed", "unknown unit"),
    ("number without unit in a string", ("11 kn", "'11'"), "wind.speed", "with its unit"),
    ("zero volume", ("3000 m^3", "0 m^3"), "balloon.envelope_volume", "expected a value in (0"),
    ("negative mass", ("800 kg", "-800 kg"), "balloon.inert_mass", "expected a value in (0"),
    ("NaN", ("lift_coefficient: 0.25", "lift_coefficient: .nan"), "balloon.lift_coefficient", "finite"),
    ("NaN in a string", ("11 kn", "nan kn"), "wind.speed", "expected a speed"),
    ("infinite", ("800 kg", ".inf"), "balloon.inert_mass", "finite"),
    ("absurd volume", ("3000 m^3", "1e9 m^3"), "balloon.envelope_volume", "expected a value in"),
    ("absurd wind", ("11 kn", "1e6 kn"), "wind.speed", "expected a value in"),
    ("below absolute zero", ("108 degC", "-300 degC"), "launch.envelope_temperature", "expected a value in"),
    ("envelope colder than ambient", ("108 degC", "10 degC"), "launch.envelope_temperature", "at or above ambient"),
    ("both pressure and altitude", ("  temperature: 20 degC\n", "  temperature: 20 degC\n  pressure_altitude: 540 m\n"), "site", "exactly one"),
    ("boolean", ("0.7", "yes"), "balloon.drag_coefficient_lateral", "boolean"),
    ("bad method", ("  step: 0.1 s\n", "  step: 0.1 s\n  method: rk45\n"), "simulation.method", "cvodes, rk4, rk2, euler"),
    ("unknown profile", ("profile: uniform", "profile: gusty"), "wind.profile", "expected one of uniform"),
    ("section not a mapping", ("site:\n  pressure: 950 hPa\n  temperature: 20 degC\n", "site: 950 hPa\n"), "site", "expected a mapping"),
    ("duplicate key", ("  inert_mass: 800 kg\n", "  inert_mass: 800 kg\n  inert_mass: 900 kg\n"), None, "duplicate key 'inert_mass'"),
    ("step longer than duration", ("  duration: 60 s\n  step: 0.1 s\n", "  duration: 5 s\n  step: 8 s\n"), "simulation.step", "no longer than the duration"),
]


@pytest.mark.parametrize("what, change, key_path, words", BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_a_scenario_error_naming_file_and_key(tmp_path, what, change, key_path, words):
    old, new = change
    assert old in VALID, f"test broken: {old!r} not in the valid file"
    path = write(tmp_path, VALID.replace(old, new, 1))
    with pytest.raises(ScenarioError) as info:
        launchopt.load_scenario(path)
    message = str(info.value)
    assert str(path) in message
    assert words in message
    assert "\n" not in message
    if key_path is not None:
        assert info.value.key_path == key_path
        assert f": {key_path}: " in message


@pytest.mark.parametrize(
    "content, words",
    [
        (b"", "empty"),
        (b"- a\n- b\n", "expected a mapping at the top level, got list"),
        (b"name: \xff\xfe bad\n", "expected UTF-8"),
        (b"a: &x [1, 2]\nb: *x\n", "aliases"),
    ],
    ids=["empty", "top-level list", "non-utf8", "alias"],
)
def test_bad_documents(tmp_path, content, words):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError, match=words):
        launchopt.load_scenario(path)


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="file not found"):
        launchopt.load_scenario(tmp_path / "nope.yaml")


def test_scenario_error_is_a_value_error():
    assert issubclass(ScenarioError, ValueError) and issubclass(ScenarioError, launchopt.LaunchoptError)


def test_knot_constant():
    # International knot: 1852 m per hour.
    assert math.isclose(KNOT, 0.514444444444, rel_tol=1e-11)


THERMAL = VALID + textwrap.dedent(
    """\
    thermal:
      model: open_envelope
      heat_loss_coefficient: 10 W/(m^2*K)
    burners:
      count: 2
      power: 3 MW
      efficiency: 0.9
      schedule:
        - {start: 2 s, end: 6 s, burners: 1}
        - {start: 10 s, end: 14 s, burners: 2}
    """
)


def test_thermal_and_burner_blocks_in_si(tmp_path):
    scenario = launchopt.load_scenario(write(tmp_path, THERMAL))
    assert scenario.thermal.model.value == "open_envelope"
    assert scenario.thermal.heat_loss_coefficient == 10.0
    assert scenario.burners.installed_power == 6.0e6 and scenario.burners.efficiency == 0.9
    assert [(b.start, b.end, b.burners) for b in scenario.burners.schedule] == [(2.0, 6.0, 1), (10.0, 14.0, 2)]
    # One of two burners over [2, 6) s: mean fraction 1/2 over [2, 6], 1/4 over [0, 8].
    assert scenario.burners.fraction(2.0, 6.0) == pytest.approx(0.5)
    assert scenario.burners.fraction(0.0, 8.0) == pytest.approx(0.25)


def test_wind_profile_keys(tmp_path):
    text = VALID.replace("  profile: uniform\n", "  profile: shelter\n  shelter_height: 4 m\n  sheltered_speed: 1 kn\n")
    scenario = launchopt.load_scenario(write(tmp_path, text))
    assert scenario.wind.shelter_height == 4.0 and scenario.wind.sheltered_speed == pytest.approx(1852 / 3600)


BAD_THERMAL = [
    ("negative power", ("power: 3 MW", "power: -3 MW"), "burners.power", "expected a value in (0"),
    ("efficiency above one", ("efficiency: 0.9", "efficiency: 1.2"), "burners.efficiency", "(0, 1]"),
    ("efficiency zero", ("efficiency: 0.9", "efficiency: 0"), "burners.efficiency", "(0, 1]"),
    ("overlapping burns", ("{start: 10 s, end: 14 s", "{start: 5 s, end: 14 s"), "burners.schedule[1].start", "without overlap"),
    ("burn past the horizon", ("end: 14 s", "end: 70 s"), "burners.schedule", "within the 60-s horizon"),
    ("burn ends before it starts", ("end: 6 s", "end: 1 s"), "burners.schedule[0].end", "after its start"),
    ("more burners than installed", ("end: 14 s, burners: 2", "end: 14 s, burners: 3"), "burners.schedule[1].burners", "at most the 2 installed"),
    ("fractional burner count", ("count: 2", "count: 1.5"), "burners.count", "whole number"),
    ("unknown burn key", ("{start: 2 s", "{begin: 2 s"), "burners.schedule[0].begin", "unknown key"),
    ("wrong unit of power", ("power: 3 MW", "power: 3 kg"), "burners.power", "expected a power"),
    ("unknown thermal model", ("model: open_envelope", "model: closed"), "thermal.model", "frozen, open_envelope"),
    ("negative heat loss", ("10 W/(m^2*K)", "-10 W/(m^2*K)"), "thermal.heat_loss_coefficient", "expected a value in"),
    ("shelter height below zero", ("profile: uniform\n", "profile: shelter\n  shelter_height: -2 m\n"), "wind.shelter_height", "expected a value in [0"),
    ("key of another profile", ("profile: uniform\n", "profile: uniform\n  gradient: 0.1 1/s\n"), "wind.gradient", "only used by the linear profile"),
]


@pytest.mark.parametrize("what, change, key_path, words", BAD_THERMAL, ids=[b[0] for b in BAD_THERMAL])
def test_bad_thermal_input_is_a_scenario_error(tmp_path, what, change, key_path, words):
    old, new = change
    assert old in THERMAL, f"test broken: {old!r} not in the valid file"
    path = write(tmp_path, THERMAL.replace(old, new, 1))
    with pytest.raises(ScenarioError) as info:
        launchopt.load_scenario(path)
    message = str(info.value)
    assert words in message and str(path) in message and "\n" not in message
    assert info.value.key_path == key_path
