"""The quantity of interest of a Monte Carlo study: an event's probability and its interval."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["wilson_interval", "EventEstimate", "estimate_event"]


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes : int
        Number of trials in which the event happened.
    trials : int
        Number of trials (> 0).
    confidence : float
        Two-sided confidence level, in (0, 1). [-]

    Returns
    -------
    (low, high) : tuple of float
        Bounds of the interval, within [0, 1]. [-]

    Notes
    -----
    p_hat = k / n, z the (1 + confidence) / 2 normal quantile:
    (p_hat + z^2 / 2n +- z sqrt(p_hat (1 - p_hat) / n + z^2 / 4n^2)) / (1 + z^2 / n)
    (Wilson 1927; Brown, Cai and DasGupta 2001 recommend it over the Wald
    interval, whose coverage collapses near 0 and 1, as it does for a rare strike).
    """
    if isinstance(trials, bool) or not isinstance(trials, int) or trials <= 0:
        raise ValueError(f"trials: expected a positive whole number, got {trials!r}")
    if isinstance(successes, bool) or not isinstance(successes, int) or not 0 <= successes <= trials:
        raise ValueError(f"successes: expected a whole number in [0, {trials}], got {successes!r}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: expected a value in (0, 1), got {confidence!r}")
    from statistics import NormalDist  # statistics, fractions, decimal: ~3 ms, loaded when an interval is computed

    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    n, p = float(trials), successes / trials
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / denominator
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denominator
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


@dataclass(frozen=True)
class EventEstimate:
    """Probability of an event over the successful points of a study."""

    event: str
    happened: int  #: points where the event happened
    trials: int  #: points that could answer (successful points)
    unanswered: int  #: failed points, left out of the estimate
    confidence: float
    probability: float | None
    interval: tuple[float, float] | None
    method: str = "wilson"

    def as_dict(self) -> dict[str, Any]:
        return {
            "event": self.event,
            "happened": self.happened,
            "trials": self.trials,
            "unanswered": self.unanswered,
            "probability": self.probability,
            "confidence": self.confidence,
            "interval": None if self.interval is None else list(self.interval),
            "interval_method": self.method,
            "bounds_with_unanswered": list(self.bounds_with_unanswered),
        }

    @property
    def bounds_with_unanswered(self) -> tuple[float, float]:
        """P(event) over all points if every unanswered point went one way or the other. [-]"""
        total = self.trials + self.unanswered
        if total == 0:
            return (0.0, 1.0)
        return (self.happened / total, (self.happened + self.unanswered) / total)


def estimate_event(answers: Iterable[bool | None], event: str, confidence: float = 0.95) -> EventEstimate:
    """Estimate the probability of ``event`` from per-point answers (None: the point failed)."""
    answers = list(answers)
    trials = sum(a is not None for a in answers)
    happened = sum(a is True for a in answers)
    if trials == 0:
        return EventEstimate(event, 0, 0, len(answers), confidence, None, None)
    return EventEstimate(
        event, happened, trials, len(answers) - trials, confidence, happened / trials, wilson_interval(happened, trials, confidence)
    )
