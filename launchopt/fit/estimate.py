"""Estimate coefficients from a log: :func:`fit_measurements` -> :class:`FitResult`.

The fit (see :mod:`launchopt.fit.problem` for the NLP):

1. solve the weighted least-squares NLP with the prior standard deviation of
   each channel;
2. with more than one channel, re-weight each channel by its own residual
   standard deviation and solve again from the last estimate until the
   weights settle (feasible generalised least squares, at most 4 rounds), so
   that the relative weights follow the data;
3. at the estimate, the single-shooting Jacobian of the whitened residuals
   gives the Gauss-Newton Hessian J^T J, and with the residual variance the
   covariance, intervals and identifiability (:mod:`launchopt.fit.statistics`);
4. verify: the multiple-shooting nodes against single shooting (continuity),
   and the fitted scenario re-simulated by :func:`launchopt.simulate` (cvodes,
   exact |v| v) against the NLP's trajectory.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..errors import LaunchoptError, ParameterError
from ..params import AfterContact, Method, Scenario
from .measurements import CHANNEL_STATES, CHANNEL_UNITS, Channel, Measurements
from .parameters import DEFAULT_FREE, ESTIMABLE, FreeParameter, nominal_value, parse_free, scenario_with
from .problem import FitProblem, RawSolution, ShootingSettings
from .statistics import Analysis, ErrorModel, analyse, lag1_autocorrelation
from .whitening import Whitening, gauss_markov_whitening, white_whitening
from .window import MAX_FIT_SPAN, fit_window

__all__ = ["FitSettings", "FitResult", "fit_measurements", "DEFAULT_SIGMA", "fit_problem_for", "error_models"]

#: Prior standard deviation of the errors of each channel (consumer GNSS; a crown thermistor). [SI]
DEFAULT_SIGMA = {Channel.DISTANCE: 2.0, Channel.HEIGHT: 3.0, Channel.ENVELOPE_TEMPERATURE: 1.0}
_AUTOCORRELATION_NOTE = 0.3


@dataclass(frozen=True)
class FitSettings:
    """How to fit: NLP transcription, error model, re-weighting, verification."""

    shooting: ShootingSettings = ShootingSettings()
    #: Of the distance and height channels (temperature: white); None: gauss_markov for positions from
    #: a GPS or barometric recorder (whose zeros are unknown), white for a CSV distance/altitude log.
    error_model: ErrorModel | None = None
    drift_share: float = 0.9  #: gauss_markov: share of the error variance that drifts. [-]
    correlation_time: float = 60.0  #: gauss_markov: correlation time of the drift. [s]
    confidence: float = 0.95  #: Two-sided level of the intervals. [-]
    #: Longest time after the release that is fitted; later samples are dropped with a note (samples
    #: closer than the node spacing are decimated to it; see launchopt.fit.window). [s]
    max_span: float = MAX_FIT_SPAN
    reweight: bool = True  #: Re-weight the channels by their residual standard deviation and solve again.
    auto_offsets: bool = True  #: Free distance/altitude offsets when the log's zeros are not known exactly (GPS).
    verify: bool = True  #: Re-simulate the fitted scenario with cvodes.

    def __post_init__(self):
        if self.error_model is not None and not isinstance(self.error_model, ErrorModel):
            raise ValueError(f"error_model: expected one of {', '.join(e.value for e in ErrorModel)}, got {self.error_model!r}")
        if not 0.5 < self.confidence < 1.0:
            raise ValueError(f"confidence: expected a level in (0.5, 1), got {self.confidence!r}")
        if not 0.0 <= self.drift_share < 1.0:
            raise ValueError(f"drift_share: expected a share in [0, 1), got {self.drift_share!r}")
        if not self.correlation_time > 0.0:
            raise ValueError(f"correlation_time: expected a time > 0 s, got {self.correlation_time!r}")
        if not (math.isfinite(self.max_span) and self.max_span > 0.0):
            raise ValueError(f"max_span: expected a time > 0 s, got {self.max_span!r}")


@dataclass(frozen=True)
class FitResult:
    """An estimate with its uncertainty; arrays in SI, parameters in the order of ``names``."""

    success: bool  #: Ipopt converged (the statistics are meaningful only then).
    status: str  #: Ipopt's raw return_status.
    message: str
    iterations: int
    names: tuple[str, ...]
    units: tuple[str, ...]
    estimates: np.ndarray
    initial: np.ndarray  #: Nominal (scenario) values, the starting point.
    bounds: np.ndarray  #: n x 2.
    analysis: Analysis
    channels: tuple[Channel, ...]
    sigma: Mapping[Channel, float]  #: Standard deviations the final weights used. [SI]
    error_models: Mapping[Channel, ErrorModel]
    residual_rms: Mapping[Channel, float]  #: [SI]
    lag1_autocorrelation: Mapping[Channel, float]
    time: np.ndarray  #: Sample times since release. [s]
    measured: Mapping[Channel, np.ndarray]
    fitted: Mapping[Channel, np.ndarray]  #: Model at the samples, offsets included.
    node_times: np.ndarray
    node_states: np.ndarray  #: Fitted states at the shooting nodes (single shooting), n_nodes x n_states.
    nominal_states: np.ndarray  #: States with the scenario's values, same grid.
    state_names: tuple[str, ...]
    objective: float
    continuity_error: float  #: Largest |multiple-shooting node - single shooting|, scaled states. [-]
    resimulation: Mapping[str, Any]
    scenario: Scenario
    fitted_scenario: Scenario | None
    measurements: Measurements
    settings: FitSettings
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def values(self) -> dict[str, float]:
        """Estimates by name. [SI]"""
        return {name: float(v) for name, v in zip(self.names, self.estimates)}

    @property
    def standard_errors(self) -> np.ndarray:
        return self.analysis.standard_errors

    @property
    def intervals(self) -> np.ndarray:
        return self.analysis.intervals

    @property
    def identifiable(self) -> np.ndarray:
        return self.analysis.identifiable

    def summary(self) -> dict[str, Any]:
        """The result as a JSON-ready dict (SI; see :func:`launchopt.fit.report.fit_summary`)."""
        from .report import fit_summary

        return fit_summary(self)


def _with_offsets(free: tuple[FreeParameter, ...], measurements: Measurements, settings: FitSettings) -> tuple[FreeParameter, ...]:
    names = {f.name for f in free}
    added = []
    if settings.auto_offsets:
        for flag, name in ((measurements.distance_offset_unknown, "distance_offset"), (measurements.height_offset_unknown, "altitude_offset")):
            if flag and name not in names:
                added.append(FreeParameter(name))
    return free + tuple(added)


def fit_problem_for(scenario: Scenario, measurements: Measurements, free=DEFAULT_FREE, settings: FitSettings = FitSettings()) -> FitProblem:
    """The built NLP :func:`fit_measurements` would use (to solve many logs on one time grid)."""
    measurements = fit_window(measurements, settings.max_span, settings.shooting.node_spacing)
    items = parse_free(free) if isinstance(free, str) else tuple(f if isinstance(f, FreeParameter) else FreeParameter(str(f)) for f in free)
    channels = measurements.channels
    return FitProblem(scenario, measurements.time, channels, _with_offsets(items, measurements, settings), settings.shooting,
                      _whitenings(measurements, channels, settings))


def error_models(measurements: Measurements, channels, settings: FitSettings) -> dict[Channel, ErrorModel]:
    """The error model of each channel (resolving ``settings.error_model = None``)."""
    unknown = {Channel.DISTANCE: measurements.distance_offset_unknown, Channel.HEIGHT: measurements.height_offset_unknown}
    out = {}
    for channel in channels:
        if channel is Channel.ENVELOPE_TEMPERATURE:
            out[channel] = ErrorModel.WHITE
        elif settings.error_model is None:
            out[channel] = ErrorModel.GAUSS_MARKOV if unknown[channel] else ErrorModel.WHITE
        else:
            out[channel] = settings.error_model
    return out


def _whitenings(measurements: Measurements, channels, settings: FitSettings) -> dict[Channel, Whitening]:
    """Whitening of each channel (unit standard deviation) for its error model: O(N) filters, no N x N matrix."""
    models = error_models(measurements, channels, settings)
    out = {}
    for channel in channels:
        finite = np.isfinite(measurements.values(channel))
        if models[channel] is ErrorModel.GAUSS_MARKOV:
            out[channel] = gauss_markov_whitening(measurements.time, finite, 1.0, settings.drift_share, settings.correlation_time)
        else:
            out[channel] = white_whitening(finite)
    return out


def _reweighted_sigma(problem: FitProblem, raw: RawSolution, scenario, measurements, sigma) -> dict | None:
    """Each channel's residual standard deviation, or None when re-weighting would not change much."""
    _, residual, _ = problem.shoot(scenario, raw.values, measurements, sigma)
    per_channel = residual.reshape(len(problem.channels), -1)
    n_total = sum(np.count_nonzero(np.isfinite(measurements.values(c))) for c in problem.channels)
    estimate = {}
    for c, channel in enumerate(problem.channels):
        count = np.count_nonzero(np.isfinite(measurements.values(channel)))
        share = count - len(problem.free) * count / n_total
        rms = math.sqrt(float(per_channel[c] @ per_channel[c]) / max(share, 1.0)) * sigma[channel]
        if rms < 1e-3 * sigma[channel]:
            return None  # (nearly) noise-free data: nothing to learn about the weights
        estimate[channel] = rms
    ratios = np.array([estimate[c] / sigma[c] for c in problem.channels])
    return estimate if ratios.max() / ratios.min() > 1.1 else None


