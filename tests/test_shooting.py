"""The shooting solver of one-decision studies (launchopt/studies/shooting.py, bracket.py, flights.py).

Reference values: the NLP path (launchopt.optimize: collocation, Ipopt, verified by re-simulation)
on every example point and on random valid scenarios, within 1e-3 K (the shooting's bracket
closes at 1e-4 K); the obstacles' own clearance measure on a dense cvodes flight; closed-form roots.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import obstacles

import launchopt
from launchopt import ScenarioError
from launchopt.model import build_model, model_options
from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies import SerialExecutor, run_study, study_from_dict
from launchopt.studies import shooting
from launchopt.studies.bracket import Brackets
from launchopt.studies.flights import Grid, clearance_margins, fly

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
ENVELOPE = PROBLEMS / "study_launch_envelope.yaml"
AGREEMENT = 1e-3  #: [K] shooting against the NLP path


def words(message: str) -> str:
    """A message with its numbers left out (the answers agree to 1e-3 K, not to every printed digit)."""
    return re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "#", message)


def rows(directory) -> dict[int, dict]:
    with open(Path(directory) / "results.csv", newline="") as handle:
        return {int(r["index"]): r for r in csv.DictReader(handle)}


# --- the bracketing -------------------------------------------------------------------------------

ROOTS = np.random.default_rng(17).uniform(300.0, 390.0, 200)
FUNCTIONS = {
    "linear": lambda t: 0.7 * (t - ROOTS),
    "smooth": lambda t: np.tanh((t - ROOTS) / 3.0),
    "kink": lambda t: np.where(t > ROOTS, (t - ROOTS) ** 3 + 1e-3, -0.01 * (ROOTS - t)),
    "step": lambda t: np.where(t >= ROOTS, 1e-3, -1.0),
    "minus infinity below": lambda t: np.where(t >= ROOTS, 0.2 * (t - ROOTS), -np.inf),
}


@pytest.mark.parametrize("name", FUNCTIONS)
@pytest.mark.parametrize("reversed_", [False, True])
def test_brackets_close_on_every_root_within_bisections_count(name, reversed_):
    f = FUNCTIONS[name] if not reversed_ else (lambda t, g=FUNCTIONS[name]: g(2 * ROOTS - t))  # f decreasing
    low, high = np.full(ROOTS.size, 293.15), np.full(ROOTS.size, 393.15)
    if reversed_:
        low, high = 2 * ROOTS - low, 2 * ROOTS - high
    brackets = Brackets(low, high, f(low), f(high), 1e-4)
    while brackets.open.any():
        trial = brackets.trials()
        brackets.update(trial, f(trial))
    assert np.all(f(brackets.holds) >= 0.0)
    assert np.max(np.abs(brackets.holds - ROOTS)) <= 1e-4 * (1 + 1e-9)
    assert brackets.iterations.max() <= math.ceil(math.log2(100.0 / 1e-4)) + 1  # ITP: never more than bisection + 1
    if name in ("linear", "smooth"):
        assert np.median(brackets.iterations) <= 12


# --- the clearance of batch flights ---------------------------------------------------------------

def _flights_of(scenario, temperatures, step=0.1):
    model = build_model(model_options(scenario))
    x0 = np.tile(model.scenario_initial_state(scenario), (len(temperatures), 1))
    x0[:, model.state_index("Tg")] = temperatures
    p = np.tile(model.parameters(scenario), (len(temperatures), 1))
    steps = math.ceil(scenario.simulation.duration / step)
    grid = Grid(model.options, scenario.simulation.duration / steps, steps, False, packs=1)
    return model, fly(grid, x0, p, model.state_index("x"), model.n_controls)


@pytest.mark.parametrize("obstacle", [
    {"name": "line", "distance": 150.0, "width": 0.0, "height": 10.0},
    {"name": "trees", "distance": 100.0, "width": 40.0, "height": 10.0},
    {"name": "ridge", "type": "terrain", "distances": [40.0, 140.0, 145.0, 190.0], "heights": [0.0, 6.0, 16.0, 16.0]},
])
def test_obstacle_margins_are_the_obstacles_own_measure(obstacle):
    # Against ClearanceObstacle.clearance on a cvodes flight sampled every millisecond (its
    # linear interpolation then errs by ~1e-8 m): the batch's 0.1-s RK4 samples with the cubic
    # at the edges and the parabola inside agree to 1e-5 m.
    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    data["obstacles"] = [obstacle]
    data["simulation"] = {"duration": 60.0, "step": 0.1}
    scenario = scenario_from_dict(data)
    temperatures = [378.0, 381.0, 384.0]
    model, flights = _flights_of(scenario, temperatures)
    (item,) = scenario.obstacles
    distances, _ = item.profile()
    heights = item.edge_heights(2.0)
    profiles = [(np.tile(distances, (3, 1)), np.tile(heights, (3, 1)))]
    ix, iz, ivz = (model.state_index(n) for n in ("x", "z", "vz"))
    x, z = flights.state(ix), flights.state(iz)
    obstacle_only = clearance_margins(flights, ix, iz, ivz, profiles)
    for k, temperature in enumerate(temperatures):
        fine = launchopt.simulate(scenario_from_dict({**data, "launch": {"envelope_temperature": temperature},
                                                      "simulation": {"duration": 60.0, "step": 0.001, "rtol": 1e-11, "atol": 1e-11}}))
        reference = item.clearance(fine.x, fine.z, 2.0).slack
        ground = np.min(z[k, 1:][(flights.state(ivz)[k, 1:] < 0) | (z[k, 1:] < 0)], initial=np.inf)
        assert min(reference, ground) == pytest.approx(obstacle_only[k], abs=1e-5)
        assert x[k, -1] > distances[-1]


def test_ground_margin_is_the_lowest_point_coming_down(case_u):
    # Case U at 108 degC climbs to 16 m and sinks back: the margin is its lowest point after the
    # peak (on the ground-free ODE: below the ground, so negative), not the first millimetres of the climb.
    scenario = scenario_from_dict({**read_yaml(PROBLEMS / "daidzic_case_u.yaml"), "simulation": {"duration": 120.0, "step": 0.1}})
    model, flights = _flights_of(scenario, [381.15, 393.15])
    ix, iz, ivz = (model.state_index(n) for n in ("x", "z", "vz"))
    margins = clearance_margins(flights, ix, iz, ivz, [])
    z = flights.state(iz)
    assert margins[0] == pytest.approx(z[0].min(), abs=1e-6) and margins[0] < 0.0
    assert margins[1] == math.inf or margins[1] > 10.0  # at 120 degC it never comes back down to the ground


# --- against the NLP path -------------------------------------------------------------------------

def _envelope_study(solver: str, grid=None):
    data = read_yaml(ENVELOPE)
    data["study"]["solver"] = solver
    if grid is not None:
        data["study"]["grid"] = grid
    return study_from_dict(data, source=str(ENVELOPE))


def test_every_example_point_agrees_with_the_nlp_path(tmp_path):
    # problems/study_launch_envelope.yaml, all 45 points: successes within 1e-3 K, calm not reached
    # with the ground-only answer (Eq. 11 at 0 kn), 900 kg infeasible, the same messages but the slack.
    found = {}
    for solver in ("nlp", "shooting"):
        run_study(_envelope_study(solver), tmp_path / solver, executor=SerialExecutor(), progress=False, figures=False)
        found[solver] = rows(tmp_path / solver)
    assert len(found["shooting"]) == 45
    for index, nlp in found["nlp"].items():
        shot = found["shooting"][index]
        assert (shot["status"], shot["success"]) == (nlp["status"], nlp["success"]), index
        assert (nlp["solver"], shot["solver"]) == ("nlp", "shooting")
        if nlp["min_launch_temperature_K"]:
            assert float(shot["min_launch_temperature_K"]) == pytest.approx(float(nlp["min_launch_temperature_K"]), abs=AGREEMENT)
        else:
            assert not shot["min_launch_temperature_K"]
        assert words(shot["message"]) == words(nlp["message"])
    statuses = {r["status"] for r in found["shooting"].values()}
    assert statuses == {"success", "not_reached", "infeasible"}
    record = json.loads((tmp_path / "shooting" / "study.json").read_text())
    assert record["study"]["solver"] == "shooting" and record["runs"][-1]["executor"] == "shooting"


@st.composite
def one_decision_scenarios(draw):
    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    data["wind"]["speed"] = draw(st.floats(3.0, 8.5))
    data["balloon"]["inert_mass"] = draw(st.floats(680.0, 860.0))
    data["balloon"]["lift_coefficient"] = draw(st.floats(0.15, 0.35))
    data["balloon"]["drag_coefficient_lateral"] = draw(st.floats(0.5, 0.9))
    data["obstacles"] = draw(obstacles())
    data["optimize"]["clearance_margin"] = draw(st.floats(0.0, 3.0))
    data["optimize"]["horizon"] = draw(st.sampled_from(["auto", 60.0]))
    if draw(st.booleans()):
        data["thermal"] = {"model": "open_envelope", "heat_loss_coefficient": draw(st.floats(0.0, 8.0))}
    data["launch"]["height"] = draw(st.sampled_from([0.0, 0.0, 2.0]))
    return scenario_from_dict(data)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(one_decision_scenarios())
def test_shooting_agrees_with_the_nlp_path_on_random_scenarios(scenario):
    nlp = launchopt.optimize(scenario)
    (shot,) = shooting.solve([scenario])
    if nlp.status.value not in ("success", "acceptable", "infeasible", "not_reached"):
        return  # an NLP without an answer to compare (its own failure, reported as such)
    assert shot.status.value == ("success" if nlp.status.value == "acceptable" else nlp.status.value), (nlp.message, shot.message)
    if nlp.success:
        assert shot.verification.clears and shot.extras["temperature_error_K"] <= shooting.TOLERANCE
        if _reached_at_the_horizon_end(scenario, nlp):
            # The knife edge of a fixed horizon: the answer is the least temperature whose flight reaches the last
            # obstacle within the horizon (hotter flights reach it a little sooner). The NLP keeps its phase after
            # the crossing at least MIN_PHASE_DURATION (1e-3 s) long, and where the crossing time hardly moves
            # with the temperature that costs it up to ~0.05 K (found by this test: 369.613 K against 369.564 K,
            # both verified). The shooting's answer is the lower, and verified.
            assert shot.objective <= nlp.objective + AGREEMENT
        else:
            assert shot.objective == pytest.approx(nlp.objective, abs=AGREEMENT)


def _reached_at_the_horizon_end(scenario, nlp) -> bool:
    """The NLP's verified flight crosses the last obstacle's far edge within 0.01 s of a fixed horizon's end."""
    from launchopt.integrate.span import crossing_time

    horizon = scenario.optimize.horizon
    if isinstance(horizon, str) or horizon is None or scenario.end_distance is None:
        return False
    crossed = crossing_time(nlp.verification.t, nlp.verification.x, scenario.end_distance)
    return crossed is not None and float(scenario.optimize.horizon) - crossed < 0.01


