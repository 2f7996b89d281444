"""Whitening of white-plus-Gauss-Markov errors in O(N): an innovations (Kalman) filter.

The position errors of a channel are modelled as

    epsilon_k = v_k + g_k,    v_k ~ N(0, (1 - s) sigma^2) white,
    g_k = phi_k g_(k-1) + q_k,  phi_k = exp(-(t_k - t_(k-1)) / tau),   Var g = s sigma^2,

a first-order Gauss-Markov drift g (share s of the variance, correlation time
tau) plus white jitter v, so that Cov(epsilon_i, epsilon_j) = sigma^2 R_ij with
R of :func:`error_correlation`. On a regular grid this is an ARMA(1,1)
process: its inverse covariance is dense, and so are the Cholesky factor and
its inverse, so a dense whitening matrix costs O(N^2) memory and O(N^3) time
(20,000 GPS fixes: 3.2 GB per matrix). The scalar Kalman filter of the state g
gives the same whitening as the Cholesky factor C = L L^T, in O(N):

    a_k = phi_k m_(k-1)                 predicted drift
    e_k = (y_k - a_k) / sqrt(S_k)       whitened residual (innovation), e = L^-1 y
    m_k = a_k + K_k (y_k - a_k)         filtered drift

with the gains K_k and innovation variances S_k depending only on the sample
times (not on the data), so they are computed once. Then r^T C^-1 r = sum e_k^2
and log det C = sum log S_k. A missing sample is a prediction step only
(K_k = 0, e_k = 0), exactly the Cholesky whitening of the measured samples.

Because the recursion is linear with constant coefficients, the estimation NLP
writes it as sparse equality constraints on lifted filter states m
(:mod:`launchopt.fit.problem`); :meth:`Whitening.apply` runs it on numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Whitening", "white_whitening", "gauss_markov_whitening", "error_correlation", "whitening_matrix", "DENSE_REFERENCE_LIMIT"]

DENSE_REFERENCE_LIMIT = 4000  #: Most samples the dense O(N^2) reference functions accept. [-]


def _readonly(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Whitening:
    """e = W y for one channel, W (sigma^2 R) W^T = I on the measured samples, as a filter (see the module docstring).

    Arrays have one entry per sample (measured or not).
    """

    carry: np.ndarray  #: phi_k, the drift carried from the previous sample (0 at the first). [-]
    gain: np.ndarray  #: K_k, Kalman gain (0 for a missing sample and for white errors). [-]
    scale: np.ndarray  #: 1 / sqrt(S_k), S_k the innovation variance (0 for a missing sample). [1/unit of sigma]
    log_det: float  #: log det(sigma^2 R) over the measured samples. [-]

    def __post_init__(self):
        for name in ("carry", "gain", "scale"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def size(self) -> int:
        return int(self.scale.size)

    @property
    def drifting(self) -> bool:
        """The filter has a state (Gauss-Markov drift); False: W is diagonal."""
        return bool(np.any(self.gain))

    @property
    def measured(self) -> np.ndarray:
        """Samples that enter the whitened residuals."""
        return self.scale != 0.0

    def filter(self, values) -> tuple[np.ndarray, np.ndarray]:
        """Whitened values W y and the filtered drift m_k, for y of shape (n,) or (n, p) (columns filtered alike)."""
        y = np.asarray(values, dtype=float)
        if y.shape[0] != self.size:
            raise ValueError(f"expected {self.size} samples, got {y.shape[0]}")
        if not self.drifting:
            return self.scale.reshape((-1,) + (1,) * (y.ndim - 1)) * y, np.zeros_like(y)
        whitened, means = np.empty_like(y), np.empty_like(y)
        mean = np.zeros(y.shape[1:])
        for k in range(self.size):
            innovation = y[k] - self.carry[k] * mean
            whitened[k] = self.scale[k] * innovation
            mean = self.carry[k] * mean + self.gain[k] * innovation
            means[k] = mean
        return whitened, means

    def apply(self, values) -> np.ndarray:
        """W y for y of shape (n,) or (n, p)."""
        return self.filter(values)[0]


def white_whitening(finite, sigma: float = 1.0) -> Whitening:
    """Independent errors of standard deviation sigma: W = I / sigma on the measured samples.

    Parameters
    ----------
    finite : array_like of bool
        Samples that were measured.
    sigma : float
        Standard deviation of one sample's error. [unit of the channel]
    """
    finite = np.asarray(finite, dtype=bool)
    n = finite.size
    return Whitening(carry=np.zeros(n), gain=np.zeros(n), scale=np.where(finite, 1.0 / sigma, 0.0),
                     log_det=2.0 * math.log(sigma) * int(np.count_nonzero(finite)))


def gauss_markov_whitening(times, finite, sigma: float, drift_share: float, correlation_time: float) -> Whitening:
    """White-plus-Gauss-Markov errors: the innovations filter of the drift (O(N) time and memory).

    Parameters
    ----------
    times : array_like
        Sample times, increasing. [s]
    finite : array_like of bool
        Samples that were measured.
    sigma : float
        Standard deviation of one sample's error (white and drift together). [unit of the channel]
    drift_share : float
        Share s of the error variance that drifts, in [0, 1). [-]
    correlation_time : float
        Correlation time tau of the drift, > 0. [s]
    """
    if not 0.0 <= drift_share < 1.0 or not correlation_time > 0.0:
        raise ValueError(f"expected a drift share in [0, 1) and a correlation time > 0 s, got {drift_share!r}, {correlation_time!r}")
    t = np.asarray(times, dtype=float)
    finite = np.asarray(finite, dtype=bool)
    steps = np.diff(t, prepend=t[:1])
    carry = np.exp(-steps / correlation_time)
    carry[:1] = 0.0
    fresh = -np.expm1(-2.0 * steps / correlation_time)  # 1 - phi^2, the drift's new share over a step
    fresh[:1] = 1.0
    gain, scale = np.zeros(t.size), np.zeros(t.size)
    white, variance, log_det = 1.0 - drift_share, 0.0, 0.0  # variance: of the drift given the samples so far (unit sigma)
    for k in range(t.size):
        predicted = carry[k] ** 2 * variance + drift_share * fresh[k]
        if finite[k]:
            innovation = predicted + white
            gain[k] = predicted / innovation
            scale[k] = 1.0 / (sigma * math.sqrt(innovation))
            variance = predicted * white / innovation  # (1 - K) P, in the form that stays positive
            log_det += math.log(innovation)
        else:
            variance = predicted
    log_det += 2.0 * math.log(sigma) * int(np.count_nonzero(finite))
    return Whitening(carry=carry, gain=gain, scale=scale, log_det=log_det)


# -- dense references (O(N^2) memory): for tests and small checks only --------------------------
def _check_dense(n: int) -> None:
    if n > DENSE_REFERENCE_LIMIT:
        raise ValueError(f"the dense reference needs O(N^2) memory; expected at most {DENSE_REFERENCE_LIMIT} samples, got {n} "
                         "(use gauss_markov_whitening)")


def error_correlation(times, drift_share: float, correlation_time: float) -> np.ndarray:
    """Correlation matrix of white-plus-Gauss-Markov errors at the given times (dense reference).

    R_ij = (1 - s) delta_ij + s exp(-|t_i - t_j| / tau), with the drift's
    share s of the error variance and its correlation time tau.

    Parameters
    ----------
    times : array_like
        Sample times (at most :data:`DENSE_REFERENCE_LIMIT`). [s]
    drift_share : float
        In [0, 1). [-]
    correlation_time : float
        > 0. [s]
    """
    if not 0.0 <= drift_share < 1.0 or not correlation_time > 0.0:
        raise ValueError(f"expected a drift share in [0, 1) and a correlation time > 0 s, got {drift_share!r}, {correlation_time!r}")
    t = np.asarray(times, dtype=float)
    _check_dense(t.size)
    return (1.0 - drift_share) * np.eye(t.size) + drift_share * np.exp(-np.abs(np.subtract.outer(t, t)) / correlation_time)


def whitening_matrix(times, finite, sigma: float, correlation: np.ndarray | None = None) -> np.ndarray:
    """Dense W with W (sigma^2 R) W^T = I on the finite samples and zero rows/columns elsewhere (reference). [1/unit of sigma]

    The inverse Cholesky factor; :func:`gauss_markov_whitening` gives the same W y in O(N).

    Parameters
    ----------
    times : array_like
        Sample times (only their number matters without ``correlation``). [s]
    finite : array_like of bool
        Samples that were measured.
    sigma : float
        Standard deviation of one sample's error.
    correlation : numpy.ndarray, optional
        Correlation matrix R of all samples (default: identity, white errors).
    """
    n = len(times)
    _check_dense(n)
    finite = np.asarray(finite, dtype=bool)
    out = np.zeros((n, n))
    index = np.nonzero(finite)[0]
    if correlation is None:
        out[index, index] = 1.0 / sigma
        return out
    lower = np.linalg.cholesky(correlation[np.ix_(index, index)])
    out[np.ix_(index, index)] = np.linalg.solve(lower, np.eye(index.size)) / sigma
    return out
