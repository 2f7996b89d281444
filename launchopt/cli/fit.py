"""Command line: ``launchopt fit LOG --scenario FILE --out DIR [--free lift_coefficient,...]``.

Wired into :mod:`launchopt.cli` by ``add_parser(subparsers)``; :func:`run`
returns the exit code (0 converged, 1 done but Ipopt did not converge, 2 bad
input, 3 solver or internal failure), catching the package's errors itself
so that it behaves the same however it is called.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path

from ..errors import LaunchoptError, ScenarioError, SolverError, reraise_interrupt

__all__ = ["add_parser", "run"]

EXIT_OK, EXIT_NOT_SUCCESSFUL, EXIT_BAD_INPUT, EXIT_FAILURE = 0, 1, 2, 3

_DESCRIPTION = """\
Estimate coefficients of the liftoff model from a recorded launch (least squares by multiple
shooting on the model, Ipopt). Writes DIR/fit.json (estimates, standard errors, 95 % intervals,
correlations, identifiability, residual RMS, Ipopt status), DIR/fit_samples.csv (measured, fitted,
residual) and DIR/fit_trajectory.png, fit_residuals.png, fit_correlation.png.

LOG is CSV (time_s, distance_m or lat_deg+lon_deg, altitude_m, optional envelope_temperature_K and
burner_fraction), GPX or IGC. The scenario's values of the free parameters are the starting point;
everything else in it is held fixed. For GPS logs the distance and altitude offsets are estimated too.
The fit covers at most 600 s after the release (later fixes are dropped) and a log denser than the
1-s shooting grid is decimated to it; the notes say so. A log is read only if it is a regular file
of at most 50 MB.
"""

_EPILOG = """\
free parameters (SI; optional bounds as name=lower:upper):
  lift_coefficient, drag_coefficient_lateral, drag_coefficient_vertical, virtual_mass_coefficient,
  inert_mass, heat_loss_coefficient, emissivity, burner_efficiency, wind_speed, wind_gradient,
  wind_exponent, wind_sheltered_speed, wind_shelter_height, *_per_slip (distortion),
  initial_envelope_temperature, initial_height, initial_vertical_speed, initial_ground_speed,
  distance_offset, altitude_offset

exit codes:
  0  converged, results written (check "identifiable" in fit.json)
  1  results written, but Ipopt did not converge
  2  bad input: log, scenario, arguments, or an existing non-empty --out without --force
  3  solver or internal failure
