"""Flight logs: the :class:`FlightLog` record, :class:`LogError`, the CSV reader and :func:`read_log`.

A log is a time series of fixes as the recorder wrote them: time, position
(a downwind distance, or latitude/longitude) and altitude, optionally the
envelope temperature and the burner fraction. Readers do no physics: turning
a log into downwind distance and height above the launch point is
:func:`launchopt.fit.measurements.measurements_from_log`.

Every problem with a file is a :class:`LogError` naming the file, the line
and the field, e.g. ``flight.csv: line 7, field 'altitude_m': expected a
number, got 'abc'``.

CSV format
----------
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
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

from ..errors import LaunchoptError

__all__ = ["LogError", "LogFormat", "AltitudeKind", "FlightLog", "read_log", "read_csv_log", "CSV_COLUMNS"]

_MAX_FILE_BYTES = 50_000_000

#: CSV columns and whether each is required ("position" columns: distance_m or lat_deg + lon_deg).
CSV_COLUMNS = ("time_s", "distance_m", "lat_deg", "lon_deg", "altitude_m", "envelope_temperature_K", "burner_fraction")
_OPTIONAL = ("envelope_temperature_K", "burner_fraction")


class LogError(LaunchoptError, ValueError):
    """A flight log is invalid; the message names the file, the line and the field.

    Parameters
    ----------
    message : str
        What was expected and what was given.
    file : str or Path, optional
        The log file.
    line : int, optional
        Line number in the file (1-based).
    field : str, optional
        Column, attribute or record field.
    """

    def __init__(self, message: str, file: str | Path | None = None, line: int | None = None, field: str | None = None):
        self.message = message
        self.file = None if file is None else str(file)
        self.line = line
        self.field = field
        where = ", ".join(part for part in (f"line {line}" if line is not None else None, f"field {field!r}" if field else None) if part)
        prefix = ": ".join(part for part in (self.file, where) if part)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class LogFormat(str, Enum):
    """File format of a flight log."""

    CSV = "csv"  #: comma-separated values with a header (see the module docstring)
    GPX = "gpx"  #: GPS Exchange Format 1.0/1.1 track points
    IGC = "igc"  #: FAI flight-recorder format (B records)

    @classmethod
    def parse(cls, value: "str | LogFormat") -> "LogFormat":
        """The LogFormat named ``value``; ValueError lists the valid names."""
        if isinstance(value, LogFormat):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            raise ValueError(f"log format: expected one of {', '.join(f.value for f in cls)}, got {value!r}") from None


class AltitudeKind(str, Enum):
    """What the altitude column of a log measures."""

    ABOVE_LAUNCH = "above_launch"  #: height above the launch point (CSV default)
    ELEVATION = "elevation"  #: geometric altitude above mean sea level (GPS, GPX <ele>, IGC GNSS altitude)
    PRESSURE = "pressure"  #: ISA pressure altitude (IGC barometric altitude, 1013.25 hPa datum)


@dataclass(frozen=True)
class FlightLog:
    """A flight log as recorded, arrays in SI (angles in degrees, as recorders write them).

    Exactly one of ``distance`` and (``latitude``, ``longitude``) is given.
    ``envelope_temperature`` holds NaN where a fix has no temperature.
    """

    source: str  #: File the log was read from.
    format: LogFormat
    time: np.ndarray  #: Time of each fix; GPX/IGC: since the first fix. [s]
    altitude: np.ndarray  #: Altitude, see ``altitude_kind``. [m]
    altitude_kind: AltitudeKind
    line_numbers: np.ndarray  #: Source line of each fix (1-based).
    distance: np.ndarray | None = None  #: Downwind distance from the release point. [m]
    latitude: np.ndarray | None = None  #: WGS-84 latitude. [deg]
    longitude: np.ndarray | None = None  #: WGS-84 longitude. [deg]
    envelope_temperature: np.ndarray | None = None  #: Envelope (hot-air) temperature. [K]
    burner_fraction: np.ndarray | None = None  #: Burner fraction from this fix to the next. [-]
    start_time: str | None = None  #: UTC time of the first fix, ISO 8601, when the file says.
    notes: tuple[str, ...] = field(default_factory=tuple)  #: What the reader skipped or assumed.

    def __post_init__(self):
        for name in ("time", "altitude", "line_numbers", "distance", "latitude", "longitude", "envelope_temperature", "burner_fraction"):
            value = getattr(self, name)
            if value is not None:
                array = np.array(value, dtype=int if name == "line_numbers" else float)
                array.setflags(write=False)
                object.__setattr__(self, name, array)
        if (self.distance is None) == (self.latitude is None or self.longitude is None):
            raise ValueError("a FlightLog needs exactly one of distance and latitude/longitude")

    @property
    def n_fixes(self) -> int:
        return int(self.time.size)

    @property
    def has_lat_lon(self) -> bool:
        return self.latitude is not None


def read_text(path: str | Path) -> str:
    """Read a log file as text; every failure is a LogError naming the file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise LogError("file not found", path) from None
    except IsADirectoryError:
        raise LogError("expected a log file, got a directory", path) from None
    except OSError as exc:
        raise LogError(f"cannot read the file: {exc.strerror}", path) from exc
    if len(data) > _MAX_FILE_BYTES:
        raise LogError(f"expected a log under {_MAX_FILE_BYTES} bytes, got {len(data)} bytes", path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if path.suffix.lower() == ".igc":  # IGC is ASCII, but H records of some recorders carry Latin-1 names
            return data.decode("latin-1")
        line = data[: exc.start].count(b"\n") + 1
        raise LogError(f"expected UTF-8 text, got byte 0x{data[exc.start]:02x}", path, line) from None


def parse_number(text: str, file: str | Path, line: int, name: str, low: float = -math.inf, high: float = math.inf, unit: str = "") -> float:
    """A finite float in [low, high] from a field, or a LogError naming line and field."""
    try:
        value = float(text)
    except ValueError:
        raise LogError(f"expected a number, got {text!r}", file, line, name) from None
    if not math.isfinite(value):
        raise LogError(f"expected a finite number, got {text!r}", file, line, name)
    if not low <= value <= high:
        raise LogError(f"expected a value in [{low:g}, {high:g}] {unit}".rstrip() + f", got {text}", file, line, name)
    return value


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


_RANGES = {
    "time_s": (-1.0e7, 1.0e7, "s"),
    "distance_m": (-1.0e6, 1.0e6, "m"),
    "lat_deg": (-90.0, 90.0, "deg"),
    "lon_deg": (-180.0, 180.0, "deg"),
    "altitude_m": (-1000.0, 20000.0, "m"),
    "envelope_temperature_K": (150.0, 800.0, "K"),
    "burner_fraction": (0.0, 1.0, ""),
}


def read_csv_log(path: str | Path) -> FlightLog:
    """Read a CSV flight log (format in the module docstring).

    Parameters
    ----------
    path : str or Path
        The file.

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
    names: list[str] | None = None
    columns: dict[str, list[float]] = {}
    lines: list[int] = []
    for number, raw in enumerate(read_text(path).splitlines(), start=1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        fields = next(csv.reader([text]))
        if names is None:
            names = _csv_header(fields, path, number)
            columns = {name: [] for name in names}
            continue
        if len(fields) != len(names):
            raise LogError(f"expected {len(names)} fields ({','.join(names)}), got {len(fields)}", path, number)
        for name, value in zip(names, fields):
            value = value.strip()
            if not value and name == "envelope_temperature_K":
                columns[name].append(math.nan)
                continue
            if not value:
                raise LogError("empty field (only envelope_temperature_K may be left empty)", path, number, name)
            columns[name].append(parse_number(value, path, number, name, *_RANGES[name]))
        if len(lines) and columns["time_s"][-1] <= columns["time_s"][-2]:
            raise LogError(
                f"expected a time after {columns['time_s'][-2]:g} s (line {lines[-1]}), got {columns['time_s'][-1]:g} s",
                path, number, "time_s",
            )
        lines.append(number)
    if names is None:
        raise LogError(f"no header line; expected columns such as {','.join(CSV_COLUMNS[:2])},altitude_m", path)
    if len(lines) < 2:
        raise LogError(f"expected at least 2 fixes, got {len(lines)}", path)
    get = lambda name: np.array(columns[name]) if name in columns else None  # noqa: E731
    return FlightLog(
        source=str(path),
        format=LogFormat.CSV,
        time=get("time_s"),
        altitude=get("altitude_m"),
        altitude_kind=AltitudeKind.ABOVE_LAUNCH,
        line_numbers=np.array(lines),
        distance=get("distance_m"),
        latitude=get("lat_deg"),
        longitude=get("lon_deg"),
        envelope_temperature=get("envelope_temperature_K"),
        burner_fraction=get("burner_fraction"),
    )


def read_log(path: str | Path, format: LogFormat | str | None = None, igc_altitude: str = "auto") -> FlightLog:
    """Read a flight log in CSV, GPX or IGC.

    Parameters
    ----------
    path : str or Path
        The file.
    format : {"csv", "gpx", "igc"}, optional
        Default: from the file suffix (``.csv``, ``.gpx``, ``.igc``, any case).
    igc_altitude : {"auto", "pressure", "gnss"}
        IGC only: which altitude of the B records to use (see
        :func:`launchopt.fit.igc.read_igc_log`).

    Raises
    ------
    LogError
        Unknown format, unreadable file, or a malformed line (number and field named).
    """
    path = Path(path)
    if format is None:
        suffix = path.suffix.lower().lstrip(".")
        try:
            format = LogFormat(suffix)
        except ValueError:
            raise LogError(f"cannot tell the log format from the suffix {path.suffix!r}; expected .csv, .gpx or .igc (or give the format)", path) from None
    try:
        format = LogFormat.parse(format)
    except ValueError as exc:
        raise LogError(str(exc), path) from None
    if format is LogFormat.CSV:
        return read_csv_log(path)
    if format is LogFormat.GPX:
        from .gpx import read_gpx_log

        return read_gpx_log(path)
    from .igc import read_igc_log

    return read_igc_log(path, altitude=igc_altitude)
