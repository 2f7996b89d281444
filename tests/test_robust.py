"""Robust tasks (issue 16 item 3): worst_case and chance against independent numbers.

The references are single-wind answers, each its own one-flight NLP verified by cvodes, over a
fine wind grid: a hotter release clears more (it lifts more and weighs less at every instant), so
the launches that strike at a release temperature T are the winds whose single-wind minimum is
above T. Hence the worst case over an interval is the largest single minimum in it, and the exact
P(strike) of a release temperature under a wind distribution is that distribution's mass where the
single minima exceed it (the normal CDF of the interpolated crossing wind). The robust methods never
see these curves: they solve multi-scenario NLPs and fly Monte Carlos on the batch grid.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pytest
import yaml

import launchopt
from launchopt.ocp import min_launch_temperature
from launchopt.ocp.chance import design_risk
from launchopt.ocp.montecarlo import Decision, fly_many, wilson_interval
from launchopt.ocp.verify import verify_launch
from launchopt.optimize import _with_horizon
from launchopt.scenario import scenario_from_dict
from launchopt.studies import wilson_interval as study_wilson

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0


def _powerline(uncertainty=None, robust=None, source="powerline"):
    data = yaml.safe_load((ROOT / "problems" / "powerline_min_temperature.yaml").read_text())
    if uncertainty is not None:
        data["uncertainty"] = uncertainty
        data["optimize"]["robust"] = robust
    return scenario_from_dict(data, source=source)


def _single(wind_kn: float) -> float:
    base = _powerline()
    scenario = _with_horizon(dataclasses.replace(base, wind=dataclasses.replace(base.wind, speed=wind_kn * KNOT)), base.optimize)
    result = min_launch_temperature(scenario, scenario.clearance)
    assert result.success, result.message
    return result.launch_temperature


@pytest.fixture(scope="module")
def single_minima():
    """Single-wind minimum release temperatures over 6-14 kn every 0.1 kn (the independent reference)."""
    winds = np.round(np.arange(6.0, 14.0001, 0.1), 10)
    return winds, np.array([_single(w) for w in winds])


@pytest.fixture(scope="module")
def worst_case():
    scenario = _powerline({"wind.speed": {"interval": ["8 kn", "14 kn"]}}, {"method": "worst_case"})
    return launchopt.optimize(scenario), scenario


def test_worst_case_is_the_largest_single_minimum_of_a_fine_scan(single_minima, worst_case):
    result, scenario = worst_case
    assert result.success, result.message
    winds, minima = single_minima
    inside = (winds >= 8.0 - 1e-9) & (winds <= 14.0 + 1e-9)
    reference = float(np.max(minima[inside]))
    # Must show: to 0.1 K. Measured: 1e-9 K (the binding wind is the interval's end, 8 kn).
    assert result.launch_temperature == pytest.approx(reference, abs=0.1)
    assert result.launch_temperature >= reference - 1e-4  # never below a single minimum of the scan
    robust = result.summary()["robust"]
    assert robust["method"] == "worst_case" and robust["scan_strikes"] == 0 and robust["scan_points"] >= 10_000
    assert robust["verification_samples"] >= 10_000 and robust["risk_estimate"] == 0.0
    assert robust["worst_scenario"]["wind.speed"] == pytest.approx(winds[inside][np.argmax(minima[inside])] * KNOT, abs=0.05 * KNOT)
    assert len(result.robust.trajectories) == len(robust["scenarios"])


def _exact_strike_probability(temperature: float, winds: np.ndarray, minima: np.ndarray, mean: float, sd: float) -> float:
    """P(single minimum > T) under normal(mean, sd): the mass of the winds (linear between grid points) where it is."""
    fine = np.linspace(winds[0], winds[-1], 200_001)
    above = np.interp(fine, winds, minima) > temperature
    normal = NormalDist(mean, sd)
    cdf = np.array([normal.cdf(w) for w in fine[:: 100]])
    mass = np.interp(fine, fine[:: 100], cdf)
    inside = float(np.sum(np.diff(mass)[above[:-1]]))
    return inside + normal.cdf(winds[0])  # below the grid: calmer still, the strikes go on (checked: minima fall with wind)


def test_chance_is_the_quantile_answer_and_its_exact_risk_is_below_the_bound(single_minima):
    scenario = _powerline({"wind.speed": {"normal": ["11 kn", "1.5 kn"]}}, {"method": "chance", "risk": 0.05})
    result = launchopt.optimize(scenario)
    assert result.success, result.message
    winds, minima = single_minima
    assert np.all(np.diff(minima) < 0.0)  # the reference's own premise: calmer needs hotter, over 6-14 kn
    exact = _exact_strike_probability(result.launch_temperature, winds, minima, 11.0, 1.5)
    quantile_answer = _single(11.0 + 1.5 * NormalDist().inv_cdf(0.05))
    # Must show: exact P(strike) <= 0.06 and at most 0.5 K above the exact 5 %-quantile answer.
    # Measured: P 0.0411 (the design's 0.04107), 0.050 K above it.
    assert exact <= 0.06
    assert result.launch_temperature <= quantile_answer + 0.5
    robust = result.summary()["robust"]
    assert robust["exact"] and robust["monotone"] and robust["design_risk"] == pytest.approx(exact, abs=0.002)
    low, high = robust["risk_interval"]
    assert high <= 0.05 and low <= robust["risk_estimate"] <= high and robust["verification_samples"] >= 10_000


def test_sampled_scenarios_agree_with_the_exact_quantile_answer():
    # The general method (sampled scenarios with a back-off), forced on the one-value case the
    # quantile answers exactly: the same release temperature to the design sample's resolution.
    from launchopt.ocp.chance import _by_sampled_scenarios
    from launchopt.ocp.robust import RobustProblem
    from launchopt.ocp import release_temperature_task, SolveOptions

    scenario = _powerline({"wind.speed": {"normal": ["11 kn", "1.5 kn"]}}, {"method": "chance", "risk": 0.05})
    settings = scenario.optimize
    planned = _with_horizon(scenario, settings)
    problem = RobustProblem(settings.task, planned, settings.uncertainty, settings.robust,
                            lambda one, clearance: release_temperature_task(one, clearance), SolveOptions())
    target = design_risk(0.05, 10_000, 0.95)
    sampled = _by_sampled_scenarios(problem, target)
    assert sampled.success, sampled.message
    exact = _single(11.0 + 1.5 * NormalDist().inv_cdf(target))
    # The design sample's quantile carries its own error (~0.002 in probability, ~0.01 kn): measured 0.02 K.
    assert sampled.launch_temperature == pytest.approx(exact, abs=0.1)
    assert not sampled.robust.exact and sampled.robust.risk_interval[1] <= 0.05


def test_the_batch_clearance_is_the_cvodes_verification():
    # fly_many (RK4 on the compiled batch grid, no ground) against verify_launch (cvodes, 1e-10): one decision, three winds.
    scenario = _with_horizon(_powerline(), _powerline().optimize)
    winds = np.array([8.0, 11.0, 14.0]) * KNOT
    launches = fly_many(scenario, {"wind.speed": winds}, Decision(382.0), 70.0)
    for wind, slack in zip(winds, launches.slack):
        one = dataclasses.replace(scenario, wind=dataclasses.replace(scenario.wind, speed=float(wind)),
                                  launch=dataclasses.replace(scenario.launch, envelope_temperature=382.0))
        reference = verify_launch(one, scenario.clearance, 393.15).check("powerline").slack
        assert slack == pytest.approx(reference, abs=2e-3)  # RK4 at 0.1 s and the line interpolated between samples
    assert list(launches.struck) == [True, False, False]  # 382.0 K is below the 8-kn minimum (382.46 K) only


def test_design_risk_passes_its_verification_with_99_percent():
    # Independent: the exact binomial (math.comb) and the Wilson bound of studies.
    p = design_risk(0.05, 10_000, 0.95)
    most = max(k for k in range(0, 1000) if study_wilson(k, 10_000, 0.95)[1] <= 0.05)
    pmf, passes = (1.0 - p) ** 10_000, 0.0  # the binomial by its recurrence (no lgamma): pmf(k + 1) = pmf(k) (n - k) p / ((k + 1)(1 - p))
    for k in range(most + 1):
        passes += pmf
        pmf *= (10_000 - k) * p / ((k + 1) * (1.0 - p))
    assert 0.99 <= passes <= 0.9905 and 0.040 < p < 0.042
    assert wilson_interval(37, 1000, 0.9) == pytest.approx(study_wilson(37, 1000, 0.9), rel=1e-12)
    with pytest.raises(launchopt.ParameterError, match="use at least"):
        design_risk(1e-4, 10_000, 0.95)


def test_a_normal_value_has_no_worst_case():
    scenario = _powerline({"wind.speed": {"normal": ["11 kn", "1.5 kn"]}}, {"method": "worst_case"}, source="f.yaml")
    with pytest.raises(launchopt.ScenarioError, match="uncertainty: worst_case clears every value within bounds; wind.speed is normal"):
        launchopt.optimize(scenario)
    interval = _powerline({"wind.speed": {"interval": ["9 kn", "13 kn"]}}, {"method": "chance", "risk": 0.01}, source="f.yaml")
    with pytest.raises(launchopt.ScenarioError, match="chance needs probabilities; wind.speed is an interval"):
        launchopt.optimize(interval)


def test_one_burn_plan_for_two_winds_costs_at_least_the_harder_wind():
    from launchopt.ocp import min_fuel

    data = yaml.safe_load((ROOT / "problems" / "powerline_min_fuel.yaml").read_text())
    data["uncertainty"] = {"wind.speed": {"interval": ["9 kn", "13 kn"]}}
    data["optimize"]["robust"] = {"method": "worst_case"}
    scenario = scenario_from_dict(data, source="fuel")
    result = launchopt.optimize(scenario)
    assert result.success, result.message
    singles = []
    for wind in (9.0, 13.0):
        one = _with_horizon(dataclasses.replace(scenario, wind=dataclasses.replace(scenario.wind, speed=wind * KNOT)), scenario.optimize)
        single = min_fuel(one, one.clearance, reaction_delay=1.0, min_burn=2.0, intervals=100)
        assert single.success
        singles.append(single.fuel)
    # One plan clears both, so it burns at least what the harder wind alone needs; the common 1-s grid costs a little.
    # Measured: 0.2005 kg against 0.2000 kg (9 kn).
    assert max(singles) - 1e-4 <= result.objective <= max(singles) + 0.01
    grid = result.extras["control_grid"]
    middles = 0.5 * (np.array((0.0, *grid.times[:-1])) + np.array(grid.times))

    def held(trajectory):
        return trajectory.burner_fraction[np.searchsorted(trajectory.t, middles, side="right") - 1]

    plans = [held(v.trajectory) for _, v in result.extras["flights"]]
    assert all(np.allclose(q, plans[0], atol=1e-6) for q in plans)  # one q(t), flown in every scenario
    assert result.summary()["robust"]["scan_strikes"] == 0


def test_the_card_and_the_plan_figure_show_the_scenario_fan(worst_case, tmp_path):
    from launchopt.card import launch_card
    from launchopt.plots import plot_clearance, write_plan_figures

    result, scenario = worst_case
    texts = [t.get_text() for t in launch_card(result, scenario).texts]
    assert any("Robust (worst case): one plan for 2 scenarios" in t for t in texts)
    assert any("Binding scenario: wind.speed 8 kn" in t for t in texts)
    assert any("for every value of the uncertainty (10000 scanned, none strikes)" in t for t in texts)
    fan = result.robust.trajectories
    ax = plot_clearance(result.trajectory, scenario.obstacles, scenario.clearance.margin, fan=fan)
    assert len([line for line in ax.get_lines() if line.get_color() == "0.55"]) == len(fan) == 2
    assert "every scenario of the robust task (2), the same plan" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert (tmp_path / "plan_trajectory.png") in write_plan_figures(result.trajectory, tmp_path, scenario.obstacles, 2.0, fan=fan)


def test_an_answer_whose_monte_carlo_fails_is_not_verified(monkeypatch):
    # A verification that sees every launch strike (patched in): the answer is refused, after the two
    # lower design risks were tried, with the status and words of a failed verification.
    from launchopt.card import headline
    from launchopt.ocp.montecarlo import Launches
    from launchopt.ocp.robust import RobustProblem

    def everything_strikes(self, decision, horizon, rng):
        n = self.settings.samples
        return Launches({}, np.full(n, -1.0), np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool), 0.01, horizon)

    monkeypatch.setattr(RobustProblem, "verify", everything_strikes)
    scenario = _powerline({"wind.speed": {"normal": ["11 kn", "1.5 kn"]}}, {"method": "chance", "risk": 0.05})
    result = launchopt.optimize(scenario)
    summary = result.summary()
    assert result.status.value == "verification_failed" and not result.success and summary["min_launch_temperature_K"] is None
    assert summary["robust"]["risk_estimate"] == 1.0 and "FAILS" in result.message
    assert summary["robust"]["design_risk"] == pytest.approx(design_risk(0.05, 10_000, 0.95) * 0.8**2)
    assert headline(result)[0] == "NOT VERIFIED" and "verification (scan or Monte Carlo)" in headline(result)[1]