def _envelope_points(count: int) -> list:
    data = read_yaml(ENVELOPE)
    del data["study"]
    scenarios = []
    for wind, mass in zip(np.linspace(4.6, 8.2, count), np.linspace(700.0, 850.0, count)[::-1]):
        point = copy.deepcopy(data)
        point["wind"]["speed"], point["balloon"]["inert_mass"] = float(wind), float(mass)
        scenarios.append(scenario_from_dict(point))
    return scenarios


def test_the_error_check_measures_the_answers_error_from_the_step(monkeypatch):
    # The reference: the same points solved at a step 16 times finer (RK4: 65536 times less error), whose answers
    # are the true roots within the bracket's width. At a coarse batch step (3 s), with no halving, the error
    # each answer reports (from its cvodes re-simulation) is the distance to that root: within the two
    # brackets' widths (each answer is the end of a bracket of TOLERANCE that holds) and 2 % (the
    # estimate is linear in g over the bracket's slope; measured within 0.6 % at 3 and 4 s).
    scenarios = _envelope_points(6)
    monkeypatch.setattr(shooting, "_HALVINGS", 0)
    monkeypatch.setattr(shooting, "STEP", 3.0)
    coarse = shooting.solve(scenarios)
    monkeypatch.setattr(shooting, "STEP", 0.125)
    fine = shooting.solve(scenarios)
    errors = [c.extras["temperature_error_K"] for c in coarse]
    true = [abs(c.launch_temperature - f.launch_temperature) for c, f in zip(coarse, fine)]
    assert all(f.success for f in fine) and all(c.extras["step_s"] == 3.0 for c in coarse)
    assert max(true) > 10 * shooting.TOLERANCE  # the coarse step does err: the check has something to measure
    for error, distance in zip(errors, true):
        assert error == pytest.approx(distance, rel=0.02, abs=2 * shooting.TOLERANCE)


