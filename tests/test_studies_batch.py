"""simulate_many: the vectorised batch equals separate simulate calls; its stated error against cvodes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import launchopt
from launchopt.errors import ScenarioError
from launchopt.params import AfterContact
from launchopt.studies import BATCH_COLUMNS, simulate_many
from launchopt.studies.points import scenario_with
from launchopt.studies.results import flatten

KNOT = 1852.0 / 3600.0  # [m/s]
# Case U's AX-9 over wind and inert mass: lifts and clears, lifts and touches down again,
# does not lift off (the aerodynamic lift of the wind is what lifts the heavier ones), and one
# invalid point (no inert mass).
WIND = np.repeat([0.0, 6.0, 11.0, 16.0], 4) * KNOT
MASS = np.tile([760.0, 820.0, 880.0, 0.0], 4)
RELATIVE = 1e-9  # the batch is the same arithmetic as simulate(method="rk4"): equal to 1e-9 relative
_SKIP = {"status", "message", "success"}


def _scenario(case_u, after_contact=AfterContact.CONTINUE):
    return dataclasses.replace(case_u, ground=dataclasses.replace(case_u.ground, after_contact=after_contact))


def _reference(scenario, values, method):
    """The batch's columns for one point (dotted key -> SI value), from one launchopt.simulate call."""
    summary = launchopt.simulate(scenario_with(scenario, values), method=method).summary()
    flat = flatten(summary)
    flat["event_ground_contact"] = summary["ground_contact"] is not None
    flat["ground_contacts_count"] = len(summary["ground_contacts"])
    return summary, flat


def _assert_point_matches(columns, i, summary, flat):
    assert columns["success"][i] and columns["status"][i] == summary["status"]
    for name in set(BATCH_COLUMNS) - _SKIP:
        expected = flat.get(name)
        if expected is None:
            assert math.isnan(columns[name][i]), (i, name)
        elif isinstance(expected, bool):
            assert bool(columns[name][i]) is expected, (i, name)
        else:
            assert columns[name][i] == pytest.approx(expected, rel=RELATIVE, abs=1e-12), (i, name)


@pytest.mark.parametrize("after_contact", [AfterContact.CONTINUE, AfterContact.STOP])
def test_simulate_many_equals_separate_rk4_simulations(case_u, after_contact):
    scenario = _scenario(case_u, after_contact)
    columns = simulate_many(scenario, {"wind.speed": WIND, "balloon.inert_mass": MASS})
    assert set(BATCH_COLUMNS) <= set(columns) and all(len(c) == len(WIND) for c in columns.values())
    assert list(columns["wind.speed"]) == list(WIND)
    statuses = set()
    for i in range(len(WIND)):
        if MASS[i] == 0.0:
            assert not columns["success"][i] and columns["status"][i] == "invalid_scenario" and "inert_mass" in columns["message"][i]
            assert math.isnan(columns["max_height_m"][i])
            continue
        summary, flat = _reference(scenario, {"wind.speed": WIND[i], "balloon.inert_mass": MASS[i]}, "rk4")
        _assert_point_matches(columns, i, summary, flat)
        statuses.add((summary["status"], flat["event_ground_contact"]))
    # A touchdown is ground_contact whether the flight stopped there or rebounded (issue 13: one meaning per status).
    assert {("no_liftoff", False), ("completed", False), ("ground_contact", True)} <= statuses  # every branch is exercised