_MAX_REWEIGHTS = 4


def _solve(problem: FitProblem, scenario, measurements, sigma, settings: FitSettings, notes: list):
    """Solve; with several channels, re-weight them by their residuals and solve again until the weights settle."""
    channels, prior = problem.channels, dict(sigma)
    raw = problem.solve(scenario, measurements, sigma)
    rounds = 0
    while settings.reweight and len(channels) > 1 and raw.success and rounds < _MAX_REWEIGHTS:
        updated = _reweighted_sigma(problem, raw, scenario, measurements, sigma)
        if updated is None:
            break
        sigma, rounds = updated, rounds + 1
        raw = problem.solve(scenario, measurements, sigma, start=raw.values)
    if rounds:
        notes.append(f"re-weighted the channels by their residual standard deviation ({rounds} round(s)): "
                     + ", ".join(f"{c.value} {prior[c]:.3g} -> {sigma[c]:.3g} {CHANNEL_UNITS[c]}" for c in channels))
    return raw, sigma


def _channels(problem: FitProblem, raw: RawSolution, states, residual, measurements, settings, notes):
    """Measured and fitted samples, residual RMS and lag-1 autocorrelation of each channel."""
    measured, fitted, rms, lag1 = {}, {}, {}, {}
    whitened = residual.reshape(len(problem.channels), -1)
    for c, channel in enumerate(problem.channels):
        values = measurements.values(channel)
        finite = np.isfinite(values)
        offset = raw.values.get({Channel.DISTANCE: "distance_offset", Channel.HEIGHT: "altitude_offset"}.get(channel, ""), 0.0)
        fitted[channel] = states[problem.sample_nodes, problem.model.state_index(CHANNEL_STATES[channel])] + offset
        measured[channel] = values
        rms[channel] = float(np.sqrt(np.mean((values - fitted[channel])[finite] ** 2)))
        lag1[channel] = lag1_autocorrelation(whitened[c][finite])
        if lag1[channel] > _AUTOCORRELATION_NOTE:
            model = error_models(measurements, [channel], settings)[channel].value
            hint = "; try --errors gauss_markov" if model == "white" and channel is not Channel.ENVELOPE_TEMPERATURE else ""
            notes.append(f"{channel.value}: the whitened residuals are serially correlated (lag-1 {lag1[channel]:.2f}), "
                         f"so the errors are not as the {model} error model assumes and the intervals may be too narrow{hint}")
    return measured, fitted, rms, lag1


