"""A Dask study whose only worker (and its nanny) is killed fails with exit 3 within the stated time.

Reproducer of issue 18: killing the only Dask worker together with its nanny hung
the study. A real scheduler and a real worker run as processes; the worker's whole
process group is killed with SIGKILL, so nothing replaces it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

distributed = pytest.importorskip("distributed")

from launchopt.studies import DaskExecutor, ExecutionError, run_study, study_from_dict  # noqa: E402

TIMEOUT = 2.0  # s without a worker before the study fails (the default, NO_WORKER_TIMEOUT, is 60 s)


def _dask(*arguments):
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_" + arguments[0], *arguments[1:]],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(process):
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)


def test_a_lost_worker_with_no_replacement_is_an_execution_error_in_time(case_u_path, tmp_path):
    scheduler_file = tmp_path / "scheduler.json"
    scheduler = _dask("scheduler", "--scheduler-file", str(scheduler_file), "--port", "0", "--no-dashboard")
    worker = None
    try:
        deadline = time.monotonic() + 30.0
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        worker = _dask("worker", "--scheduler-file", str(scheduler_file), "--nthreads", "1", "--nworkers", "1", "--no-dashboard")
        with distributed.Client(scheduler_file=str(scheduler_file), timeout="20s") as client:
            client.wait_for_workers(1, timeout=30)
            _stop(worker)  # the worker and its nanny: nothing restarts it
            while client.nthreads() and time.monotonic() < deadline + 30.0:
                time.sleep(0.05)
            data = yaml.safe_load(case_u_path.read_text())
            study = study_from_dict({**data, "study": {"grid": {"wind.speed": ["6 kn", "11 kn"]}}})
            start = time.monotonic()
            with pytest.raises(ExecutionError, match=f"no worker for {TIMEOUT:g} s"):
                run_study(study, tmp_path / "out", executor=DaskExecutor(client=client, no_worker_timeout=TIMEOUT), figures=False, progress=False)
            assert time.monotonic() - start < TIMEOUT + 5.0
        assert json.loads((tmp_path / "out" / "study.json").read_text())["status"] == "interrupted"
    finally:
        if worker is not None:
            _stop(worker)
        _stop(scheduler)


def test_the_timeout_must_be_positive():
    with pytest.raises(ValueError, match="no_worker_timeout"):
        DaskExecutor(client=object(), no_worker_timeout=0)
