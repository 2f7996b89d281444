"""Writing results: atomic files and whole output folders that replace only launchopt's own.

Every file is written to a temporary name in its destination folder and
renamed into place, so a reader never sees half a file. :func:`output_directory`
builds a whole result set in a fresh temporary folder and moves it to its
final name only when complete, so an ``--out`` folder never mixes old and new
files.

Every output folder holds a marker, :data:`MARKER_NAME`, listing the files
launchopt wrote into it. ``force`` replaces an existing folder only if it has
the marker and nothing but the files the marker lists (and launchopt's own
temporary files), never the folder holding an input file or the current
directory, and only at the very end, after success. The swap of the finished
folder into place runs under an exclusive lock (``flock``) on the parent
folder, so concurrent forced writes of one folder replace each other in turn;
a temporary folder (``.NAME.launchopt-tmp-*``) is locked by its writer while it
lives, is removed on every failure, and is removed by the next writer of NAME
if its writer was killed.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .errors import LaunchoptError
from .trajectory import Trajectory

__all__ = [
    "OutputExistsError", "atomic_write_text", "json_ready", "write_summary", "write_trajectory_csv", "output_directory", "TRAJECTORY_COLUMNS",
    "MARKER_NAME", "check_output_directory", "write_marker", "read_marker", "check_replaceable", "replace_directory", "staging_path", "hold_directory",
]

#: Derived outputs in trajectory.csv after the states: (output name, column, scale).
_OUTPUT_COLUMNS = (
    ("wind_speed", "wind_m_s", 1.0),
    ("ground_speed", "ground_speed_m_s", 1.0),
    ("accel_x", "accel_x_m_s2", 1.0),
    ("accel_z", "accel_z_m_s2", 1.0),
    ("aero_lift", "aero_lift_N", 1.0),
    ("static_lift", "static_lift_N", 1.0),
    ("inert_weight", "inert_weight_N", 1.0),
    ("excess_lift", "excess_lift_N", 1.0),
    ("drag_lateral", "drag_lateral_N", 1.0),
    ("drag_vertical", "drag_vertical_N", 1.0),
    ("climb_angle", "climb_angle_deg", 180.0 / math.pi),
)
_STATE_COLUMNS = (("x", "x_m"), ("u", "u_m_s"), ("z", "z_m"), ("vz", "vz_m_s"))
_THERMAL_COLUMNS = ("Tg_K", "burner_fraction", "fuel_kg")
TRAJECTORY_COLUMNS = ("t_s",) + tuple(c for _, c in _STATE_COLUMNS) + tuple(c for _, c, _ in _OUTPUT_COLUMNS) + _THERMAL_COLUMNS


def _umasked(mode: int) -> int:
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


_FILE_MODE = _umasked(0o666)  # what open() would give; mkstemp makes 0o600
_DIR_MODE = _umasked(0o777)


class OutputExistsError(LaunchoptError, FileExistsError):
    """The output directory exists and may not be replaced (not empty without ``force``, not launchopt's, busy)."""


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}-", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def json_ready(value: Any) -> Any:
    """Recursively turn numpy scalars into Python numbers and non-finite floats into None."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def write_summary(summary: dict, path: str | Path) -> Path:
    """Write a summary dict as JSON (non-finite numbers become null)."""
    return atomic_write_text(path, json.dumps(json_ready(summary), indent=2, allow_nan=False) + "\n")


def write_trajectory_csv(trajectory: Trajectory, path: str | Path) -> Path:
    """Write the samples of a trajectory as CSV with the columns :data:`TRAJECTORY_COLUMNS`."""
    columns = [trajectory.t] + [trajectory.state(name) for name, _ in _STATE_COLUMNS]
    columns += [scale * trajectory.output(name) for name, _, scale in _OUTPUT_COLUMNS]
    columns += [trajectory.Tg, trajectory.burner_fraction, trajectory.fuel_mass]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(TRAJECTORY_COLUMNS)
    for row in np.column_stack(columns):
        writer.writerow([f"{value + 0.0:.10g}" for value in row])  # + 0.0 turns -0 into 0
    return atomic_write_text(path, buffer.getvalue())


# --- output folders: the marker, replacing, locks --------------------------------------------------

#: The marker file launchopt writes into every output folder: JSON with the names it wrote.
MARKER_NAME = ".launchopt-output.json"
_TEMPORARY = ".launchopt-tmp-"  # .NAME.launchopt-tmp-XXXX: a folder being written
_OLD = ".launchopt-old-"  # .NAME.launchopt-old-XXXX: a replaced folder being removed
_STAGING = ".launchopt-staging"  # .NAME.launchopt-staging: a forced study's resumable new folder


def write_marker(folder: str | Path, files: Iterator[str] | list[str] | tuple[str, ...]) -> Path:
    """Write the marker into ``folder``: these ``files`` are launchopt's, ``--force`` may replace them."""
    names = sorted({str(name) for name in files} - {MARKER_NAME})
    record = {"written_by": "launchopt", "files": names, "note": "launchopt --force replaces this folder only while it holds just these files"}
    return atomic_write_text(Path(folder) / MARKER_NAME, json.dumps(record, indent=2) + "\n")


