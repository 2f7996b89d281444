"""The collocation transcription and the NLP builder, on problems with known answers, no balloon.

References, none computed by launchopt:

- Lagrange interpolation on d + 1 points reproduces every polynomial of degree <= d, and
  Gauss-Legendre (Radau) quadrature on d points is exact to degree 2d - 1 (2d - 2);
- the brachistochrone of Dymos' documentation (from (0, 10) m to (10, 5) m, g = 9.80665 m/s^2),
  t_f = 1.8016 s; the exact value comes from the cycloid through the two points:
  x = R (phi - sin phi), y0 - y = R (1 - cos phi), t = phi sqrt(R / g).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from launchopt.ocp import NlpBuilder, collocation_defects, collocation_scheme, interval_times

GRAVITY = 9.80665  # [m/s^2], as in the Dymos example


@pytest.mark.parametrize("method", ["legendre", "radau"])
@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_scheme_reproduces_polynomials(method, degree):
    # Interpolation on the d + 1 points 0, tau_1..tau_d is exact for every polynomial of degree
    # <= d: its slopes at the roots, its value at 1 and its integral over [0, 1] are those of
    # tau^k exactly (round-off only, hence 1e-11).
    scheme = collocation_scheme(method, degree)
    tau = scheme.tau
    for power in range(degree + 1):
        values = tau**power
        slopes = power * tau[1:] ** (power - 1) if power else np.zeros(degree)
        np.testing.assert_allclose(values @ scheme.derivative[:, 1:], slopes, atol=1e-11)
        assert values @ scheme.continuity == pytest.approx(1.0, abs=1e-11)
        assert values @ scheme.quadrature == pytest.approx(1.0 / (power + 1), abs=1e-11)
    if method == "radau":
        assert tau[-1] == pytest.approx(1.0)  # Radau IIA ends on the interval's end
    else:
        np.testing.assert_allclose(tau[1:] + tau[:0:-1], 1.0, atol=1e-12)  # Gauss roots symmetric about 1/2


def test_scheme_rejects_bad_choices():
    with pytest.raises(ValueError, match="legendre, radau"):
        collocation_scheme("gauss", 3)
    with pytest.raises(ValueError, match="degree"):
        collocation_scheme("legendre", 0)


def test_interval_times():
    scheme = collocation_scheme("radau", 2)
    nodes, points = interval_times(scheme, np.array([1.0, 2.0]), start=10.0)
    np.testing.assert_allclose(nodes, [10.0, 11.0, 13.0])
    np.testing.assert_allclose(points, [10.0 + 1 / 3, 11.0, 11.0 + 2 / 3, 13.0])  # Radau IIA d = 2: 1/3, 1


def cycloid_time(dx: float, dy: float, g: float) -> float:
    """Time along the cycloid from rest through a drop dy over a run dx. [s]"""
    phi = brentq(lambda ph: (ph - math.sin(ph)) / (1.0 - math.cos(ph)) - dx / dy, 1e-6, 2 * math.pi - 1e-6)
    radius = dy / (1.0 - math.cos(phi))
    return phi * math.sqrt(radius / g)


def solve_brachistochrone(method: str, n_intervals: int):
    """Minimum-time slide from (0, 10) to (10, 5): states x, y, v; control theta (from the vertical)."""
    x, u, p = ca.SX.sym("x", 3), ca.SX.sym("u"), ca.SX.sym("p")
    dynamics = ca.Function(
        "rhs", [x, u, p], [ca.vertcat(x[2] * ca.sin(u), -x[2] * ca.cos(u), p * ca.cos(u))], ["x", "u", "p"], ["xdot"]
    )
    scheme = collocation_scheme(method, 3)
    nlp = NlpBuilder("brachistochrone")
    gravity = nlp.parameter("g")
    nlp.scaling("state", 3)
    nodes = nlp.variable("X", 3, n_intervals + 1, scaling="state")
    points = nlp.variable("Xc", 3, n_intervals * scheme.degree, scaling="state")
    theta = nlp.variable("theta", 1, n_intervals * scheme.degree)  # one value per collocation point
    final_time = nlp.variable("tf")
    collocation, continuity = collocation_defects(dynamics, scheme, nodes, points, theta, final_time / n_intervals, gravity)
    nlp.constrain("collocation", collocation)
    nlp.constrain("continuity", continuity)
    built = nlp.build(final_time)
    low = np.full((3, n_intervals + 1), -np.inf)
    high = np.full((3, n_intervals + 1), np.inf)
    low[:, 0] = high[:, 0] = (0.0, 10.0, 0.0)
    low[:2, -1] = high[:2, -1] = (10.0, 5.0)
    guess = np.vstack([np.linspace(0, 10, n_intervals + 1), np.linspace(10, 5, n_intervals + 1), np.linspace(0, 10, n_intervals + 1)])
    return built.solve(
        {"g": GRAVITY},
        scaling={"state": (0.0, 10.0)},
        bounds={"X": (low, high), "theta": (0.0, math.pi), "tf": (0.1, 10.0)},
        guess={"X": guess, "theta": 1.0, "tf": 2.0},
    )


@pytest.mark.parametrize("method", ["legendre", "radau"])
def test_brachistochrone_time(method):
    exact = cycloid_time(10.0, 5.0, GRAVITY)
    assert exact == pytest.approx(1.8016, abs=5e-5)  # the printed figure, to its 4 decimals
    solution = solve_brachistochrone(method, 10)
    assert solution.converged, solution.return_status
    # Degree-3 collocation on 10 intervals of a smooth problem is accurate to ~1e-8 s (measured
    # 1e-8 s for both schemes); 1e-6 s leaves room for Ipopt's tolerance, not for a wrong transcription.
    assert solution.variables["tf"].item() == pytest.approx(exact, abs=1e-6)
    np.testing.assert_allclose(solution.variables["X"][:2, -1], [10.0, 5.0], atol=1e-9)
    # Energy: v = sqrt(2 g (y0 - y)) at every node (the dynamics conserve it exactly).
    x_nodes = solution.variables["X"]
    np.testing.assert_allclose(x_nodes[2], np.sqrt(2 * GRAVITY * (10.0 - x_nodes[1])), atol=1e-6)


def test_nlp_builder_reports_bad_values():
    nlp = NlpBuilder("tiny")
    offset = nlp.parameter("target")
    value = nlp.variable("v")
    built = nlp.build((value - offset) ** 2)
    solution = built.solve({"target": 3.0})
    assert solution.converged and solution.variables["v"].item() == pytest.approx(3.0, abs=1e-8)
    with pytest.raises(ValueError, match="target"):
        built.solve({})
    with pytest.raises(ValueError, match="lower bound above upper bound"):
        built.solve({"target": 3.0}, bounds={"v": (1.0, 0.0)})


def test_phase_intervals_come_in_steps_so_nearby_guesses_share_one_nlp():
    # Each different interval split is a different built NLP; beyond the minimum per phase, intervals
    # are shared out in steps of n // 12, so a sweep meets a few splits instead of one per point.
    # Counts must still sum to n, respect the minimum and follow the guess's phase durations to
    # within one step (5 intervals at n = 60).
    import numpy as np

    from launchopt.obstacles import ClearanceRequirement, Obstacle
    from launchopt.ocp.phases import _share_intervals, plan_phases

    clearance = ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, 15.0),), 2.0)
    t = np.linspace(0.0, 60.0, 601)
    splits = set()
    for speed in np.linspace(4.0, 8.0, 41):  # the line is crossed between 18.8 s and 37.5 s
        plan = plan_phases(clearance, t, speed * t, 60)
        assert sum(plan.intervals) == 60 and min(plan.intervals) >= 2
        crossing = 150.0 / speed
        assert abs(plan.intervals[0] - 60 * crossing / 60.0) <= 5.0
        splits.add(plan.intervals)
    assert len(splits) <= 5  # one interval at a time gives 19 here
    # Short phases keep the minimum and do not take whole steps from the long one (review finding).
    uneven = _share_intervals(np.array([95.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.01]), 60, 2)
    assert list(uneven) == [48, 2, 2, 2, 2, 2, 2]  # all but the six minimums
    # Too few steps to share among many phases: one interval at a time, as before (equal phases, equal counts).
    assert list(_share_intervals(np.ones(12), 60, 2)) == [5] * 12
    rng = np.random.default_rng(0)
    for _ in range(2000):
        phases = int(rng.integers(1, 8))
        n = int(rng.integers(2 * phases, 400))
        durations = rng.exponential(1.0, phases) + 1e-3
        counts = _share_intervals(durations, n, 2)
        assert counts.sum() == n and counts.min() >= 2
        if n // 12 > 1 and (n - 2 * phases) // (n // 12) >= 2 * phases:  # the stepped case
            assert np.all(np.abs(counts - np.maximum(2, n * durations / durations.sum())) <= 2 * (n // 12))
    few = plan_phases(clearance, t, 6.0 * t, 7)  # fewer than 12 intervals: shared out one by one
    assert sum(few.intervals) == 7 and min(few.intervals) >= 2


def test_stepped_shares_keep_a_long_phase_long():
    # Three phases at 60 intervals (stepped): a 1-s phase keeps the minimum, the long ones split the rest.
    import numpy as np

    from launchopt.ocp.phases import _share_intervals

    counts = _share_intervals(np.array([40.0, 1.0, 19.0]), 60, 2)
    assert counts.sum() == 60 and counts[1] == 2
    assert abs(counts[0] - 40.0) <= 5 and abs(counts[2] - 19.0) <= 5
