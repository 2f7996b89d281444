"""Running studies: rows in input order with failures kept, identical executors, resume, atomic files."""

from __future__ import annotations

import copy
import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from launchopt.output import OutputExistsError
from launchopt.scenario import read_yaml
from launchopt.studies import ProcessExecutor, ResultsMismatchError, SerialExecutor, run_study, study_from_dict
from launchopt.studies.tasks import TASKS, TaskSpec

# 4 winds x 3 masses; 0 kg is deliberately infeasible (the inert mass must be positive).
GRID = {"wind.speed": ["0 kn", "6 kn", "11 kn", "16 kn"], "balloon.inert_mass": ["780 kg", "0 kg", "860 kg"]}


@pytest.fixture(scope="module")
def base(case_u_path):
    return read_yaml(case_u_path)


def _study(base, block, source="study.yaml"):
    return study_from_dict({**copy.deepcopy(base), "study": block}, source=source)


def _rows(directory):
    with open(directory / "results.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def test_grid_yields_one_row_per_point_in_input_order_with_failures(base, tmp_path):
    study = _study(base, {"grid": GRID})
    report = run_study(study, tmp_path / "out", workers=1, progress=False)
    rows = _rows(tmp_path / "out")
    assert len(rows) == len(study) == 12
    assert [int(r["index"]) for r in rows] == list(range(12))
    assert [float(r["wind.speed"]) for r in rows] == [p["wind.speed"] for p in study.points]
    assert [float(r["balloon.inert_mass"]) for r in rows] == [780.0, 0.0, 860.0] * 4
    failed = [r for r in rows if r["success"] == "False"]
    assert len(failed) == 4 and all(r["balloon.inert_mass"] == "0.0" and r["status"] == "invalid_scenario" for r in failed)
    assert all("balloon.inert_mass" in r["message"] and r["max_height_m"] == "" for r in failed)
    ok = [r for r in rows if r["success"] == "True"]
    assert {r["status"] for r in ok} == {"completed", "ground_contact", "no_liftoff"} and all(r["max_height_m"] for r in ok)
    assert all((r["status"] == "ground_contact") == (r["event_ground_contact"] == "True") for r in ok)  # one meaning each
    assert (report.successes, report.failures, report.internal_errors) == (8, 4, 0)
    record = json.loads((tmp_path / "out" / "study.json").read_text())
    assert record["status"] == "complete" and record["counts"]["failures"] == 4 and record["counts"]["successes"] == 8
    assert record["versions"]["casadi"] and record["versions"]["numpy"] and record["study"]["fingerprint"] == study.fingerprint()
    import casadi
    import matplotlib

    # the versions of the code that ran (the figures drew with matplotlib), as the packages report them
    assert record["versions"]["casadi"] == casadi.__version__ and record["versions"]["matplotlib"] == matplotlib.__version__
    assert record["runs"][0]["computed"] == 12 and record["runs"][0]["wall_s"] > 0
    assert {p.name for p in report.figures} == {"contour_max_height_m.png", "sweep_max_height_m.png"}
    for path in report.figures:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def serial_results(base, tmp_path_factory):
    """results.csv of the GRID study computed serially in this process."""
    out = tmp_path_factory.mktemp("serial")
    run_study(_study(base, {"grid": GRID}), out, executor=SerialExecutor(), figures=False, progress=False)
    return (out / "results.csv").read_bytes()


def test_serial_and_local_processes_give_identical_results(base, tmp_path, serial_results):
    study = _study(base, {"grid": GRID})
    run_study(study, tmp_path / "processes", executor=ProcessExecutor(2), chunk_size=2, figures=False, progress=False)
    assert (tmp_path / "processes" / "results.csv").read_bytes() == serial_results
    assert json.loads((tmp_path / "processes" / "study.json").read_text())["runs"][0]["executor"] == "processes"


def test_dask_cluster_gives_identical_results(base, tmp_path, serial_results, dask_client):
    from launchopt.studies import DaskExecutor

    study = _study(base, {"grid": GRID})
    run_study(study, tmp_path / "dask", executor=DaskExecutor(client=dask_client), chunk_size=3, figures=False, progress=False)
    assert (tmp_path / "dask" / "results.csv").read_bytes() == serial_results
    assert json.loads((tmp_path / "dask" / "study.json").read_text())["runs"][0]["executor"] == "dask"


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield client


def test_cli_runs_on_a_dask_scheduler(base, tmp_path, dask_client):
    import yaml

    from launchopt.cli import study as cli_study

    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**base, "study": {"grid": {"wind.speed": ["6 kn", "16 kn"]}}}))
    args = _parse(["study", str(path), "--out", str(tmp_path / "out"), "--scheduler", dask_client.scheduler.address, "--quiet", "--no-plots"])
    assert cli_study.run(args) == 0
    assert len(_rows(tmp_path / "out")) == 2


