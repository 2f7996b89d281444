"""Malformed flight logs (issue 18): every one an error naming file, line and field; through the CLI exit 2, one line.

The small reproducers live in tests/bad_logs/ (each says what it reproduces); files that must not
be read at all (FIFOs, devices, directories, oversized files) are made here in tmp_path.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest

from launchopt.cli import main
from launchopt.fit import LogError, read_log
from launchopt.fit.logs import MAX_FILE_BYTES, read_bytes_bounded

ROOT = Path(__file__).resolve().parents[1]
BAD_LOGS = ROOT / "tests" / "bad_logs"
SCENARIO = ROOT / "problems" / "daidzic_case_u.yaml"

#: file -> (line, field, part of the message). The reader must refuse each with exactly this.
EXPECTED = {
    "underscore_digits.csv": (4, "distance_m", "expected a number, got '2_5' (underscores between digits are not allowed)"),
    "fullwidth_digits.csv": (4, "distance_m", "expected a number, got '２５' (only the ASCII digits 0-9 are numbers here)"),
    "superscript_digit.csv": (5, "altitude_m", "expected a number, got '²'"),
    "arabic_indic_digits.csv": (4, "time_s", "expected a number, got '١'"),
    "nul_byte.csv": (4, "distance_m", "expected a number, got '2\\x00'"),
    "nested_trkpt.gpx": (6, "trkpt", "malformed GPX: <trkpt> inside the <trkpt> of line 5"),
    "trkpt_outside_segment.gpx": (5, "trkpt", "malformed GPX: <trkpt> in gpx/trk; a track point belongs in gpx/trk/trkseg"),
    "second_ele.gpx": (5, "ele", "malformed GPX: a second <ele> in the <trkpt> of line 4"),
    "element_in_ele.gpx": (3, "ele", "malformed GPX: <b> inside <ele>"),
    "not_gpx.gpx": (2, None, "malformed GPX: expected the root element <gpx>, got <kml>"),
    "fullwidth_elevation.gpx": (4, "ele", "expected a number, got '５４３'"),
    "date_without_time.gpx": (4, "time", "expected an ISO 8601 time such as 2024-05-01T07:12:03Z, got '2024-05-02'"),
    "superscript_digit.igc": (4, "latitude", "expected 5 digits (columns 10-14), got '5700²'"),
    "fullwidth_digits.igc": (4, "GNSS altitude", "expected 5 digits (columns 31-35), got '０５６１５'"),
    "superscript_date.igc": (2, "date", "expected a date DDMMYY in ASCII digits"),
}
READ_FINE = {"huge_gap.csv"}  # read fine; the fit's window deals with it (tests/test_fit_large_logs.py)


def test_every_bad_log_is_listed():
    assert {p.name for p in BAD_LOGS.iterdir()} == set(EXPECTED) | READ_FINE


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_log_is_refused_naming_file_line_and_field(name):
    line, field, text = EXPECTED[name]
    with pytest.raises(LogError) as info:
        read_log(BAD_LOGS / name)
    error = info.value
    assert (error.line, error.field) == (line, field)
    assert text in str(error)
    assert str(error).startswith(f"{BAD_LOGS / name}: line {line}")
    assert str(error).isprintable()  # one line, control characters escaped


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_log_through_the_cli_is_exit_2_with_one_line(tmp_path, capsys, name):
    line = EXPECTED[name][0]
    code = main(["fit", str(BAD_LOGS / name), "--scenario", str(SCENARIO), "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.count("\n") == 1 and f"{name}: line {line}" in captured.err
    assert "Traceback" not in captured.err and not (tmp_path / "out").exists()


# -- bounded reading ----------------------------------------------------------------------------
def _refused(path, message):
    with pytest.raises(LogError) as info:
        read_log(path, format="csv")
    assert str(info.value) == f"{path}: {message}"


@pytest.fixture()
def alarm():
    """Fail instead of hanging: a read that blocks is interrupted after 5 s."""
    def _timeout(signum, frame):
        raise TimeoutError("the read blocked")

    previous = signal.signal(signal.SIGALRM, _timeout)
    signal.alarm(5)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def test_fifo_is_refused_without_blocking(tmp_path, alarm):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    _refused(fifo, "expected a regular log file, got a FIFO (named pipe)")


def test_devices_and_directories_are_refused(tmp_path, alarm):
    _refused(Path("/dev/zero"), "expected a regular log file, got a character device")
    link = tmp_path / "zero.csv"
    link.symlink_to("/dev/zero")
    _refused(link, "expected a regular log file, got a character device")
    (tmp_path / "folder.csv").mkdir()
    _refused(tmp_path / "folder.csv", "expected a regular log file, got a directory")


def test_size_limit_is_checked_before_reading(tmp_path):
    """A sparse 60 MB file: refused from its fstat size, nothing of it read (a few kB allocated)."""
    big = tmp_path / "big.csv"
    with open(big, "wb") as stream:
        stream.truncate(MAX_FILE_BYTES + 10_000_000)
    tracemalloc.start()
    try:
        with pytest.raises(LogError, match=f"expected a log of at most {MAX_FILE_BYTES} bytes, got 60000000 bytes"):
            read_log(big)
        assert tracemalloc.get_traced_memory()[1] < 1_000_000
    finally:
        tracemalloc.stop()


def test_read_stops_at_limit_plus_one_byte(tmp_path):
    """/proc files say size 0 and hold more: the read itself stops at limit + 1 bytes and refuses."""
    exact = tmp_path / "ten.csv"
    exact.write_bytes(b"0123456789")
    assert read_bytes_bounded(exact, limit=10) == b"0123456789"
    with pytest.raises(LogError, match="at most 9 bytes, got 10 bytes"):
        read_bytes_bounded(exact, limit=9)
    if Path("/proc/self/status").exists():
        with pytest.raises(LogError, match="expected a log of at most 10 bytes, but it grew past that while being read"):
            read_bytes_bounded("/proc/self/status", limit=10)


def test_dev_zero_through_the_command_line(tmp_path):
    """The installed entry point: exit 2 and one line, no traceback (was: read until killed at 24 GB)."""
    run = subprocess.run([sys.executable, "-m", "launchopt", "fit", "/dev/zero", "--format", "csv", "--scenario", str(SCENARIO),
                          "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stderr
    assert run.stderr == "launchopt: error: /dev/zero: expected a regular log file, got a character device\n"


@pytest.mark.parametrize("value", ["5_0", "５", "nan", "1e999"])
def test_numeric_options_are_plain_decimals(tmp_path, capsys, value):
    """argparse's float() would take '5_0' as 50 and '５' as 5: refused (argparse's exit 2)."""
    with pytest.raises(SystemExit) as info:
        main(["fit", str(ROOT / "problems" / "fit_windy_launch.csv"), "--scenario", str(SCENARIO), "--out", str(tmp_path / "out"),
              "--release-time", value])
    assert info.value.code == 2
    assert f"argument --release-time: expected a finite number in decimal notation, got {value!r}" in capsys.readouterr().err