def read_marker(folder: str | Path) -> dict | None:
    """The marker of ``folder``, or None if it has none (or an unreadable one: not launchopt's)."""
    path = Path(folder) / MARKER_NAME
    try:
        if not path.is_file() or path.stat().st_size > 1_000_000:
            return None
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("written_by") != "launchopt" or not isinstance(record.get("files"), list):
        return None
    return record


def _absolute(path: str | Path) -> Path:
    """``path`` made absolute without resolving symbolic links (``--out .`` has a name and a parent)."""
    return Path(os.path.abspath(path))


def _inside(inner: Path, outer: Path) -> bool:
    """Whether ``inner`` is ``outer`` or inside it (symbolic links resolved)."""
    try:
        Path(os.path.realpath(inner)).relative_to(os.path.realpath(outer))
    except (ValueError, OSError):  # OSError: the current directory was deleted
        return False
    return True


def _foreign(folder: Path, record: dict) -> list[str]:
    """Entries of ``folder`` that its marker does not list (launchopt's temporary files excepted)."""
    listed = {str(name) for name in record["files"]} | {MARKER_NAME}
    temporary = tuple(f".{name}-" for name in listed)  # atomic_write_text's temporary names
    return sorted(p.name for p in folder.iterdir() if p.name not in listed and not p.name.startswith(temporary))


def check_replaceable(path: str | Path, inputs: tuple = ()) -> None:
    """Refuse (OutputExistsError) to replace ``path`` unless launchopt wrote all of it.

    An empty folder or a missing one may always be replaced. Otherwise
    ``path`` must be a real folder (not a symbolic link), must not be or hold
    the current directory or any of ``inputs``, and must hold the marker and
    only the files it lists.
    """
    path = _absolute(path)
    if not os.path.lexists(path):
        return
    if path.is_symlink() or not path.is_dir():
        raise OutputExistsError(f"{path}: exists and is not a directory; --force replaces only a folder launchopt wrote")
    for item in inputs:
        if item is not None and _inside(Path(item), path):
            raise OutputExistsError(f"{path}: holds the input file {item}; launchopt never replaces the folder of its input: choose another --out")
    if _inside(Path("."), path):
        raise OutputExistsError(f"{path}: is (or holds) the current directory; choose another --out")
    if not any(path.iterdir()):
        return
    record = read_marker(path)
    if record is None:
        raise OutputExistsError(
            f"{path}: was not written by launchopt (no {MARKER_NAME}), so --force does not replace it: "
            "choose another --out, or empty the folder yourself"
        )
    foreign = _foreign(path, record)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise OutputExistsError(f"{path}: holds files launchopt did not write ({shown}), so --force does not replace it: move them or choose another --out")


def check_output_directory(path: str | Path, force: bool = False, inputs: tuple = (), hint: str = "choose another --out or pass --force to replace it") -> None:
    """Refuse (OutputExistsError) an output folder that is busy without ``force``, or not replaceable with it.

    Checked under the parent folder's lock, so a concurrent writer's swap is never seen half done.
    """
    path = _absolute(path)
    with _locked(path.parent) if path.parent.is_dir() else contextlib.nullcontext():
        if os.path.lexists(path) and (path.is_symlink() or not path.is_dir()):
            raise OutputExistsError(f"{path}: exists and is not a directory")
        if path.is_dir() and any(path.iterdir()) and not force:
            raise OutputExistsError(f"{path}: output directory exists and is not empty; {hint}")
        check_replaceable(path, inputs)