def _parse(argv):
    import argparse

    from launchopt.cli import study as cli_study

    parser = argparse.ArgumentParser(prog="launchopt")
    cli_study.add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(argv)


class _InterruptAfter(SerialExecutor):
    """Serial executor whose run is interrupted (Ctrl-C) after some chunks."""

    def __init__(self, chunks):
        self.chunks = chunks

    def results(self, jobs):
        for count, result in enumerate(super().results(jobs)):
            if count == self.chunks:
                raise KeyboardInterrupt
            yield result


def test_interrupted_then_resumed_equals_uninterrupted(base, tmp_path):
    study = _study(base, {"grid": GRID})
    run_study(study, tmp_path / "whole", workers=1, figures=False, progress=False)
    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "cut", executor=_InterruptAfter(2), chunk_size=2, flush_seconds=0.0, figures=False, progress=False)
    record = json.loads((tmp_path / "cut" / "study.json").read_text())
    assert record["status"] == "interrupted" and len(_rows(tmp_path / "cut")) == 4
    report = run_study(study, tmp_path / "cut", workers=1, resume=True, figures=False, progress=False)
    assert (report.reused, report.computed) == (4, 8)
    assert (tmp_path / "cut" / "results.csv").read_bytes() == (tmp_path / "whole" / "results.csv").read_bytes()
    assert len(json.loads((tmp_path / "cut" / "study.json").read_text())["runs"]) == 2


def test_resume_computes_only_the_missing_points(base, tmp_path):
    study = _study(base, {"grid": GRID})
    run_study(study, tmp_path / "whole", workers=1, figures=False, progress=False)
    whole = (tmp_path / "whole" / "results.csv").read_text()
    lines = whole.splitlines(keepends=True)
    kept = [lines[0], lines[1], lines[4], lines[9]]  # the header and points 0, 3 and 8
    (tmp_path / "whole" / "results.csv").write_text("".join(kept))
    computed = []

    class Counting(SerialExecutor):
        def results(self, jobs):
            computed.extend(index for job in jobs for index, _ in job.items)
            return super().results(jobs)

    report = run_study(study, tmp_path / "whole", executor=Counting(), resume=True, figures=False, progress=False)
    assert computed == [1, 2, 4, 5, 6, 7, 9, 10, 11] and report.reused == 3
    assert (tmp_path / "whole" / "results.csv").read_text() == whole
    # nothing missing: nothing computed
    computed.clear()
    run_study(study, tmp_path / "whole", executor=Counting(), resume=True, figures=False, progress=False)
    assert computed == []


_KILLED_RUN = textwrap.dedent(
    """
    import sys
    from launchopt.studies import load_study, run_study
    if __name__ == "__main__":
        run_study(load_study(sys.argv[1]), sys.argv[2], workers=1, chunk_size=2, flush_seconds=0.0, figures=False, progress=False)
    """
)


def test_killed_study_resumes_to_the_same_results(base, tmp_path):
    import yaml

    block = {"grid": {"wind.speed": {"start": "4 kn", "stop": "16 kn", "num": 20}, "balloon.inert_mass": ["780 kg", "0 kg", "800 kg", "820 kg", "840 kg", "860 kg"]}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**base, "study": block}))
    out = tmp_path / "killed"
    script = tmp_path / "run.py"
    script.write_text(_KILLED_RUN)
    process = subprocess.Popen([sys.executable, str(script), str(path), str(out)], stderr=subprocess.PIPE)
    seen = []
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and process.poll() is None:
            if (out / "results.csv").exists():
                rows = _rows(out)  # every read sees a whole file: header and complete rows
                assert all(None not in row and None not in row.values() for row in rows)
                if rows:
                    seen.append(len(rows))
                    break
            time.sleep(0.002)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert process.returncode == -signal.SIGKILL and seen, process.stderr.read().decode()
    done = len(_rows(out))
    assert 0 < done < 120 and json.loads((out / "study.json").read_text())["status"] == "running"
    from launchopt.studies import load_study

    study = load_study(path)
    report = run_study(study, out, workers=1, resume=True, figures=False, progress=False)
    assert report.reused == done and report.computed == 120 - done
    run_study(study, tmp_path / "whole", workers=1, figures=False, progress=False)
    assert (out / "results.csv").read_bytes() == (tmp_path / "whole" / "results.csv").read_bytes()
    assert not list(out.glob(".results.csv-*"))  # no temporary file of a killed write is left


