"""simulate_many's checks on arrays (Points.passing) and the summary of stopped flights read in place.

A batch judges its points' checks at once on arrays (the sections' ``passing``, the twin of
Scenario's ``_check_bounds``); a point that does not pass there is built and checked the old
way. The reference is the ordinary way of building a point: ``dataclasses.replace`` of the
scenario's sections, which runs every dataclass's own checks and Scenario's.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from launchopt.errors import ParameterError
from launchopt.integrate import flight_summary
from launchopt.params import Launch
from launchopt.registry import check_fields, fields_pass
from launchopt.studies import simulate_many
from launchopt.studies.points import Points
from launchopt.wind import MAX_WIND_SPEED, Wind, WindProfile

KELVIN = 273.15


def _built(scenario, wind_speed: float, temperature: float):
    """The point built the ordinary way, or the message simulate_many must report for it."""
    try:
        return dataclasses.replace(scenario, wind=dataclasses.replace(scenario.wind, speed=wind_speed),
                                   launch=dataclasses.replace(scenario.launch, envelope_temperature=temperature))
    except ParameterError as exc:
        return f"{exc.field}: {exc.message}"


def _linear(case_u, gradient=0.01):
    # 0.01 1/s over the 2,000 m from the release to the ceiling adds 20 m/s: a wind of 45 m/s at
    # the ground is 65 m/s at the ceiling, above MAX_WIND_SPEED (Scenario._check_bounds).
    return dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, profile=WindProfile.LINEAR, gradient=gradient))


def _profile(name):
    # the profile's default fields (power_law: 1/7 above 10 m, the wind at 2 km ~2.1x the speed given;
    # shelter: a tanh step): profiles with CasADi functions, judged on numpy arrays
    return lambda case_u: dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, profile=WindProfile(name)))


def _lossy(case_u):
    # A volume loss of 5 % per m/s of slip: above 10 m/s of wind the largest slip loses more than
    # half the volume (Scenario._check_bounds' distortion bound).
    return dataclasses.replace(case_u, distortion=dataclasses.replace(case_u.distortion, volume_loss_per_slip=0.05))


# Each value at, just inside and just outside a bound, and NaN: the wind speed's declared range
# [0, 60] m/s, the release temperature's [200, 600] K and at or above ambient (293.15 K in case U).
WINDS = [5.0, 0.0, MAX_WIND_SPEED, np.nextafter(MAX_WIND_SPEED, 100.0), -1e-300, math.nan, 12.0, 9.99, 45.0, 39.0, 40.0]
TEMPERATURES = [381.15, 293.15, np.nextafter(293.15, 0.0), 200.0, 600.0, 600.5, math.nan]


@pytest.mark.parametrize(("make", "at_bound"), [(lambda s: s, MAX_WIND_SPEED), (_linear, 40.0), (_lossy, None),
                                                 (_profile("power_law"), None), (_profile("shelter"), MAX_WIND_SPEED)],
                         ids=["uniform", "linear", "volume_loss", "power_law", "shelter"])
def test_points_that_pass_on_arrays_are_exactly_those_built_without_error(case_u, make, at_bound):
    scenario = make(case_u)
    grid = [(w, t) for w in WINDS for t in TEMPERATURES]
    points = Points(scenario, ["wind.speed", "launch.envelope_temperature"])
    passing = points.passing(np.array(grid, dtype=float))
    built = [_built(scenario, float(w), float(t)) for w, t in grid]
    valid = np.array([not isinstance(b, str) for b in built])
    # No point passes on arrays that fails when built (it would skip its message) ...
    assert not (passing & ~valid).any()
    # ... and every valid one passes there, but for a wind whose greatest speed below the ceiling is
    # MAX_WIND_SPEED exactly (``at_bound`` at the ground): the array check keeps a margin of 1e-9
    # relative (a profile's numpy function may differ from the scalar's in the last bit), so that
    # point is checked the old way and passes there.
    near = np.array([w == at_bound for w, _ in grid])
    assert (passing == (valid & ~near)).all()
    assert valid.sum() >= 5 and (~valid).sum() >= 10  # both kinds, over every bound


def test_a_failing_point_among_valid_ones_keeps_its_exact_message(case_u):
    scenario = _lossy(_linear(case_u, 0.002))  # 4 m/s more at the ceiling; half the volume lost above 10 m/s of slip
    wind = np.array([5.0, 200.0, 5.5, math.nan, 6.0, 9.0, 5.9, 58.0, 4.0])
    temperature = KELVIN + np.array([108.0, 108.0, 10.0, 108.0, 1e4, 108.0, 100.0, 108.0, 110.0])
    columns = simulate_many(scenario, {"wind.speed": wind, "launch.envelope_temperature": temperature}, batch_size=4)
    expected = [_built(scenario, float(w), float(t)) for w, t in zip(wind, temperature)]
    messages = [e for e in expected if isinstance(e, str)]
    # every kind of failure: the Wind's own range, NaN, Scenario's ambient, the Launch's range,
    # the wind above MAX_WIND_SPEED at the ceiling (at 58 m/s), the distortion's volume loss (at 9 m/s + 4)
    assert len(messages) == 6 and any("at every height" in m for m in messages) and any("volume loss" in m for m in messages)
    valid = [i for i, e in enumerate(expected) if not isinstance(e, str)]
    for i, e in enumerate(expected):
        if isinstance(e, str):
            assert columns["status"][i] == "invalid_scenario" and columns["message"][i] == e, i
            assert not columns["success"][i] and math.isnan(columns["max_height_m"][i])
        else:
            assert columns["success"][i] and columns["message"][i] == "", i
    # the valid points' columns are those of a batch of the valid points alone (bit for bit: same arithmetic)
    alone = simulate_many(scenario, {"wind.speed": wind[valid], "launch.envelope_temperature": temperature[valid]}, batch_size=4)
    for name, values in alone.items():
        ours = columns[name][valid]
        if values.dtype.kind == "f":
            np.testing.assert_array_equal(ours, values, err_msg=name)
        else:
            assert ours.tolist() == values.tolist(), name


def test_points_without_an_array_twin_are_all_checked_one_by_one(case_u):
    # launch.height moves the heights where the wind is sampled (not judged on arrays); the
    # thermal section has no ``passing``: every point is then checked the old way.
    assert not Points(case_u, ["launch.height", "wind.speed"]).passing(np.array([[0.0, 5.0], [10.0, 6.0]])).any()
    assert not Points(case_u, ["thermal.heat_loss_coefficient"]).passing(np.array([[1.0], [2.0]])).any()
    gusty = dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, gusts=()))
    assert Points(gusty, ["wind.speed"]).passing(np.array([[5.0], [6.0]])).all()


@pytest.mark.parametrize("cls, name", [(Wind, "speed"), (Wind, "height_offset"), (Launch, "envelope_temperature"), (Launch, "vertical_speed")])
def test_fields_pass_is_check_fields_on_each_value(case_u, cls, name):
    base = {Wind: case_u.wind, Launch: case_u.launch}[cls]
    spec = dict(f for f in __import__("launchopt.registry", fromlist=["parameters"]).parameters(cls))[name]
    values = np.array([spec.low, spec.high, np.nextafter(spec.low, -np.inf), np.nextafter(spec.high, np.inf),
                       (spec.low + spec.high) / 2, math.nan, math.inf])
    expected = []
    for value in values:
        try:
            check_fields(dataclasses.replace(base, **{name: float(value)}))
            expected.append(True)
        except ParameterError:
            expected.append(False)
    assert fields_pass(cls, {name: values}).tolist() == expected
    assert fields_pass(cls, {"no_such_field": values}) is None


def test_summary_of_flights_stopped_early_equals_each_flight_cut_at_its_last_sample():
    # Reference: each flight alone, its samples after its last one dropped (the summary of whole
    # flights, no masks). Random flights with the highest point and the hottest envelope after the
    # last sample for some (which must be ignored), and a NaN after the last sample of one.
    rng = np.random.default_rng(3)
    names = ("x", "u", "z", "vz", "Tg", "fuel_mass")
    count, samples = 40, 30
    states = rng.normal(size=(count, len(names), samples)).cumsum(axis=2)
    last = rng.integers(0, samples, count)
    last[:5] = samples - 1
    states[7, 2, last[7] + 1:] = 1e3
    states[8, 4, last[8] + 1:] = 1e3
    states[9, 3, last[9] + 1] = math.nan
    states[10, 2, :] = 1.0  # a flat row: the first of equal highest samples
    times = np.tile(0.1 * np.arange(samples), (count, 1)) + rng.uniform(0, 0.01, (count, 1))
    limits = rng.uniform(-1, 1, count)
    ours = flight_summary(times, states, names, limits, last)
    for r in range(count):
        cut = slice(0, last[r] + 1)
        alone = flight_summary(times[r:r + 1, cut], states[r:r + 1, :, cut], names, limits[r:r + 1])
        for key, value in alone.items():
            assert ours[key][r] == value[0] or (math.isnan(value[0]) and math.isnan(ours[key][r])), (r, key)


def test_balloon_coefficients_pass_on_arrays_as_built(case_u):
    # C_L in [0, 2], C_Dx in [0, 5] (declared ranges); a change of the envelope's proportions
    # (read by Balloon._check_proportions) is always checked point by point.
    values = np.array([[0.25, 0.5], [0.0, 5.0], [2.0, 0.0], [-1e-9, 0.5], [0.25, 5.0 + 1e-9], [math.nan, 0.5], [0.3, math.inf]])
    passing = Points(case_u, ["balloon.lift_coefficient", "balloon.drag_coefficient_lateral"]).passing(values)
    expected = []
    for cl, cdx in values:
        try:
            dataclasses.replace(case_u.balloon, lift_coefficient=float(cl), drag_coefficient_lateral=float(cdx))
            expected.append(True)
        except ParameterError:
            expected.append(False)
    assert passing.tolist() == expected and expected.count(True) == 3
    assert not Points(case_u, ["balloon.envelope_diameter"]).passing(np.array([[18.0], [19.0]])).any()
