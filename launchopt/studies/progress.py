"""Progress of a running study on stderr: a bar on a terminal, dated lines in a log.

On a terminal (or when asked, ``enabled=True``) it is a tqdm bar with the
study's whole name, the count, the rate, the ETA and the failures so far. When
stderr is not a terminal (CI, ``nohup``, a cluster job's log) it prints one line
at the start, then whenever another 10 % of the points is done or 30 s have
passed without a line (a heartbeat, also while a long chunk runs), and at the end::

    launchopt study: AX-9 launch envelope: 18/45 points (40 %), 4 failed, 12 s elapsed, ETA 18 s

``enabled=False`` is silent.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

__all__ = ["Progress", "LOG_INTERVAL", "LOG_STEPS"]

LOG_INTERVAL = 30.0  #: at most this long between two lines in a log [s]
LOG_STEPS = 10  #: a line each time another 1/LOG_STEPS of the points is done (10 %)


def _duration(seconds: float) -> str:
    if seconds < 90.0:
        return f"{seconds:.0f} s"
    if seconds < 5400.0:
        return f"{seconds / 60.0:.1f} min"
    return f"{seconds / 3600.0:.1f} h"


class Progress:
    """Progress of ``total`` points of which ``initial`` (with ``failed`` failures) were done before this run."""

    def __init__(self, total: int, initial: int, enabled: bool | None, description: str, failed: int = 0,
                 stream: TextIO | None = None, interval: float = LOG_INTERVAL, clock=time.monotonic):
        self._stream = stream if stream is not None else sys.stderr
        self._total, self._initial, self._done, self._failed = total, initial, initial, failed
        self._description, self._interval, self._clock = description, interval, clock
        self._bar = self._thread = None
        self._log = False
        self._lock = threading.Lock()
        self._stop = threading.Event()
        if enabled is False or total <= 0:
            return
        terminal = bool(getattr(self._stream, "isatty", lambda: False)())
        if enabled or terminal:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, initial=initial, unit="pt", desc=description, file=self._stream, dynamic_ncols=True)
                self._bar.set_postfix_str(f"{failed} failed", refresh=False)
                return
        self._log = True
        self._start = self._last = clock()
        self._step = initial * LOG_STEPS // total + 1  # the next tenth to announce
        self._line()
        self._thread = threading.Thread(target=self._heartbeat, name="launchopt-progress", daemon=True)
        self._thread.start()

    def update(self, count: int, failed: int = 0) -> None:
        """``count`` more points done, ``failed`` of them failed."""
        with self._lock:
            self._done += count
            self._failed += failed
            if self._bar is not None:
                self._bar.set_postfix_str(f"{self._failed} failed", refresh=False)
                self._bar.update(count)
            elif self._log and (self._done * LOG_STEPS >= self._step * self._total or self._done == self._total):
                self._step = self._done * LOG_STEPS // self._total + 1
                self._line()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        if self._bar is not None:
            self._bar.close()

    def _heartbeat(self) -> None:
        while not self._stop.wait(min(1.0, self._interval)):
            with self._lock:
                if self._clock() - self._last >= self._interval:
                    self._line()

    def _line(self) -> None:
        """One log line (the caller holds the lock)."""
        now = self._clock()
        self._last = now
        elapsed, computed = now - self._start, self._done - self._initial
        left = self._total - self._done
        if left == 0:
            eta = "done"
        elif computed > 0:
            eta = "ETA " + _duration(elapsed / computed * left)
        else:
            eta = "ETA unknown yet"
        kept = f" ({self._initial} kept from an earlier run)" if self._initial and computed == 0 else ""
        print(f"launchopt study: {self._description}: {self._done}/{self._total} points ({100 * self._done / self._total:.0f} %){kept}, "
              f"{self._failed} failed, {_duration(elapsed)} elapsed, {eta}", file=self._stream, flush=True)
