"""Measured wind profiles (``profile: table``): the interpolant, linear data, the checks, the file.

Expected values never come from launchopt: ``scipy.interpolate.PchipInterpolator``
(Fritsch-Carlson monotone cubic with the Fritsch-Butland derivatives, the
interpolant the table writes in CasADi math), the linear profile's flights
(its own closed form, w + gradient h, tested in test_wind.py), and the linear
profile's least launch temperature.

Tolerances: issue 16 asks for 1 % between a table of linear data and the
linear profile. PCHIP reproduces a line exactly, so the only difference is
round-off in the different arithmetic: measured 5e-12 m (cvodes) and 3e-14 m
(RK4) over 60 s of case U, and 1e-12 K in the NLP's answer; the tests hold
1e-9 relative, which any modelling error (a wrong slope at a point, a kink)
would break by orders of magnitude.
"""

from __future__ import annotations

import copy
import dataclasses

import casadi as ca
import jsonschema
import numpy as np
import pytest
import yaml
from scipy.interpolate import PchipInterpolator

import launchopt
from launchopt.errors import ParameterError, ScenarioError
from launchopt.json_schema import json_schema
from launchopt.model import build_model, model_options
from launchopt.params import WindProfile
from launchopt.scenario import scenario_from_dict
from launchopt.wind import Wind, speed, speed_range, speed_samples
from launchopt.wind.table import Table

from conftest import CASE_U, ROOT

HEIGHTS = (0.0, 3.0, 10.0, 25.0, 40.0, 80.0, 150.0)
SPEEDS = (2.0, 2.5, 6.0, 5.0, 5.0, 8.0, 7.5)  # rises, falls, flat, rises, falls: every case of the slopes
GRADIENT = 0.02  # [1/s]: case U's 5.66 m/s at the ground to 45.7 m/s at the 2-km ceiling


def table_wind(heights=HEIGHTS, speeds=SPEEDS, **more) -> Wind:
    return Wind(speed=speeds[0], profile=WindProfile.TABLE, heights=tuple(heights), speeds=tuple(speeds), **more)


def linear_table(case_u):
    """Case U's wind at the ground plus GRADIENT h, tabulated at five heights up to the ceiling."""
    heights = (0.0, 5.0, 20.0, 60.0, 2000.0)
    return table_wind(heights, [case_u.wind.speed + GRADIENT * h for h in heights])


def test_the_interpolant_is_scipys_pchip():
    reference = PchipInterpolator(HEIGHTS, SPEEDS)
    wind = table_wind()
    heights = np.linspace(0.0, 150.0, 3001)
    assert [speed(wind, h) for h in heights] == pytest.approx(reference(heights), abs=1e-12)
    h = ca.SX.sym("h")
    shape = wind.shape
    slope = ca.Function("slope", [h], [ca.jacobian(shape.speed(wind.speed, h), h)])
    inside = heights[(heights > 0.0) & (heights < 150.0)]
    assert [float(slope(x)) for x in inside] == pytest.approx(reference.derivative()(inside), abs=1e-12)


def test_beyond_its_ends_the_table_is_constant_and_between_points_it_never_overshoots():
    wind = table_wind()
    assert speed(wind, -5.0) == speed(wind, 0.0) == 2.0
    assert speed(wind, 150.0) == speed(wind, 500.0) == speed(wind, 1e4) == 7.5
    for k in range(len(HEIGHTS) - 1):  # monotone on every interval: within its two readings
        inside = [speed(wind, h) for h in np.linspace(HEIGHTS[k], HEIGHTS[k + 1], 101)]
        low, high = sorted(SPEEDS[k : k + 2])
        assert low - 1e-12 <= min(inside) and max(inside) <= high + 1e-12
    assert speed(wind, 32.0) == pytest.approx(5.0, abs=1e-14)  # flat between equal readings


def test_the_extremes_over_heights_are_found_at_the_tabulated_points():
    """The profile is not monotone: the bound check samples its points (6 m/s at 10 m, above both range ends)."""
    wind = table_wind()
    (_, least), (h_max, greatest) = speed_range(wind, 0.0, 30.0)
    assert (least, h_max, greatest) == (2.0, 10.0, 6.0)
    assert 10.0 in [h for h, _ in speed_samples(wind, 0.0, 30.0)]


def test_wind_speed_shifts_the_table_and_defaults_to_its_first_speed():
    data = yaml.safe_load(CASE_U.read_text())
    data["wind"] = {"profile": "table", "heights": ["0 m", "10 m", "40 m"], "speeds": ["6 kn", "11 kn", "14 kn"]}
    wind = scenario_from_dict(data).wind
    assert wind.heights == (0.0, 10.0, 40.0) and wind.speeds == pytest.approx((6 * 0.514444, 11 * 0.514444, 14 * 0.514444), rel=1e-5)
    assert wind.speed == wind.speeds[0] and speed(wind, 10.0) == pytest.approx(wind.speeds[1], abs=1e-14)
    shifted = dataclasses.replace(wind, speed=wind.speed + 1.0)
    assert [speed(shifted, h) for h in (0.0, 7.0, 40.0)] == pytest.approx([speed(wind, h) + 1.0 for h in (0.0, 7.0, 40.0)], abs=1e-13)


