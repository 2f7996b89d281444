"""`launchopt optimize` and `launchopt.optimize`: YAML obstacles and optimize block, exit codes, outputs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.cli import main
from launchopt.optimize import optimize

POWERLINE = Path(__file__).resolve().parents[1] / "problems" / "powerline_min_temperature.yaml"


def test_yaml_obstacles_and_optimize_block_in_si():
    scenario = launchopt.load_scenario(POWERLINE)
    (line,) = scenario.obstacles
    assert (line.name, line.distance, line.width, line.height) == ("powerline", 150.0, 0.0, 15.0)
    assert scenario.optimize.clearance_margin == 2.0
    assert scenario.optimize.max_envelope_temperature == pytest.approx(393.15)
    assert scenario.clearance.required_heights() == (17.0,)


def test_optimize_writes_verified_results_and_exits_0(tmp_path, capsys):
    out = tmp_path / "plan"
    assert main(["optimize", str(POWERLINE), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["verification"]["clears"]
    # The re-simulated clearance is the margin to within the verification tolerance (1 cm).
    (obstacle,) = summary["obstacles"]
    assert obstacle["achieved_m"] >= obstacle["required_m"] - 0.01
    assert (out / "trajectory.csv").exists() and (out / "plan_trajectory.png").exists()
    assert "FEASIBLE" in capsys.readouterr().out


def test_python_api_matches_the_cli_task():
    result = optimize(launchopt.load_scenario(POWERLINE))
    # tests/test_ocp.py checks this optimum against a bisection over the simulator.
    assert result.success and 380.0 < result.objective < 383.81


def test_unclearable_obstacle_exits_1_naming_it(tmp_path, capsys):
    text = POWERLINE.read_text().replace("height: 15 m}", "height: 120 m}").replace("name: powerline", "name: radio mast")
    path = tmp_path / "mast.yaml"
    path.write_text(text)
    assert main(["optimize", str(path), "--out", str(tmp_path / "o")]) == 1
    captured = capsys.readouterr()
    assert "radio mast" in captured.out and "Traceback" not in captured.err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["success"] is False and summary["status"] == "infeasible"


@pytest.mark.parametrize(
    "old, new, key_path, words",
    [
        ("  - {name: powerline, distance: 150 m, width: 0 m, height: 15 m}",
         "  - {name: trees, distance: 150 m, width: 20 m, height: 10 m}\n  - {name: line, distance: 100 m, width: 0 m, height: 15 m}",
         "obstacles", "sorted"),
        ("  - {name: powerline, distance: 150 m, width: 0 m, height: 15 m}",
         "  - {name: trees, distance: 100 m, width: 60 m, height: 10 m}\n  - {name: line, distance: 150 m, width: 0 m, height: 15 m}",
         "obstacles", "disjoint spans"),
        ("height: 15 m}", "height: -15 m}", "obstacles[0].height", "expected"),
        ("width: 0 m,", "widht: 0 m,", "obstacles[0].widht", "did you mean 'width'"),
        ("clearance_margin: 2 m", "clearance_margin: -2 m", "optimize.clearance_margin", "expected a value in"),
        ("task: min_launch_temperature", "task: max_fun", "optimize.task", "min_launch_temperature, min_fuel"),
        ("intervals: 60", "intervals: 6.5", "optimize.intervals", "whole number"),
    ],
    ids=["unsorted", "overlapping", "negative height", "unknown key", "negative margin", "bad task", "fractional intervals"],
)
def test_bad_obstacles_and_settings(tmp_path, old, new, key_path, words):
    text = POWERLINE.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new))
    with pytest.raises(ScenarioError) as info:
        launchopt.load_scenario(path)
    assert info.value.key_path == key_path and words in str(info.value), str(info.value)


def test_an_obstacle_without_width_is_a_line(tmp_path):
    path = tmp_path / "line.yaml"
    path.write_text(POWERLINE.read_text().replace("distance: 150 m, width: 0 m, height: 15 m", "distance: 150 m, height: 15 m"))
    (line,) = launchopt.load_scenario(path).obstacles
    assert line.width == 0.0 and line.is_line
