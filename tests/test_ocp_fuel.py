"""min_fuel and the burner part of min_launch_temperature, against references that are not the OCP.

The balloon is case U (REFERENCE.md) with the open-envelope heat balance: two 3-MW burners
at 80 % efficiency, propane's 46.42 MJ/kg, c_p 1005 J/(kg K) and a still-air loss of
3 W/(m^2 K) over the natural-shape area. These thermal figures of the paper enter only
through the model; nothing below asserts a number derived from them by hand. Released at
110 degC from rest on the ground, reaction delay 1 s, horizon 45 s (the unburnt flight
touches down at 52.7 s). Without a burn the flight is 14.96 m up where it crosses 150 m.

Independent references:

- a brute-force search (``scipy.optimize.brentq``) over the length of one full-power burn
  of both burners from the reaction delay, each flight run by :func:`launchopt.simulate`
  with that burn as its YAML-style schedule (cvodes in segments, 0.005 s steps,
  rtol = atol = 1e-11), for the burn that is exactly 32 m up at the line. The optimum is
  such a burn (heat early lifts longest), so the OCP must come out close to it. It cannot
  quite reach it: q is held over each collocation interval, and the switch-off falls
  inside one, which then burns a fraction (the same heat later). Measured: 0.138035 kg at
  100 intervals, 0.137925 kg at 240, against 0.137905 kg for the single burn (+0.09 % and
  +0.015 %). We assert 0.5 %.
- later single burns, to show that burning at the delay is the best start of the family.
- the hottest flight allowed (full burners from the delay, T_g held at the limit) for the
  least release temperature with burners: 0.5 K below the optimum it must fail.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

import launchopt
from launchopt.obstacles import ClearanceRequirement, Obstacle
from launchopt.ocp import OptimizationStatus, min_fuel, min_launch_temperature
from launchopt.ocp.launch import launch_nlp
from launchopt.ocp.plan import pilot_burns
from launchopt.ocp.schedule import BurnerSchedule, hottest_schedule, simulate_schedule, verify_schedule
from launchopt.params import AfterContact, Burn, Burners

DELAY = 1.0  # [s]
FUEL_AGREEMENT = 5e-3  # relative, OCP vs single-burn brute force (module docstring)


def line(height: float) -> ClearanceRequirement:
    return ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, height),), margin=2.0)


@pytest.fixture(scope="module")
def powerline(burning):
    return min_fuel(burning, line(30.0), reaction_delay=DELAY, intervals=100)


def single_burn_fuel(scenario, start: float, required: float = 32.0) -> float:
    """Least propane of one full-power burn of every burner from ``start`` that is ``required`` m up at 150 m."""
    base = replace(
        scenario,
        simulation=replace(scenario.simulation, step=0.005, rtol=1e-11, atol=1e-11),
        ground=replace(scenario.ground, after_contact=AfterContact.STOP),
    )

    def flight(length):
        burn = Burn(start, start + length, scenario.burners.count)
        return launchopt.simulate(replace(base, burners=replace(base.burners, schedule=(burn,))))

    length = brentq(lambda L: float(np.interp(150.0, flight(L).x, flight(L).z)) - required, 0.01, 5.0, xtol=1e-9)
    trajectory = flight(length)
    assert trajectory.status is launchopt.SimulationStatus.COMPLETED  # and no ground contact on the way
    return float(trajectory.fuel_mass[-1])


def test_no_burn_needed(burning):
    result = min_fuel(burning, line(10.0), reaction_delay=DELAY, intervals=60)
    assert result.success, result.message
    assert result.fuel == pytest.approx(0.0, abs=1e-6)  # [kg]: Ipopt leaves q ~1e-8 on "off"
    assert np.max(result.schedule.fractions) < 1e-4
    assert result.pilot_plan.burns == () and result.pilot_plan.clears
    assert result.verification.check("powerline").achieved == pytest.approx(14.96, abs=0.01)  # the unburnt flight


def test_powerline_optimum_is_verified_and_matches_brute_force(burning, powerline):
    result = powerline
    assert result.success and result.status is OptimizationStatus.SUCCESS, result.message
    verification = result.verification
    assert verification.clears and verification.max_violation <= verification.tolerance
    check = verification.check("powerline")
    assert check.achieved >= 32.0 - verification.tolerance
    assert check.achieved == pytest.approx(32.0, abs=0.01)  # active
    assert result.fuel > 0.05
    # The re-simulated propane is the NLP's (same q, exact integral of it).
    assert result.fuel == pytest.approx(result.objective, rel=1e-6)
    assert np.all(result.schedule.at(np.linspace(0.0, DELAY - 1e-9, 50)) == 0.0)  # nothing during the delay
    best_single = single_burn_fuel(burning, DELAY)
    assert result.fuel == pytest.approx(best_single, rel=FUEL_AGREEMENT)
    assert result.fuel <= best_single * (1.0 + FUEL_AGREEMENT)  # "no worse", to the control grid's resolution
    later = single_burn_fuel(burning, DELAY + 1.0)
    assert later > best_single * 1.02  # measured +4.5 %: starting at the delay is the best single burn
    # Performance goal of the issue (a benchmark, recorded, not a timing): <= 50 iterations at 100 intervals.
    assert result.iterations <= 50


def test_never_exceed_is_respected(burning):
    # Released at 116 degC with a 118 degC limit, an 80-m line: the burner must heat to the limit and
    # hold there (the hottest flight reaches 87.7 m at the line; without burning it is far lower).
    hot = replace(burning, launch=replace(burning.launch, envelope_temperature=389.15))
    result = min_fuel(hot, line(80.0), max_envelope_temperature=391.15, reaction_delay=DELAY, intervals=60)
    assert result.success, result.message
    hottest = result.verification.check("envelope temperature")
    assert hottest.achieved <= 391.15 + result.verification.temperature_tolerance
    assert hottest.achieved > 391.15 - 0.05  # the limit is active
    assert float(np.max(result.trajectory.Tg)) <= 391.15 + 1e-3
    assert result.verification.check("powerline").achieved >= 82.0 - result.verification.tolerance
    plan = result.pilot_plan  # whole-burner pulses overshoot a held limit: a plan that fails must say so
    assert plan.clears or "FAILS where the continuous optimum passes" in plan.message


def test_unclearable_obstacle_is_a_result(burning):
    result = min_fuel(burning, line(300.0), reaction_delay=DELAY, intervals=60)
    assert not result.success and result.status is OptimizationStatus.INFEASIBLE
    assert result.solver_status  # Ipopt's raw status
    assert "powerline at 150 m needs 302.00 m; the best reachable height there is" in result.message
    assert "with full burners from 1 s" in result.message
    assert math.isnan(result.objective) and result.fuel is None and result.pilot_plan is None
    summary = json.loads(json.dumps(result.summary()))
    assert summary["success"] is False and summary["obstacles"][0]["achieved_m"] < 302.0


def test_release_that_does_not_lift_is_infeasible(burning):
    heavy = replace(burning, balloon=replace(burning.balloon, inert_mass=1000.0))
    result = min_fuel(heavy, line(30.0), reaction_delay=DELAY, intervals=60)
    assert result.status is OptimizationStatus.INFEASIBLE and "does not lift off" in result.message


def test_pilot_plan_is_resimulated(powerline):
    plan = powerline.pilot_plan
    assert plan.clears, plan.message
    assert plan.burns and all(b.end - b.start >= plan.min_burn - 1e-9 for b in plan.burns)
    assert plan.burns[0].start >= DELAY
    assert plan.fuel >= powerline.fuel - 1e-6  # never less heat than the optimum
    assert plan.verification.trajectory.fuel_mass[-1] == pytest.approx(plan.fuel, rel=1e-9)
    assert plan.verification.check("powerline").achieved >= 32.0
    summary = json.loads(json.dumps(powerline.summary()))
    assert summary["burn_plan"] == plan.as_dicts() and summary["burn_plan_fuel_kg"] == pytest.approx(plan.fuel)
    assert summary["burn_plan_verification"]["clears"] is True
    assert summary["fuel_kg"] == pytest.approx(powerline.fuel)


def test_grid_refinement(burning, powerline):
    # Measured: 0.138289 kg at 60 intervals, 0.138035 at 100, 0.137955 at 120 (the switch-off
    # falls inside an interval, so the error is first order in the interval length).
    coarse = min_fuel(burning, line(30.0), reaction_delay=DELAY, intervals=60)
    assert coarse.success and powerline.success
    assert coarse.objective == pytest.approx(powerline.objective, rel=1e-2)  # the 1 %
    assert coarse.objective == pytest.approx(powerline.objective, rel=5e-3)


def test_terminal_requirements(burning):
    result = min_fuel(burning, line(30.0), reaction_delay=DELAY, intervals=60, min_final_height=40.0, min_final_climb_rate=0.5)
    assert result.success, result.message
    final = result.trajectory
    assert final.z[-1] >= 40.0 - 0.01 and final.vz[-1] >= 0.5 - 1e-3
    assert result.fuel > min_fuel(burning, line(30.0), reaction_delay=DELAY, intervals=60).fuel


def test_min_launch_temperature_with_burners(burning):
    frozen = min_launch_temperature(burning, line(30.0), intervals=60)  # burners off by default
    result = min_launch_temperature(burning, line(30.0), burners_allowed=True, reaction_delay=DELAY, intervals=60)
    assert frozen.success and result.success, result.message
    assert result.schedule is not None and result.fuel > 0.0
    assert result.objective < frozen.objective - 5.0  # measured 97.64 vs 111.85 degC
    assert result.verification.clears
    # 0.5 K colder, even the hottest flight allowed fails: the optimum is not beaten by more heat.
    colder = replace(burning, launch=replace(burning.launch, envelope_temperature=result.objective - 0.5))
    schedule, _, _ = hottest_schedule(colder, 393.15, DELAY)
    assert not verify_schedule(colder, schedule, line(30.0), 393.15).clears
    assert result.summary()["min_launch_temperature_K"] == pytest.approx(result.objective)


def test_simulate_schedule_matches_simulate(burning):
    # A whole-burner schedule through both paths: launchopt.simulate (YAML-style burns) and the
    # interval-by-interval re-simulation of a q(t).
    burns = (Burn(1.0, 3.0, 2), Burn(10.0, 12.5, 1))
    reference = launchopt.simulate(replace(
        burning, burners=replace(burning.burners, schedule=burns),
        simulation=replace(burning.simulation, step=0.01, rtol=1e-11, atol=1e-11)))
    schedule = BurnerSchedule([0.0, 1.0, 3.0, 10.0, 12.5, 45.0], [0.0, 1.0, 0.0, 0.5, 0.0])
    ours = simulate_schedule(burning, schedule, step=0.01, rtol=1e-11, atol=1e-11)
    for name in ("x", "z", "Tg", "fuel_mass"):
        np.testing.assert_allclose(np.interp(reference.t, ours.t, ours.state(name)), reference.state(name), atol=1e-6)


def test_pilot_burns_lead_the_demand():
    edges = np.linspace(0.0, 45.0, 91)
    q = np.zeros(90)
    q[2:14], q[14], q[20:60] = 1.0, 0.4, 0.1  # a full stretch with a fractional tail, then a trickle
    schedule = BurnerSchedule(edges, q)
    burns = pilot_burns(schedule, 2, min_burn=2.0, resolution=0.1, burners_from=1.0)
    assert burns[0] == Burn(1.0, 7.2, 2)  # the full stretch and its tail: one burn of the same energy
    assert all(b.end - b.start >= 2.0 - 1e-9 for b in burns) and burns[0].start >= 1.0
    assert all(a.end <= b.start for a, b in zip(burns, burns[1:]))
    t = np.linspace(0.0, 45.0, 4501)
    demand = np.interp(t, edges, 2 * schedule.cumulative())
    supplied = sum(b.burners * np.clip(t - b.start, 0.0, b.end - b.start) for b in burns)
    assert np.all(supplied >= demand - 1e-3 - 1e-9)  # burnt at least the optimum's heat, at every instant


def test_sweep_reuses_the_built_solver(burning, powerline):
    before = launch_nlp.cache_info()
    lighter = replace(burning, balloon=replace(burning.balloon, inert_mass=790.0))
    result = min_fuel(lighter, line(30.0), reaction_delay=DELAY, intervals=100)
    after = launch_nlp.cache_info()
    assert after.misses == before.misses and result.build_time < 0.1
    assert result.success and result.fuel < powerline.fuel  # lighter: less propane


def test_bad_inputs_raise(case_u, burning):
    with pytest.raises(launchopt.ParameterError, match="open_envelope"):
        min_fuel(case_u, line(30.0))
    with pytest.raises(launchopt.ParameterError, match="release_temperature"):
        min_fuel(burning, line(30.0), release_temperature=400.0)
    with pytest.raises(launchopt.ParameterError, match="reaction_delay"):
        min_fuel(burning, line(30.0), reaction_delay=45.0)
    no_burners = replace(burning, burners=Burners())
    with pytest.raises(launchopt.ParameterError, match="burners.count"):
        min_fuel(no_burners, line(30.0))
    with pytest.raises(launchopt.ParameterError, match="open_envelope"):
        min_launch_temperature(case_u, line(30.0), burners_allowed=True)