def test_an_answer_whose_error_is_too_large_is_solved_again_at_half_the_step(monkeypatch):
    # At a 3-s batch step the answers err by 1.5e-4 to 4.5e-3 K (above); the error check solves them again
    # at 1.5 s, 0.75 s ... until each is within TOLERANCE, and the answers agree with the default step's
    # (each within its bracket and error of the root: 3 TOLERANCE together).
    scenarios = _envelope_points(4)
    default = shooting.solve(scenarios)
    monkeypatch.setattr(shooting, "_HALVINGS", 4)
    monkeypatch.setattr(shooting, "STEP", 3.0)
    coarse = shooting.solve(scenarios)
    assert all(c.success and c.extras["step_s"] < 3.0 for c in coarse)
    for c, d in zip(coarse, default):
        assert c.extras["temperature_error_K"] <= shooting.TOLERANCE
        assert c.launch_temperature == pytest.approx(d.launch_temperature, abs=3 * shooting.TOLERANCE)


def test_an_answer_not_shown_within_the_tolerance_is_acceptable_with_its_error_stated(monkeypatch):
    # At a 3-s batch step with no halving the answers err by 1.5e-4 to 4.5e-3 K (above): verified, they are
    # plans that clear, but not the least temperature within TOLERANCE: "acceptable", the error in the message.
    scenarios = _envelope_points(3)
    monkeypatch.setattr(shooting, "_HALVINGS", 0)
    monkeypatch.setattr(shooting, "STEP", 3.0)
    for shot in shooting.solve(scenarios):
        assert shot.extras["temperature_error_K"] > shooting.TOLERANCE
        assert shot.status.value == "acceptable" and shot.success and shot.verification.clears
        assert f"{shot.extras['temperature_error_K']:.1e} K, above the 0.0001 K asked" in shot.message


