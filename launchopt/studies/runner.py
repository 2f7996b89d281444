"""Run a whole study into a directory: resumable results, record, progress and figures.

``DIR/results.csv`` gets one row per point in input order, failures
included, rewritten atomically as chunks complete (at most every
``flush_seconds``, and whenever the run stops, Ctrl-C included). A run
killed outright loses at most the chunks finished since the last write;
``resume=True`` keeps the rows already in ``results.csv`` (after checking that
they belong to this study) and computes only the missing points.
``DIR/study.json`` records the study, package versions, the seed, counts,
the event estimate and the timings of every run.

``force=True`` never deletes before the end: a non-empty ``DIR`` is checked to
be launchopt's (:func:`launchopt.output.check_replaceable`), the run writes
into the staging folder ``.DIR.launchopt-staging`` beside it
(:func:`launchopt.output.staging_path`), and only a complete run replaces
``DIR`` with it. An interrupted forced run leaves ``DIR`` as it was and its
progress in the staging folder; ``resume=True`` continues there when it
exists (and then replaces ``DIR``), else in ``DIR`` itself.
"""

from __future__ import annotations

import collections
import datetime
import itertools
import math
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import raise_noted_interrupt
from ..output import MARKER_NAME, OutputExistsError, check_replaceable, hold_directory, read_marker, replace_directory, staging_path, write_marker
from .execute import ChunkJob, Executor, ProcessExecutor, SerialExecutor, WarmStartPlan, available_cpus
from .progress import Progress
from .results import (
    RESULTS_NAME,
    STUDY_NAME,
    ResultsMismatchError,
    format_cell,
    package_versions,
    parse_cell,
    read_results,
    read_study_json,
    write_results,
    write_study_json,
)
from .spec import Study, StudyKind, StudySolver

if TYPE_CHECKING:
    from .quantity import EventEstimate

__all__ = ["StudyReport", "run_study", "default_chunk_size", "chunk_sizes"]

_MAX_CHUNK = 64


@dataclass(frozen=True)
class StudyReport:
    """What a run of :func:`run_study` did and found."""

    study: Study
    directory: Path
    rows: dict  #: index -> CSV row (text cells), every point
    computed: int  #: points computed by this run
    reused: int  #: points kept from an earlier run (resume)
    successes: int
    failures: int
    internal_errors: int  #: failures from unexpected exceptions (bugs), see the rows' messages
    by_status: dict
    estimate: EventEstimate | None
    figures: tuple[Path, ...] = ()
    record: dict = field(default_factory=dict)

    @property
    def first_failure(self) -> str | None:
        """Message of the first failed point, or None."""
        for index in sorted(self.rows):
            if self.rows[index].get("success") != "True":
                return f"point {index}: {self.rows[index].get('message', '')}"
        return None


def default_chunk_size(points: int, workers: int) -> int:
    """About four chunks per worker (serial) or sixteen (parallel), at most 64 points each."""
    per_worker = 4 if workers <= 1 else 16
    return max(1, min(_MAX_CHUNK, math.ceil(points / (per_worker * max(1, workers)))))


