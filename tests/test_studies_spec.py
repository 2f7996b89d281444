"""Study files: grid expansion order and units, Monte Carlo sampling, and the errors of a bad study block."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from launchopt.errors import ScenarioError
from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies import StudyKind, load_study, study_from_dict
from launchopt.studies.keys import base_in_si

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0  # [m/s], exact by definition


@pytest.fixture()
def base(case_u_path):
    return read_yaml(case_u_path)


def _study(base, block):
    return study_from_dict({**copy.deepcopy(base), "study": block}, source="test.yaml")


def test_grid_is_the_cartesian_product_last_key_fastest_in_si(base):
    study = _study(base, {"grid": {"wind.speed": ["0 kn", "8 kn", 5.0], "balloon.inert_mass": {"start": "700 kg", "stop": "1 t", "num": 4}}})
    assert study.kind is StudyKind.GRID and study.shape == (3, 4) and len(study) == 12
    speeds = [p["wind.speed"] for p in study.points]
    masses = [p["balloon.inert_mass"] for p in study.points]
    assert speeds == [0.0] * 4 + [pytest.approx(8 * KNOT)] * 4 + [5.0] * 4  # a plain number is SI
    assert masses == [700.0, 800.0, 900.0, 1000.0] * 3
    assert study.display_units == {"wind.speed": "kn", "balloon.inert_mass": "kg"}


def test_each_point_sets_its_keys_and_builds_like_a_file(base):
    study = _study(base, {"grid": {"launch.envelope_temperature": ["100 degC", "110 degC"], "wind.profile": ["uniform"]}})
    scenario = scenario_from_dict(study.scenario_data(1))
    assert scenario.launch.envelope_temperature == pytest.approx(383.15)
    assert study.base["wind"]["speed"] == "11 kn"  # the base is not modified
    # the SI copy of the base that workers use builds the same scenario, bit for bit
    assert scenario_from_dict(base_in_si(base)) == scenario_from_dict(base)


@pytest.mark.parametrize(
    "key, hint",
    [("wind.sped", "did you mean 'wind.speed'"), ("balloon.inert_mas", "did you mean 'balloon.inert_mass'"), ("baloon.inert_mass", "did you mean 'balloon.inert_mass'"), ("speed", "did you mean 'wind.speed'")],
)
def test_unknown_dotted_key_is_named_with_a_suggestion(base, key, hint):
    with pytest.raises(ScenarioError) as info:
        _study(base, {"grid": {key: [1.0, 2.0]}})
    assert info.value.key_path == f"study.grid.{key}" and hint in str(info.value) and "test.yaml" in str(info.value)


@pytest.mark.parametrize(
    "grid, key_path, text",
    [
        ({"wind.speed": ["3 kg"]}, "study.grid.wind.speed[0]", "a speed"),
        ({"wind.speed": {"start": "0 kn", "stop": "8 kn"}}, "study.grid.wind.speed", "missing num"),
        ({"wind.speed": []}, "study.grid.wind.speed", "non-empty list"),
        ({"burners.schedule": [[]]}, "study.grid.burners.schedule", "cannot be varied"),
        ({"wind.profile": ["gusty"]}, "study.grid.wind.profile[0]", "uniform"),
        ({"wind.profile": {"start": 0, "stop": 1, "num": 2}}, "study.grid.wind.profile", "list of values"),
    ],
)
def test_bad_grid_values_name_the_entry(base, grid, key_path, text):
    with pytest.raises(ScenarioError) as info:
        _study(base, {"grid": grid})
    assert info.value.key_path == key_path and text in str(info.value)


def test_bad_study_blocks(base):
    with pytest.raises(ScenarioError, match="did you mean 'grid'"):
        _study(base, {"gird": {"wind.speed": [1.0]}})
    with pytest.raises(ScenarioError, match="exactly one of 'grid' or 'monte_carlo'"):
        _study(base, {"task": "simulate"})
    with pytest.raises(ScenarioError, match="unknown task 'simulat'; did you mean 'simulate'"):
        _study(base, {"task": "simulat", "grid": {"wind.speed": [1.0]}})
    with pytest.raises(ScenarioError, match="unknown option 'methd'"):
        _study(base, {"options": {"methd": "rk4"}, "grid": {"wind.speed": [1.0]}})
    with pytest.raises(ScenarioError, match="a scenario with a 'study:' block"):
        study_from_dict(base)
    broken = copy.deepcopy(base)
    del broken["balloon"]["inert_mass"]  # the base must be a valid scenario by itself
    with pytest.raises(ScenarioError, match="inert_mass"):
        _study(broken, {"grid": {"wind.speed": [1.0]}})


@pytest.mark.parametrize("task", ["min_launch_temperature", "min_fuel"])
def test_optimisation_tasks_are_registered(base, task):
    base = copy.deepcopy(base)
    if task == "min_fuel":  # min_fuel needs burners that heat the envelope
        base.update(thermal={"model": "open_envelope"}, burners={"count": 2})
    study = _study(base, {"task": task, "grid": {"wind.speed": [1.0]}})
    assert study.task.name == task and study.task.available


MONTE_CARLO = {
    "samples": 50,
    "seed": 7,
    "distributions": {
        "balloon.lift_coefficient": {"uniform": [0.2, 0.3]},
        "balloon.drag_coefficient_lateral": {"triangular": [0.56, 0.7, 0.84]},
        "launch.envelope_temperature": {"normal": ["108 degC", "2 K"]},
    },
}


def test_monte_carlo_is_reproducible_and_follows_the_distributions(base):
    first, again = _study(base, {"monte_carlo": MONTE_CARLO}), _study(base, {"monte_carlo": MONTE_CARLO})
    assert first.points == again.points and first.fingerprint() == again.fingerprint()
    other = _study(base, {"monte_carlo": {**MONTE_CARLO, "seed": 8}})
    assert other.points != first.points and other.fingerprint() != first.fingerprint()
    assert first.kind is StudyKind.MONTE_CARLO and len(first) == 50 and first.event == "ground_contact"
    # numpy's Generator, seeded, drawing the keys in the file's order
    rng = np.random.default_rng(7)
    expected_lift = rng.uniform(0.2, 0.3, 50)
    assert [p["balloon.lift_coefficient"] for p in first.points] == list(expected_lift)
    drag = np.array([p["balloon.drag_coefficient_lateral"] for p in first.points])
    assert drag.min() >= 0.56 and drag.max() <= 0.84
    temperature = np.array([p["launch.envelope_temperature"] for p in first.points])
    assert temperature.mean() == pytest.approx(381.15, abs=1.5) and 1.0 < temperature.std() < 3.0  # in K, from degC


@pytest.mark.parametrize(
    "change, key_path, text",
    [
        ({"seed": None}, "study.monte_carlo.seed", "missing required key 'seed'"),
        ({"samples": 0}, "study.monte_carlo.samples", "whole number"),
        ({"event": "obstacle_hit"}, "study.monte_carlo.event", "valid events: ground_contact, obstacle_struck"),
        ({"confidence": 95}, "study.monte_carlo.confidence", "(0, 1)"),
        ({"distributions": {"balloon.lift_coefficient": {"unifrom": [0.2, 0.3]}}}, "study.monte_carlo.distributions.balloon.lift_coefficient", "did you mean 'uniform'"),
        ({"distributions": {"balloon.lift_coefficient": {"uniform": [0.3, 0.2]}}}, "study.monte_carlo.distributions.balloon.lift_coefficient.uniform", "low < high"),
        # A spread "2 degC" is 2 K (issue 18); another temperature scale is refused.
        ({"distributions": {"launch.envelope_temperature": {"normal": ["108 degC", "2 degRe"]}}}, "study.monte_carlo.distributions.launch.envelope_temperature.normal[1]", "not accepted"),
        ({"distributions": {"wind.profil": {"uniform": [0, 1]}}}, "study.monte_carlo.distributions.wind.profil", "did you mean 'wind.profile'"),
    ],
)
def test_bad_monte_carlo_blocks(base, change, key_path, text):
    block = {**MONTE_CARLO, **change}
    block = {k: v for k, v in block.items() if v is not None}
    with pytest.raises(ScenarioError) as info:
        _study(base, {"monte_carlo": block})
    assert info.value.key_path == key_path and text in str(info.value)


@pytest.mark.parametrize("name", ["study_wind_sweep.yaml", "study_monte_carlo.yaml"])
def test_example_study_files_load(name):
    study = load_study(ROOT / "problems" / name)
    assert len(study) in (119, 400) and study.task.name == "simulate"


def test_min_fuel_study_without_burners_is_refused_at_load(base):
    # Every point would fail the same way: one clear error naming the key, not N failed rows.
    with pytest.raises(ScenarioError) as info:
        _study(base, {"task": "min_fuel", "grid": {"wind.speed": [1.0, 2.0]}})
    assert info.value.key_path == "thermal.model" and "open_envelope" in str(info.value)
