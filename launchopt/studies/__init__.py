"""Scenario studies: grids and Monte Carlo over dotted scenario keys, run anywhere, never lost.

Public API::

    study = load_study("problems/study_wind_sweep.yaml")
    report = run_study(study, "out/sweep", workers=4, resume=True)   # results.csv, study.json, figures
    columns = simulate_many(scenario, {"wind.speed": speeds})       # vectorised, numpy columns

Layout: :mod:`.keys` (dotted keys, units), :mod:`.spec` (study files),
:mod:`.tasks` (what a point computes), :mod:`.execute` (serial, process and
Dask executors), :mod:`.results` (results.csv, study.json), :mod:`.runner`
(resumable runs), :mod:`.quantity` (event probability), :mod:`.batch`
(``simulate_many``), :mod:`.figures`.
"""

from .batch import BATCH_COLUMNS, simulate_many
from .execute import DaskExecutor, ExecutionError, ProcessExecutor, SerialExecutor
from .quantity import EventEstimate, estimate_event, wilson_interval
from .results import ResultsMismatchError
from .runner import StudyReport, run_study
from .spec import Study, StudyKind, load_study, study_from_dict
from .tasks import EVENTS, TASKS

__all__ = [
    "BATCH_COLUMNS",
    "DaskExecutor",
    "EVENTS",
    "EventEstimate",
    "ExecutionError",
    "ProcessExecutor",
    "ResultsMismatchError",
    "SerialExecutor",
    "Study",
    "StudyKind",
    "StudyReport",
    "TASKS",
    "estimate_event",
    "load_study",
    "run_study",
    "simulate_many",
    "study_from_dict",
    "wilson_interval",
]