def _resimulate(scenario: Scenario | None, result_states: np.ndarray, node_times: np.ndarray, model, measurements: Measurements) -> dict[str, Any]:
    """Re-simulate the fitted scenario with cvodes (exact |v| v) and compare with the NLP's trajectory."""
    if scenario is None:
        return {"done": False, "reason": "the fitted values do not make a valid scenario"}
    if measurements.burner_times is not None and np.any(measurements.burner_values > 0.0):
        return {"done": False, "reason": "the log has its own burner record; launchopt.simulate uses the scenario's schedule"}
    duration = float(node_times[-1])
    step = min(0.05, duration)
    try:
        settings = dataclasses.replace(scenario.simulation, duration=duration, step=step, method=Method.CVODES)
        run = dataclasses.replace(scenario, simulation=settings, ground=dataclasses.replace(scenario.ground, after_contact=AfterContact.STOP),
                                  burners=dataclasses.replace(scenario.burners, schedule=tuple(b for b in scenario.burners.schedule if b.start < duration)))
        from ..simulate import simulate

        trajectory = simulate(run)
    except (LaunchoptError, ValueError) as exc:
        return {"done": False, "reason": f"re-simulation failed: {exc}"}
    inside = node_times <= trajectory.t[-1] + 1e-9
    out = {"done": True, "method": "cvodes", "status": trajectory.status.value, "compared_until_s": float(node_times[inside][-1])}
    for state, key in (("x", "max_distance_difference_m"), ("z", "max_height_difference_m"), ("Tg", "max_envelope_temperature_difference_K")):
        simulated = np.interp(node_times[inside], trajectory.t, trajectory.state(state))
        out[key] = float(np.max(np.abs(simulated - result_states[inside, model.state_index(state)])))
    return out


