"""min_launch_temperature on case U, against a bisection over the simulator and Eq. (11).

Independent references:

- a bisection over :func:`launchopt.simulate` (cvodes, rtol = atol = 1e-11, 0.02 s samples,
  ``ground.after_contact: stop``) for the lowest envelope temperature whose flight has no
  ground contact within the horizon and, with the powerline, is at least 17 m up where x
  crosses 150 m. That is the NLP's constraint set exactly (z >= 0 after release; z >= 15 m
  + 2 m at the line). It never touches the collocation code.
- the paper's Eq. (11), the static limit: the minimum over a horizon T rises towards it as T
  grows (below it the balloon sinks eventually; the false lift only buys time).

Tolerances: the issue asks for 0.1 K. Measured agreement is 2e-6 K (ground only) and 6e-7 K
(powerline); the bisection itself stops at a 1e-5 K bracket. Heights move by about 30 m per
kelvin at the end of the horizon, so 1e-3 K is ~3 cm: we assert 1e-3 K, 100 times tighter
than asked and still 100 times looser than measured.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import launchopt
from launchopt import analysis
from launchopt.obstacles import ClearanceRequirement, Obstacle
from launchopt.ocp import DEFAULT_IPOPT_OPTIONS, CheckKind, OptimizationStatus, min_launch_temperature, status_from_ipopt
from launchopt.ocp.launch import launch_nlp
from launchopt.params import AfterContact
from launchopt.trajectory import SimulationStatus

AGREEMENT = 1e-3  # [K] OCP optimum vs bisection; see the module docstring
POWERLINE = ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, 15.0),), margin=2.0)


def flies(scenario, temperature: float, line: tuple[float, float] | None = None) -> bool:
    """Simulated flight at ``temperature``: no ground contact, and at least line[1] m up at x = line[0] m."""
    trial = replace(
        scenario,
        launch=replace(scenario.launch, envelope_temperature=temperature),
        simulation=replace(scenario.simulation, step=0.02, rtol=1e-11, atol=1e-11),
        ground=replace(scenario.ground, after_contact=AfterContact.STOP),
    )
    trajectory = launchopt.simulate(trial)
    if trajectory.status is not SimulationStatus.COMPLETED:
        return False
    return line is None or float(np.interp(line[0], trajectory.x, trajectory.z)) >= line[1]


def bisect(predicate, low: float = 370.0, high: float = 393.15, bracket: float = 1e-5) -> float:
    """Lowest temperature where ``predicate`` turns true (it is false at ``low``, true at ``high``)."""
    assert not predicate(low) and predicate(high)
    while high - low > bracket:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if predicate(middle) else (middle, high)
    return 0.5 * (low + high)


@pytest.fixture(scope="module")
def ground_only(case_u):
    return min_launch_temperature(case_u, intervals=40)


@pytest.fixture(scope="module")
def powerline(case_u):
    return min_launch_temperature(case_u, POWERLINE, intervals=40)


def test_ground_only_matches_bisection(case_u, ground_only):
    result = ground_only
    assert result.success and result.status is OptimizationStatus.SUCCESS, result.message
    assert result.solver_status == "Solve_Succeeded"
    assert result.objective == pytest.approx(bisect(lambda t: flies(case_u, t)), abs=AGREEMENT)
    # The flight only has to last the horizon: it comes down exactly at 60 s (the active constraint),
    # which is below Eq. (11)'s static limit (110.66 degC, REFERENCE.md).
    verification = result.verification
    assert verification.clears and verification.max_violation <= verification.tolerance
    assert verification.tightest.kind is CheckKind.GROUND
    assert abs(verification.tightest.achieved) < 0.01  # [m] touches the ground, within the verification tolerance
    # Ipopt relaxes bounds by 1e-8 of the scaled variable (z is scaled by ~160 m): ~2e-6 m.
    assert result.collocation.state("z")[-1] == pytest.approx(0.0, abs=1e-5)
    assert result.objective < 383.81


def test_powerline_is_cleared_by_its_margin(case_u, powerline):
    result = powerline
    assert result.success, result.message
    assert result.objective == pytest.approx(bisect(lambda t: flies(case_u, t, (150.0, 17.0))), abs=AGREEMENT)
    check = result.verification.check("powerline")
    # Re-simulated height over the line: at least 15 m + 2 m margin less the 1 cm tolerance, and the
    # line is the active constraint (its slack ~0; the ground is metres away).
    assert check.achieved >= 17.0 - result.verification.tolerance
    assert check.achieved == pytest.approx(17.0, abs=0.01)
    assert result.verification.tightest.name == "powerline"
    assert result.verification.check("ground").slack > 1.0
    # The phase boundary is the crossing: the NLP's own node sits on the line at the required height.
    crossing = result.collocation.phase_boundaries[0]
    k = int(np.argmin(np.abs(result.collocation.t - crossing)))
    assert result.collocation.state("x")[k] == pytest.approx(150.0, abs=1e-9)  # a fixed variable: exact
    assert result.collocation.state("z")[k] == pytest.approx(17.0, abs=1e-5)  # bound relaxation, as above


def test_wide_obstacle_span_is_verified(case_u):
    trees = ClearanceRequirement((Obstacle("trees", 100.0, 30.0, 12.0),), margin=2.0)
    result = min_launch_temperature(case_u, trees, intervals=40)
    assert result.success, result.message
    check = result.verification.check("trees")
    assert check.achieved == pytest.approx(14.0, abs=0.01)  # active: the least height over 100-130 m
    assert result.verification.tightest.name == "trees"


def test_obstacles_beyond_reach(case_u):
    # x(60 s) is about 247 m: a powerline at 1 km is never reached (no phase, reported as such).
    # An obstacle never reached within the horizon is not shown to be cleared: not a success but
    # not_reached (since 902490f, over a fixed horizon too), with the ground-only answer.
    far = ClearanceRequirement((Obstacle("far line", 1000.0, 0.0, 50.0),), margin=2.0)
    result = min_launch_temperature(case_u, far, intervals=40)
    assert not result.success and result.status is OptimizationStatus.NOT_REACHED and result.intervals == (40,)
    assert "far line" in result.message and "not reached within 60 s" in result.message
    assert result.summary()["obstacles"][0]["achieved_m"] is None
    # Entered but not left by the horizon is not passed either: not_reached, naming its far edge.
    wood = ClearanceRequirement((Obstacle("wood", 200.0, 500.0, 10.0),), margin=2.0)
    result = min_launch_temperature(case_u, wood, intervals=40)
    assert result.status is OptimizationStatus.NOT_REACHED and "wood (ending at 700 m)" in result.message


@pytest.mark.parametrize(
    "clearance, limit, words",
    [
        (ClearanceRequirement((Obstacle("tower", 150.0, 0.0, 120.0),), margin=2.0), None, "tower at 150 m needs 122.00 m"),
        (POWERLINE, 378.0, "powerline at 150 m needs 17.00 m"),  # 104.85 degC cannot reach the line's height
        (ClearanceRequirement(), 375.0, "back on the ground before the 60 s horizon"),
    ],
)
def test_impossible_case_is_a_result(case_u, clearance, limit, words):
    result = min_launch_temperature(case_u, clearance, max_envelope_temperature=limit, intervals=40)
    assert not result.success
    assert result.status is OptimizationStatus.INFEASIBLE
    assert result.solver_status  # Ipopt's raw status is kept
    assert words in result.message  # names the constraint, with its numbers
    assert math.isnan(result.objective) and result.summary()["min_launch_temperature_K"] is None
    assert result.diagnosis is not None and not result.diagnosis.clears


def test_grid_refinement(case_u, powerline):
    # Doubling the intervals moves the optimum by less than 1e-4 K (measured 3e-8 K): order-6
    # Gauss collocation of a smooth flight is converged long before 40 intervals.
    finer = min_launch_temperature(case_u, POWERLINE, intervals=80)
    assert finer.success
    assert finer.objective == pytest.approx(powerline.objective, abs=1e-4)
    radau = min_launch_temperature(case_u, POWERLINE, intervals=40, method="radau")
    assert radau.success and radau.objective == pytest.approx(powerline.objective, abs=1e-4)


def test_fine_grid_solves(case_u):
    # Regression: from ~156 intervals MUMPS's automatic (MC64) scaling of the KKT matrix underflowed
    # (smallest pivot ~1e-300), and 200 intervals stopped with Restoration_Failed after one iteration
    # and minutes of factorisation; see launchopt.ocp.nlp.IPOPT_LINEAR_SOLVER. Measured 15
    # iterations, and 7e-10 K from 50 intervals; the tolerance is test_grid_refinement's.
    coarse = min_launch_temperature(case_u, POWERLINE, intervals=50)
    fine = min_launch_temperature(case_u, POWERLINE, intervals=200)
    assert fine.success and fine.solver_status == "Solve_Succeeded", fine.message
    assert fine.iterations < 50
    assert fine.objective == pytest.approx(coarse.objective, abs=1e-4)


def test_long_horizon_approaches_eq_11(case_u):
    site, balloon = case_u.site, case_u.balloon
    static_limit = analysis.min_safe_envelope_temperature(site.pressure, site.temperature, balloon.envelope_volume, balloon.inert_mass, site.gas_constant)
    optima = []
    for horizon in (60.0, 240.0, 900.0):
        scenario = replace(case_u, simulation=replace(case_u.simulation, duration=horizon))
        result = min_launch_temperature(scenario, intervals=40)
        assert result.success, result.message
        optima.append(result.objective)
    gaps = static_limit - np.array(optima)
    # Below Eq. (11) the balloon sinks sooner or later: a longer horizon needs a hotter envelope,
    # always short of the static limit, and the gap shrinks roughly as 1 / T (measured 2.97, 0.67
    # and 0.10 K at 60, 240 and 900 s).
    assert np.all(gaps > 0.0) and np.all(np.diff(gaps) < 0.0)
    assert gaps[-1] < 0.2 and gaps[-1] < gaps[0] / 10.0


def test_a_sweep_reuses_the_built_solver(case_u, ground_only):
    before = launch_nlp.cache_info()
    lighter = replace(case_u, balloon=replace(case_u.balloon, inert_mass=780.0))
    result = min_launch_temperature(lighter, intervals=40)
    after = launch_nlp.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + 1
    assert result.success and result.objective < ground_only.objective  # lighter: less heat needed
    assert result.objective == pytest.approx(bisect(lambda t: flies(lighter, t)), abs=AGREEMENT)


def test_summary_is_json(powerline):
    summary = json.loads(json.dumps(powerline.summary()))
    assert summary["task"] == "min_launch_temperature" and summary["success"] is True
    assert summary["min_launch_temperature_K"] == pytest.approx(powerline.objective)
    assert summary["verification"]["clears"] is True
    assert summary["obstacles"][0]["name"] == "powerline" and summary["obstacles"][0]["required_m"] == 17.0
    assert summary["iterations"] == powerline.iterations > 0


def test_bad_inputs_raise(case_u):
    with pytest.raises(launchopt.ParameterError, match="max_envelope_temperature"):
        min_launch_temperature(case_u, max_envelope_temperature=250.0)
    behind = replace(case_u, launch=replace(case_u.launch, distance=200.0))
    with pytest.raises(launchopt.ParameterError, match="not downwind"):
        min_launch_temperature(behind, POWERLINE)
    with pytest.raises(launchopt.ParameterError, match="intervals"):
        min_launch_temperature(case_u, intervals=2)


@pytest.mark.parametrize(
    "raw, status",
    [
        ("Solve_Succeeded", OptimizationStatus.SUCCESS),
        ("Solved_To_Acceptable_Level", OptimizationStatus.ACCEPTABLE),
        ("Infeasible_Problem_Detected", OptimizationStatus.INFEASIBLE),
        ("Maximum_Iterations_Exceeded", OptimizationStatus.ITERATION_LIMIT),
        ("Maximum_WallTime_Exceeded", OptimizationStatus.ITERATION_LIMIT),
        ("Maximum_CpuTime_Exceeded", OptimizationStatus.ITERATION_LIMIT),
        ("Restoration_Failed", OptimizationStatus.RESTORATION_FAILED),
        ("Invalid_Number_Detected", OptimizationStatus.INVALID_NUMBER),
        ("Error_In_Step_Computation", OptimizationStatus.SOLVER_ERROR),
    ],
)
def test_ipopt_status_mapping(raw, status):
    assert status_from_ipopt(raw) is status
    assert status.is_success == (raw in ("Solve_Succeeded", "Solved_To_Acceptable_Level"))


def test_iteration_limit_is_not_success(case_u):
    result = min_launch_temperature(case_u, POWERLINE, intervals=40, ipopt_options={"ipopt.max_iter": 2})
    assert not result.success
    assert result.solver_status == "Maximum_Iterations_Exceeded"
    assert result.status is OptimizationStatus.ITERATION_LIMIT
    assert "120.00 degC clears every constraint" in result.message


def test_time_limit_is_not_success(case_u):
    # Every solve has a wall-clock limit by default, so one point cannot stall a sweep; a limit that
    # is reached is an ITERATION_LIMIT result, not an exception, and the raw status is kept.
    assert 0.0 < DEFAULT_IPOPT_OPTIONS["ipopt.max_wall_time"] < math.inf
    result = min_launch_temperature(case_u, POWERLINE, intervals=40, ipopt_options={"ipopt.max_wall_time": 1e-9})
    assert not result.success
    assert result.solver_status == "Maximum_WallTime_Exceeded"
    assert result.status is OptimizationStatus.ITERATION_LIMIT
    assert "Maximum_WallTime_Exceeded" in result.message and math.isnan(result.objective)
