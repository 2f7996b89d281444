"""The event probability of a Monte Carlo study and its Wilson interval."""

from __future__ import annotations

import numpy as np
import pytest

from launchopt.studies import estimate_event, wilson_interval


@pytest.mark.parametrize(
    "successes, trials, low, high",
    [
        # Brown, Cai and DasGupta (2001), "Interval estimation for a binomial proportion", and
        # Newcombe (1998), Stat. Med. 17:857, Table I (method 3, Wilson score without correction).
        (5, 10, 0.2366, 0.7634),
        (0, 10, 0.0, 0.2775),
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
    ],
)
def test_wilson_interval_matches_published_values(successes, trials, low, high):
    assert wilson_interval(successes, trials, 0.95) == pytest.approx((low, high), abs=1e-4)


def test_wilson_interval_covers_the_true_probability_at_its_level():
    rng = np.random.default_rng(3)
    for p, n in ((0.3, 100), (0.05, 200)):
        hits = rng.binomial(n, p, size=4000)
        covered = np.mean([low <= p <= high for low, high in (wilson_interval(int(k), n) for k in hits)])
        assert 0.93 <= covered <= 0.97, (p, n, covered)


def test_estimate_leaves_failed_points_out():
    estimate = estimate_event([True, False, None, False, True, None], "ground_contact")
    assert (estimate.happened, estimate.trials, estimate.unanswered) == (2, 4, 2)
    assert estimate.probability == 0.5 and estimate.interval == pytest.approx(wilson_interval(2, 4))
    assert estimate_event([None], "ground_contact").probability is None


@pytest.mark.parametrize("args", [(1, 0), (3, 2), (-1, 5), (1, 5, 1.0)])
def test_bad_counts_are_refused(args):
    with pytest.raises(ValueError):
        wilson_interval(*args)


def test_unanswered_points_bound_the_probability():
    # 1 yes, 1 no, 2 unanswered: over all 4 points P is between 1/4 (both no) and 3/4 (both yes).
    from launchopt.studies import estimate_event

    estimate = estimate_event([True, False, None, None], "ground_contact")
    assert (estimate.happened, estimate.trials, estimate.unanswered) == (1, 2, 2)
    assert estimate.bounds_with_unanswered == (0.25, 0.75)
