"""How long a flight lasts when its duration is ``auto``: until the last obstacle is passed.

A flight with ``simulation.duration: auto`` (or ``optimize.horizon: auto``)
lasts until the balloon passes the downwind end of the last obstacle, plus a
``tail``, capped by a maximum. :func:`passing_end` finds that end on sampled
times and distances; the integrators (simulate, the verification, the burn
plans, the initial guesses) integrate in chunks and stop at it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["crossing_time", "passing_end"]


def crossing_time(t: np.ndarray, x: np.ndarray, distance: float) -> float | None:
    """First time x reaches ``distance`` (linear between samples), or None if it never does. [s]"""
    beyond = np.nonzero(x >= distance)[0]
    if beyond.size == 0:
        return None
    k = int(beyond[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (distance - x[k - 1]) / (x[k] - x[k - 1]))


def passing_end(t: np.ndarray, x: np.ndarray, distance: float, tail: float) -> int | None:
    """Index of the last sample of a flight that ends ``tail`` after passing ``distance``.

    The flight keeps every sample up to and including the first one at or
    after the end time, and at least one sample strictly beyond ``distance``
    (so that the crossing is bracketed). None: not passed yet, or the tail
    not yet flown, within the samples.
    """
    beyond = np.nonzero(x > distance)[0]
    if beyond.size == 0:
        return None
    passed = crossing_time(t, x, distance)
    end = passed + tail
    after = np.nonzero(t >= end - 1e-9)[0]
    if after.size == 0:
        return None
    return int(max(after[0], beyond[0]))
