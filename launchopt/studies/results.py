"""Study results on disk: ``results.csv`` (one row per point, input order) and ``study.json``.

A row is a dict of column -> text cell. Numbers are written with ``repr``
(shortest text that reads back to the same float), so a row read back from a
partial file and written again is unchanged, and an interrupted and resumed
study ends with the same bytes as an uninterrupted one. An empty cell is a
missing value (a failed point's summary, a ground contact that did not
happen). Columns: ``index``, the study's inputs (SI, dotted keys), ``success``,
``status``, ``message``, the event columns, then every other field of the
flat summary in alphabetical order. Every write is atomic
(:func:`launchopt.output.atomic_write_text`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import platform
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from ..errors import LaunchoptError
from ..output import atomic_write_text, json_ready

__all__ = [
    "RESULTS_NAME",
    "STUDY_NAME",
    "ResultsMismatchError",
    "flatten",
    "format_cell",
    "parse_cell",
    "make_row",
    "columns_of",
    "write_results",
    "read_results",
    "write_study_json",
    "read_study_json",
    "package_versions",
    "numeric_column",
]

RESULTS_NAME = "results.csv"
STUDY_NAME = "study.json"
LEADING = ("index",)
STATUS_COLUMNS = ("success", "status", "message")
_VERSIONED = ("launchopt", "casadi", "numpy", "matplotlib", "pyyaml", "pint", "dask", "distributed", "tqdm")


class ResultsMismatchError(LaunchoptError, ValueError):
    """An existing results file does not belong to the study being resumed."""


def flatten(summary: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten a summary: nested dicts become ``outer_inner`` keys, lists JSON text plus ``name_count``.

    None values are left out (missing), so ``ground_contact: None`` has no columns.
    """
    flat: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}_"))
        elif isinstance(value, (list, tuple)):
            flat[name] = json.dumps(json_ready(value), separators=(",", ":"), allow_nan=False)
            flat[f"{name}_count"] = len(value)
        elif value is not None:
            flat[name] = value
    return flat


def format_cell(value: Any) -> str:
    """Text of one CSV cell: repr of floats, True/False, '' for None and non-finite numbers."""
    value = json_ready(value)
    if value is None:
        return ""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        return repr(value + 0.0)  # + 0.0 turns -0.0 into 0.0
    return str(value)


def parse_cell(text: str) -> Any:
    """Python value of a cell written by :func:`format_cell` ('' -> None)."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def make_row(index: int, inputs: Mapping[str, Any], result: Mapping[str, Any], events: Mapping[str, Any]) -> dict[str, str]:
    """The CSV row of one point from its inputs, the task's result and the event answers."""
    row = {"index": str(index)}
    row.update({key: format_cell(value) for key, value in inputs.items()})
    row["success"] = format_cell(bool(result.get("success", False)))
    row["status"] = str(result.get("status", ""))
    row["message"] = " ".join(str(result.get("message", "")).split())  # one line
    row.update({f"event_{name}": format_cell(answer) for name, answer in events.items()})
    for key, value in flatten(result.get("summary") or {}).items():
        if key not in row and key not in ("status", "message"):
            row[key] = format_cell(value)
    return {key: cell for key, cell in row.items() if cell != "" or key in LEADING + STATUS_COLUMNS}


def columns_of(rows: Iterable[Mapping[str, str]], input_keys: Iterable[str]) -> list[str]:
    """Column order: index, inputs, success/status/message, event columns, the rest sorted."""
    lead = [*LEADING, *input_keys, *STATUS_COLUMNS]
    seen: set[str] = set()
    for row in rows:
        seen.update(row)
    events = sorted(c for c in seen if c.startswith("event_") and c not in lead)
    rest = sorted(seen.difference(lead, events))
    return lead + events + rest


def write_results(path: str | Path, rows: Mapping[int, Mapping[str, str]], input_keys: Iterable[str]) -> Path:
    """Write the rows (by point index) atomically, sorted by index."""
    input_keys = list(input_keys)
    ordered = [rows[i] for i in sorted(rows)]
    columns = columns_of(ordered, input_keys)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n", restval="")
    writer.writeheader()
    writer.writerows(ordered)
    return atomic_write_text(path, buffer.getvalue())


def read_results(path: str | Path) -> dict[int, dict[str, str]]:
    """Rows of an existing results file by index (empty cells dropped); {} if there is none."""
    path = Path(path)
    if not path.exists():
        return {}
    rows: dict[int, dict[str, str]] = {}
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        if reader.fieldnames is None:
            return {}
        if "index" not in reader.fieldnames:
            raise ResultsMismatchError(f"{path}: not a study results file (no 'index' column)")
        for line, row in enumerate(reader, start=2):
            if None in row or any(value is None for value in row.values()):
                raise ResultsMismatchError(f"{path}: line {line} does not have the header's {len(reader.fieldnames)} cells")
            try:
                index = int(row["index"])
            except ValueError:
                raise ResultsMismatchError(f"{path}: line {line}: index {row['index']!r} is not a whole number") from None
            rows[index] = {key: value for key, value in row.items() if value != "" or key in LEADING + STATUS_COLUMNS}
    return rows


def package_versions(extra: Iterable[str] = ()) -> dict[str, str | None]:
    """Versions of Python and the packages a study depends on (None: not installed)."""
    from importlib import metadata  # ~8 ms to import: here, not at start-up

    versions: dict[str, str | None] = {"python": platform.python_version()}
    for name in (*_VERSIONED, *extra):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def write_study_json(path: str | Path, record: Mapping[str, Any]) -> Path:
    """Write study.json atomically (non-finite numbers become null)."""
    return atomic_write_text(path, json.dumps(json_ready(dict(record)), indent=2, allow_nan=False) + "\n")


def read_study_json(path: str | Path) -> dict[str, Any] | None:
    """The record of an earlier run, or None if there is none."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ResultsMismatchError(f"{path}: not a readable study record ({exc})") from None


def numeric_column(rows: Iterable[Mapping[str, str]], column: str) -> np.ndarray:
    """Float values of a column (NaN where missing or not a number)."""
    values = []
    for row in rows:
        value = parse_cell(row.get(column, ""))
        values.append(float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan)
    return np.array(values, dtype=float)