def chunk_sizes(points: int, workers: int, chunk_size: int | None = None) -> list[int]:
    """Sizes of the consecutive chunks of ``points`` points (a results write per chunk at most).

    Given ``chunk_size``, or in one process: equal chunks (:func:`default_chunk_size`).
    In parallel, guided: each chunk takes a quarter of the remaining points'
    share per worker (at most 64, at least 1), so the chunks shrink towards
    the end and no worker idles long while another finishes a big last one
    (four chunks of 62 points per worker had left one idle for up to 4 s).
    """
    if chunk_size or workers <= 1:
        size = chunk_size or default_chunk_size(points, workers)
        return [min(size, points - k) for k in range(0, points, size)]
    sizes, left = [], points
    while left > 0:
        size = max(1, min(_MAX_CHUNK, math.ceil(left / (4 * workers))))
        sizes.append(size)
        left -= size
    return sizes


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _directories(directory: Path, resume: bool, force: bool, source: str | None) -> tuple[Path, Path | None]:
    """Where this run writes, and the folder it replaces at the end (None: it writes in place)."""
    if os.path.lexists(directory) and (directory.is_symlink() or not directory.is_dir()):
        raise OutputExistsError(f"{directory}: exists and is not a directory")
    staging = staging_path(directory)
    inputs = (source,) if source else ()
    if resume and staging.is_dir():
        check_replaceable(directory, inputs)
        return staging, directory  # an interrupted forced run: continue it, then replace
    busy = directory.is_dir() and any(directory.iterdir())
    if resume or not busy:
        return directory, None
    if not force:
        raise OutputExistsError(
            f"{directory}: output directory exists and is not empty; pass --resume to continue the study in it, "
            "--force to replace it, or choose another --out"
        )
    check_replaceable(directory, inputs)  # refused now, before any work, not at the end
    if os.path.lexists(staging):
        if staging.is_symlink() or not staging.is_dir() or (any(staging.iterdir()) and read_marker(staging) is None):
            raise OutputExistsError(f"{staging}: is in the way of the forced run's staging folder and was not written by launchopt")
        with hold_directory(staging):  # not while another run writes into it
            shutil.rmtree(staging)  # an earlier forced run's progress; --force starts again
    return staging, directory


def _clear_stale_temporaries(directory: Path) -> None:
    for stale in (*directory.glob(f".{RESULTS_NAME}-*"), *directory.glob(f".{STUDY_NAME}-*")):
        stale.unlink(missing_ok=True)  # temporary files of an atomic write that was killed


def _previous_rows(study: Study, directory: Path) -> tuple[dict, list]:
    """Rows and run records of an earlier run of the same study in ``directory``."""
    record = read_study_json(directory / STUDY_NAME)
    results = directory / RESULTS_NAME
    if record is None:
        if results.exists() or any(p.name != MARKER_NAME for p in directory.iterdir()):
            raise ResultsMismatchError(f"{directory}: no {STUDY_NAME} to resume from; choose another --out or pass --force")
        return {}, []
    if record.get("study", {}).get("fingerprint") != study.fingerprint():
        raise ResultsMismatchError(
            f"{directory}: holds the results of another study (or of this file before an edit); "
            "choose another --out, or pass --force to start again"
        )
    rows = read_results(results)
    for index, row in rows.items():
        if not 0 <= index < len(study):
            raise ResultsMismatchError(f"{results}: row index {index} is outside the study's {len(study)} points")
        for key, value in study.points[index].items():
            if row.get(key, "") != format_cell(value):
                raise ResultsMismatchError(f"{results}: point {index} has {key}={row.get(key)!r}, the study asks for {format_cell(value)}")
    return rows, list(record.get("runs", []))


def _choose_executor(executor: Executor | None, workers: int | None, missing: int, chunk_size: int | None) -> Executor:
    if executor is not None:
        return executor
    workers = available_cpus() if workers is None else min(workers, available_cpus())  # more processes than CPUs only slow down
    size = chunk_size or default_chunk_size(missing, workers)
    if workers <= 1 or missing <= size:
        return SerialExecutor()
    return ProcessExecutor(workers)


def _counts(study: Study, rows: dict) -> dict[str, Any]:
    by_status = collections.Counter(row.get("status", "") for row in rows.values())
    successes = sum(row.get("success") == "True" for row in rows.values())
    estimate = None
    if study.kind is StudyKind.MONTE_CARLO and study.event is not None:
        from .quantity import estimate_event  # a Monte Carlo study's event probability

        answers = [parse_cell(rows[i].get(f"event_{study.event}", "")) if i in rows else None for i in range(len(study))]
        estimate = estimate_event(answers, study.event, study.confidence)
    return {
        "points": len(study),
        "done": len(rows),
        "successes": successes,
        "failures": len(rows) - successes,
        "internal_errors": by_status.get("internal_error", 0),
        "by_status": dict(sorted(by_status.items())),
        "estimate": estimate,
    }


