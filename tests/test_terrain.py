"""Rising terrain (``type: terrain``): the obstacle protocol's second type, against an independent bisection.

Reference: a bisection over the release temperature on the paper's equations written again in
numpy (tests/reference_model.py), integrated by SciPy's DOP853 with two terminal events, the
ground (z = 0 falling) and the terrain's last point (x = its distance): tests/reference_flight.py. A release temperature is
feasible when the last point comes first and the balloon is at least h(x) + margin over the whole
span, h linear between the points, checked on 100,001 dense-output samples and at every point.
Nothing of launchopt is used but the scenario's numbers (the pattern of tests/test_horizon_auto.py).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.errors import ParameterError
from launchopt.obstacles import ClearanceRequirement, Obstacle, Terrain
from reference_flight import flight_until

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "problems" / "terrain_ridge_min_temperature.yaml"
KNOT = 1852.0 / 3600.0
#: Tangent from below to the 3-kn flight released at 384.5 K where it still curves upward (x = 20 m),
#: 2 m (the margin) down: the requirement touches the optimum inside the segment, not at a point.
SLOPE = Terrain("slope", (8.0, 32.0), (2.8, 19.2))
RIDGE = Terrain("ridge", (40.0, 140.0, 145.0, 190.0), (0.0, 6.0, 16.0, 16.0))  # the example's field, crest and trees


def _scenario(wind: float, terrain: Terrain):
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    return dataclasses.replace(base, wind=dataclasses.replace(base.wind, speed=wind), obstacles=(terrain,))


def _reference_feasible(scenario, temperature: float) -> bool:
    (terrain,) = scenario.obstacles
    distances, heights = np.array(terrain.distances), np.array(terrain.heights)
    flight = flight_until(scenario, temperature, distances[-1])
    if flight is None:
        return False
    x, z = flight
    margin = scenario.clearance.margin
    over = (x >= distances[0]) & (x <= distances[-1])
    slack = z[over] - np.interp(x[over], distances, heights) - margin
    at_points = np.interp(distances, x, z) - heights - margin
    return bool(min(np.min(slack, initial=np.inf), np.min(at_points)) >= 0.0)


def _bisection(scenario) -> float:
    low, high = scenario.site.temperature + 1.0, 393.15
    assert not _reference_feasible(scenario, low) and _reference_feasible(scenario, high)
    while high - low > 1e-4:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if _reference_feasible(scenario, mid) else (mid, high)
    return high


@pytest.mark.parametrize("wind_kn, terrain", [(3.0, SLOPE), (11.0, RIDGE), (8.0, RIDGE)], ids=["slope 3 kn", "ridge 11 kn", "ridge 8 kn"])
def test_terrain_matches_an_independent_bisection(wind_kn, terrain):
    scenario = _scenario(wind_kn * KNOT, terrain)
    result = launchopt.optimize(scenario)  # horizon: auto, until the last point is passed
    assert result.success, result.message
    # 0.1 K is the bound (measured: each within 1e-4 K, the bisection's own bracket).
    assert result.launch_temperature == pytest.approx(_bisection(scenario), abs=0.1)
    check = result.verification.check(terrain.name)
    assert check.achieved >= check.required - 0.01 and check.achieved == pytest.approx(check.required, abs=0.01)  # active
    # The flight lasts until the last point is passed (tail 0 s, at least the 1-ms shortest phase): the
    # last phase boundary sits on it, the flight ends a few millimetres on.
    collocation = result.collocation
    k = int(np.argmin(np.abs(collocation.t - collocation.phase_boundaries[-1])))
    assert collocation.state("x")[k] == pytest.approx(terrain.far_edge, abs=1e-9)
    assert 0.0 < collocation.state("x")[-1] - terrain.far_edge < 0.01


def test_the_requirement_holds_between_the_points():
    # Between two points the requirement is linear in x, a linear constraint on every node and collocation
    # point of the phase: here the optimum touches it inside the segment (at ~19 m of 8-32 m), so points
    # alone would have allowed a cooler, failing release.
    scenario = _scenario(3.0 * KNOT, SLOPE)
    result = launchopt.optimize(scenario)
    assert result.success, result.message
    tightest = SLOPE.clearance(result.verification.x, result.verification.z, 2.0)
    assert 12.0 < tightest.distance < 28.0 and tightest.slack == pytest.approx(0.0, abs=0.01)
    x, z = result.collocation.state("x"), result.collocation.state("z")
    over = (x >= 8.0) & (x <= 32.0)
    assert over.sum() > 20  # nodes and collocation points over the span
    assert np.min(z[over] - np.interp(x[over], SLOPE.distances, SLOPE.heights) - 2.0) >= -1e-5  # Ipopt's bound relaxation
    plan = result.extras["phase_plan"]
    assert [b.edge.value for b in plan.boundaries] == ["near", "far"] and plan.sloped_phases == (1,)


def test_the_example_file_and_its_summary(tmp_path, capsys):
    from launchopt.cli import main

    scenario = launchopt.load_scenario(EXAMPLE)
    (ridge,) = scenario.obstacles
    assert isinstance(ridge, Terrain) and ridge.distances == RIDGE.distances and ridge.heights == RIDGE.heights
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path / "out")]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    (row,) = summary["obstacles"]
    assert row["type"] == "terrain" and row["distances_m"] == list(RIDGE.distances) and row["height_m"] == 16.0
    assert row["achieved_m"] >= row["required_m"] - 0.01
    assert (tmp_path / "out" / "plan_trajectory.png").exists()
    assert "ridge at 40 m: needs" in capsys.readouterr().out


def test_terrain_and_a_line_after_it():
    line = Obstacle("powerline", 230.0, 0.0, 12.0)
    scenario = dataclasses.replace(_scenario(11.0 * KNOT, RIDGE), obstacles=(RIDGE, line))
    result = launchopt.optimize(scenario)
    assert result.success, result.message
    assert [b.edge.value for b in result.extras["phase_plan"].boundaries] == ["near", "break", "break", "far", "line"]
    assert result.verification.check("powerline").achieved >= 14.0 - 0.01


# -- the type itself --------------------------------------------------------------------------
def test_profile_bounds_and_clearance():
    assert RIDGE.distance == 40.0 and RIDGE.far_edge == 190.0 and RIDGE.width == 150.0 and RIDGE.height == 16.0
    assert RIDGE.edges() == RIDGE.distances and RIDGE.edge_heights(2.0) == (2.0, 8.0, 18.0, 18.0)
    bounds = RIDGE.bounds(2.0)
    assert len(bounds) == 3 and bounds[2].flat and bounds[2].intercept == 18.0
    assert bounds[0].at(40.0) == pytest.approx(2.0) and bounds[0].at(140.0) == pytest.approx(8.0)
    assert bounds[1].at(145.0) == pytest.approx(18.0)
    x = np.arange(0.0, 300.0, 7.0)
    z = 0.1 * x + 5.0  # 9 m at 40 m, 19 m at 140 m: tightest at the trees' foot, 19.5 m for 16 + 2
    tightest = RIDGE.clearance(x, z, 2.0)
    assert tightest.distance == pytest.approx(145.0) and tightest.achieved == pytest.approx(19.5) and tightest.required == 18.0
    assert RIDGE.clearance(x[x < 30.0], z[x < 30.0]) is None  # never reaches the span


@pytest.mark.parametrize("fields, field, words", [
    (dict(distances=(10.0,), heights=(0.0,)), "distances", "at least two"),
    (dict(distances=(10.0, 5.0), heights=(0.0, 1.0)), "distances[1]", "increasing"),
    (dict(distances=(10.0, 20.0), heights=(0.0, 1.0, 2.0)), "heights", "one height per distance"),
    (dict(distances=(10.0, 20.0), heights=(0.0, -1.0)), "heights[1]", "-1 m"),
    (dict(distances=(10.0, "20 m"), heights=(0.0, 1.0)), "distances[1]", "number"),
])
def test_terrain_validation(fields, field, words):
    with pytest.raises(ParameterError, match=words) as caught:
        Terrain("t", **fields)
    assert caught.value.field == field


def test_spans_must_not_overlap():
    with pytest.raises(ParameterError, match="disjoint"):
        ClearanceRequirement((RIDGE, Obstacle("mast", 150.0, 0.0, 30.0)))


@pytest.mark.parametrize("entry, key_path, words", [
    ("{name: ridge, type: terrain, distances: [40 m, 20 m], heights: [0 m, 5 m]}", "obstacles[0].distances[1]", "increasing"),
    ("{name: ridge, type: terrain, distances: [40 m, 90 m], heights: [0 m, 5 ft, 2 m]}", "obstacles[0].heights", "one height per distance"),
    ("{name: ridge, type: terrain, distances: [40 m, 90 m], heights: [0 m, 5 kg]}", "obstacles[0].heights[1]", "kg"),
    ("{name: ridge, type: terrain, distances: 40 m, heights: [0 m, 5 m]}", "obstacles[0].distances", "a list of numbers"),
    ("{name: ridge, type: terrain, distances: [40 m, 90 m]}", "obstacles[0].heights", "missing required key"),
    ("{name: ridge, type: terrain, distances: [40 m, 90 m], heights: [0 m, 5 m], width: 3 m}", "obstacles[0].width", "unknown key"),
    ("{name: ridge, type: terain, distances: [40 m, 90 m], heights: [0 m, 5 m]}", "obstacles[0].type", "block, terrain"),
])
def test_bad_terrain_in_a_file(tmp_path, entry, key_path, words):
    text = EXAMPLE.read_text()
    start = text.index("  - {name: ridge")
    path = tmp_path / "bad.yaml"
    path.write_text(text[:start] + "  - " + entry + text[text.index("\n", start):])
    with pytest.raises(ScenarioError) as info:
        launchopt.load_scenario(path)
    assert info.value.key_path == key_path and words in str(info.value), str(info.value)


def test_struck_and_not_reached_in_a_study_point():
    from launchopt.studies.tasks import simulate_task

    scenario = dataclasses.replace(_scenario(11.0 * KNOT, RIDGE), optimize=None)
    flight = launchopt.simulate(scenario)
    at_crest = float(np.interp(145.0, flight.x, flight.z))
    for height, struck in ((at_crest - 1.0, False), (at_crest + 1.0, True)):
        terrain = Terrain("ridge", (40.0, 140.0, 145.0), (0.0, 6.0, height))
        summary = simulate_task(dataclasses.replace(scenario, obstacles=(terrain,)), {})["summary"]
        assert summary["obstacle_struck"] is struck
    far = Terrain("far hill", (2000.0, 2500.0), (0.0, 50.0))
    summary = simulate_task(dataclasses.replace(scenario, obstacles=(far,)), {})["summary"]
    assert summary["obstacle_struck"] is None and summary["obstacles_not_reached"] == "far hill"


def test_the_clearance_plot_draws_the_terrain():
    from launchopt.plots import plot_clearance

    scenario = dataclasses.replace(_scenario(11.0 * KNOT, RIDGE), optimize=None)
    ax = plot_clearance(launchopt.simulate(scenario), (RIDGE,), 2.0)
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert any(list(line.get_xdata()) == list(RIDGE.distances) and list(line.get_ydata()) == [2.0, 8.0, 18.0, 18.0] for line in dashed)
    assert ax.collections  # the terrain, filled to the ground
