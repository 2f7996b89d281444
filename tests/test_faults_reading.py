"""Bounded reading of scenario files: never more than the limit, never blocked, one-line errors.

Reproducers of issue 18: ``launchopt simulate /dev/zero`` read until the kernel
killed it at 24 GB, and a FIFO hung forever.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from launchopt import ScenarioError
from launchopt.cli import main
from launchopt.yamlio import MAX_FILE_BYTES, read_limited, read_yaml


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda tmp: "/dev/zero", "got a character device"),
        (lambda tmp: _symlink(tmp, "/dev/zero"), "got a character device"),
        (lambda tmp: _fifo(tmp), "got a FIFO"),
        (lambda tmp: str(tmp), "got a directory"),
        (lambda tmp: _sparse(tmp, 10 * MAX_FILE_BYTES), f"at most {MAX_FILE_BYTES} bytes, got {10 * MAX_FILE_BYTES} bytes"),
    ],
    ids=["dev_zero", "symlink_to_dev_zero", "fifo", "directory", "oversized"],
)
def test_non_regular_or_oversized_files_are_refused_at_once(tmp_path, make, words):
    path = make(tmp_path)
    start = time.monotonic()
    with pytest.raises(ScenarioError) as info:
        read_yaml(path)
    assert time.monotonic() - start < 1.0
    message = str(info.value)
    assert str(path) in message and words in message and "\n" not in message


def test_a_fifo_does_not_hang_the_command_line(tmp_path):
    fifo = _fifo(tmp_path)
    done = subprocess.run(
        [sys.executable, "-m", "launchopt", "simulate", fifo, "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0 and "got a FIFO" in done.stderr


def test_dev_zero_is_exit_2_on_the_command_line(tmp_path, capsys):
    assert main(["simulate", "/dev/zero", "--out", str(tmp_path / "out")]) == 2
    assert "/dev/zero: expected a scenario file, got a character device" in capsys.readouterr().err


def test_the_read_stops_after_the_limit_plus_one_byte(monkeypatch):
    """A file whose size stat does not tell (like /proc files, size 0) is still read at most limit + 1 bytes."""
    requested = []
    real_read = os.read

    def counting_read(fd, size):
        requested.append(size)
        return real_read(fd, size)

    monkeypatch.setattr(os, "read", counting_read)
    with pytest.raises(ScenarioError, match="at most 10 bytes, got more"):
        read_limited("/proc/self/status", 10)
    assert sum(requested) <= 11
    assert read_limited("/proc/self/status", 100_000).startswith(b"Name:")


def test_missing_file_is_still_file_not_found(tmp_path):
    with pytest.raises(ScenarioError, match="file not found"):
        read_yaml(tmp_path / "none.yaml")


def _symlink(tmp_path, target):
    link = tmp_path / "link.yaml"
    link.symlink_to(target)
    return str(link)


def _fifo(tmp_path):
    path = tmp_path / "pipe.yaml"
    os.mkfifo(path)
    return str(path)


def _sparse(tmp_path, size):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as handle:
        handle.truncate(size)
    return str(path)
