"""Bounded reading: the bytes of a regular file, never blocked on and never read past a limit.

One mechanism for every file launchopt reads from a user: scenarios
(:func:`launchopt.yamlio.read_limited`) and flight logs
(:func:`launchopt.fit.logs.read_bytes_bounded`). Each caller gives its own
error type and the words of its refusals (:class:`Refusals`).

- The file is opened without blocking, so a FIFO without a writer does not hang.
- ``fstat`` must say a regular file (``/dev/zero``, a FIFO, a directory are
  refused at once) of at most the limit.
- At most the limit + 1 bytes are read, so a file whose size ``fstat`` does
  not tell (``/proc``) or that grows while it is read is refused too.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

__all__ = ["Refusals", "read_bounded"]

_KINDS = {stat.S_IFDIR: "a directory", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFIFO: "a FIFO (named pipe)", stat.S_IFSOCK: "a socket"}
_CHUNK = 1 << 24  #: Largest single read. [bytes]


@dataclass(frozen=True)
class Refusals:
    """How one caller refuses a file: its error type and its words.

    The messages are ``expected {what}, got a directory``, ``expected {sized}
    of at most {limit} bytes, got {size} bytes``, ``expected {sized} of at most
    {limit} bytes, {grew}``, ``{cannot_open}: {reason}``, ``cannot read the
    file: {reason}`` and ``file not found``.
    """

    error: Callable[[str, Path], Exception]  #: ``error(message, path)``, the exception raised.
    what: str  #: The file expected, e.g. "a scenario file".
    sized: str  #: The same in a size limit, e.g. "a log" ("expected a log of at most ...").
    grew: str  #: How a file that held more than it said is described, e.g. "got more".
    cannot_open: str = "cannot read the file"  #: The words before the system's reason when open fails.


def read_bounded(path: str | Path, limit: int, refusals: Refusals) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; every failure is ``refusals.error(message, path)``."""
    path = Path(path)
    descriptor = _open(path, refusals)
    try:
        _check_regular(descriptor, path, limit, refusals)
        data = _read_at_most(descriptor, limit + 1)
    except OSError as exc:
        raise refusals.error(f"cannot read the file: {exc.strerror}", path) from exc
    finally:
        os.close(descriptor)
    if len(data) > limit:
        raise refusals.error(f"expected {refusals.sized} of at most {limit} bytes, {refusals.grew}", path)
    return data


def _open(path: Path, refusals: Refusals) -> int:
    """A descriptor of ``path`` opened read-only without blocking (a FIFO does not hang)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        return os.open(path, flags)
    except FileNotFoundError:
        raise refusals.error("file not found", path) from None
    except IsADirectoryError:
        raise refusals.error(f"expected {refusals.what}, got a directory", path) from None
    except OSError as exc:
        raise refusals.error(f"{refusals.cannot_open}: {exc.strerror}", path) from exc


def _check_regular(descriptor: int, path: Path, limit: int, refusals: Refusals) -> None:
    """Refuse anything but a regular file, and one that says it is larger than ``limit``, before reading."""
    info = os.fstat(descriptor)
    if not stat.S_ISREG(info.st_mode):
        kind = _KINDS.get(stat.S_IFMT(info.st_mode), "not a regular file")
        raise refusals.error(f"expected {refusals.what}, got {kind}", path)
    if info.st_size > limit:
        raise refusals.error(f"expected {refusals.sized} of at most {limit} bytes, got {info.st_size} bytes", path)
    os.set_blocking(descriptor, True)


def _read_at_most(descriptor: int, count: int) -> bytes:
    """Up to ``count`` bytes, less only at the end of the file."""
    chunks, size = [], 0
    while size < count:
        chunk = os.read(descriptor, min(count - size, _CHUNK))
        if not chunk:
            break
        chunks.append(chunk)
        size += len(chunk)
    return b"".join(chunks)