def test_a_point_the_finer_step_finds_not_reached_is_not_reached_as_by_the_nlp_path():
    # A fixed horizon that the hot flight's 150 m crossing just reaches at the 0.2-s step (38.1976 s, found by a
    # review): the batch flights pass the line at the very end, the cvodes re-simulation does not ("not reached
    # within the horizon"). A failed verification is solved again at half the step, which finds the point not
    # reached: its answer is then the NLP path's (collocation, Ipopt), not_reached with the ground-only answer,
    # the same words but the numbers for why, the ground-only temperature within 1e-3 K (its re-simulation's
    # tightest point may read "touches" on one side and "clears by 0.00 m" on the other).
    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    data["wind"].update({"profile": "power_law", "reference_height": "10 m", "exponent": 0.143, "min_height": "1 m"})
    data["optimize"]["horizon"] = "38.19757665079081 s"
    scenario = scenario_from_dict(data)
    (shot,) = shooting.solve([scenario])
    nlp = launchopt.optimize(scenario)
    assert shot.status.value == nlp.status.value == "not_reached"
    assert shot.launch_temperature == pytest.approx(nlp.launch_temperature, abs=AGREEMENT)
    assert words(shot.message.split("; without it")[0]) == words(nlp.message.split("; without it")[0])
    assert "without it: minimum release temperature" in shot.message