@pytest.mark.parametrize("method", ["cvodes", "rk4"])
def test_a_table_linear_in_height_flies_the_linear_profile(case_u, method):
    linear = dataclasses.replace(case_u, wind=Wind(speed=case_u.wind.speed, profile=WindProfile.LINEAR, gradient=GRADIENT))
    tabulated = dataclasses.replace(case_u, wind=linear_table(case_u))
    a, b = launchopt.simulate(linear, method=method), launchopt.simulate(tabulated, method=method)
    assert a.status == b.status and len(a.t) == len(b.t) == 601
    for name in ("x", "u", "z", "vz"):
        scale = np.max(np.abs(a.state(name)))
        assert np.max(np.abs(a.state(name) - b.state(name))) <= 1e-9 * scale, name  # 1 % asked; measured 1e-12
    assert np.max(b.state("z")) > 9.0  # it climbs through the tabulated points (5, 20, 60 m: up to 16 m here)


def test_a_table_linear_in_height_gives_the_linear_least_launch_temperature():
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    linear = dataclasses.replace(base, wind=Wind(speed=base.wind.speed, profile=WindProfile.LINEAR, gradient=GRADIENT))
    tabulated = dataclasses.replace(base, wind=linear_table(base))
    a, b = launchopt.optimize(linear).summary(), launchopt.optimize(tabulated).summary()
    assert a["success"] and b["success"] and b["verification"]["clears"]
    assert b["min_launch_temperature_K"] == pytest.approx(a["min_launch_temperature_K"], abs=1e-6)  # measured 1e-12 K


def test_the_readings_are_entries_of_p(case_u):
    """One built model serves every table of the same length; the points are numbers, not structure."""
    first = dataclasses.replace(case_u, wind=table_wind())
    second = dataclasses.replace(case_u, wind=table_wind([h * 2 for h in HEIGHTS], [s + 1 for s in SPEEDS]))
    model = build_model(model_options(first))
    assert build_model(model_options(second)) is model and model_options(first).wind_points == len(HEIGHTS)
    for scenario in (first, second):
        p = model.parameters(scenario)
        for h in (0.0, 7.0, 33.0, 200.0):
            assert model.wind_speed(h, p) == pytest.approx(speed(scenario.wind, h), abs=1e-12)


@pytest.mark.parametrize("wind, path, words", [
    ({"profile": "table", "heights": [0, 10], "speeds": [3]}, "wind.speeds", "expected one speed per height (2), got 1"),
    ({"profile": "table", "heights": [0, 20, 10], "speeds": [3, 4, 5]}, "wind.heights[2]", "expected heights in increasing order"),
    ({"profile": "table", "heights": [0, 0], "speeds": [3, 4]}, "wind.heights[1]", "expected heights in increasing order"),
    ({"profile": "table", "heights": [0], "speeds": [3]}, "wind.heights", "expected at least 2 points"),
    ({"profile": "table", "heights": [0, 10], "speeds": [3, 61]}, "wind.speeds[1]", "expected a speed in [0, 60] m/s, got 61 m/s"),
    ({"profile": "table", "heights": [0, 10], "speeds": [-1, 3]}, "wind.speeds[0]", "expected a speed in [0, 60] m/s"),
    ({"profile": "table", "heights": [-1, 10], "speeds": [1, 3]}, "wind.heights[0]", "expected a height in [0, 20000] m"),
    ({"profile": "table", "heights": [0, "ten"], "speeds": [1, 3]}, "wind.heights[1]", "expected"),
    ({"profile": "table", "heights": "0 10", "speeds": [1, 3]}, "wind.heights", "expected a list of numbers"),
    ({"profile": "table", "speeds": [1, 3]}, "wind.heights", "expected at least 2 points"),
    ({"speed": 3, "heights": [0, 10]}, "wind.heights", "only used by the table profile, not by uniform"),
    ({"profile": "linear", "gradient": 0.1}, "wind.speed", "missing required key 'speed'"),
])
def test_bad_tables_name_their_key(wind, path, words):
    data = yaml.safe_load(CASE_U.read_text())
    data["wind"] = wind
    with pytest.raises(ScenarioError) as caught:
        scenario_from_dict(data, source="mast.yaml")
    assert f"mast.yaml: {path}: " in str(caught.value) and words in str(caught.value)


def test_the_python_api_checks_the_table():
    with pytest.raises(ParameterError, match=r"^heights: expected at least 2 points"):
        Wind(speed=1.0, profile=WindProfile.TABLE)
    Table().check  # noqa: B018 - an unused table's empty lists are fine on another profile
    assert Wind(speed=1.0).heights == ()


def test_the_json_schema_takes_a_table_without_speed_and_wants_speed_elsewhere():
    schema = json_schema()
    validator = jsonschema.Draft202012Validator(schema)
    data = yaml.safe_load(CASE_U.read_text())
    table = copy.deepcopy(data)
    table["wind"] = {"profile": "table", "heights": ["0 m", 10], "speeds": ["6 kn", 7.0],
                     "gusts": [{"start": "3 s", "duration": "6 s", "amplitude": "-2 kn"}],
                     "turbulence": {"model": "dryden", "intensity": "1 m/s", "length_scale": "45 m", "seed": 3}}
    assert not list(validator.iter_errors(table))
    missing = copy.deepcopy(data)
    missing["wind"] = {"profile": "linear", "gradient": 0.1}
    assert any("'speed' is a required property" in e.message for e in validator.iter_errors(missing))
    bad = copy.deepcopy(table)
    bad["wind"]["gusts"][0]["peak"] = 1
    assert list(validator.iter_errors(bad))