# Each point is built as a view of the base with only its changed sections (the dataclasses'
# checks), Scenario's own cross-section checks run only when they read a changed section, and
# only the parameter entries whose rules read one are recomputed. Reference: launchopt.simulate
# on the Scenario built the ordinary way, point by point, over every section simulate_many takes.
# Point 3 releases the balloon 2 m up, climbing; point 4 is refused by a dataclass check,
# point 5 by Scenario's check that the envelope is not colder than the air (site and launch
# both changed), point 6 by its distortion check at the released slip speed.
MIXED = {
    "balloon.lift_coefficient": [0.25, 0.30, 0.20, 0.25, 0.25, 0.25, 0.25],
    "site.temperature": [293.15, 288.15, 298.15, 293.15, 293.15, 330.0, 293.15],
    "wind.speed": [5.66, 6.5, 4.0, 5.0, 5.66, 5.66, 5.66],
    "thermal.never_exceed_temperature": [393.15, 380.0, 381.0, 393.15, 393.15, 400.0, 393.15],
    "launch.envelope_temperature": [381.15, 379.0, 383.0, 381.15, 381.15, 325.0, 381.15],
    "launch.height": [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0],
    "launch.vertical_speed": [0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
    "distortion.lift_per_slip": [0.0, 0.01, 0.0, 0.02, 0.0, 0.0, 0.0],
    "distortion.volume_loss_per_slip": [0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.1],
    "ground.natural_frequency": [1.0, 1.5, 1.0, 2.0, 1.0, 1.0, 1.0],
    "balloon.inert_mass": [800.0, 790.0, 780.0, 800.0, -5.0, 800.0, 800.0],
}


@pytest.mark.parametrize("after_contact", [AfterContact.CONTINUE, AfterContact.STOP])
def test_points_over_every_section_equal_separate_simulations(case_u, after_contact):
    from launchopt.errors import ParameterError

    scenario = _scenario(case_u, after_contact)
    columns = simulate_many(scenario, MIXED)
    for i in range(len(MIXED["wind.speed"])):
        values = {key: column[i] for key, column in MIXED.items()}
        try:
            summary, flat = _reference(scenario, values, "rk4")
        except ParameterError as exc:  # the ordinary build refuses it: the batch must refuse it with the same words
            assert columns["status"][i] == "invalid_scenario" and columns["message"][i] == f"{exc.field}: {exc.message}", i
            continue
        _assert_point_matches(columns, i, summary, flat)
    assert list(columns["status"][4:]) == ["invalid_scenario"] * 3
    assert [m.split(":")[0] for m in columns["message"][4:]] == ["inert_mass", "envelope_temperature", "distortion.volume_loss_per_slip"]
    assert columns["success"][:4].all()


def test_sections_scenario_checks_read(case_u):
    # Scenario's cross-section checks, run on a view of the base, read the sections that decide
    # whether a point needs them: never balloon, thermal or ground (which C_L/C_Dx/C_vm Monte Carlo
    # draws change), always wind, launch, site and distortion.
    from launchopt.studies.points import reads

    read = reads(type(case_u).__post_init__, case_u)
    assert {"wind", "launch", "site", "distortion"} <= read
    assert not {"balloon", "thermal", "ground"} & read


def test_parameter_matrix_equals_each_points_parameter_vector(case_u):
    # parameter_matrix recomputes only the entries whose rules read a changed section; every row must
    # equal model.parameters of that point's Scenario built the ordinary way, exactly.
    from launchopt.model import build_model, model_options
    from launchopt.studies.points import Points, parameter_matrix, recomputed_entries

    model = build_model(model_options(case_u))
    rng = np.random.default_rng(7)
    keys = ["balloon.envelope_volume", "site.pressure", "wind.height_offset", "thermal.heat_loss_coefficient",
            "distortion.heat_loss_per_slip", "ground.restitution"]
    base = [case_u.balloon.envelope_volume, case_u.site.pressure, 0.5, case_u.thermal.heat_loss_coefficient, 0.001,
            case_u.ground.restitution]
    for changed in ([0], [1, 2], [3], [0, 3], [4, 5], list(range(len(keys)))):
        chosen = [keys[k] for k in changed]
        points = Points(case_u, chosen)
        rows = [[base[k] * rng.uniform(0.9, 1.1) for k in changed] for _ in range(5)]
        views = [points.point(row) for row in rows]
        matrix = parameter_matrix(model, model.parameters(case_u), recomputed_entries(model, case_u, set(points.sections)), views)
        for view, row in zip(views, matrix):
            np.testing.assert_array_equal(row, model.parameters(points.scenario(view)), err_msg=str(chosen))


def test_a_view_runs_the_scenarios_descriptors_on_its_own_sections(case_u):
    # Properties, methods, cached properties and static methods of the scenario class must see the
    # view's changed sections (a fallback to the base would be a silent wrong answer), and a
    # recording view must note the sections they read.
    import functools

    from launchopt.studies.points import View, reads

    class Probe(type(case_u)):
        @property
        def wind_by_property(self):
            return self.wind.speed

        def wind_by_method(self):
            return self.wind.speed

        @functools.cached_property
        def wind_cached(self):
            return self.wind.speed

        @staticmethod
        def twice(value):
            return 2.0 * value

    base = Probe(**{f.name: getattr(case_u, f.name) for f in dataclasses.fields(case_u)})
    view = View(base, {"wind": dataclasses.replace(case_u.wind, speed=9.0)})
    assert (view.wind_by_property, view.wind_by_method(), view.wind_cached, view.twice(view.wind.speed)) == (9.0, 9.0, 9.0, 18.0)
    assert base.wind_cached == case_u.wind.speed  # the base's own cache untouched
    assert "wind" in reads(lambda s: s.wind_cached, base)


def test_initial_state_of_many_winds_equals_one_by_one(case_u):
    from launchopt.model import build_model, model_options

    model = build_model(model_options(case_u))
    winds = np.array([0.0, 3.5, 5.66])
    many = model.initial_state(case_u.launch, winds)
    assert many.shape == (3, model.n_states)
    for row, wind in zip(many, winds):
        np.testing.assert_array_equal(row, model.initial_state(case_u.launch, float(wind)))


def test_simulate_many_against_cvodes_within_the_stated_error(case_u):
    """RK4 at the scenario's 0.1 s step against cvodes (rtol = atol = 1e-9).

    The flight up to the first touchdown agrees to about 1e-6 (height, time, distance
    and, with after_contact: stop, the touchdown speed). After a touchdown with after_contact:
    continue the fixed step crosses the stiff penalty ground model and differs more (0.17 m/s in
    the touchdown speed, decimetres in the bounce), so only the first contact is compared there.
    """
    scenario = _scenario(case_u, AfterContact.STOP)
    overrides = {"wind.speed": WIND, "balloon.inert_mass": MASS}
    fast, reference = simulate_many(scenario, overrides), simulate_many(scenario, overrides, method="cvodes")
    assert list(fast["status"]) == list(reference["status"])
    assert list(fast["event_ground_contact"]) == list(reference["event_ground_contact"])
    assert fast["event_ground_contact"].any()
    tolerance = {"max_height_m": 1e-5, "time_of_max_height_s": 1e-5, "ground_contact_time_s": 1e-5, "ground_contact_distance_m": 1e-5,
                 "ground_contact_vertical_speed_m_s": 1e-5, "final_distance_m": 1e-5, "final_height_m": 1e-5}
    for name, atol in tolerance.items():
        np.testing.assert_allclose(fast[name], reference[name], rtol=0, atol=atol, equal_nan=True, err_msg=name)


def test_scalar_overrides_apply_to_every_point(case_u):
    columns = simulate_many(case_u, {"wind.speed": [4.0, 6.0], "balloon.inert_mass": 780.0})
    assert list(columns["balloon.inert_mass"]) == [780.0, 780.0] and columns["success"].all()
    assert columns["max_height_m"][1] > columns["max_height_m"][0]  # more wind, more aerodynamic lift


@pytest.mark.parametrize(
    "key, text",
    [
        ("wind.sped", "did you mean 'wind.speed'"),
        ("simulation.step", "changes the model or its grid"),
        ("wind.profile", "changes the model or its grid"),
        ("burners.count", "changes the model or its grid"),
        ("site.pressure_altitude", "give site.pressure"),
        ("wind.gradient", "only used by the linear profile"),
    ],
)
def test_keys_that_cannot_be_batched_are_refused(case_u, key, text):
    with pytest.raises(ScenarioError, match=text):
        simulate_many(case_u, {key: [1.0]})


def test_unequal_lengths_are_refused(case_u):
    with pytest.raises(ScenarioError, match="expected 3 values"):
        simulate_many(case_u, {"wind.speed": [1.0, 2.0, 3.0], "balloon.inert_mass": [700.0, 800.0]})


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_point_with_non_finite_samples_is_reported_and_its_neighbours_are_not_touched(case_u, monkeypatch, bad):
    # The batch's finiteness test is a sum over each point's samples: NaN or an infinity in any one
    # sample must flag that point (status non_finite, success False) and leave the others as they were.
    from launchopt.studies import batch

    # All three lift off (so the batch holds all three); the first and the last touch down, so the
    # contact bookkeeping runs beside the non-finite point.
    overrides = {"balloon.inert_mass": [820.0, 800.0, 860.0]}
    clean = simulate_many(_scenario(case_u, AfterContact.STOP), overrides)
    assert list(clean["status"]) == ["ground_contact", "completed", "ground_contact"]
    original = batch._integrate

    def poisoned(*args, **kwargs):
        states = original(*args, **kwargs)
        states[1, 3, 200] = bad  # point 1, vertical speed, sample 200
        return states

    monkeypatch.setattr(batch, "_integrate", poisoned)
    columns = simulate_many(_scenario(case_u, AfterContact.STOP), overrides)
    assert list(columns["status"]) == [clean["status"][0], "non_finite", clean["status"][2]]
    assert not columns["success"][1] and "non-finite" in columns["message"][1]
    for name in ("max_height_m", "final_distance_m", "final_time_s", "ground_contact_time_s", "ground_contact_vertical_speed_m_s"):
        np.testing.assert_array_equal(columns[name][[0, 2]], clean[name][[0, 2]])


def test_pipelined_batches_give_the_columns_of_one_batch(case_u):
    # Batches are integrated in a background thread while the next is built and the one before is
    # summarised: with invalid and grounded points spread over batch boundaries, batches of 2 and
    # 3 (partial packs too) must give exactly the columns of one batch holding every point.
    scenario = _scenario(case_u, AfterContact.STOP)
    overrides = {"wind.speed": WIND, "balloon.inert_mass": MASS}
    whole = simulate_many(scenario, overrides, batch_size=len(WIND))
    for size in (2, 3):
        parts = simulate_many(scenario, overrides, batch_size=size)
        for name, column in whole.items():
            if column.dtype.kind == "f":
                np.testing.assert_array_equal(parts[name], column, err_msg=f"{name}, batches of {size}")
            else:
                assert list(parts[name]) == list(column), (name, size)


def test_a_failure_in_the_background_integration_is_raised_not_lost(case_u, monkeypatch):
    from launchopt.studies import batch

    def broken(*args, **kwargs):
        raise RuntimeError("integration failed")

    monkeypatch.setattr(batch, "_integrate", broken)
    with pytest.raises(RuntimeError, match="integration failed"):
        simulate_many(case_u, {"wind.speed": WIND, "balloon.inert_mass": MASS}, batch_size=3)
