"""CSV flight logs.

Lines starting with ``#`` and blank lines are ignored. The first other line is
the header; the columns are, in any order::

    time_s                  time of the fix (any origin, increasing)     [s]
    distance_m              downwind distance from the release point     [m]
    lat_deg, lon_deg        WGS-84 latitude and longitude (instead of distance_m) [deg]
    altitude_m              altitude above the launch point (or above sea level,
                            when the launch elevation is given)          [m]
    envelope_temperature_K  optional; an empty field is a missing value  [K]
    burner_fraction         optional; share of the installed burner power
                            burning from this fix to the next, in [0, 1] [-]

Numbers are plain ASCII decimals (``12``, ``-0.5``, ``1.2e3``); ``2_5``,
full-width or other non-ASCII digits, ``nan`` and ``inf`` are refused with the
line and the column. A million-line log is parsed column by column at NumPy
speed; when anything is off, a line-by-line pass names the first problem.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from .logs import AltitudeKind, FlightLog, LogError, LogFormat, parse_number, read_text

__all__ = ["read_csv_log", "CSV_COLUMNS"]

#: CSV columns ("position" columns: distance_m or lat_deg + lon_deg).
CSV_COLUMNS = ("time_s", "distance_m", "lat_deg", "lon_deg", "altitude_m", "envelope_temperature_K", "burner_fraction")
_MAY_BE_EMPTY = "envelope_temperature_K"

_RANGES = {
    "time_s": (-1.0e7, 1.0e7, "s"),
    "distance_m": (-1.0e6, 1.0e6, "m"),
    "lat_deg": (-90.0, 90.0, "deg"),
    "lon_deg": (-180.0, 180.0, "deg"),
    "altitude_m": (-1000.0, 20000.0, "m"),
    "envelope_temperature_K": (150.0, 800.0, "K"),
    "burner_fraction": (0.0, 1.0, ""),
}

# Characters of the data lines that may go to NumPy's parser at once: with only these, what it
# accepts is exactly a decimal number per field (no '2_5', no non-ASCII digits, no nan/inf); anything
# it refuses (or an empty field) sends the file to the line-by-line pass, which names the line.
_NUMBER_CHARACTERS = str.maketrans("", "", "0123456789+-.eE, \t\n")


def _csv_header(fields: list[str], path: Path, line: int) -> list[str]:
    names = [name.strip() for name in fields]
    for index, name in enumerate(names):
        if name not in CSV_COLUMNS:
            raise LogError(f"unknown column {name!r}; valid columns: {', '.join(CSV_COLUMNS)}", path, line, name or f"column {index + 1}")
        if names.index(name) != index:
            raise LogError("duplicate column", path, line, name)
    for required in ("time_s", "altitude_m"):
        if required not in names:
            raise LogError(f"missing required column {required!r} (header: {','.join(names)})", path, line, required)
    has_distance, has_lat, has_lon = "distance_m" in names, "lat_deg" in names, "lon_deg" in names
    if has_lat != has_lon:
        missing = "lon_deg" if has_lat else "lat_deg"
        raise LogError(f"missing column {missing!r}: lat_deg and lon_deg come together", path, line, missing)
    if has_distance == has_lat:
        got = "both" if has_distance else "neither"
        raise LogError(f"expected either distance_m or lat_deg + lon_deg, got {got}", path, line, "distance_m")
    return names


def _fields(text: str) -> list[str]:
    """The fields of one line (the csv module only when the line quotes something)."""
    return next(csv.reader([text])) if '"' in text else text.split(",")


def _lines(path: Path) -> tuple[list[str] | None, list[str], list[int]]:
    """Header names, the data lines (stripped) and their line numbers."""
    lines = [line.strip() for line in read_text(path).split("\n")]
    numbers = [k for k, text in enumerate(lines, start=1) if text and text[0] != "#"]
    if not numbers:
        return None, [], []
    names = _csv_header(_fields(lines[numbers[0] - 1]), path, numbers[0])
    numbers = numbers[1:]
    return names, [lines[k - 1] for k in numbers], numbers


def _columns_fast(names: list[str], data: list[str]) -> dict[str, np.ndarray] | None:
    """Every column parsed and checked at once; None when anything is off (then :func:`_columns_by_line` names it)."""
    block = "\n".join(data)
    if not block.isascii() or block.translate(_NUMBER_CHARACTERS):
        return None
    try:
        table = np.loadtxt(io.StringIO(block), delimiter=",", comments=None, ndmin=2, dtype=float)
    except ValueError:
        return None
    if table.shape != (len(data), len(names)):
        return None
    out = {}
    for name, values in zip(names, table.T):
        low, high, _ = _RANGES[name]
        if not (np.all(np.isfinite(values)) and np.all(values >= low) and np.all(values <= high)):
            return None
        out[name] = np.ascontiguousarray(values)
    if np.any(np.diff(out["time_s"]) <= 0.0):
        return None
    return out


def _columns_by_line(names: list[str], data: list[str], lines: list[int], path: Path) -> dict[str, np.ndarray]:
    """Line by line: the first problem in file order is a LogError naming its line and column."""
    columns: dict[str, list[float]] = {name: [] for name in names}
    for k, (number, text) in enumerate(zip(lines, data)):
        fields = _fields(text)
        if len(fields) != len(names):
            raise LogError(f"expected {len(names)} fields ({','.join(names)}), got {len(fields)}", path, number)
        for name, value in zip(names, fields):
            value = value.strip()
            if not value and name == _MAY_BE_EMPTY:
                columns[name].append(math.nan)
                continue
            if not value:
                raise LogError(f"empty field (only {_MAY_BE_EMPTY} may be left empty)", path, number, name)
            columns[name].append(parse_number(value, path, number, name, *_RANGES[name]))
        if k and columns["time_s"][-1] <= columns["time_s"][-2]:
            raise LogError(f"expected a time after {columns['time_s'][-2]:g} s (line {lines[k - 1]}), got {columns['time_s'][-1]:g} s",
                           path, number, "time_s")
    return {name: np.array(values) for name, values in columns.items()}


def read_csv_log(path: str | Path) -> FlightLog:
    """Read a CSV flight log (format in the module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file: a header line naming the columns, then one fix a line.

    Returns
    -------
    FlightLog
        ``altitude_kind`` is ``above_launch``; give the launch elevation to
        :func:`~launchopt.fit.measurements.measurements_from_log` when the
        column holds altitude above sea level.

    Raises
    ------
    LogError
        A malformed header or line, with the line number and the column.
    """
    path = Path(path)
    names, data, lines = _lines(path)
    if names is None:
        raise LogError(f"no header line; expected columns such as {','.join(CSV_COLUMNS[:2])},altitude_m", path)
    columns = _columns_fast(names, data) if data else None
    if columns is None:
        columns = _columns_by_line(names, data, lines, path)
    if len(lines) < 2:
        raise LogError(f"expected at least 2 fixes, got {len(lines)}", path)
    return FlightLog(
        source=str(path),
        format=LogFormat.CSV,
        time=columns["time_s"],
        altitude=columns["altitude_m"],
        altitude_kind=AltitudeKind.ABOVE_LAUNCH,
        line_numbers=np.array(lines),
        distance=columns.get("distance_m"),
        latitude=columns.get("lat_deg"),
        longitude=columns.get("lon_deg"),
        envelope_temperature=columns.get("envelope_temperature_K"),
        burner_fraction=columns.get("burner_fraction"),
    )