@contextlib.contextmanager
def _locked(folder: Path, blocking: bool = True) -> Iterator[bool | None]:
    """Hold an exclusive flock on ``folder``: yields True (held), False (busy, not ``blocking``) or None.

    None: the folder cannot be locked here (no fcntl, cannot be opened, a
    file system without flock); the caller goes on without the lock.
    """
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield None
        return
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        yield None
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
        except BlockingIOError:
            state = False
        except OSError:  # flock not supported here
            state = None
        else:
            state = True
        yield state
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def hold_directory(folder: str | Path) -> Iterator[Path]:
    """Hold ``folder`` for the writer while it writes; OutputExistsError if another run holds it."""
    folder = Path(folder)
    with _locked(folder, blocking=False) as state:
        if state is False:
            raise OutputExistsError(f"{folder}: another launchopt run is writing into it")
        yield folder


def _remove_stale(parent: Path, name: str) -> None:
    """Remove the temporary and old folders of ``name`` whose writer is gone (not locked). Under the parent's lock."""
    prefixes = (f".{name}{_TEMPORARY}", f".{name}{_OLD}")
    for entry in parent.iterdir():
        if entry.name.startswith(prefixes) and entry.is_dir() and not entry.is_symlink():
            with _locked(entry, blocking=False) as state:
                if state is True:  # locked by us: its writer is gone
                    shutil.rmtree(entry, ignore_errors=True)


def staging_path(path: str | Path) -> Path:
    """Where a forced study builds the folder that replaces ``path`` (found again by ``--resume``)."""
    path = _absolute(path)
    return path.parent / f".{path.name}{_STAGING}"


def replace_directory(staging: str | Path, path: str | Path, inputs: tuple = (), force: bool = True) -> Path:
    """Move the finished folder ``staging`` to ``path``, replacing a folder launchopt wrote there.

    Under the parent folder's lock: ``path`` is checked again
    (:func:`check_replaceable`; without ``force`` it must be missing or
    empty), moved aside, ``staging`` renamed into its place (the old one moved
    back if that fails), and the old folder removed. Returns ``path``.
    """
    staging, path = _absolute(staging), _absolute(path)
    old = None
    with _locked(path.parent):
        if os.path.lexists(path):
            if not force and path.is_dir() and any(path.iterdir()):
                raise OutputExistsError(f"{path}: output directory exists and is not empty (written meanwhile by another run)")
            check_replaceable(path, inputs)
            import secrets  # only a forced replacement names a folder at random

            old = path.parent / f".{path.name}{_OLD}{secrets.token_hex(4)}"
            os.rename(path, old)
            try:
                os.rename(staging, path)
            except BaseException:
                os.rename(old, path)
                raise
        else:
            os.rename(staging, path)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return path


@contextlib.contextmanager
def output_directory(path: str | Path, force: bool = False, inputs: tuple = ()) -> Iterator[Path]:
    """Yield a fresh temporary folder; on success it becomes ``path``, with the marker.

    An existing non-empty ``path`` is refused unless ``force``, and then it
    is replaced only if launchopt wrote it (:func:`check_replaceable`, with
    the ``inputs`` of the run). On an error, or if the final rename fails,
    the temporary folder is removed and ``path`` is left as it was.
    """
    path = _absolute(path)
    check_output_directory(path, force, inputs)
    path.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.ExitStack() as stack:
        with _locked(path.parent):  # no one removes our new folder as stale before we hold it
            _remove_stale(path.parent, path.name)
            staging = Path(tempfile.mkdtemp(prefix=f".{path.name}{_TEMPORARY}", dir=path.parent))
            stack.callback(shutil.rmtree, staging, ignore_errors=True)  # a no-op once renamed into place
            stack.enter_context(_locked(staging, blocking=False))
        os.chmod(staging, _DIR_MODE)
        yield staging
        write_marker(staging, [p.name for p in staging.iterdir()])
        replace_directory(staging, path, inputs, force)
