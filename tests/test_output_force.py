"""Output folders: --force replaces only what launchopt wrote, at the end; temporary folders never stay behind.

Reproducers of issue 18: ``simulate proj/my.yaml --out proj --force`` deleted the
scenario and a notes.txt; a failed final rename left ``.NAME-xxxx`` folders in the
parent; 20 concurrent forced writes left hidden folders and raised ENOTEMPTY.
"""

from __future__ import annotations

import errno
import json
import multiprocessing
import os
import shutil
import threading
from pathlib import Path

import pytest

from launchopt import output
from launchopt.cli import main
from launchopt.output import MARKER_NAME, OutputExistsError, output_directory


def _write(path: Path, force: bool = False, text: str = "new", inputs: tuple = ()) -> None:
    with output_directory(path, force=force, inputs=inputs) as staging:
        (staging / "summary.json").write_text(text)
        (staging / "trajectory.csv").write_text(text)


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def test_every_output_folder_has_the_marker_listing_its_files(tmp_path):
    _write(tmp_path / "out")
    record = json.loads((tmp_path / "out" / MARKER_NAME).read_text())
    assert record["written_by"] == "launchopt" and record["files"] == ["summary.json", "trajectory.csv"]
    _write(tmp_path / "out", force=True, text="newer")
    assert (tmp_path / "out" / "summary.json").read_text() == "newer" and _hidden(tmp_path) == []


def test_cli_force_never_deletes_the_scenario_or_the_users_files(case_u_path, tmp_path, capsys):
    project = tmp_path / "proj"
    project.mkdir()
    scenario = project / "my.yaml"
    shutil.copy(case_u_path, scenario)
    (project / "notes.txt").write_text("mine")
    assert main(["simulate", str(scenario), "--out", str(project), "--force", "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds the input file" in err[0]
    assert sorted(p.name for p in project.iterdir()) == ["my.yaml", "notes.txt"] and _hidden(tmp_path) == []
    scenario.rename(tmp_path / "my.yaml")  # the notes alone: not launchopt's folder either
    assert main(["simulate", str(tmp_path / "my.yaml"), "--out", str(project), "--force", "--no-plots", "--quiet"]) == 2
    assert "not written by launchopt" in capsys.readouterr().err
    assert (project / "notes.txt").read_text() == "mine"


def test_force_refuses_a_launchopt_folder_the_user_added_files_to(tmp_path):
    out = tmp_path / "out"
    _write(out)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match=r"holds files launchopt did not write \(notes.txt\)"):
        _write(out, force=True)
    assert (out / "notes.txt").exists() and (out / "summary.json").read_text() == "new" and _hidden(tmp_path) == []


def test_force_refuses_the_current_directory_and_a_folder_holding_an_input(tmp_path, monkeypatch):
    out = tmp_path / "out"
    _write(out)
    monkeypatch.chdir(out)
    with pytest.raises(OutputExistsError, match="current directory"):
        _write(Path("."), force=True)
    monkeypatch.chdir(tmp_path)
    (out / "summary.json").write_text("an input now")
    with pytest.raises(OutputExistsError, match="holds the input file"):
        _write(out, force=True, inputs=(out / "summary.json",))
    assert (out / "summary.json").read_text() == "an input now" and _hidden(tmp_path) == []


def test_an_empty_folder_is_filled_and_a_file_is_refused(tmp_path):
    (tmp_path / "empty").mkdir()
    _write(tmp_path / "empty")
    assert (tmp_path / "empty" / "summary.json").exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputExistsError, match="not a directory"):
        _write(tmp_path / "file", force=True)


@pytest.mark.parametrize("failing", ["old_aside", "new_in_place"])
def test_a_failed_final_rename_leaves_the_old_folder_and_no_temporary_folders(tmp_path, monkeypatch, failing):
    """A read-only mount, an immutable folder: the rename fails (EROFS / EPERM), simulated here as root ignores modes."""
    out = tmp_path / "out"
    _write(out, text="old")
    real_rename = os.rename
    calls = []

    def rename(source, target):
        calls.append((Path(source).name, Path(target).name))
        if (failing == "old_aside" and len(calls) == 1) or (failing == "new_in_place" and len(calls) == 2):
            raise OSError(errno.EROFS, "Read-only file system")
        return real_rename(source, target)

    monkeypatch.setattr(output.os, "rename", rename)
    with pytest.raises(OSError, match="Read-only"):
        _write(out, force=True)
    monkeypatch.setattr(output.os, "rename", real_rename)
    assert (out / "summary.json").read_text() == "old" and _hidden(tmp_path) == []


def test_a_failure_while_writing_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        with output_directory(tmp_path / "out") as staging:
            (staging / "summary.json").write_text("half")
            raise RuntimeError("the simulation failed")
    assert list(tmp_path.iterdir()) == []


def test_cli_out_dot_is_refused_without_leaving_a_folder(case_u_path, tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    _write(out)
    monkeypatch.chdir(out)
    assert main(["simulate", str(case_u_path), "--out", ".", "--force", "--no-plots", "--quiet"]) == 2
    assert "current directory" in capsys.readouterr().err
    assert _hidden(tmp_path) == [] and _hidden(out) == [MARKER_NAME]


def test_the_temporary_folder_of_a_killed_writer_is_removed_by_the_next(tmp_path):
    stale = tmp_path / f".out{output._TEMPORARY}dead1234"  # what a kill -9 during writing leaves
    stale.mkdir()
    (stale / "summary.json").write_text("half")
    foreign = tmp_path / ".out-notes"  # not launchopt's name: kept
    foreign.mkdir()
    _write(tmp_path / "out")
    assert _hidden(tmp_path) == [".out-notes"]


def test_a_live_writers_temporary_folder_is_not_removed(tmp_path):
    with output_directory(tmp_path / "out") as first:
        (first / "summary.json").write_text("first")
        _write(tmp_path / "other-out")
        _write(tmp_path / "out-2")
        assert first.exists()
    assert (tmp_path / "out" / "summary.json").read_text() == "first"


def _forced_writes(out: Path, label: str, count: int) -> list[str]:
    errors = []
    for i in range(count):
        try:
            _write(out, force=True, text=f"{label}-{i}")
        except Exception as exc:  # noqa: BLE001 - collected and asserted empty
            errors.append(f"{type(exc).__name__}: {exc}")
    return errors


def test_concurrent_forced_writes_in_threads_and_processes(tmp_path):
    """20 threads and 4 processes replace one folder at once: no error, no hidden folder, one whole result."""
    out = tmp_path / "out"
    errors: list[str] = []
    threads = [threading.Thread(target=lambda k=k: errors.extend(_forced_writes(out, f"thread{k}", 3))) for k in range(20)]
    context = multiprocessing.get_context("fork")
    with context.Pool(4) as pool:
        pending = pool.starmap_async(_forced_writes, [(out, f"process{k}", 5) for k in range(4)])
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        for result in pending.get(timeout=60):
            errors.extend(result)
    assert errors == []
    assert _hidden(tmp_path) == []
    assert sorted(p.name for p in out.iterdir()) == [MARKER_NAME, "summary.json", "trajectory.csv"]
    assert (out / "summary.json").read_text() == (out / "trajectory.csv").read_text()  # both from the same writer
