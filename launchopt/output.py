"""Writing results: atomic files and a whole output directory at once.

Every file is written to a temporary name in its destination folder and
renamed into place, so a reader never sees half a file. :func:`output_directory`
builds a whole result set in a fresh temporary folder and moves it to its
final name only when complete, so an ``--out`` folder never mixes old and new
files.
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

__all__ = ["OutputExistsError", "atomic_write_text", "json_ready", "write_summary", "write_trajectory_csv", "output_directory", "TRAJECTORY_COLUMNS"]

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
    """The output directory exists and is not empty (and replacing it was not asked for)."""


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


@contextlib.contextmanager
def output_directory(path: str | Path, force: bool = False) -> Iterator[Path]:
    """Yield a fresh temporary folder; on success it becomes ``path``.

    An existing non-empty ``path`` is refused unless ``force``, in which case
    it is replaced as a whole. On an error the temporary folder is removed and
    ``path`` is left as it was.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"{path}: exists and is not a directory")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise OutputExistsError(f"{path}: output directory exists and is not empty; choose another --out or pass --force to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}-", dir=path.parent))
    os.chmod(staging, _DIR_MODE)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if path.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{path.name}-old-", dir=path.parent))
        os.replace(path, old / "previous")
    os.replace(staging, path)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
