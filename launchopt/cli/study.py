"""Command line: ``launchopt study FILE --out DIR [--workers N] [--scheduler ADDRESS] [--resume]``.

Wired into :mod:`launchopt.cli` with ``add_parser(commands)`` and, for the
``study`` command, ``return cli_study.run(args)``. Exit codes as for the
other commands: 0 every point succeeded; 1 the study is complete but some
points failed (their rows say why); 2 bad input (study file, arguments, an
output directory that is busy or holds another study); 3 a worker or the
cluster was lost, or a point hit an internal error; 130 interrupted (Ctrl-C),
143 terminated (SIGTERM, handled like Ctrl-C: study.json says ``interrupted``).
After 3, 130 or 143 the finished rows are saved: run again with ``--resume``.
With ``--force`` the run writes into ``.DIR.launchopt-staging`` beside DIR and
replaces DIR only when complete, so an interrupted forced run keeps the old
DIR; ``--resume`` then continues in the staging folder.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import time

from ..errors import Terminated, clear_interrupts, note_interrupt

__all__ = ["add_parser", "run"]

EXIT_OK, EXIT_NOT_SUCCESSFUL, EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 3, 130, 143

_DESCRIPTION = """\
Run a study: a scenario file with a 'study:' block that varies dotted scenario keys over a
grid (Cartesian product, last key fastest) or a Monte Carlo sample. Writes DIR/results.csv
(one row per point in input order: inputs in SI, success, status, message, every summary
field; failed points included), DIR/study.json (versions, seed, counts, event probability,
timings) and PNG figures. See problems/study_*.yaml.
"""

_EPILOG = """\
exit codes:
  0    every point succeeded
  1    the study is complete, but some points failed (see their rows)
  2    bad input: study file, arguments, a busy --out without --resume/--force
  3    a worker or the cluster was lost, or a point hit an internal error
  130  interrupted (Ctrl-C); 143 terminated (SIGTERM)
