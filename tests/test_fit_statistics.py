"""Gauss-Newton covariance, t quantiles, whitening: against SciPy and closed forms of linear regression."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from launchopt.fit.statistics import analyse, error_correlation, lag1_autocorrelation, student_t_quantile, whitening_matrix
from launchopt.fit.whitening import gauss_markov_whitening, white_whitening


@pytest.mark.parametrize("dof", [1, 2, 3, 4, 7, 10, 30, 100, 1999, 2500, 10**5])
def test_t_quantile_matches_scipy(dof):
    for probability in (0.975, 0.995, 0.8):
        assert student_t_quantile(probability, dof) == pytest.approx(stats.t.ppf(probability, dof), rel=1e-6)


def test_linear_regression_standard_errors_match_scipy():
    """For a linear model the Gauss-Newton covariance is exact: compare with scipy.stats.linregress."""
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 10.0, 25)
    y = 1.5 + 0.3 * t + 0.2 * rng.standard_normal(t.size)
    fit = stats.linregress(t, y)
    typical = np.array([2.0, 0.5])  # value = typical * w
    jacobian = -np.column_stack([np.ones_like(t), t]) * typical  # r = y - (a + b t), in w
    residual = y - (fit.intercept + fit.slope * t)
    a = analyse(jacobian, residual, typical, [fit.intercept, fit.slope], ["a", "b"], [True, True])
    assert a.rank == 2 and a.dof == t.size - 2
    np.testing.assert_allclose(a.standard_errors, [fit.intercept_stderr, fit.stderr], rtol=1e-10)
    np.testing.assert_allclose(a.correlation[0, 1], -t.mean() / math.sqrt(np.mean(t**2)), rtol=1e-10)
    half = stats.t.ppf(0.975, t.size - 2) * fit.stderr
    np.testing.assert_allclose(a.intervals[1], [fit.slope - half, fit.slope + half], rtol=1e-8)
    assert a.identifiable.all() and not a.notes


def test_rank_deficiency_and_no_information():
    rng = np.random.default_rng(2)
    base = rng.standard_normal((30, 1))
    jacobian = np.column_stack([base, 2.0 * base, np.zeros(30), rng.standard_normal(30)])  # a, b collinear; c absent
    a = analyse(jacobian, rng.standard_normal(30), np.ones(4), np.ones(4), ["a", "b", "c", "d"], [True] * 4)
    assert a.rank == 2
    assert np.isinf(a.standard_errors[:3]).all() and np.isfinite(a.standard_errors[3])
    assert list(a.identifiable) == [False, False, False, True]
    assert any("c: no information in this log" in note for note in a.notes)
    assert any("only a combination of b, a" in note or "only a combination of a, b" in note for note in a.notes)
    assert np.isnan(a.correlation[0, 3]) and a.correlation[3, 3] == 1.0


def test_large_relative_standard_error_is_not_identified():
    jacobian = np.array([[1e-3], [2e-3], [-1e-3], [1.5e-3]])
    a = analyse(jacobian, np.array([1.0, -1.0, 0.5, 0.2]), [1.0], [0.4], ["weak"], [True])
    assert not a.identifiable[0] and a.reasons[0].startswith("relative standard error")


def test_whitening_matrix_whitens_and_skips_missing():
    t = np.arange(6.0)
    r = error_correlation(t, 0.8, 20.0)
    assert np.allclose(np.diag(r), 1.0) and r[0, 1] == pytest.approx(0.2 * 0 + 0.8 * math.exp(-1 / 20))
    finite = np.array([True, True, False, True, True, True])
    w = whitening_matrix(t, finite, 2.0, r)
    keep = np.ix_(finite, finite)
    np.testing.assert_allclose(w[keep] @ (4.0 * r[keep]) @ w[keep].T, np.eye(5), atol=1e-12)
    assert not w[2].any() and not w[:, 2].any()
    np.testing.assert_array_equal(np.diag(whitening_matrix(t, finite, 2.0)), [0.5, 0.5, 0.0, 0.5, 0.5, 0.5])


def test_lag1_autocorrelation():
    x = np.sin(np.linspace(0, 3, 200))
    assert lag1_autocorrelation(x) > 0.95
    assert abs(lag1_autocorrelation(np.random.default_rng(0).standard_normal(4000))) < 0.05


# -- O(N) whitening (innovations filter) against the dense Cholesky whitening -------------------
@pytest.mark.parametrize("drift_share, correlation_time", [(0.9, 60.0), (0.5, 3.0), (0.0, 10.0), (0.999, 1000.0)])
def test_innovations_filter_matches_dense_cholesky(drift_share, correlation_time):
    """r^T C^-1 r and log det C of the filter equal the dense Cholesky's (the independent reference) to 1e-10.

    Irregular times (gaps from 0.05 s to 200 s) and missing samples; columns of a Jacobian alike.
    """
    rng = np.random.default_rng(18)
    t = np.cumsum(rng.choice([0.05, 1.0, 1.0, 7.0, 200.0], size=240))
    finite = rng.random(t.size) > 0.15
    sigma = 2.5
    filtered = gauss_markov_whitening(t, finite, sigma, drift_share, correlation_time)
    covariance = sigma**2 * error_correlation(t, drift_share, correlation_time)[np.ix_(finite, finite)]
    y = 3.0 * rng.standard_normal(t.size)
    e = filtered.apply(y)
    rss_reference = float(y[finite] @ np.linalg.solve(covariance, y[finite]))
    assert float(e @ e) == pytest.approx(rss_reference, rel=1e-10)
    sign, log_det = np.linalg.slogdet(covariance)
    assert sign == 1.0 and filtered.log_det == pytest.approx(log_det, rel=1e-10, abs=1e-10)
    dense = whitening_matrix(t, finite, sigma, error_correlation(t, drift_share, correlation_time))
    np.testing.assert_allclose(e, dense @ y, rtol=0.0, atol=1e-10 * np.abs(dense @ y).max())
    jacobian = rng.standard_normal((t.size, 3))
    np.testing.assert_allclose(filtered.apply(jacobian), dense @ jacobian, rtol=0.0, atol=1e-10 * np.abs(dense @ jacobian).max())
    assert not e[~finite].any() and np.array_equal(filtered.measured, finite)


def test_white_whitening_is_diagonal():
    finite = np.array([True, False, True, True])
    w = white_whitening(finite, 2.0)
    np.testing.assert_array_equal(w.apply(np.array([1.0, 5.0, -2.0, 4.0])), [0.5, 0.0, -1.0, 2.0])
    assert not w.drifting and w.log_det == pytest.approx(3.0 * math.log(4.0))


def test_whitening_of_20000_samples_is_linear_in_memory():
    """20,000 GPS fixes (a dense whitening would be 3.2 GB and segfaulted numpy's Cholesky): a few hundred kB."""
    import tracemalloc

    t = np.arange(20000) * 0.1
    tracemalloc.start()
    try:
        filtered = gauss_markov_whitening(t, np.ones(t.size, dtype=bool), 2.0, 0.9, 60.0)
        e = filtered.apply(np.ones(t.size))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5_000_000 and np.isfinite(e).all()
    with pytest.raises(ValueError, match="O\\(N\\^2\\)"):
        error_correlation(t, 0.9, 60.0)  # the dense reference refuses
