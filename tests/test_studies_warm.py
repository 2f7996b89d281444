"""Warm-started NLP studies (``study.warm_start``): the same answers as cold ones, and the record of where each started.

Reference: the same study solved cold (``warm_start: false``), every point from its own
diagnosis flight. Ipopt stops at tol 1e-9 on the scaled objective (the fuel over its scale,
~0.1-1 kg), so two starts agree to ~1e-9 kg; measured: within 8e-12 kg on 30 points of
problems/powerline_min_fuel.yaml. We assert 1e-7 kg.
"""

from __future__ import annotations

import copy
import csv
import math
from pathlib import Path

import pytest

from launchopt.errors import ScenarioError
from launchopt.scenario import read_yaml
from launchopt.studies import ProcessExecutor, run_study, study_from_dict

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
FUEL_TOLERANCE = 1e-7  # [kg] (module docstring)
GRID = {"wind.speed": ["10 kn", "11 kn", "12 kn"], "balloon.inert_mass": ["800 kg", "820 kg"]}


@pytest.fixture(scope="module")
def fuel_base():
    data = read_yaml(PROBLEMS / "powerline_min_fuel.yaml")
    data["optimize"]["intervals"] = 40  # a small NLP: the test is about the starts
    return data


def _study(base, **block):
    return study_from_dict({**copy.deepcopy(base), "study": {"task": "min_fuel", "grid": GRID, **block}}, source="study.yaml")


def _rows(directory):
    with open(directory / "results.csv", newline="") as handle:
        return sorted(csv.DictReader(handle), key=lambda row: int(row["index"]))


@pytest.fixture(scope="module")
def cold_rows(fuel_base, tmp_path_factory):
    out = tmp_path_factory.mktemp("cold") / "out"
    run_study(_study(fuel_base, warm_start=False), out, workers=1, progress=False, figures=False)
    return _rows(out)


def _nearest_before(points, index, spans):
    """Brute force: the earlier point nearest to ``index`` (distance relative to each key's span; ties to the later)."""
    def distance(a, b):
        return math.sqrt(sum(((a[k] - b[k]) / spans[k]) ** 2 for k in spans))
    best = min(range(index), key=lambda j: (distance(points[j], points[index]), -j))
    return best


def test_warm_and_cold_studies_give_the_same_fuel(fuel_base, cold_rows, tmp_path):
    study = _study(fuel_base)
    assert study.warm_start is True  # min_fuel's default
    run_study(study, tmp_path / "out", workers=1, progress=False, figures=False)
    rows = _rows(tmp_path / "out")
    assert [r["status"] for r in rows] == [r["status"] for r in cold_rows] == ["success"] * 6
    for warm, cold in zip(rows, cold_rows):
        assert float(warm["fuel_kg"]) == pytest.approx(float(cold["fuel_kg"]), abs=FUEL_TOLERANCE)
        assert float(warm["fuel_kg"]) > 0.01  # every point burns: the starts matter
    spans = {k: max(p[k] for p in study.points) - min(p[k] for p in study.points) for k in GRID}
    assert rows[0]["warm_start_from"] == ""  # nothing solved before it
    for index in range(1, 6):
        assert int(rows[index]["warm_start_from"]) == _nearest_before(study.points, index, spans)
    assert all(r["warm_start_retried"] == "False" for r in rows)
    assert "warm_start_from" not in cold_rows[0]  # a cold study has no such column
    assert all(int(r["iterations"]) > 0 for r in rows)


def test_workers_warm_start_within_their_own_process(fuel_base, cold_rows, tmp_path):
    # Two processes, chunks of two points: each point starts from one solved in its own process
    # (its chunk's first from an earlier chunk of that process, or cold), and gives the cold answer.
    run_study(_study(fuel_base), tmp_path / "out", executor=ProcessExecutor(2), chunk_size=2, progress=False, figures=False)
    rows = _rows(tmp_path / "out")
    assert [r["status"] for r in rows] == ["success"] * 6
    for warm, cold in zip(rows, cold_rows):
        assert float(warm["fuel_kg"]) == pytest.approx(float(cold["fuel_kg"]), abs=FUEL_TOLERANCE)
    assert rows[0]["warm_start_from"] == "" and rows[1]["warm_start_from"] == "0"  # the first chunk, in whichever process
    assert sum(r["warm_start_from"] == "" for r in rows) <= 2  # at most one cold point a process


def test_warm_start_is_a_flag_of_nlp_studies(fuel_base):
    with pytest.raises(ScenarioError, match="study.warm_start.*expected true or false, got 'yes'"):
        _study(fuel_base, warm_start="yes")
    assert _study(fuel_base, warm_start=False).warm_start is False
    data = read_yaml(PROBLEMS / "study_launch_envelope.yaml")  # solved by shooting (auto)
    envelope = study_from_dict(data, source="envelope.yaml")
    assert envelope.solver.value == "shooting" and envelope.warm_start is None
    data["study"]["warm_start"] = True
    with pytest.raises(ScenarioError, match="study.warm_start.*solved by shooting"):
        study_from_dict(data, source="envelope.yaml")
    data["study"]["solver"] = "nlp"
    assert study_from_dict(data, source="envelope.yaml").warm_start is True
    del data["study"]["warm_start"]
    assert study_from_dict(data, source="envelope.yaml").warm_start is False  # min_launch_temperature's default


def test_a_robust_study_solves_every_point_cold():
    data = read_yaml(PROBLEMS / "powerline_robust_temperature.yaml")
    data["study"] = {"task": "min_launch_temperature", "grid": {"wind.speed": ["9 kn", "12 kn"]}}
    assert study_from_dict(copy.deepcopy(data), source="robust.yaml").warm_start is None
    data["study"]["warm_start"] = True
    with pytest.raises(ScenarioError, match="optimize.robust solves several flights at once"):
        study_from_dict(data, source="robust.yaml")
