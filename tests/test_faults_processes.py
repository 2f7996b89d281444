"""Killing a study: no worker left running, nothing lost, and --resume gives the same rows.

Reproducers of issue 18: ``kill -9`` or ``kill -TERM`` of a study left its spawn
workers and multiprocessing's resource tracker running indefinitely, and SIGTERM
left study.json saying "running". Each test starts the real command line with two
worker processes, kills it once rows are being written, and checks that every
process it started is gone within a few seconds.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from launchopt.studies import load_study, run_study

GONE_WITHIN = 5.0  # s for the workers and the resource tracker to end after their parent
POINTS = 1600  # about 1.2 s of work for two workers after their ~2.5 s start: killed mid-run


@pytest.fixture(scope="module")
def study_file(case_u_path, tmp_path_factory):
    data = yaml.safe_load(case_u_path.read_text())
    data["study"] = {"grid": {"wind.speed": {"start": "2 kn", "stop": "16 kn", "num": 80}, "balloon.inert_mass": {"start": "700 kg", "stop": "900 kg", "num": 20}}}
    path = tmp_path_factory.mktemp("study") / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def whole(study_file, tmp_path_factory):
    """results.csv of the same study run without interruption, in this process."""
    out = tmp_path_factory.mktemp("whole") / "out"
    run_study(load_study(study_file), out, workers=1, figures=False, progress=False)
    return (out / "results.csv").read_bytes()


def _children(pid: int) -> set[int]:
    """Every descendant of ``pid`` (from /proc)."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a zombie has ended (nobody reaped it yet)


def _start_and_kill(study_file, out, sig):
    process = subprocess.Popen(
        [sys.executable, "-m", "launchopt", "study", str(study_file), "--out", str(out), "--workers", "2", "--no-plots", "--quiet"],
        stderr=subprocess.PIPE, text=True,
    )
    children: set[int] = set()
    deadline = time.monotonic() + 60.0
    try:
        while time.monotonic() < deadline and process.poll() is None:
            children |= _children(process.pid)
            results = out / "results.csv"
            if len(children) >= 3 and results.exists() and len(results.read_text().splitlines()) > 1:
                break  # two workers and the resource tracker, and rows on disk
            time.sleep(0.02)
        assert process.poll() is None, "the study ended before it was killed: make it longer"
        process.send_signal(sig)
        stderr = process.communicate(timeout=30)[1]
    finally:
        if process.poll() is None:
            process.kill()
    gone_by = time.monotonic() + GONE_WITHIN
    while time.monotonic() < gone_by and any(_running(pid) for pid in children):
        time.sleep(0.05)
    return process.returncode, stderr, [pid for pid in children if _running(pid)]


def _rows(out):
    with open(out / "results.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def test_kill_9_leaves_no_worker_running_and_resumes(study_file, tmp_path, whole):
    out = tmp_path / "out"
    code, stderr, left = _start_and_kill(study_file, out, signal.SIGKILL)
    assert code == -signal.SIGKILL
    assert left == [], f"still running {GONE_WITHIN} s after kill -9: {left}"
    done = len(_rows(out))
    assert 0 < done < POINTS
    report = run_study(load_study(study_file), out, workers=1, resume=True, figures=False, progress=False)
    assert (report.reused, report.computed) == (done, POINTS - done)
    assert (out / "results.csv").read_bytes() == whole


def test_sigterm_is_an_interruption_like_ctrl_c(study_file, tmp_path, whole):
    out = tmp_path / "out"
    code, stderr, left = _start_and_kill(study_file, out, signal.SIGTERM)
    assert code == 143 and "terminated; the finished points are in" in stderr and "--resume" in stderr
    assert "Traceback" not in stderr
    assert left == []
    record = json.loads((out / "study.json").read_text())
    assert record["status"] == "interrupted"
    done = len(_rows(out))
    assert record["counts"]["done"] == done and 0 < done < POINTS
    report = run_study(load_study(study_file), out, workers=1, resume=True, figures=False, progress=False)
    assert report.reused == done and (out / "results.csv").read_bytes() == whole
    assert json.loads((out / "study.json").read_text())["status"] == "complete"


def test_a_worker_dies_with_its_parent_even_before_its_first_chunk():
    """The initializer itself: a worker whose parent is already gone ends at once."""
    code = subprocess.run(
        [sys.executable, "-c", "import os; from launchopt.studies.execute import _die_with_parent; _die_with_parent(os.getppid() + 1); print('alive')"],
        capture_output=True, text=True, timeout=60,
    )
    assert code.returncode == 1 and "alive" not in code.stdout
    if sys.platform.startswith("linux"):
        probe = "import ctypes, os; from launchopt.studies.execute import _die_with_parent; _die_with_parent(os.getppid()); "
        probe += "value = ctypes.c_int(); ctypes.CDLL(None).prctl(2, ctypes.byref(value), 0, 0, 0); print(value.value)"  # PR_GET_PDEATHSIG
        shown = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
        assert shown.stdout.strip() == str(int(signal.SIGKILL))


def test_sigterm_during_a_shooting_study_ends_it_and_it_resumes(tmp_path):
    """A shooting study spends its time inside CasADi (the batch grid, the stacked cvodes verification); a
    signal raised there comes back from CasADi as a RuntimeError, which must not pass for a solver failure."""
    from launchopt.scenario import read_yaml

    data = read_yaml(Path(__file__).resolve().parents[1] / "problems" / "study_launch_envelope.yaml")
    data["study"]["grid"] = {"wind.speed": {"start": "9 kn", "stop": "16 kn", "num": 40},
                             "balloon.inert_mass": {"start": "700 kg", "stop": "850 kg", "num": 25}}
    study_file = tmp_path / "envelope.yaml"
    study_file.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "launchopt", "study", str(study_file), "--out", str(out), "--workers", "1",
                                "--no-plots", "--quiet"], stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and process.poll() is None and not (out / "study.json").exists():
            time.sleep(0.01)
        time.sleep(0.3)  # into the bracketing: compiled grids and cvodes
        assert process.poll() is None, "the study ended before it was signalled: make it longer"
        process.send_signal(signal.SIGTERM)
        stderr = process.communicate(timeout=60)[1]
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 143, stderr[-2000:]
    assert "Traceback" not in stderr and "right-hand side routine failed" not in stderr
    resumed = subprocess.run([sys.executable, "-m", "launchopt", "study", str(study_file), "--out", str(out), "--workers", "1",
                              "--no-plots", "--quiet", "--resume"], capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    rows = _rows(out)
    assert len(rows) == 1000 and all(row["status"] == "success" for row in rows)
