"""Study tasks beyond simulate: the optimisation tasks per point, and the obstacle_struck event."""

from __future__ import annotations

import copy
import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies import SerialExecutor, run_study, study_from_dict

ENVELOPE = Path(__file__).resolve().parents[1] / "problems" / "study_launch_envelope.yaml"


def rows(directory):
    with open(Path(directory) / "results.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize("solver, tolerance", [("nlp", 1e-6), ("shooting", 1e-3)])
def test_min_launch_temperature_study_matches_optimize_point_by_point(tmp_path, solver, tolerance):
    # nlp: each point is launchopt.optimize itself; shooting: the same answers within 1e-3 K (its
    # bracket closes at 1e-4 K), the same statuses, and the solver column says which.
    data = read_yaml(ENVELOPE)
    data["study"]["grid"] = {"wind.speed": ["8 kn", "12 kn"], "balloon.inert_mass": ["800 kg", "950 kg"]}
    data["study"]["solver"] = solver
    study = study_from_dict(data, source=str(ENVELOPE))
    run_study(study, tmp_path / "out", executor=SerialExecutor(), progress=False, figures=False)
    records = rows(tmp_path / "out")
    inputs = np.array([(float(r["wind.speed"]), float(r["balloon.inert_mass"])) for r in records])
    expected = [(8 * 1852 / 3600, 800.0), (8 * 1852 / 3600, 950.0), (12 * 1852 / 3600, 800.0), (12 * 1852 / 3600, 950.0)]
    np.testing.assert_allclose(inputs, expected, rtol=1e-12)  # input order: the last key varies fastest
    for record in records:
        point = copy.deepcopy(data)
        del point["study"]
        point["wind"]["speed"] = float(record["wind.speed"])
        point["balloon"]["inert_mass"] = float(record["balloon.inert_mass"])
        direct = launchopt.optimize(scenario_from_dict(point))
        assert (record["success"] == "True") == direct.success
        if direct.success:
            assert float(record["min_launch_temperature_K"]) == pytest.approx(direct.objective, abs=tolerance)
        assert record["status"] == direct.status.value and record["solver"] == solver
    # 950 kg cannot clear the line at 120 degC: a record with success False, kept in order.
    assert [r["success"] for r in records] == ["True", "False", "True", "False"]
    assert records[1]["status"] == "infeasible"


def test_obstacle_struck_event(case_u):
    # The frozen case-U flight peaks at 15.96 m near 133 m downwind (tests/test_simulate.py).
    from launchopt.obstacles import Obstacle
    from launchopt.studies.tasks import EVENTS, simulate_task

    trajectory = launchopt.simulate(case_u)
    height_at_140 = float(np.interp(140.0, trajectory.x, trajectory.z))
    for height, struck in ((height_at_140 - 1.0, False), (height_at_140 + 1.0, True)):
        scenario = dataclasses.replace(case_u, obstacles=(Obstacle("line", 140.0, 0.0, height),))
        summary = simulate_task(scenario, {})["summary"]
        assert summary["obstacle_struck"] is struck
        assert EVENTS["obstacle_struck"].test(summary) is struck


def test_an_obstacle_beyond_reach_is_an_unanswered_trial(case_u):
    # 60 s at 11 kn covers ~246 m (tests/test_simulate.py): an obstacle at 1 km is never reached.
    from launchopt.obstacles import Obstacle
    from launchopt.studies.tasks import EVENTS, simulate_task

    scenario = dataclasses.replace(case_u, obstacles=(Obstacle("far wall", 1000.0, 0.0, 50.0),))
    summary = simulate_task(scenario, {})["summary"]
    assert summary["obstacle_struck"] is None and summary["obstacles_not_reached"] == "far wall"
    assert EVENTS["obstacle_struck"].test(summary) is None
