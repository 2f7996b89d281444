"""The uncertainty: block (issue 16 item 3): distributions against closed forms, the reader's keys and errors."""

from __future__ import annotations

import copy
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pytest
import yaml

import launchopt
from launchopt.scenario import scenario_from_dict
from launchopt.uncertainty import Distribution, DistributionKind, scenario_at

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0
BASE = yaml.safe_load((ROOT / "problems" / "powerline_min_temperature.yaml").read_text())


def _load(uncertainty, robust=None, **changes):
    data = copy.deepcopy(BASE)
    data["uncertainty"] = uncertainty
    data["optimize"]["robust"] = robust or {"method": "worst_case"}
    for section, values in changes.items():
        data[section].update(values)
    return scenario_from_dict(data, source="u.yaml")


@pytest.mark.parametrize("p", [1e-4, 0.05, 0.5, 0.9])
def test_quantiles_and_cdfs_are_the_closed_forms(p):
    normal = Distribution(DistributionKind.NORMAL, (5.0, 0.7))
    assert normal.quantile(p) == pytest.approx(NormalDist(5.0, 0.7).inv_cdf(p), rel=1e-12)
    assert normal.cdf(normal.quantile(p)) == pytest.approx(p, rel=1e-9)
    low, mode, high = 1.0, 1.5, 3.0  # triangular: F(x) = (x - a)^2 / ((b - a)(c - a)) up to the mode c
    triangle = Distribution(DistributionKind.TRIANGULAR, (low, mode, high))
    x = triangle.quantile(p)
    closed = (x - low) ** 2 / ((high - low) * (mode - low)) if x <= mode else 1 - (high - x) ** 2 / ((high - low) * (high - mode))
    assert closed == pytest.approx(p, rel=1e-12)
    assert triangle.cdf(x) == pytest.approx(p, rel=1e-12)
    uniform = Distribution(DistributionKind.INTERVAL, (2.0, 4.0))
    assert uniform.quantile(p) == pytest.approx(2.0 + 2.0 * p) and uniform.cdf(2.0 + 2.0 * p) == pytest.approx(p)


def test_draws_are_the_study_monte_carlo_draws():
    # The same numpy Generator calls as study.monte_carlo, so a seed draws the same values in both.
    for kind, parameters in (("normal", (0.25, 0.025)), ("uniform", (0.2, 0.3)), ("triangular", (0.56, 0.7, 0.84))):
        ours = Distribution(DistributionKind(kind), parameters).sample(np.random.default_rng(7), 1000)
        assert np.array_equal(ours, getattr(np.random.default_rng(7), kind)(*parameters, size=1000))


def test_the_block_in_units_with_offsets_and_gusts():
    scenario = _load({
        "wind.speed": {"normal": ["0 kn", "1.5 kn"], "offset": True},
        "site.temperature": {"uniform": ["-2 degC", "2 degC"], "offset": True},  # offsets of a temperature are differences
        "balloon.lift_coefficient": {"triangular": [0.2, 0.25, 0.3]},
        "wind.gusts[0].amplitude": {"interval": ["-3 kn", "0 kn"]},
    }, robust={"method": "chance", "risk": 0.01}, wind={"gusts": [{"start": "5 s", "duration": "8 s", "amplitude": "-1 kn"}]})
    uncertainty = scenario.optimize.uncertainty
    assert uncertainty.paths == ("wind.speed", "site.temperature", "balloon.lift_coefficient", "wind.gusts[0].amplitude")
    speed, temperature = uncertainty.values[0], uncertainty.values[1]
    assert speed.distribution.parameters == pytest.approx((0.0, 1.5 * KNOT)) and speed.shift(scenario) == pytest.approx(11 * KNOT)
    assert temperature.distribution.parameters == pytest.approx((-2.0, 2.0))  # 2 K, not 275.15 K
    bounds = uncertainty.bounds(scenario)
    assert bounds["site.temperature"] == pytest.approx((291.15, 295.15)) and bounds["wind.gusts[0].amplitude"] == pytest.approx((-3 * KNOT, 0.0))
    gusty = scenario_at(scenario, {"wind.gusts[0].amplitude": -2 * KNOT, "wind.speed": 9 * KNOT})
    assert gusty.wind.gusts[0].amplitude == pytest.approx(-2 * KNOT) and gusty.wind.gusts[0].start == 5.0 and gusty.wind.speed == 9 * KNOT
    assert uncertainty.shown("wind.speed", 9 * KNOT) == "9 kn"


