"""Study progress (launchopt/studies/progress.py) in a log: a line every 10 % of the points or every 30 s, never cut."""

from __future__ import annotations

import io
import time

from launchopt.studies.progress import Progress

NAME = "AX-9 launch envelope, powerline 150 m downwind, a name longer than thirty characters"


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def _lines(stream):
    return stream.getvalue().splitlines()


def test_a_line_every_tenth_with_done_failures_and_eta():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(100, 0, None, NAME, stream=stream, interval=1e9, clock=clock)
    for k in range(100):
        clock.now += 2.0
        progress.update(1, failed=int(k % 10 == 0))
    progress.close()
    lines = _lines(stream)
    assert len(lines) == 11  # the start, then 10 %, 20 %, ... 100 %
    assert lines[0] == f"launchopt study: {NAME}: 0/100 points (0 %), 0 failed, 0 s elapsed, ETA unknown yet"
    assert lines[3] == f"launchopt study: {NAME}: 30/100 points (30 %), 3 failed, 60 s elapsed, ETA 2.3 min"
    assert lines[-1] == f"launchopt study: {NAME}: 100/100 points (100 %), 10 failed, 3.3 min elapsed, done"


def test_a_resumed_run_counts_the_kept_points_and_their_failures():
    stream, clock = io.StringIO(), Clock()
    progress = Progress(10, 4, None, NAME, failed=1, stream=stream, interval=1e9, clock=clock)
    clock.now = 6.0
    progress.update(6)
    progress.close()
    first, last = _lines(stream)
    assert first.endswith("4/10 points (40 %) (4 kept from an earlier run), 1 failed, 0 s elapsed, ETA unknown yet")
    assert last.endswith("10/10 points (100 %), 1 failed, 6 s elapsed, done")


def test_a_heartbeat_while_a_long_chunk_runs():
    stream = io.StringIO()
    progress = Progress(1000, 0, None, NAME, stream=stream, interval=0.05)
    time.sleep(0.4)  # no point done: still a sign of life
    progress.close()
    lines = _lines(stream)
    assert len(lines) >= 3 and all(line.startswith(f"launchopt study: {NAME}: 0/1000 points") for line in lines)


def test_silent_when_disabled_or_empty():
    stream = io.StringIO()
    for progress in (Progress(10, 0, False, NAME, stream=stream), Progress(0, 0, None, NAME, stream=stream)):
        progress.update(0)
        progress.close()
    assert stream.getvalue() == ""
