"""Error models, standard errors, confidence intervals and identifiability (Gauss-Newton).

The residuals are whitened, r = W (measured - model) with W C W^T = I for the
assumed error covariance C of a channel (white errors: W = I / sigma; GNSS
errors: white jitter plus a first-order Gauss-Markov drift, whitened in O(N)
by an innovations filter, :mod:`launchopt.fit.whitening`). With the Jacobian J of r in the free parameters
at the estimate, the Gauss-Newton Hessian is J^T J and

    C_theta = s^2 (J^T J)^+,    s^2 = r^T r / (n - rank)

(the residual variance scales the covariance, so an error model right in
shape but wrong in size still gives the right intervals). The pseudo-inverse
keeps the singular values above ``RANK_TOLERANCE`` times the largest; a
parameter with a component in the null space of J is not identifiable from
the log and gets an infinite standard error. Intervals use Student's t with
n - rank degrees of freedom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from statistics import NormalDist

import numpy as np

from .whitening import error_correlation, whitening_matrix  # the dense references, re-exported

__all__ = [
    "ErrorModel",
    "Analysis",
    "analyse",
    "error_correlation",
    "whitening_matrix",
    "lag1_autocorrelation",
    "student_t_quantile",
    "RANK_TOLERANCE",
    "MAX_RELATIVE_STANDARD_ERROR",
    "CORRELATION_WARNING",
]

RANK_TOLERANCE = 1e-8  #: Singular values below this times the largest count as zero. [-]
MAX_RELATIVE_STANDARD_ERROR = 0.5  #: Above it a parameter counts as not identified (95 % interval wider than about +-100 %). [-]
CORRELATION_WARNING = 0.99  #: Above it (in absolute value) a pair is reported as not separable. [-]
_NULL_SHARE = 1e-3  # a parameter whose row in the null-space basis is longer than this is in the null space


class ErrorModel(str, Enum):
    """Assumed structure of the position errors (the envelope temperature is always white)."""

    WHITE = "white"  #: independent errors
    GAUSS_MARKOV = "gauss_markov"  #: GNSS: white jitter plus a slowly drifting first-order Gauss-Markov error


def _two_sided_t(t: float, dof: int) -> float:
    """P(|T| <= t) for Student's t with an integer number of degrees of freedom (A&S 26.7.3-4)."""
    theta = math.atan(t / math.sqrt(dof))
    c2, s = math.cos(theta) ** 2, math.sin(theta)
    if dof % 2 == 1:
        term = math.cos(theta)
        total = term if dof > 1 else 0.0
        for k in range(3, dof - 1, 2):
            term *= c2 * (k - 1) / k
            total += term
        return 2.0 / math.pi * (theta + s * total)
    term, total = 1.0, 1.0
    for k in range(2, dof - 1, 2):
        term *= c2 * (k - 1) / k
        total += term
    return s * total


def student_t_quantile(probability: float, dof: int) -> float:
    """Quantile of Student's t distribution (exact series for dof <= 2000, else the normal).

    Parameters
    ----------
    probability : float
        In (0.5, 1), e.g. 0.975 for a two-sided 95 % interval. [-]
    dof : int
        Degrees of freedom, >= 1.
    """
    if not 0.5 < probability < 1.0 or dof < 1:
        raise ValueError(f"expected a probability in (0.5, 1) and dof >= 1, got {probability!r}, {dof!r}")
    z = NormalDist().inv_cdf(probability)
    if dof > 2000:
        return z + (z**3 + z) / (4.0 * dof)
    target, low, high = 2.0 * probability - 1.0, 0.0, max(2.0 * z, 1.0)
    while _two_sided_t(high, dof) < target:
        high *= 2.0
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if _two_sided_t(mid, dof) < target else (low, mid)
        if high - low < 1e-12 * high:
            break
    return 0.5 * (low + high)


def lag1_autocorrelation(residuals: np.ndarray) -> float:
    """Lag-1 autocorrelation of a residual series (0 for fewer than 3 samples). [-]"""
    r = np.asarray(residuals, dtype=float)
    if r.size < 3 or not np.any(r):
        return 0.0
    r = r - r.mean()
    denominator = float(r @ r)
    return float(r[1:] @ r[:-1]) / denominator if denominator > 0.0 else 0.0


