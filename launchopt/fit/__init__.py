"""Parameter estimation from flight logs: fit C_L, C_Dx, C_Dz, C_vm, heat loss, wind ... to a recorded launch.

Public API::

    from launchopt import fit, load_scenario

    scenario = load_scenario("problems/fit_windy_launch.yaml")
    result = fit.fit_log("problems/fit_windy_launch.csv", scenario,
                         free="lift_coefficient,drag_coefficient_lateral,heat_loss_coefficient",
                         release_time=5.0, launch_elevation=540.0)   # log time [s], field altitude [m]
    result.values, result.standard_errors, result.intervals, result.identifiable
    fit.write_fit_report(result, "out/fit")          # fit.json, fit_samples.csv, PNGs

Command line: ``launchopt fit LOG --scenario FILE --out DIR [--free NAME[=LO:HI],...]``
(:mod:`launchopt.cli.fit`).

Layers (imports flow down):

``logs``, ``csvlog``,         bounded readers -> :class:`FlightLog` (:class:`LogError` names file, line, field)
``gpx``, ``igc``
``geo``                      lat/lon -> local east/north -> distance along the mean track
``window``                   the part that is fitted: at most 600 s after the release, decimated to the node spacing
``measurements``             FlightLog -> :class:`Measurements` in the model's frame (SI)
``parameters``               what can be estimated, bounds, mapping back onto the scenario
``whitening``                O(N) whitening of white-plus-Gauss-Markov errors (innovations filter)
``problem``                  the multiple-shooting least-squares NLP on ``model.rhs`` (Ipopt)
``statistics``               Gauss-Newton covariance, intervals, identifiability
``estimate``                 :func:`fit_measurements` -> :class:`FitResult`
``report``                   fit.json, fit_samples.csv, figures
``synthetic``                logs made by simulation plus GPS noise (tests, examples)
"""

from __future__ import annotations

from pathlib import Path

from ..params import Scenario
from .estimate import DEFAULT_SIGMA, FitResult, FitSettings, fit_measurements, fit_problem_for
from .geo import Track, local_east_north, mean_track
from .logs import AltitudeKind, FlightLog, LogError, LogFormat, read_log
from .measurements import Channel, Measurements, measurements_from_log
from .parameters import DEFAULT_FREE, ESTIMABLE, FreeParameter, parse_free
from .problem import FitProblem, ShootingSettings
from .statistics import ErrorModel

__all__ = [
    "AltitudeKind",
    "Channel",
    "DEFAULT_FREE",
    "DEFAULT_SIGMA",
    "ESTIMABLE",
    "ErrorModel",
    "FitProblem",
    "FitResult",
    "FitSettings",
    "FlightLog",
    "FreeParameter",
    "LogError",
    "LogFormat",
    "Measurements",
    "ShootingSettings",
    "Track",
    "fit_log",
    "fit_measurements",
    "fit_problem_for",
    "fit_summary",
    "local_east_north",
    "mean_track",
    "measurements_from_log",
    "parse_free",
    "read_log",
    "write_fit_report",
]


def __getattr__(name: str):
    """The report (matplotlib) is imported on first use, so ``launchopt --help`` and ``fit`` parsing stay light."""
    if name in ("fit_summary", "write_fit_report"):
        from . import report

        return getattr(report, name)
    raise AttributeError(f"module 'launchopt.fit' has no attribute {name!r}")


def fit_log(
    path: str | Path,
    scenario: Scenario,
    free=DEFAULT_FREE,
    *,
    format: str | None = None,
    release_time: float | None = None,
    end_time: float | None = None,
    launch_elevation: float | None = None,
    igc_altitude: str = "auto",
    sigma=None,
    settings: FitSettings = FitSettings(),
) -> FitResult:
    """Read a log and fit it: :func:`read_log` -> :func:`measurements_from_log` -> :func:`fit_measurements`.

    Parameters
    ----------
    path : str or Path
        CSV, GPX or IGC log.
    scenario : Scenario
        The launch; its values of the free parameters are the starting point.
    free : str or sequence
        Parameters to estimate, e.g. ``"lift_coefficient,wind_speed=2:10"``.
    format, igc_altitude
        See :func:`read_log`.
    release_time, end_time, launch_elevation
        See :func:`measurements_from_log` (log time [s], altitude [m]).
    sigma, settings
        See :func:`fit_measurements`.
    """
    log = read_log(path, format=format, igc_altitude=igc_altitude)
    measurements = measurements_from_log(log, release_time=release_time, end_time=end_time, launch_elevation=launch_elevation,
                                         ambient_temperature=scenario.site.temperature, max_span=settings.max_span)
    return fit_measurements(scenario, measurements, free=free, sigma=sigma, settings=settings)
