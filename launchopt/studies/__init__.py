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

from .._lazy import lazy_exports

#: Public names and the submodule each lives in, imported on first use (PEP 562): a study imports only
#: what it runs (a one-decision study need not load ``simulate_many``'s batch machinery or the process pools).
_LAZY = {
    "BATCH_COLUMNS": ".batch", "simulate_many": ".batch",
    "DaskExecutor": ".execute", "ExecutionError": ".execute", "ProcessExecutor": ".execute", "SerialExecutor": ".execute",
    "EventEstimate": ".quantity", "estimate_event": ".quantity", "wilson_interval": ".quantity",
    "ResultsMismatchError": ".results",
    "StudyReport": ".runner", "run_study": ".runner",
    "Study": ".spec", "StudyKind": ".spec", "load_study": ".spec", "study_from_dict": ".spec",
    "EVENTS": ".tasks", "TASKS": ".tasks",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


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