def test_a_failed_write_leaves_the_previous_results_whole(base, tmp_path, monkeypatch):
    study = _study(base, {"grid": GRID})
    out = tmp_path / "out"
    run_study(study, out, workers=1, figures=False, progress=False)
    before = (out / "results.csv").read_bytes()

    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    from launchopt.studies.results import read_results, write_results

    rows = read_results(out / "results.csv")
    rows[0] = {**rows[0], "message": "changed"}
    with pytest.raises(OSError, match="No space"):
        write_results(out / "results.csv", rows, list(GRID))
    assert (out / "results.csv").read_bytes() == before
    assert sorted(p.name for p in out.iterdir()) == [".launchopt-output.json", "results.csv", "study.json"]


def test_busy_or_foreign_directories_are_refused(base, tmp_path):
    study = _study(base, {"grid": {"wind.speed": ["6 kn", "11 kn"]}})
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match="--resume"):
        run_study(study, out, workers=1, figures=False, progress=False)
    with pytest.raises(ResultsMismatchError, match="no study.json"):
        run_study(study, out, workers=1, resume=True, figures=False, progress=False)
    with pytest.raises(OutputExistsError, match="not written by launchopt"):  # --force replaces only launchopt's folders
        run_study(study, out, workers=1, force=True, figures=False, progress=False)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"] and (out / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder either
    (out / "notes.txt").unlink()
    run_study(study, out, workers=1, figures=False, progress=False)
    other = _study(base, {"grid": {"wind.speed": ["6 kn", "12 kn"]}})
    with pytest.raises(ResultsMismatchError, match="another study"):
        run_study(other, out, workers=1, resume=True, figures=False, progress=False)
    run_study(other, out, workers=1, force=True, figures=False, progress=False)  # launchopt's own folder: replaced
    assert [float(r["wind.speed"]) for r in _rows(out)] == [p["wind.speed"] for p in other.points]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def _raise_type_error(scenario, options):
    raise TypeError("a bug in a task")


def test_an_internal_error_is_a_kept_and_flagged_row(base, tmp_path, monkeypatch):
    monkeypatch.setitem(TASKS, "buggy", TaskSpec("buggy", f"{__name__}:_raise_type_error", events=("ground_contact",)))
    study = _study(base, {"task": "buggy", "grid": {"wind.speed": ["6 kn", "11 kn"]}})
    report = run_study(study, tmp_path / "out", workers=1, figures=False, progress=False)
    rows = _rows(tmp_path / "out")
    assert [r["status"] for r in rows] == ["internal_error", "internal_error"]
    assert rows[0]["message"] == "TypeError: a bug in a task" and report.internal_errors == 2


def test_monte_carlo_interval_covers_a_large_sample_estimate(base, tmp_path):
    """The study's 95 % interval (60 samples) holds the probability from 1,000 batch samples."""
    from launchopt.scenario import scenario_from_dict
    from launchopt.studies import simulate_many

    distributions = {"balloon.lift_coefficient": {"uniform": [0.2, 0.3]}, "balloon.drag_coefficient_lateral": {"triangular": [0.56, 0.7, 0.84]}}
    study = _study(base, {"monte_carlo": {"samples": 60, "seed": 11, "distributions": distributions}})
    report = run_study(study, tmp_path / "mc", workers=1, progress=False)
    estimate = report.estimate
    assert estimate.trials == 60 and 0 < estimate.happened < 60
    large = _study(base, {"monte_carlo": {"samples": 1000, "seed": 12, "distributions": distributions}})
    overrides = {key.path: [p[key.path] for p in large.points] for key in large.keys}
    columns = simulate_many(scenario_from_dict(base), overrides)
    truth = float(columns["event_ground_contact"].mean())
    assert estimate.interval[0] <= truth <= estimate.interval[1]
    record = json.loads((tmp_path / "mc" / "study.json").read_text())
    assert record["study"]["seed"] == 11 and record["estimate"]["happened"] == estimate.happened
    assert {p.name for p in report.figures} == {"histogram_max_height_m.png", "inputs_max_height_m.png"}