def test_a_fixed_horizon_and_an_open_envelope_agree(case_u):
    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    fixed = copy.deepcopy(data)
    fixed["optimize"]["horizon"] = "60 s"
    cooling = copy.deepcopy(data)
    cooling["thermal"] = {"model": "open_envelope", "heat_loss_coefficient": "5 W/(m^2*K)"}
    scenarios = [scenario_from_dict(d) for d in (data, fixed, cooling)]
    for scenario, shot in zip(scenarios, shooting.solve(scenarios)):
        nlp = launchopt.optimize(scenario)
        assert shot.success and nlp.success
        assert shot.objective == pytest.approx(nlp.objective, abs=AGREEMENT)
        assert shot.summary()["flight_time_s"] == pytest.approx(nlp.summary()["flight_time_s"], abs=0.02)


# --- the study key -------------------------------------------------------------------------------

def test_auto_is_shooting_for_one_decision_else_nlp():
    assert _envelope_study("auto").solver.value == "shooting"
    data = read_yaml(ENVELOPE)
    data["study"]["grid"]["optimize.burners_allowed"] = [False, True]
    assert study_from_dict(data).solver.value == "nlp"
    fuel = read_yaml(PROBLEMS / "powerline_min_fuel.yaml")
    fuel["study"] = {"task": "min_fuel", "grid": {"wind.speed": ["10 kn", "11 kn"]}}
    assert study_from_dict(fuel).solver.value == "nlp"
    with pytest.raises(ScenarioError, match="study.solver.*one decision"):
        study_from_dict({**fuel, "study": {**fuel["study"], "solver": "shooting"}})
    simulate = read_yaml(PROBLEMS / "daidzic_case_u.yaml")
    simulate["study"] = {"task": "simulate", "grid": {"wind.speed": ["10 kn"]}}
    assert study_from_dict(simulate).solver is None
    with pytest.raises(ScenarioError, match="study.solver.*optimisation tasks"):
        study_from_dict({**simulate, "study": {**simulate["study"], "solver": "nlp"}})
    with pytest.raises(ScenarioError, match="study.solver.*auto, nlp, shooting"):
        _envelope_study("ipopt")


def test_an_invalid_point_is_a_failed_row_beside_the_others(tmp_path):
    study = _envelope_study("shooting", {"wind.speed": ["11 kn"], "balloon.inert_mass": ["800 kg", "-5 kg"]})
    report = run_study(study, tmp_path / "out", executor=SerialExecutor(), progress=False, figures=False)
    found = rows(tmp_path / "out")
    assert found[0]["status"] == "success" and found[1]["status"] == "invalid_scenario"
    assert report.internal_errors == 0


def test_a_scenario_not_reachable_even_hot_answers_the_ground_alone():
    # Calm: the powerline is never reached; the ground-only answer is Eq. (11), 383.809 K at 800 kg.
    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    data["wind"]["speed"] = 0.0
    (shot,) = shooting.solve([scenario_from_dict(data)])
    assert shot.status.value == "not_reached" and not shot.success
    assert shot.objective == pytest.approx(383.809, abs=1e-3)
    assert "not reached within 600 s" in shot.message and shot.summary()["obstacles"][0]["achieved_m"] is None