def _check_solution(problem: FitProblem, states: np.ndarray, estimates: np.ndarray, notes: list) -> None:
    """Notes on a fitted trajectory below the ground and on estimates at a bound."""
    z = states[:, problem.model.state_index("z")]
    if np.min(z) < -0.5:
        notes.append(f"the fitted height goes {-np.min(z):.1f} m below the ground (the NLP has no ground model): cut the log at the touchdown (end time)")
    for i, free in enumerate(problem.free):
        if min(estimates[i] - free.lower, free.upper - estimates[i]) <= 1e-6 * (free.upper - free.lower):
            notes.append(f"{free.name} is at its bound ({estimates[i]:g}): the interval assumes an interior optimum and is not valid")


def _converged(raw: RawSolution, jacobian: np.ndarray, residual: np.ndarray, continuity: float) -> tuple[bool, str]:
    """Ipopt's verdict; a stop on a tiny step counts as converged at a stationary, continuous point."""
    if raw.success:
        return True, "converged"
    gradient = float(np.max(np.abs(jacobian.T @ residual))) if jacobian.size else 0.0
    scale = max(float(np.linalg.norm(jacobian)), 1.0) * max(float(np.linalg.norm(residual)), 1.0)
    if raw.status == "Search_Direction_Becomes_Too_Small" and gradient <= 1e-8 * scale and continuity < 1e-8:
        return True, "converged (Ipopt stopped on a tiny step at a stationary point: Search_Direction_Becomes_Too_Small)"
    return False, f"Ipopt did not converge: {raw.status}"


def _note_added_offsets(problem: FitProblem, free, notes: list) -> None:
    """A note naming the offsets the problem estimates without being asked (GPS fixes, zeros taken from the log)."""
    requested = {f.name if isinstance(f, FreeParameter) else str(f).partition("=")[0].strip()
                 for f in (free.split(",") if isinstance(free, str) else free)}
    added = [f.name for f in problem.free if f.spec.kind == "offset" and f.name not in requested]
    if added:
        notes.append(f"also estimated: {', '.join(added)} (GPS fixes, or a zero taken from the log, carry an unknown offset)")


def _check_enough_values(problem: FitProblem, measurements: Measurements) -> None:
    """ParameterError unless there are more measured values than free parameters."""
    n_values = sum(np.count_nonzero(np.isfinite(measurements.values(c))) for c in problem.channels)
    if n_values <= len(problem.free):
        raise ParameterError("free", f"expected more measured values ({n_values}) than free parameters ({len(problem.free)})")


def _prior_sigma(sigma: Mapping[Channel | str, float] | None, channels) -> dict[Channel, float]:
    """The prior standard deviation of each channel: as given, else :data:`DEFAULT_SIGMA`. [SI]"""
    prior = {Channel(k): float(v) for k, v in (sigma or {}).items()}
    return {c: prior.get(c, DEFAULT_SIGMA[c]) for c in channels}


