"""The fitted window (launchopt.fit.window): span limit and decimation to the shooting-node spacing."""

from __future__ import annotations

import numpy as np
import pytest

from launchopt.fit import Measurements
from launchopt.fit.window import decimate, fit_window, limit_span


def _measurements(t, **extra) -> Measurements:
    t = np.asarray(t, dtype=float)
    return Measurements(time=t, distance=2.0 * t, height=t**2, line_numbers=np.arange(t.size) + 3, source="log.csv", **extra)


def test_ten_hertz_decimated_to_one_per_second():
    m = decimate(_measurements(np.arange(0, 601) * 0.1), 1.0)
    np.testing.assert_allclose(m.time, np.arange(61.0))
    np.testing.assert_array_equal(m.line_numbers, np.arange(0, 601, 10) + 3)  # the rows kept, with their lines
    np.testing.assert_allclose(m.distance, 2.0 * m.time)
    assert m.notes == ("log.csv: decimated 601 fixes (10 per second) to 61, the one nearest each 1 s: that is the fit's time scale, "
                       "its shooting-node spacing (ShootingSettings.node_spacing), on which the NLP resolves the trajectory (the balloon "
                       "responds over seconds to minutes); closer fixes add little about the trajectory (their errors are correlated in "
                       "time), but each enlarges the NLP",)


@pytest.mark.parametrize("times", [
    np.arange(0.0, 60.0),                                                  # 1 Hz
    np.arange(0.0, 60.0) + 0.5,                                            # released between two fixes
    np.arange(0.0, 60.0) + np.random.default_rng(3).uniform(-0.3, 0.3, 60),  # 1 Hz with jitter
    np.array([0.0, 1.0, 5.0, 300.0, 301.0]),                               # gaps
])
def test_logs_no_denser_than_the_grid_are_kept_whole(times):
    m = _measurements(np.sort(times) - np.sort(times)[0])
    assert decimate(m, 1.0) is m


def test_irregular_dense_log_keeps_the_fix_nearest_each_grid_point():
    m = decimate(_measurements([0.0, 0.3, 0.6, 0.9, 1.2, 2.05, 2.4, 2.6, 4.0]), 1.0)
    np.testing.assert_allclose(m.time, [0.0, 0.9, 2.05, 2.6, 4.0])  # grid points 0, 1, 2, 3 (2.6 is nearer 3 than 2), 4
    m = decimate(_measurements([0.0, 0.3, 0.6, 0.9, 1.2, 2.05, 2.4, 2.6, 3.45]), 1.0)
    np.testing.assert_allclose(m.time, [0.0, 0.9, 2.05, 2.6])  # 3.45 is farther from 3 than 2.6


def test_bursts_are_bounded():
    """However the fixes bunch, a fit keeps at most 2 span / (0.75 spacing) + 1 of them."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        steps = np.where(rng.random(5000) < rng.random(), 1e-3, rng.uniform(0.75, 2.0, 5000))
        m = fit_window(_measurements(np.cumsum(steps) - steps[0]), 600.0, 1.0)
        assert m.time.size <= 2 * 600 / 0.75 + 1 and m.time[-1] <= 600.0


def test_span_cut_keeps_the_burner_record_up_to_the_last_sample():
    t = np.arange(0.0, 1000.0)
    m = _measurements(t, burner_times=t, burner_values=(t % 20 < 4).astype(float))
    cut = limit_span(m, 600.0)
    assert cut.time[-1] == 600.0 and cut.burner_times[-1] == 600.0
    assert cut.notes[0] == ("log.csv: fitted the first 600 s after the release, the span a fit covers (FitSettings.max_span; the NLP grows "
                            "with the span): dropped the 399 fix(es) from line 604 on (601 s after the release); choose another window "
                            "with the release and end times")
    for t0, t1 in ((0.0, 1.0), (3.5, 4.5), (0.0, 600.0), (17.2, 43.9)):
        assert cut.burner_fraction(t0, t1) == pytest.approx(m.burner_fraction(t0, t1), rel=1e-12)
    assert fit_window(cut, 600.0, 1.0) is cut


@pytest.mark.parametrize("t0, t1", [(0.0, 0.5), (0.2, 3.7), (2.0, 2.0001), (0.0, 10.0), (6.5, 50.0), (-1.0, 0.5)])
def test_burner_fraction_is_the_mean_of_the_step_function(t0, t1):
    """The O(log n) integral against the direct overlap sum over the steps (the old formula)."""
    times, values = np.array([0.5, 1.0, 2.5, 3.0, 7.0]), np.array([0.2, 1.0, 0.0, 0.5, 0.3])
    m = Measurements(time=np.array([0.5, 1.0]), distance=np.zeros(2), height=np.zeros(2), burner_times=times, burner_values=values)
    edges = np.append(times, np.inf)
    overlap = np.clip(np.minimum(edges[1:], t1) - np.maximum(edges[:-1], t0), 0.0, None)
    assert m.burner_fraction(t0, t1) == pytest.approx(float(overlap @ values) / (t1 - t0), rel=1e-12, abs=1e-15)
