"""Warm starts: the store of solved points (launchopt.ocp.warm), BuiltNlp.solve's multipliers, the driver's fallback.

References: the nearest neighbour by a brute-force distance written out here; a textbook NLP
with a closed-form optimum and multiplier; a cold solve of the same problem.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

import launchopt
from launchopt.ocp import warm
from launchopt.ocp.nlp import IPOPT_WARM_START, NlpBuilder, NlpStart


def start(value: float) -> NlpStart:
    return NlpStart({"w": np.array([[value]])}, {}, {})


def test_distance_is_relative_to_each_keys_span():
    store = warm.WarmStarts([4.0, 80.0, None])
    # 1 of 4 in the first, 40 of 80 in the second, a choice that differs: sqrt(0.25^2 + 0.5^2 + 1)
    assert store.distance((9.0, 760.0, "a"), (10.0, 800.0, "b")) == pytest.approx(math.sqrt(0.0625 + 0.25 + 1.0), rel=1e-15)
    assert store.distance((9.0, 760.0, "a"), (9.0, 760.0, "a")) == 0.0
    assert warm.WarmStarts([0.0]).distance((3.0,), (5.0,)) == 0.0  # a key with one value says nothing
    with pytest.raises(ValueError, match="expected 3 coordinates"):
        store.distance((1.0,), (2.0,))


def test_nearest_of_the_same_structure_ties_to_the_most_recent():
    store = warm.WarmStarts([10.0, 100.0])
    store.add("A", 0, (0.0, 0.0), start(0.0))
    store.add("A", 1, (10.0, 0.0), start(1.0))
    store.add("A", 2, (0.0, 10.0), start(2.0))  # 0.1 from (0, 0): nearer than a whole span
    store.add("B", 3, (5.0, 50.0), start(3.0))
    assert store.nearest("A", (0.0, 0.0))[0] == 0
    assert store.nearest("A", (1.0, 9.0))[0] == 2  # sqrt(0.01 + 0.0001) against sqrt(0.01 + 0.0081) for point 0
    assert store.nearest("A", (5.0, 0.0))[0] == 1  # 0.5 from both 0 and 1: the most recent
    assert store.nearest("B", (0.0, 0.0))[0] == 3  # only its own structure
    assert store.nearest("C", (0.0, 0.0)) is None
    view = store.point(9, (9.0, 0.0))
    assert view.nearest("A").variables["w"][0, 0] == 1.0 and view.started_from == 1
    assert view.nearest("C") is None and view.started_from is None


def test_the_store_keeps_the_most_recent_points_of_each_structure():
    store = warm.WarmStarts([1.0])
    for index in range(warm.MAX_KEPT + 5):
        store.add("A", index, (float(index),), start(float(index)))
    assert store.nearest("A", (0.0,))[0] == 5  # points 0-4 are gone
    assert store.nearest("A", (1e9,))[0] == warm.MAX_KEPT + 4


def test_starting_from_sets_the_view_for_the_block_only():
    view = warm.WarmStarts([1.0]).point(0, (0.0,))
    assert warm.active() is None
    with warm.starting_from(view):
        assert warm.active() is view
        with warm.starting_from(None):
            assert warm.active() is None
        assert warm.active() is view
    assert warm.active() is None


def _textbook(options=None):
    """min (x - a)^2 + (y - 2)^2 s.t. x + y <= 1: x = (a - 1)/2, y = (3 - a)/2, multiplier a + 1 (for a > -1)."""
    nlp = NlpBuilder("textbook")
    a = nlp.parameter("a")
    v = nlp.variable("v", 2)
    nlp.constrain("sum", v[0] + v[1], lower=-np.inf, upper=1.0)
    return nlp.build((v[0] - a) ** 2 + (v[1] - 2.0) ** 2, options)


def test_solve_takes_the_multipliers_of_a_neighbour():
    cold = _textbook().solve({"a": 1.0}, bounds={"v": (-5.0, 5.0)})
    assert cold.converged
    np.testing.assert_allclose(cold.variables["v"].ravel(), [0.0, 1.0], atol=1e-8)  # closed form, Ipopt tol 1e-8
    assert cold.constraint_multipliers["sum"][0, 0] == pytest.approx(2.0, abs=1e-7)
    warm_solver = _textbook(IPOPT_WARM_START)
    begin = cold.start()
    moved = warm_solver.solve({"a": 1.2}, bounds={"v": (-5.0, 5.0)}, guess=begin.variables,
                              lam_x0=begin.bound_multipliers, lam_g0=begin.constraint_multipliers)
    again = _textbook().solve({"a": 1.2}, bounds={"v": (-5.0, 5.0)})
    assert moved.converged and again.converged
    np.testing.assert_allclose(moved.variables["v"].ravel(), [0.1, 0.9], atol=1e-8)
    assert moved.constraint_multipliers["sum"][0, 0] == pytest.approx(2.2, abs=1e-7)
    assert moved.iterations <= again.iterations  # from the neighbour's optimum and multiplier (measured 3 against 6)


def test_solve_refuses_multipliers_of_unknown_blocks():
    built = _textbook()
    with pytest.raises(ValueError, match="lam_g0: no block 'total'; blocks: sum"):
        built.solve({"a": 1.0}, lam_g0={"total": 1.0})
    with pytest.raises(ValueError, match="lam_x0: no block 'u'"):
        built.solve({"a": 1.0}, lam_x0={"u": 1.0})


@pytest.fixture(scope="module")
def powerline():
    from pathlib import Path

    scenario = launchopt.load_scenario(Path(__file__).resolve().parents[1] / "problems" / "powerline_min_fuel.yaml")
    import dataclasses

    return dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, intervals=40))


def test_a_failed_warm_solve_is_solved_again_cold(powerline):
    # A start that cannot be evaluated (NaN): Ipopt stops at once, the driver solves the point again
    # cold and gets the cold answer exactly.
    cold = launchopt.optimize(powerline)
    store = warm.WarmStarts([1.0])
    with warm.starting_from(store.point(0, (0.0,))):
        first = launchopt.optimize(powerline)
    ((key, kept),) = store._kept.items()
    solved = kept[0][2]
    poisoned = NlpStart({k: np.full_like(v, np.nan) for k, v in solved.variables.items()}, solved.bound_multipliers,
                        solved.constraint_multipliers)
    bad = warm.WarmStarts([1.0])
    bad.add(key, 7, (0.0,), poisoned)
    view = bad.point(1, (0.0,))
    with warm.starting_from(view):
        retried = launchopt.optimize(powerline)
    assert view.started_from == 7 and view.retried_cold
    assert retried.success and retried.fuel == cold.fuel and retried.iterations == cold.iterations
    assert first.success and first.fuel == pytest.approx(cold.fuel, abs=1e-8)  # warm-start options, no neighbour
    assert bad.nearest(key, (0.0,))[0] == 1  # the retried point is kept for the next


def test_an_infeasible_point_is_not_solved_again(powerline):
    # A 100-m line: even the hottest flight allowed is 82 m up there, so the diagnosis proves the
    # failed solve infeasible and the point is not solved again cold.
    import dataclasses

    high = dataclasses.replace(powerline, obstacles=(dataclasses.replace(powerline.obstacles[0], height=100.0),))
    view = warm.WarmStarts([1.0]).point(0, (0.0,))
    with warm.starting_from(view):
        result = launchopt.optimize(high)
    assert result.status.value == "infeasible" and "needs 102.00 m" in result.message
    assert not view.retried_cold and view.discarded_iterations == 0