@dataclass(frozen=True)
class Analysis:
    """Covariance and identifiability of an estimate, in physical units."""

    covariance: np.ndarray
    standard_errors: np.ndarray  #: inf: not identifiable (null space).
    correlation: np.ndarray  #: NaN for a parameter in the null space.
    intervals: np.ndarray  #: n x 2, lower and upper end.
    relative_standard_errors: np.ndarray
    identifiable: np.ndarray
    reasons: tuple[str, ...]  #: Why a parameter is not identifiable ("" when it is).
    rank: int
    singular_values: np.ndarray  #: Of the whitened Jacobian in the scaled parameters.
    dof: int
    residual_variance: float  #: s^2 of the whitened residuals.
    t_quantile: float
    notes: tuple[str, ...]


def _null_space_notes(vt: np.ndarray, rank: int, names) -> list[str]:
    notes = []
    for vector in vt[rank:]:
        members = [names[i] for i in np.argsort(-np.abs(vector)) if abs(vector[i]) > 0.1]
        if len(members) == 1:
            notes.append(f"{members[0]}: no information in this log (the residuals do not depend on it)")
        else:
            notes.append(f"rank-deficient: only a combination of {', '.join(members)} is determined by this log")
    return notes


def analyse(jacobian, residuals, typical, estimates, names, relative, confidence=0.95) -> Analysis:
    """Covariance, intervals and identifiability of a least-squares estimate.

    Parameters
    ----------
    jacobian : numpy.ndarray
        d r / d w, n x p, of the whitened residuals in the scaled parameters
        (value = nominal + typical * w); only measured rows.
    residuals : numpy.ndarray
        Whitened residuals r (n).
    typical, estimates : numpy.ndarray
        Scale and estimate of each parameter. [SI]
    names : sequence of str
    relative : sequence of bool
        Judge the standard error relative to the estimate (else to ``typical``).
    confidence : float
        Two-sided level of the intervals. [-]
    """
    jacobian, residuals = np.asarray(jacobian, dtype=float), np.asarray(residuals, dtype=float)
    n, p = jacobian.shape
    # vt must be p x p (its last rows span the null space); U is not needed, and full U would be n x n.
    _, s, vt = np.linalg.svd(jacobian, full_matrices=n < p)
    s_full = np.zeros(p)
    s_full[: s.size] = s
    rank = int(np.count_nonzero(s_full > RANK_TOLERANCE * s_full.max())) if s_full.max() > 0.0 else 0
    dof = n - rank
    variance = float(residuals @ residuals) / dof if dof > 0 else math.nan
    v_r, s_r = vt[:rank].T, s_full[:rank]
    cov_w = variance * (v_r / s_r**2) @ v_r.T
    null = np.linalg.norm(vt[rank:].T, axis=1) if rank < p else np.zeros(p)
    in_null = null > _NULL_SHARE
    typical = np.asarray(typical, dtype=float)
    covariance = typical[:, None] * cov_w * typical[None, :]
    covariance[in_null, :] = np.inf
    covariance[:, in_null] = np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        se = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
        correlation = covariance / np.outer(se, se)
    correlation[in_null, :] = np.nan
    correlation[:, in_null] = np.nan
    for i in range(p):
        correlation[i, i] = 1.0 if not in_null[i] else np.nan
    t_q = student_t_quantile(0.5 + confidence / 2.0, dof) if dof > 0 else math.inf
    estimates = np.asarray(estimates, dtype=float)
    intervals = np.column_stack([estimates - t_q * se, estimates + t_q * se])
    reference = np.where(relative, np.maximum(np.abs(estimates), 1e-3 * typical), typical)
    relative_se = se / reference
    reasons, notes = [], _null_space_notes(vt, rank, names)
    for i, name in enumerate(names):
        if in_null[i]:
            reasons.append("rank-deficient: not determined by this log, the estimate is arbitrary (see notes)")
        elif not np.isfinite(se[i]):
            reasons.append("standard error undefined (no degrees of freedom)")
        elif relative_se[i] > MAX_RELATIVE_STANDARD_ERROR:
            base = "of the estimate" if relative[i] else f"of its typical size {typical[i]:g}"
            reasons.append(f"relative standard error {100 * relative_se[i]:.0f} % {base}")
        else:
            reasons.append("")
    for i in range(p):
        for j in range(i + 1, p):
            if abs(correlation[i, j]) > CORRELATION_WARNING:
                notes.append(f"{names[i]} and {names[j]} are not separable by this log (correlation {correlation[i, j]:+.4f}): "
                             "the data fix a combination of them")
    identifiable = np.array([reason == "" for reason in reasons])
    return Analysis(
        covariance=covariance, standard_errors=se, correlation=correlation, intervals=intervals,
        relative_standard_errors=relative_se, identifiable=identifiable, reasons=tuple(reasons), rank=rank,
        singular_values=s_full, dof=dof, residual_variance=variance, t_quantile=t_q, notes=tuple(notes),
    )