"""


_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


def _number(text: str) -> float:
    """A finite number in plain ASCII decimal notation (float() would also take '1_0', full-width digits, 'nan')."""
    if _DECIMAL.fullmatch(text.strip()) is None or not math.isfinite(float(text)):
        raise argparse.ArgumentTypeError(f"expected a finite number in decimal notation, got {text!r}")
    return float(text)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``fit`` subcommand to an ``argparse`` subparsers object; returns its parser.

    With launchopt's own parser class (:class:`launchopt.cli._Parser`) the arguments are added
    when ``fit`` is parsed, not for ``launchopt --help``: their defaults need :mod:`launchopt.fit`.
    """
    kwargs = dict(help="estimate C_L, C_Dx, C_Dz, heat loss, wind ... from a flight log (CSV, GPX, IGC)",
                  description=_DESCRIPTION, epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    try:
        return subparsers.add_parser("fit", arguments=_add_arguments, **kwargs)
    except TypeError:  # a plain argparse parser: the arguments now
        parser = subparsers.add_parser("fit", **kwargs)
        _add_arguments(parser)
        return parser


def _add_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``launchopt fit``."""
    from ..fit.parameters import DEFAULT_FREE

    parser.add_argument("log", metavar="LOG", help="flight log: .csv, .gpx or .igc")
    parser.add_argument("--scenario", metavar="FILE", required=True, help="scenario YAML of the launch (starting values, fixed parameters)")
    parser.add_argument("--out", metavar="DIR", required=True, help="output directory (created; must be new or empty unless --force)")
    parser.add_argument("--free", metavar="NAMES", default=",".join(DEFAULT_FREE), help=f"comma-separated parameters to estimate (default: {','.join(DEFAULT_FREE)})")
    parser.add_argument("--format", choices=("csv", "gpx", "igc"), help="log format (default: from the suffix)")
    parser.add_argument("--release-time", type=_number, metavar="S", help="log time of the release in seconds (default: the first fix)")
    parser.add_argument("--end-time", type=_number, metavar="S", help="log time after which fixes are ignored, e.g. a touchdown")
    parser.add_argument("--launch-elevation", type=_number, metavar="M", help="altitude of the launch point in the log's datum (m above sea level)")
    parser.add_argument("--igc-altitude", choices=("auto", "pressure", "gnss"), default="auto", help="IGC: which altitude to use (default auto: pressure if recorded)")
    parser.add_argument("--errors", choices=("auto", "white", "gauss_markov"), default="auto",
                        help="position error model: independent, or white jitter plus a drifting Gauss-Markov error (GNSS); "
                        "default auto: gauss_markov for GPS/barometric positions, white for a CSV distance/altitude log")
    parser.add_argument("--correlation-time", type=_number, default=60.0, metavar="S", help="gauss_markov: correlation time of the drift (default 60 s)")
    parser.add_argument("--drift-share", type=_number, default=0.9, metavar="F", help="gauss_markov: share of the error variance that drifts (default 0.9)")
    parser.add_argument("--sigma-distance", type=_number, metavar="M", help="prior standard deviation of the distance errors (default 2 m)")
    parser.add_argument("--sigma-altitude", type=_number, metavar="M", help="prior standard deviation of the height errors (default 3 m)")
    parser.add_argument("--sigma-temperature", type=_number, metavar="K", help="prior standard deviation of the envelope temperature (default 1 K)")
    parser.add_argument("--force", action="store_true", help="replace an existing output directory as a whole")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    parser.set_defaults(run=run)


def _positive(value: float | None, option: str) -> None:
    if value is not None and not (math.isfinite(value) and value > 0.0):
        raise ScenarioError(f"expected a positive number, got {value:g}", None, option)


def _fit(args: argparse.Namespace) -> int:
    from ..fit import FitSettings, fit_log, write_fit_report
    from ..fit.measurements import Channel
    from ..fit.statistics import ErrorModel
    from ..output import MARKER_NAME, check_output_directory, output_directory
    from ..scenario import load_scenario

    for value, option in ((args.sigma_distance, "--sigma-distance"), (args.sigma_altitude, "--sigma-altitude"),
                          (args.sigma_temperature, "--sigma-temperature"), (args.correlation_time, "--correlation-time")):
        _positive(value, option)
    if not 0.0 <= args.drift_share < 1.0:
        raise ScenarioError(f"expected a share in [0, 1), got {args.drift_share:g}", None, "--drift-share")
    inputs = (args.log, args.scenario)
    check_output_directory(args.out, args.force, inputs)  # refused before any work
    scenario = load_scenario(args.scenario)
    sigma = {c: v for c, v in ((Channel.DISTANCE, args.sigma_distance), (Channel.HEIGHT, args.sigma_altitude),
                                (Channel.ENVELOPE_TEMPERATURE, args.sigma_temperature)) if v is not None}
    settings = FitSettings(error_model=None if args.errors == "auto" else ErrorModel(args.errors), drift_share=args.drift_share, correlation_time=args.correlation_time)
    result = fit_log(args.log, scenario, args.free, format=args.format, release_time=args.release_time, end_time=args.end_time,
                     launch_elevation=args.launch_elevation, igc_altitude=args.igc_altitude, sigma=sigma, settings=settings)
    with output_directory(args.out, force=args.force, inputs=inputs) as staging:
        write_fit_report(result, staging, plots=not args.no_plots)
        written = sorted(p.name for p in staging.iterdir() if p.name != MARKER_NAME)
    if not args.quiet:
        print(format_fit(result))
        print(f"  wrote {Path(args.out)}/: {', '.join(written)}")
    return EXIT_OK if result.success else EXIT_NOT_SUCCESSFUL


def format_fit(result) -> str:
    """A short human summary of a fit."""
    from ..fit.parameters import ESTIMABLE

    level = round(100 * result.settings.confidence)
    lines = [f"{result.scenario.name}: fit to {result.measurements.source} ({result.time.size} samples over {result.time[-1]:.0f} s)",
             f"  Ipopt: {result.status}, {result.iterations} iterations; {result.message}",
             f"  {'parameter':30s} {'estimate':>11s} {'std. error':>11s}   {level} % interval"]
    for i, name in enumerate(result.names):
        se, (low, high) = result.standard_errors[i], result.intervals[i]
        spread = f"{se:11.4g}   [{low:.4g}, {high:.4g}]" if math.isfinite(se) else f"{'-':>11s}   (not determined)"
        unit = f" {result.units[i]}" if result.units[i] else ""
        offset = ESTIMABLE[name].kind == "offset"
        verdict = "  (log offset)" if offset else "" if result.identifiable[i] else f"  NOT IDENTIFIED: {result.analysis.reasons[i]}"
        lines.append(f"  {name:30s} {result.estimates[i]:11.4g} {spread}{unit}{verdict}")
    for channel in result.channels:
        lines.append(f"  residual RMS {channel.value}: {result.residual_rms[channel]:.3g}; error model {result.error_models[channel].value}, "
                     f"sigma {result.sigma[channel]:.3g}")
    lines += [f"  note: {note}" for note in result.notes]
    return "\n".join(lines)


def _say(prefix: str, exc: BaseException) -> None:
    """One line on stderr, whatever the message holds (newlines and control characters escaped)."""
    text = str(exc)
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    print(f"launchopt: {prefix}{text}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Run ``launchopt fit`` for parsed arguments; returns the exit code."""
    try:
        return _fit(args)
    except SolverError as exc:
        _say("solver failure: ", exc)
        return EXIT_FAILURE
    except (LaunchoptError, ValueError) as exc:  # LogError, ScenarioError, ParameterError, OutputExistsError
        _say("error: ", exc)
        return EXIT_BAD_INPUT
    except RuntimeError as exc:  # CasADi evaluation errors
        reraise_interrupt(exc)
        _say("solver failure: ", exc)
        return EXIT_FAILURE
    except OSError as exc:
        _say("error: cannot write output: ", exc)
        return EXIT_FAILURE
    except MemoryError:
        print("launchopt: error: out of memory (a log that large should have been refused or decimated: please report it)", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # noqa: BLE001 - last resort: a bug of ours, reported in one line
        if os.environ.get("LAUNCHOPT_DEBUG"):
            raise
        _say("internal error: ", RuntimeError(f"{exc.__class__.__name__}: {exc} (a bug: please report it; set LAUNCHOPT_DEBUG=1 for the traceback)"))
        return EXIT_FAILURE
