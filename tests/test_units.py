"""Units at the edge: what pint alone would get silently wrong is converted right or refused.

Reproducers of issue 18: ``ground.natural_frequency: 12.566 rad/s`` was taken as
12.566 Hz; ``site.temperature: 293 delta_degC`` as 293 K; a Monte Carlo sigma of
``2 degRe`` as 275.65 K. The refusals of scenario files are in tests/bad_inputs/.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from launchopt import ScenarioError
from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies import study_from_dict
from launchopt.units import to_si


@pytest.mark.parametrize(
    "text, hertz",
    [("2 Hz", 2.0), ("12.566370614359172 rad/s", 2.0), ("120 rpm", 2.0), ("720 deg/s", 2.0), ("2 cycle/s", 2.0), ("120 1/min", 2.0)],
)
def test_angular_frequencies_are_divided_by_two_pi(text, hertz):
    assert to_si(text, "Hz") == pytest.approx(hertz, rel=1e-15)


def test_a_scenario_frequency_in_rad_per_s_is_the_same_as_in_hz(case_u_path):
    data = read_yaml(case_u_path)
    in_hz = scenario_from_dict({**data, "ground": {"natural_frequency": "2 Hz"}})
    in_rad = scenario_from_dict({**data, "ground": {"natural_frequency": f"{4 * math.pi} rad/s"}})
    assert in_rad.ground.natural_frequency == pytest.approx(in_hz.ground.natural_frequency, rel=1e-15) == 2.0


@pytest.mark.parametrize("text, unit", [("0.05 rad/s", "1/s"), ("0.25 rad", ""), ("3 deg*m", "m"), ("1 sr", "")])
def test_angles_are_refused_outside_frequencies(text, unit):
    with pytest.raises(ValueError, match="has an angle in its unit"):
        to_si(text, unit)


@pytest.mark.parametrize("text, kelvin", [("20 degC", 293.15), ("68 degF", 293.15), ("293.15 K", 293.15), ("20 °C", 293.15), ("20 celsius", 293.15)])
def test_absolute_temperatures_in_k_degc_degf(text, kelvin):
    assert to_si(text, "K") == pytest.approx(kelvin, abs=1e-12)


@pytest.mark.parametrize(
    "text, words",
    [("293 delta_degC", "a temperature difference"), ("20 delta_degF", "a temperature difference"), ("16 degRe", "other scales"), ("527.67 degR", "other scales"), ("293 mK", "other scales")],
)
def test_absolute_temperatures_as_differences_or_other_scales_are_refused(text, words):
    with pytest.raises(ValueError, match="K, degC or degF") as info:
        to_si(text, "K")
    assert words in str(info.value)


@pytest.mark.parametrize("text, kelvin", [("2 degC", 2.0), ("2 K", 2.0), ("2 delta_degC", 2.0), ("9 degF", 5.0), ("9 delta_degF", 5.0), (2.0, 2.0)])
def test_a_temperature_difference_counts_degrees(text, kelvin):
    assert to_si(text, "K", difference=True) == pytest.approx(kelvin, rel=1e-15)


def test_compound_units_with_degc_are_differences():
    assert to_si("10 W/(m^2*degC)", "W/(m^2*K)") == pytest.approx(10.0)
    assert to_si("1005 J/(kg*degC)", "J/(kg*K)") == pytest.approx(1005.0)


def _monte_carlo(case_u_path, sigma):
    data = copy.deepcopy(read_yaml(case_u_path))
    block = {"samples": 400, "seed": 3, "distributions": {"launch.envelope_temperature": {"normal": ["108 degC", sigma]}}}
    return study_from_dict({**data, "study": {"monte_carlo": block}}, source="mc.yaml")


def test_a_monte_carlo_sigma_in_degc_is_that_many_kelvin(case_u_path):
    in_k, in_c = _monte_carlo(case_u_path, "2 K"), _monte_carlo(case_u_path, "2 degC")
    assert in_c.distributions["launch.envelope_temperature"]["parameters"] == [381.15, 2.0]
    assert [p["launch.envelope_temperature"] for p in in_c.points] == [p["launch.envelope_temperature"] for p in in_k.points]
    samples = np.array([p["launch.envelope_temperature"] for p in in_c.points])
    assert samples.std() == pytest.approx(2.0, rel=0.15)  # not 275 K


def test_a_monte_carlo_sigma_in_reaumur_is_refused_naming_the_key(case_u_path):
    with pytest.raises(ScenarioError) as info:
        _monte_carlo(case_u_path, "2 degRe")
    assert info.value.key_path == "study.monte_carlo.distributions.launch.envelope_temperature.normal[1]"
    assert "other scales are not accepted" in str(info.value) and str(info.value).startswith("mc.yaml: ")


@pytest.mark.parametrize(
    "value, words",
    [
        ("13:20", "base-60"), ("0x1F kg", "hexadecimal"), ("0o17", "octal"), ("017 kg", "leading zero"), ("1_000 kg", "underscores"),
        ("８００ kg", "ASCII"), ("1" + "0" * 400 + " kg", "a 401-digit number"), (10**400, "a 401-digit number"),
    ],
)
def test_number_forms_refused_with_what_they_are(value, words):
    with pytest.raises(ValueError, match=words):
        to_si(value, "kg")


def test_long_messages_stay_short():
    with pytest.raises(ValueError) as info:
        to_si("x" * 5000, "kg")
    assert len(str(info.value)) < 200