def _fitted_scenario(scenario: Scenario, values: Mapping[str, float], notes: list) -> Scenario | None:
    """The scenario with the estimates, or None (and a note) when they do not make a valid one."""
    try:
        return scenario_with(scenario, values)
    except (LaunchoptError, ValueError) as exc:
        notes.append(f"the estimates do not make a valid scenario: {exc}")
        return None


def fit_measurements(
    scenario: Scenario,
    measurements: Measurements,
    free=DEFAULT_FREE,
    sigma: Mapping[Channel | str, float] | None = None,
    settings: FitSettings = FitSettings(),
    problem: FitProblem | None = None,
) -> FitResult:
    """Estimate the free parameters of a scenario from measurements.

    Parameters
    ----------
    scenario : Scenario
        The launch; its values of the free parameters are the starting point.
    measurements : Measurements
        From :func:`launchopt.fit.measurements_from_log` (or built directly);
        samples beyond ``settings.max_span`` after the release are dropped and
        samples closer than the node spacing decimated, with notes
        (:func:`launchopt.fit.window.fit_window`).
    free : str or sequence
        Names with optional bounds, e.g. ``"lift_coefficient,wind_speed=2:10"``
        (see :data:`launchopt.fit.parameters.ESTIMABLE`).
    sigma : mapping, optional
        Prior standard deviation per channel (default :data:`DEFAULT_SIGMA`). [SI]
    settings : FitSettings
    problem : FitProblem, optional
        A problem built by :func:`fit_problem_for` for the same grid, to skip building.

    Returns
    -------
    FitResult
        ``success`` False (with Ipopt's status) when the solver did not converge.

    Raises
    ------
    ParameterError
        An unknown free parameter, bounds that exclude the scenario's value,
        or fewer samples than free parameters.
    """
    measurements = fit_window(measurements, settings.max_span, settings.shooting.node_spacing)  # bounded in size
    notes = list(measurements.notes)
    problem = problem or fit_problem_for(scenario, measurements, free, settings)
    _note_added_offsets(problem, free, notes)
    channels = problem.channels
    _check_enough_values(problem, measurements)
    raw, sigma_used = _solve(problem, scenario, measurements, _prior_sigma(sigma, channels), settings, notes)
    states, residual, jacobian = problem.shoot(scenario, raw.values, measurements, sigma_used)
    nominal_states, _, _ = problem.shoot(scenario, {}, measurements, sigma_used)  # the logged burner, the scenario's values
    mask = np.concatenate([np.isfinite(measurements.values(c)) for c in channels])
    names = tuple(f.name for f in problem.free)
    estimates = np.array([raw.values[n] for n in names])
    specs = [ESTIMABLE[n] for n in names]
    analysis = analyse(jacobian[mask], residual[mask], [s.typical for s in specs], estimates, names, [s.relative for s in specs], settings.confidence)
    notes.extend(analysis.notes)
    measured, fitted, rms, lag1 = _channels(problem, raw, states, residual, measurements, settings, notes)
    _check_solution(problem, states, estimates, notes)
    continuity = float(np.max(np.abs((raw.node_states - states) / problem.state_scale)))
    fitted_scenario = _fitted_scenario(scenario, raw.values, notes)
    success, message = _converged(raw, jacobian[mask], residual[mask], continuity)
    resim = _resimulate(fitted_scenario, states, problem.node_times, problem.model, measurements) if settings.verify and success else {"done": False}
    return FitResult(
        success=success, status=raw.status, message=message, iterations=raw.iterations, names=names,
        units=tuple(s.unit for s in specs), estimates=estimates,
        initial=np.array([nominal_value(n, scenario) for n in names]),
        bounds=np.array([[f.lower, f.upper] for f in problem.free]), analysis=analysis, channels=channels,
        sigma=sigma_used, error_models=error_models(measurements, channels, settings), residual_rms=rms, lag1_autocorrelation=lag1, time=measurements.time, measured=measured,
        fitted=fitted, node_times=problem.node_times, node_states=states, nominal_states=nominal_states,
        state_names=problem.model.state_names, objective=raw.objective, continuity_error=continuity, resimulation=resim,
        scenario=scenario, fitted_scenario=fitted_scenario, measurements=measurements, settings=settings, notes=tuple(notes),
    )