def test_vertices_and_scans_cover_the_box():
    scenario = _load({"wind.speed": {"interval": ["9 kn", "13 kn"]}, "balloon.lift_coefficient": {"uniform": [0.2, 0.3]}})
    uncertainty = scenario.optimize.uncertainty
    corners = {(round(v["wind.speed"] / KNOT, 9), v["balloon.lift_coefficient"]) for v in uncertainty.vertices(scenario)}
    assert corners == {(9.0, 0.2), (9.0, 0.3), (13.0, 0.2), (13.0, 0.3)}
    scan = uncertainty.scan(scenario, 10_000)
    assert scan["wind.speed"].size == 10_000 and scan["wind.speed"].min() == pytest.approx(9 * KNOT)
    assert scan["balloon.lift_coefficient"].max() == pytest.approx(0.3) and np.unique(scan["balloon.lift_coefficient"]).size == 100


@pytest.mark.parametrize("uncertainty, robust, where, words", [
    ({"wind.sped": {"interval": [1, 2]}}, None, "uncertainty.wind.sped", "did you mean 'wind.speed'"),
    ({"wind.speed": {"intervl": [1, 2]}}, None, "uncertainty.wind.speed", "did you mean 'interval'"),
    ({"wind.speed": {"interval": ["13 kn", "9 kn"]}}, None, "uncertainty.wind.speed.interval", "expected low < high"),
    ({"wind.speed": {"normal": ["11 kn", "1 m"]}}, None, "uncertainty.wind.speed.normal[1]", "expected a speed"),
    ({"wind.speed": {"interval": ["-3 kn", "2 kn"]}}, None, "uncertainty.wind.speed", "makes an invalid scenario"),
    ({"wind.profile": {"interval": [1, 2]}}, None, "uncertainty.wind.profile", "not a quantity"),
    ({"wind.gusts[0].amplitude": {"interval": [-1, 0]}}, None, "uncertainty.wind.gusts[0].amplitude", "list entry the scenario does not have"),
    ({"wind.speed": {"interval": [4, 6], "offset": "yes"}}, None, "uncertainty.wind.speed.offset", "expected true or false"),
    ({"wind.speed": {"interval": [4, 6]}}, {"method": "chance"}, "optimize.robust.risk", "needs the largest P(strike)"),
    ({"wind.speed": {"interval": [4, 6]}}, {"method": "worst_case", "risk": 0.1}, "optimize.robust.risk", "risk is the chance method's"),
    ({"wind.speed": {"interval": [4, 6]}}, {"method": "chance", "risk": 0.01, "samples": 100}, "optimize.robust.samples", "[10000, 1000000]"),
    ({"wind.speed": {"interval": [4, 6]}}, {"method": "robust"}, "optimize.robust.method", "worst_case, chance"),
])
def test_bad_blocks_name_their_key(uncertainty, robust, where, words):
    with pytest.raises(launchopt.ScenarioError) as error:
        _load(uncertainty, robust)
    assert error.value.key_path == where and words in error.value.message


def test_uncertainty_and_robust_need_each_other():
    data = copy.deepcopy(BASE)
    data["uncertainty"] = {"wind.speed": {"interval": ["9 kn", "13 kn"]}}
    with pytest.raises(launchopt.ScenarioError, match="read by optimize.robust") as error:
        scenario_from_dict(data, source="u.yaml")
    assert error.value.key_path == "uncertainty"
    data = copy.deepcopy(BASE)
    data["optimize"]["robust"] = {"method": "worst_case"}
    with pytest.raises(launchopt.ScenarioError, match="needs the uncertain values") as error:
        scenario_from_dict(data, source="u.yaml")
    assert error.value.key_path == "optimize.robust"