after 3, 130 or 143 the finished rows are kept: run the same command with --resume.
--force writes into .DIR.launchopt-staging beside DIR and replaces DIR (only a folder
launchopt wrote) when the run completes; --resume continues an interrupted forced run there.
on a Dask cluster, a study with no worker for 60 s fails with exit 3.
"""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``study`` subcommand to an argparse subparsers object; returns its parser."""
    parser = subparsers.add_parser(
        "study",
        help="run a sweep or Monte Carlo study and write results.csv, study.json and figures",
        description=_DESCRIPTION,
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", metavar="FILE", help="study YAML file (a scenario with a 'study:' block)")
    parser.add_argument("--out", metavar="DIR", required=True, help="output directory (new or empty, unless --resume or --force)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes (default and at most: the CPUs available; 1 runs in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on this dask.distributed scheduler (needs launchopt[dask])")
    parser.add_argument("--resume", action="store_true", help="keep the rows already in DIR/results.csv and compute only the missing points")
    parser.add_argument("--force", action="store_true", help="replace an output directory that launchopt wrote, when the run completes")
    parser.add_argument("--chunk-size", type=int, metavar="N", help="points per work unit (default: about 4 per worker, at most 64)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    parser.add_argument("--quiet", action="store_true", help="no progress (a bar on a terminal, a line every 10 %% or 30 s in a log) and nothing printed on success")
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the ``study`` subcommand for parsed ``args``; returns the exit code."""
    from ..errors import LaunchoptError, ScenarioError
    from ..output import OutputExistsError
    from ..studies import ExecutionError, ResultsMismatchError, load_study, run_study

    problem = _count_problem(args)
    if problem is not None:
        print(f"launchopt: error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    _cap_workers(args)
    executor = None
    try:
        study = load_study(args.file)
        executor = _executor(args.scheduler)
        start = time.perf_counter()
        with _terminate_as_interrupt():
            report = run_study(
                study, args.out, executor=executor, workers=args.workers, resume=args.resume, force=args.force,
                chunk_size=args.chunk_size, progress=False if args.quiet else None, figures=not args.no_plots,
            )
    except (ScenarioError, OutputExistsError, ResultsMismatchError) as exc:
        print(f"launchopt: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ExecutionError as exc:
        print(f"launchopt: failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt as exc:
        return _interrupted(args, terminated=isinstance(exc, Terminated))
    except LaunchoptError as exc:
        print(f"launchopt: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"launchopt: error: cannot write output: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        if executor is not None:
            executor.close()
    if not args.quiet:
        print(format_report(report, time.perf_counter() - start))
    if report.internal_errors:
        print(f"launchopt: {report.internal_errors} point(s) hit an internal error (status internal_error in results.csv); please report it", file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK if report.failures == 0 else EXIT_NOT_SUCCESSFUL


def _count_problem(args: argparse.Namespace) -> str | None:
    """What is wrong with --workers or --chunk-size (each a whole number >= 1 when given), or None."""
    for name in ("workers", "chunk_size"):
        value = getattr(args, name, None)
        if value is not None and value < 1:
            return f"--{name.replace('_', '-')}: expected a whole number >= 1, got {value}"
    return None


def _cap_workers(args: argparse.Namespace) -> None:
    """At most as many --workers as CPUs are available (with a notice)."""
    from ..studies.execute import available_cpus

    cpus = available_cpus()
    if args.workers is not None and args.workers > cpus:
        print(f"launchopt: notice: --workers {args.workers} capped at the {cpus} CPU(s) available", file=sys.stderr)
        args.workers = cpus


def _executor(scheduler: str | None):
    """A Dask executor on ``scheduler``, or None (local processes)."""
    if not scheduler:
        return None
    from ..studies import DaskExecutor

    return DaskExecutor(scheduler)


def _interrupted(args: argparse.Namespace, terminated: bool) -> int:
    """Say where the finished points are after Ctrl-C or SIGTERM; exit code 130 or 143."""
    from ..output import staging_path

    staging = staging_path(args.out)
    where = f"{staging}/results.csv ({args.out} is unchanged until the run completes)" if (args.force or args.resume) and staging.is_dir() else f"{args.out}/results.csv"
    print(f"launchopt: {'terminated' if terminated else 'interrupted'}; the finished points are in {where}: run again with --resume", file=sys.stderr)
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


@contextlib.contextmanager
def _terminate_as_interrupt():
    """While running, SIGTERM raises :class:`~launchopt.errors.Terminated` (once; a second one is ignored during the
    cleanup) and Ctrl-C KeyboardInterrupt, each noted first: a handler that runs inside CasADi may be turned into a
    RuntimeError or swallowed by a retried cvodes step, and the note lets the run end all the same
    (:func:`~launchopt.errors.reraise_interrupt`, :func:`~launchopt.errors.raise_noted_interrupt`)."""

    def terminated(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        note_interrupt(Terminated)
        raise Terminated

    def interrupted(signum, frame):
        note_interrupt(KeyboardInterrupt)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, terminated)
        previous_int = signal.signal(signal.SIGINT, interrupted) if signal.getsignal(signal.SIGINT) is signal.default_int_handler else None
    except ValueError:  # not the main thread: signals stay as they are
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        if previous_int is not None:
            signal.signal(signal.SIGINT, previous_int)
        clear_interrupts()


def format_report(report, seconds: float) -> str:
    """A few lines on what a study run did and found."""
    study = report.study
    run_record = report.record["runs"][-1]
    lines = [
        f"{study.name}  [{study.task.name}, {study.kind.value}, {len(study)} points]",
        f"  computed {report.computed} point(s), kept {report.reused} from an earlier run, in {seconds:.1f} s "
        f"({run_record['executor']}, {run_record['workers']} worker(s))",
        f"  {report.successes} succeeded, {report.failures} failed; status: "
        + ", ".join(f"{status} {count}" for status, count in report.by_status.items()),
    ]
    if report.failures:
        lines.append(f"  first failure: {report.first_failure}")
    if report.estimate is not None and report.estimate.probability is not None:
        e = report.estimate
        lines.append(
            f"  P({e.event.replace('_', ' ')}) = {e.probability:.3f} ({e.happened}/{e.trials}), "
            f"{100 * e.confidence:g} % interval [{e.interval[0]:.3f}, {e.interval[1]:.3f}] (Wilson)"
        )
        if e.unanswered:
            low, high = e.bounds_with_unanswered
            lines.append(
                f"  {e.unanswered} point(s) could not answer (failed, or the event undetermined) and are left out; "
                f"counting them either way gives [{low:.3f}, {high:.3f}]"
            )
    for output, reason in report.record.get("figures_skipped", {}).items():
        lines.append(f"  no figure of {output!r}: {reason}")
    written = ["results.csv", "study.json", *(p.name for p in report.figures)]
    lines.append(f"  wrote {report.directory}/: {', '.join(written)}")
    return "\n".join(lines)