def test_parallel_runs_get_smaller_chunks_so_no_worker_idles_long_at_the_end():
    from launchopt.studies.runner import default_chunk_size

    assert default_chunk_size(992, 1) == 64 and default_chunk_size(200, 1) == 50  # serial: about four chunks, at most 64
    assert default_chunk_size(992, 2) == 31  # 16 per worker
    from launchopt.studies.runner import chunk_sizes

    guided = chunk_sizes(992, 2)
    assert sum(guided) == 992 and max(guided) <= 64 and guided[-1] == 1  # shrinking to single points at the end
    assert all(a >= b for a, b in zip(guided, guided[1:]))
    assert chunk_sizes(992, 1) == [64] * 15 + [32] and chunk_sizes(10, 2, chunk_size=4) == [4, 4, 2] and chunk_sizes(0, 2) == []
    assert default_chunk_size(10**6, 2) == 64 and default_chunk_size(3, 2) == 1


def test_an_interrupted_forced_run_keeps_the_old_results_and_its_own_progress(base, tmp_path):
    """--force replaces at the very end: until then the old folder is whole and the new rows are in the staging folder."""
    from launchopt.output import staging_path

    out = tmp_path / "out"
    old = _study(base, {"grid": {"wind.speed": ["6 kn", "12 kn"]}})
    run_study(old, out, workers=1, figures=False, progress=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    study = _study(base, {"grid": GRID})
    with pytest.raises(KeyboardInterrupt):
        run_study(study, out, executor=_InterruptAfter(2), chunk_size=2, force=True, flush_seconds=0.0, figures=False, progress=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing deleted before the end
    staging = staging_path(out)
    assert len(_rows(staging)) == 4 and json.loads((staging / "study.json").read_text())["status"] == "interrupted"
    report = run_study(study, out, workers=1, resume=True, figures=False, progress=False)  # --resume finds the staging folder
    assert (report.reused, report.computed) == (4, 8) and report.directory == out
    assert not staging.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    whole = tmp_path / "whole"
    run_study(study, whole, workers=1, figures=False, progress=False)
    assert (out / "results.csv").read_bytes() == (whole / "results.csv").read_bytes()


def test_force_starts_again_over_an_earlier_forced_runs_staging(base, tmp_path):
    from launchopt.output import staging_path

    out = tmp_path / "out"
    study = _study(base, {"grid": GRID})
    run_study(_study(base, {"grid": {"wind.speed": ["6 kn"]}}), out, workers=1, figures=False, progress=False)
    with pytest.raises(KeyboardInterrupt):
        run_study(study, out, executor=_InterruptAfter(1), chunk_size=2, force=True, flush_seconds=0.0, figures=False, progress=False)
    report = run_study(study, out, workers=1, force=True, figures=True, progress=False)
    assert (report.reused, report.computed) == (0, 12) and not staging_path(out).exists()
    assert all(p.parent == out and p.exists() for p in report.figures)
    marker = json.loads((out / ".launchopt-output.json").read_text())
    assert set(marker["files"]) == {"results.csv", "study.json", *(p.name for p in report.figures)}


def test_force_refuses_a_folder_holding_the_study_file_and_a_second_run_into_a_busy_folder(base, tmp_path):
    from launchopt.output import hold_directory

    out = tmp_path / "out"
    run_study(_study(base, {"grid": {"wind.speed": ["6 kn"]}}), out, workers=1, figures=False, progress=False)
    inside = _study(base, {"grid": {"wind.speed": ["6 kn", "8 kn"]}}, source=str(out / "study.json"))
    with pytest.raises(OutputExistsError, match="holds the input file"):
        run_study(inside, out, workers=1, force=True, figures=False, progress=False)
    with hold_directory(out):  # another run writing into it
        with pytest.raises(OutputExistsError, match="another launchopt run is writing into it"):
            run_study(_study(base, {"grid": {"wind.speed": ["6 kn"]}}), out, workers=1, resume=True, figures=False, progress=False)