def run_study(
    study: Study,
    directory: str | Path,
    *,
    executor: Executor | None = None,
    workers: int | None = None,
    resume: bool = False,
    force: bool = False,
    chunk_size: int | None = None,
    progress: bool | None = None,
    flush_seconds: float = 1.0,
    figures: bool = True,
) -> StudyReport:
    """Compute a study's points into ``directory`` (see the module docstring).

    Parameters
    ----------
    study : Study
        From :func:`launchopt.studies.load_study`.
    directory : str or Path
        Output directory; must be new or empty unless ``resume`` or ``force``.
    executor : Executor, optional
        Where the chunks run. Default: ``workers`` local processes, or this
        process when ``workers`` is 1 or the work fits in one chunk.
    workers : int, optional
        Local processes when no executor is given (default, and at most: the
        CPUs this process may use).
    resume : bool
        Keep the rows of an earlier run of the same study; compute the rest.
    force : bool
        Replace a non-empty ``directory`` that launchopt wrote, at the end of a
        complete run (see the module docstring); until then the run writes
        into :func:`launchopt.output.staging_path` of ``directory``.
    chunk_size : int, optional
        Points per chunk (default :func:`default_chunk_size`).
    progress : bool, optional
        Progress on stderr (:mod:`launchopt.studies.progress`): True a bar, False
        nothing; default: a bar on a terminal, else a line every 10 % or 30 s.
    flush_seconds : float
        Least time between two writes of results.csv while running; 0 writes
        after every chunk. [s]
    figures : bool
        Write the PNG figures at the end.

    Raises
    ------
    OutputExistsError
        ``directory`` is busy and neither ``resume`` nor ``force`` is given,
        ``force`` may not replace it (not launchopt's, holds the study file),
        or another run is writing into it.
    ResultsMismatchError
        ``resume`` into the results of another study.
    ExecutionError
        A worker or the cluster was lost (the finished rows are saved).
    """
    started, wall_start = _now(), time.perf_counter()
    directory = Path(os.path.abspath(directory))
    work, replaces = _directories(directory, resume, force, study.source)
    work.mkdir(parents=True, exist_ok=True)
    with hold_directory(work):
        _clear_stale_temporaries(work)
        rows, runs = _previous_rows(study, work) if resume else ({}, [])
        reused = len(rows)
        written = [RESULTS_NAME, STUDY_NAME, *(read_marker(work) or {}).get("files", [])]
        write_marker(work, written)  # before the results, so even a killed run's folder is launchopt's
        record = _compute(study, work, rows, runs, started, wall_start, executor, workers, chunk_size, progress, flush_seconds)
        paths = _figures(study, work, rows, record) if figures else ()
        write_marker(work, [*written, *(p.name for p in paths)])
        if replaces is not None:
            replace_directory(work, replaces, (study.source,) if study.source else ())
            paths = tuple(directory / p.name for p in paths)
    counts = _counts(study, rows)
    return StudyReport(
        study=study, directory=directory, rows=rows, computed=len(rows) - reused, reused=reused,
        successes=counts["successes"], failures=counts["failures"], internal_errors=counts["internal_errors"],
        by_status=counts["by_status"], estimate=counts["estimate"], figures=paths, record=record,
    )


def _warm_start_plan(study: Study) -> WarmStartPlan | None:
    """The warm starts of a study solved by the NLP with ``warm_start`` (each key's span over the study's points); else None."""
    if not study.warm_start:
        return None
    spans = []
    for key in study.keys:
        values = [point.get(key.path) for point in study.points]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        spans.append(float(max(values) - min(values)) if numeric and values else None)
    return WarmStartPlan(study.fingerprint(), tuple(key.path for key in study.keys), tuple(spans))


