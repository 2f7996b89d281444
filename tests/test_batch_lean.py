"""simulate_many over wind x release temperature (issue 17): batch against single launches and cvodes.

The vectorised release quantities (parameter rules run once on the points' values as
arrays, the release states of many launches in one call) and the points' checks (only those
of Scenario's that read a changed section) must give what separate launchopt.simulate calls
give, point by point, over a batch with every outcome: lifted and clear, lifted and touching
down, no lift-off, and invalid points.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import launchopt
from launchopt.errors import ParameterError
from launchopt.params import AfterContact
from launchopt.studies import simulate_many
from launchopt.studies.points import Points, column_rule, parameter_matrix, recomputed_entries, scenario_with
from test_studies_batch import _assert_point_matches, _reference

KELVIN = 273.15
# Winds 2-8 m/s x release temperatures around case U's 108 degC, plus two invalid points: a
# release below ambient (20 degC: Scenario's cross-section check) and a wind out of the wind
# speed's declared range (the Wind section's own check).
WIND = np.array([2.0, 2.0, 4.0, 4.0, 6.0, 6.0, 8.0, 8.0, 5.0, 200.0])
TEMPERATURE = KELVIN + np.array([96.0, 112.0, 100.0, 118.0, 98.0, 110.0, 104.0, 116.0, 10.0, 108.0])


def _scenario(case_u, after_contact, step=None):
    scenario = dataclasses.replace(case_u, ground=dataclasses.replace(case_u.ground, after_contact=after_contact))
    if step is not None:
        scenario = dataclasses.replace(scenario, simulation=dataclasses.replace(scenario.simulation, step=step))
    return scenario


@pytest.mark.parametrize("after_contact", [AfterContact.CONTINUE, AfterContact.STOP])
@pytest.mark.parametrize("jit", [False, True])
def test_wind_temperature_batch_equals_separate_rk4_simulations(case_u, after_contact, jit):
    # Each valid point against launchopt.simulate(method="rk4") of the same scenario, built and
    # checked as any: the same arithmetic, so equal to 1e-9 relative (RELATIVE of
    # test_studies_batch); compiled (jit) equals interpreted to 1e-12 (tests/test_compiled.py).
    scenario = _scenario(case_u, after_contact)
    columns = simulate_many(scenario, {"wind.speed": WIND, "launch.envelope_temperature": TEMPERATURE}, jit=jit)
    statuses = set()
    for i, (wind, temperature) in enumerate(zip(WIND, TEMPERATURE)):
        values = {"wind.speed": float(wind), "launch.envelope_temperature": float(temperature)}
        try:
            summary, flat = _reference(scenario, values, "rk4")
        except ParameterError as exc:  # the same message as building the scenario gives
            assert columns["status"][i] == "invalid_scenario" and columns["message"][i] == f"{exc.field}: {exc.message}", i
            assert not columns["success"][i] and math.isnan(columns["max_height_m"][i])
            statuses.add("invalid_scenario")
            continue
        _assert_point_matches(columns, i, summary, flat)
        statuses.add(summary["status"])
    assert statuses == {"completed", "ground_contact", "no_liftoff", "invalid_scenario"}  # every branch exercised
    assert [m.split(":")[0] for m in columns["message"][-2:]] == ["envelope_temperature", "speed"]
    assert "ambient" in columns["message"][-2]


@pytest.mark.parametrize(("method", "step", "tolerance"), [
    # RK4 at the scenario's 0.1 s: the flight to the first touchdown within ~1e-6 of cvodes (measured
    # over 81 points of 4-8 m/s x 108 +- 10 degC: 3e-7 m in height, 4e-6 s in the touchdown time).
    ("rk4", 0.1, {"max_height_m": 1e-5, "ground_contact_time_s": 1e-4, "ground_contact_distance_m": 1e-5, "final_distance_m": 1e-5,
                  "final_height_m": 1e-5, "ground_contact_vertical_speed_m_s": 1e-6}),
    # RK4 at 0.2 s (half the arithmetic): measured 1.4e-5 m in height, 1.1e-5 s in the touchdown time,
    # 3e-6 m in its distance; bounds with a margin of ~5x.
    ("rk4", 0.2, {"max_height_m": 1e-4, "ground_contact_time_s": 1e-4, "ground_contact_distance_m": 2e-5, "final_distance_m": 2e-5,
                  "final_height_m": 1e-5, "ground_contact_vertical_speed_m_s": 1e-6}),
    # RK2 at 0.2 s (the paper's "indistinguishable"; a quarter of the arithmetic): measured 1.2 mm in
    # height, 62 ms in the touchdown time (a shallow descent: dt = dz / |vz|), 1.8 cm in its distance,
    # 1e-3 m/s in the touchdown speed; bounds with a margin of ~2x.
    ("rk2", 0.2, {"max_height_m": 3e-3, "ground_contact_time_s": 0.15, "ground_contact_distance_m": 0.04, "final_distance_m": 0.04,
                  "final_height_m": 3e-3, "ground_contact_vertical_speed_m_s": 3e-3}),
])
def test_wind_temperature_batch_against_cvodes_within_the_stated_error(case_u, method, step, tolerance):
    # The reference: cvodes (simulate_many's point-by-point path, rtol = atol = 1e-9 as simulate's
    # default) on the same points; same statuses (touchdown or not, lift-off or not) at every point.
    winds, temperatures = np.meshgrid(np.linspace(4.0, 8.0, 5), case_u.launch.envelope_temperature + np.linspace(-10.0, 10.0, 5))
    overrides = {"wind.speed": winds.ravel(), "launch.envelope_temperature": temperatures.ravel()}
    reference = simulate_many(_scenario(case_u, AfterContact.STOP), overrides, method="cvodes")
    fast = simulate_many(_scenario(case_u, AfterContact.STOP, step), overrides, method=method)
    assert list(fast["status"]) == list(reference["status"])
    assert {"completed", "ground_contact", "no_liftoff"} <= set(reference["status"])
    for name, atol in tolerance.items():
        np.testing.assert_allclose(fast[name], reference[name], rtol=0, atol=atol, equal_nan=True, err_msg=name)


@pytest.mark.parametrize("keys", [
    ("wind.speed", "launch.envelope_temperature"),
    ("balloon.lift_coefficient", "balloon.drag_coefficient_lateral", "balloon.virtual_mass_coefficient"),
    ("site.temperature", "thermal.heat_loss_coefficient", "burners.power", "ground.restitution", "distortion.volume_loss_per_slip"),
])
def test_parameter_rules_on_arrays_equal_each_points_parameter_vector(case_u, keys):
    # The rules run once on the points' values as arrays must give each point's own
    # Model.parameters bit for bit (numpy's IEEE arithmetic, the same operations).
    rng = np.random.default_rng(3)
    base = [float(np.asarray(getattr(getattr(case_u, k.split(".")[0]), k.split(".")[1]))) for k in keys]
    values = np.array([[b * f for b, f in zip(base, rng.uniform(0.9, 1.1, len(keys)))] for _ in range(7)])
    points = Points(case_u, list(keys))
    views = [points.point(row) for row in values.tolist()]
    model = launchopt.model.build_model(launchopt.model.model_options(case_u))
    recomputed = recomputed_entries(model, case_u, set(points.sections))
    matrix = parameter_matrix(model, model.parameters(case_u), recomputed, views, points.columns(values))
    for view, row in zip(views, matrix):
        np.testing.assert_array_equal(row, model.parameters(points.scenario(view)))


def test_a_rule_that_does_not_take_arrays_runs_point_by_point(case_u):
    points = Points(case_u, ["wind.speed"])
    values = np.array([[3.0], [4.0], [5.0]])
    views = [points.point(row) for row in values.tolist()]
    columns = points.columns(values)
    expected = [math.sqrt(w) for w in (3.0, 4.0, 5.0)]
    assert list(column_rule(lambda s: math.sqrt(s.wind.speed), views, columns)) == expected  # math rejects arrays
    assert list(column_rule(lambda s: s.wind.speed if s.wind.speed > 4.0 else 0.0, views, columns)) == [0.0, 0.0, 5.0]  # a branch
    assert list(column_rule(lambda s: float(np.max(s.wind.speed)), views, columns)) == [3.0, 4.0, 5.0]  # one value, not each point's
    assert list(column_rule(lambda s: 2.0 * s.wind.speed, views, columns)) == [6.0, 8.0, 10.0]


def test_initial_state_of_launches_as_arrays_equals_one_by_one(case_u):
    model = launchopt.model.build_model(launchopt.model.model_options(case_u))
    points = Points(case_u, ["launch.envelope_temperature", "launch.height", "launch.ground_speed"])
    values = np.array([[380.0, 0.0, 0.0], [385.0, 2.0, 1.0], [390.0, 4.0, -0.5]])
    wind = np.array([5.0, 6.0, 7.0])
    many = model.initial_state(points.columns(values).launch, wind)
    assert many.shape == (3, model.n_states)
    for row, view, w in zip(many, [points.point(r) for r in values.tolist()], wind):
        np.testing.assert_array_equal(row, model.initial_state(view.launch, float(w)))


def test_a_point_runs_only_the_scenario_checks_that_read_its_sections(case_u):
    # Balloon coefficients: no check reads the balloon; wind and launch: only the bounds.
    assert Points(case_u, ["balloon.lift_coefficient"]).checks == ()
    assert [c.__name__ for c in Points(case_u, ["wind.speed", "launch.envelope_temperature"]).checks] == ["_check_bounds"]
    # The checks Scenario's constructor runs are exactly Scenario.CHECKS.
    assert type(case_u).CHECKS == ("_check_name", "_check_plan", "_check_bounds")
    with pytest.raises(ParameterError, match="at or above ambient"):
        scenario_with(case_u, {"launch.envelope_temperature": 280.0})


@pytest.mark.parametrize("there", [False, True])
def test_summaries_in_either_thread_give_the_same_columns(case_u, monkeypatch, there):
    # simulate_many summarises a batch in the background thread when that is the cheaper side
    # (_Balance); forced either way, with batches of 3 over every outcome, the columns must be
    # exactly those of one batch summarised in the calling thread.
    from launchopt.studies import batch

    scenario = _scenario(case_u, AfterContact.STOP)
    overrides = {"wind.speed": WIND, "launch.envelope_temperature": TEMPERATURE}
    whole = simulate_many(scenario, overrides, batch_size=len(WIND))
    monkeypatch.setattr(batch._Balance, "summarise_there", lambda self: there)
    parts = simulate_many(scenario, overrides, batch_size=3)
    for name, column in whole.items():
        if column.dtype.kind == "f":
            np.testing.assert_array_equal(parts[name], column, err_msg=name)
        else:
            assert list(parts[name]) == list(column), name


def test_points_held_on_the_ground_by_a_burning_envelope_equal_separate_simulations(case_u_path):
    # Open envelope with burns (problems/sheltered_field_burn.yaml): a point too heavy and too cool
    # to lift is integrated on the ground model while the burner heats it and never leaves the
    # ground (no_liftoff); the others lift, one of them touching down again. Each equals
    # simulate(method="rk4") to 1e-9 relative (the same arithmetic).
    scenario = launchopt.load_scenario(case_u_path.parent / "sheltered_field_burn.yaml")
    temperature = scenario.launch.envelope_temperature + np.array([-20.0, -10.0, -5.0, 5.0])
    mass = np.array([900.0, 760.0, 760.0, 760.0])
    columns = simulate_many(scenario, {"launch.envelope_temperature": temperature, "balloon.inert_mass": mass})
    for i, (t, m) in enumerate(zip(temperature, mass)):
        summary, flat = _reference(scenario, {"launch.envelope_temperature": float(t), "balloon.inert_mass": float(m)}, "rk4")
        _assert_point_matches(columns, i, summary, flat)
    assert list(columns["status"][:3]) == ["no_liftoff", "ground_contact", "completed"]
