"""optimize.horizon: auto — the flight lasts until the last obstacle is passed.

Reference: an independent bisection over the release temperature on the
paper's equations written again in numpy (tests/reference_model.py) and
integrated by SciPy's DOP853 with two terminal events, the ground (z = 0
falling) and the line (x = its distance): tests/reference_flight.py. A release temperature is feasible
when the line comes first and the balloon is at least height + margin
there. Nothing of launchopt is used but the scenario's numbers.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.obstacles import Obstacle
from reference_flight import flight_until

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0


def _scenario(wind: float, distance: float = 150.0, height: float = 15.0, obstacles=None):
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    line = dataclasses.replace(base.obstacles[0], distance=distance, height=height)
    return dataclasses.replace(base, wind=dataclasses.replace(base.wind, speed=wind), obstacles=obstacles or (line,))


def _reference_feasible(scenario, temperature: float, cap: float) -> bool:
    """Feasible: no ground contact before the last obstacle is passed, and height + margin over every span."""
    flight = flight_until(scenario, temperature, max(o.far_edge for o in scenario.obstacles), cap)
    if flight is None:
        return False
    x, z = flight
    for obstacle in scenario.obstacles:
        required = obstacle.height + scenario.clearance.margin
        over = (x >= obstacle.distance) & (x <= obstacle.far_edge)
        edges = np.interp([obstacle.distance, obstacle.far_edge], x, z)
        if min(np.min(z[over], initial=np.inf), *edges) < required:
            return False
    return True


def _bisection(scenario, cap: float = 600.0) -> float:
    low, high = scenario.site.temperature + 1.0, 393.15
    assert not _reference_feasible(scenario, low, cap) and _reference_feasible(scenario, high, cap)
    while high - low > 1e-4:
        mid = 0.5 * (low + high)
        if _reference_feasible(scenario, mid, cap):
            high = mid
        else:
            low = mid
    return high


@pytest.mark.parametrize("wind_kn, distance", [(2.0, 150.0), (3.0, 150.0), (6.0, 300.0)])
def test_auto_horizon_matches_an_independent_bisection(wind_kn, distance):
    scenario = _scenario(wind_kn * KNOT, distance)
    settings = dataclasses.replace(scenario.optimize, horizon="auto")
    result = launchopt.optimize(dataclasses.replace(scenario, optimize=settings))
    expected = _bisection(scenario)
    assert result.success, result.message
    # 0.1 K is the bound; collocation at 1-s intervals and the bisection's 1e-4 K give ~1e-3 K.
    assert result.launch_temperature == pytest.approx(expected, abs=0.1)
    crossing = result.verification.check("powerline")
    assert crossing.achieved >= crossing.required - 0.01


@pytest.mark.parametrize("wind_kn, obstacles", [
    (2.5, (Obstacle("trees", 120.0, 40.0, 12.0),)),
    (3.0, (Obstacle("hedge", 60.0, 0.0, 4.0), Obstacle("line", 200.0, 0.0, 15.0))),
    (1.5, (Obstacle("trees", 100.0, 30.0, 10.0),)),
], ids=["wide trees 2.5 kn", "hedge and line 3 kn", "wide trees 1.5 kn"])
def test_auto_horizon_over_wide_and_several_obstacles(wind_kn, obstacles):
    # Measured: each within 1e-4 K of the bisection; 0.1 K is the bound.
    scenario = _scenario(wind_kn * KNOT, obstacles=obstacles)
    result = launchopt.optimize(dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, horizon="auto")))
    assert result.success, result.message
    assert result.launch_temperature == pytest.approx(_bisection(scenario), abs=0.1)


def test_the_line_is_reached_late_at_low_wind():
    # The case the fixed 60-s horizon got wrong: at 2 kn the line at 150 m is reached after ~100 s.
    scenario = _scenario(2.0 * KNOT)
    result = launchopt.optimize(dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, horizon="auto")))
    assert result.collocation.t[-1] > 100.0


# -- what is not reached ------------------------------------------------------------------
def _eq11(scenario) -> float:
    """Eq. (11) by hand: p V / (R T_g) = p V / (R T_a) - m_B  ->  T_g = 1 / (1 / T_a - m_B R / (p V))."""
    b, site = scenario.balloon, scenario.site
    return 1.0 / (1.0 / site.temperature - b.inert_mass * site.gas_constant / (site.pressure * b.envelope_volume))


def test_calm_is_not_reached_with_eq11_as_the_ground_only_answer(tmp_path, capsys):
    from launchopt.cli import main

    path = tmp_path / "calm.yaml"
    text = (ROOT / "problems" / "powerline_min_temperature.yaml").read_text().replace("speed: 11 kn", "speed: 0 kn")
    path.write_text(text)
    assert main(["optimize", str(path), "--out", str(tmp_path / "out"), "--no-plots"]) == 1  # not_reached: exit 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "not reached within 600 s" in captured.out
    summary = __import__("json").loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "not_reached" and not summary["success"]
    assert summary["obstacles"][0]["achieved_m"] is None
    # In calm there is no aerodynamic lift: keeping off the ground needs exactly the static balance,
    # Eq. (11) (0.02 K: the paper's precision; the NLP lands within 1e-4 K of it).
    assert summary["min_launch_temperature_K"] == pytest.approx(_eq11(launchopt.load_scenario(path)), abs=0.02)


def test_fixed_horizon_short_of_the_line_is_not_reached():
    # Was: Ipopt "succeeded" at the ground-limited 380.844 K, ignoring the line, and the printer crashed.
    scenario = _scenario(6.0 * KNOT)
    result = launchopt.optimize(dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, horizon=60.0)))
    assert result.status.value == "not_reached" and not result.success
    assert "lengthen optimize.horizon" in result.message


def test_simulate_auto_duration_ends_past_the_last_obstacle_or_is_not_reached():
    scenario = _scenario(11.0 * KNOT)
    auto = dataclasses.replace(scenario, simulation=dataclasses.replace(scenario.simulation, duration=600.0, auto=True, tail=5.0))
    run = launchopt.simulate(auto)
    crossing = float(np.interp(150.0, run.x, run.t))
    # The flight ends at the first 0.1-s sample at or after passing + tail.
    assert run.x[-1] > 150.0 and crossing + 5.0 <= run.t[-1] < crossing + 5.0 + 0.1 + 1e-9
    assert run.status.value in ("completed", "ground_contact")
    calm = dataclasses.replace(auto, wind=dataclasses.replace(auto.wind, speed=0.0),
                               launch=dataclasses.replace(auto.launch, envelope_temperature=_eq11(auto) + 2.0))
    run = launchopt.simulate(calm)
    assert run.status.value == "not_reached" and run.t[-1] == pytest.approx(600.0)


def test_the_ground_is_judged_up_to_the_flights_end_not_the_sample_after():
    # A flight coming down through its end (auto horizon): z = 1 - 2 t (m), sampled every 0.01 s past an end at
    # t = 0.4975 s, where it is 0.005 m up; the sample after (0.50 s) is at 0.0 m, the one beyond at -0.02 m.
    # Judged up to the end (its state there interpolated, linear here exactly), the lowest height while coming down
    # is z(0.4975) = 0.005 m; judged on every sample, -0.02 m, a violation beyond the 1-cm tolerance.
    from launchopt.obstacles import ClearanceRequirement
    from launchopt.ocp.verify import check_flight

    t = 0.01 * np.arange(52)
    z, vz = 1.0 - 2.0 * t, np.full(t.size, -2.0)
    states = np.column_stack([10.0 * t, np.zeros_like(t), z, vz, np.full_like(t, 370.0)])
    names = ("x", "u", "z", "vz", "Tg")
    judged = check_flight(t, states, names, ClearanceRequirement(), 393.15, end_time=0.4975)
    assert judged.clears and judged.checks[0].achieved == pytest.approx(0.005, abs=1e-12)
    assert not check_flight(t, states, names, ClearanceRequirement(), 393.15).clears


def test_a_flight_coming_down_at_its_end_has_an_answer_that_does_not_move_with_the_step():
    # The powerline launch with a cooling envelope and a 24.9-s tail comes down onto the ground at its very end:
    # the ground margin is the height at the end. Each flight ends exactly at the crossing plus the tail (not at
    # the sample after it, which made the answer depend on the step by 2e-3 to 1e-2 K at 0.2 s). References: the
    # shooting at a 16-times finer step (RK4: its error 65536 times smaller), and the NLP path (collocation,
    # its own horizon), within 1e-3 K; the reported error is the distance to the fine answer within the brackets.
    from launchopt import optimize
    from launchopt.scenario import read_yaml, scenario_from_dict
    from launchopt.studies import shooting

    data = read_yaml(ROOT / "problems" / "powerline_min_temperature.yaml")
    data["thermal"] = {"model": "open_envelope", "heat_loss_coefficient": "9 W/(m^2*K)"}
    data["optimize"]["tail"] = "24.9 s"
    scenario = scenario_from_dict(data)
    (shot,) = shooting.solve([scenario])
    assert shot.status.value == "success" and shot.extras["step_s"] == shooting.STEP
    assert shot.verification.tightest.name == "ground"
    fine = shooting._solve_points([shooting._prepare(scenario)], False, shooting.STEP / 16)[0]
    assert shot.launch_temperature == pytest.approx(fine.temperature, abs=2 * shooting.TOLERANCE)
    assert shot.extras["temperature_error_K"] <= shooting.TOLERANCE
    assert shot.launch_temperature == pytest.approx(optimize(scenario).launch_temperature, abs=1e-3)