def _compute(study, work, rows, runs, started, wall_start, executor, workers, chunk_size, progress, flush_seconds):
    """Compute the missing points into ``work`` (rows and study.json saved as they come); returns the record."""
    reused = len(rows)
    missing = [i for i in range(len(study)) if i not in rows]
    shooting = study.solver is StudySolver.SHOOTING  # every point together, in this process (its grid on the CPUs' threads)
    chosen = SerialExecutor() if shooting else _choose_executor(executor, workers, len(missing), chunk_size)
    sizes = chunk_sizes(len(missing), chosen.workers, chunk_size)
    size = max(sizes, default=0)
    events = (study.event,) if study.event else tuple(study.task.events)
    point_base = study.point_base()
    starts = [0, *itertools.accumulate(sizes)]
    warm = _warm_start_plan(study)
    jobs = [
        ChunkJob(study.task.target, study.options, point_base, events, study.source, tuple((i, study.points[i]) for i in missing[a:b]), warm)
        for a, b in zip(starts[:-1], starts[1:])
    ]
    input_keys = [key.path for key in study.keys]
    run = {"started": started, "executor": "shooting" if shooting else chosen.name, "workers": chosen.workers, "chunk_size": size,
           "chunks": len(sizes), "reused": reused, "solver": None if study.solver is None else study.solver.value,
           "warm_start": study.warm_start}
    record: dict[str, Any] = {"study": study.describe(), "status": "running", "versions": package_versions(), "runs": runs + [run]}
    point_seconds = 0.0

    def save(status: str) -> None:
        write_results(work / RESULTS_NAME, rows, input_keys)
        counts = _counts(study, rows)
        estimate = counts.pop("estimate")
        run.update(computed=len(rows) - reused, wall_s=time.perf_counter() - wall_start, points_s=point_seconds, finished=_now())
        record.update(status=status, counts=counts, estimate=None if estimate is None else estimate.as_dict(),
                      versions=package_versions())  # the packages this run has used by now
        write_study_json(work / STUDY_NAME, record)

    write_study_json(work / STUDY_NAME, record)  # first the record, so a results file always has one
    save("running")
    bar = Progress(len(study), reused, progress, study.name, failed=sum(row.get("success") != "True" for row in rows.values()))
    last_write = time.monotonic()
    if shooting:
        from .shooting_rows import shooting_results

        stream = shooting_results(study, missing, sizes)
    else:
        stream = chosen.results(jobs)
    try:
        for results in stream:
            raise_noted_interrupt()  # a Ctrl-C or SIGTERM that CasADi swallowed while computing this chunk
            for result in results:
                rows[result.index] = result.row
                point_seconds += result.seconds
            bar.update(len(results), failed=sum(result.row.get("success") != "True" for result in results))
            if time.monotonic() - last_write >= flush_seconds:
                write_results(work / RESULTS_NAME, rows, input_keys)
                last_write = time.monotonic()
    except BaseException:
        stream.close()
        save("interrupted")
        raise
    finally:
        bar.close()
    stream.close()
    save("complete")
    return record


def _figures(study: Study, work: Path, rows: dict, record: dict) -> tuple[Path, ...]:
    """Write the study's figures into ``work`` and note them in study.json."""
    from .figures import write_study_figures

    figure_start = time.perf_counter()
    paths = tuple(write_study_figures(study, rows, work))
    record["runs"][-1]["figures_s"] = time.perf_counter() - figure_start
    record["figures"] = [p.name for p in paths]
    record["versions"] = package_versions()  # matplotlib's too, now that it drew them
    skipped = [o for o in study.outputs if not any(o in row for row in rows.values())]
    if skipped:
        record["figures_skipped"] = {o: "no point has this summary field (misspelt, or every point failed)" for o in skipped}
    write_study_json(work / STUDY_NAME, record)
    return paths
