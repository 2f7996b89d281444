"""Flight logs: the :class:`FlightLog` record, :class:`LogError`, bounded reading, numbers, and :func:`read_log`.

A log is a time series of fixes as the recorder wrote them: time, position
(a downwind distance, or latitude/longitude) and altitude, optionally the
envelope temperature and the burner fraction. Readers do no physics: turning
a log into downwind distance and height above the launch point is
:func:`launchopt.fit.measurements.measurements_from_log`.

Every problem with a file is a :class:`LogError` naming the file, the line
and the field, e.g. ``flight.csv: line 7, field 'altitude_m': expected a
number, got 'abc'``.

Readers: :mod:`launchopt.fit.csvlog`, :mod:`launchopt.fit.gpx`, :mod:`launchopt.fit.igc`. Every reader
reads through :func:`read_text` (bounded: a regular file of at most
:data:`MAX_FILE_BYTES`) and parses numbers with :func:`parse_number` (ASCII decimal only).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

from ..errors import LaunchoptError
from ..reading import Refusals, read_bounded

__all__ = ["LogError", "LogFormat", "AltitudeKind", "FlightLog", "read_log", "read_bytes_bounded", "read_text", "text_lines",
           "parse_number", "MAX_FILE_BYTES"]

MAX_FILE_BYTES = 50_000_000  #: Largest log read. [bytes]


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
        super().__init__(_one_line(f"{prefix}: {message}" if prefix else message))


def _one_line(text: str) -> str:
    """The text with control characters (newlines, escapes, NUL) written as escapes: a message stays one line."""
    return text if text.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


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


def _shown(text: str, limit: int = 40) -> str:
    """``repr`` of a field for a message: control characters escaped, long values cut."""
    return repr(text if len(text) <= limit else text[:limit] + "...")


#: How a flight log is refused (the reading itself is :func:`launchopt.reading.read_bounded`).
_LOG_REFUSALS = Refusals(LogError, what="a regular log file", sized="a log", grew="but it grew past that while being read",
                         cannot_open="cannot open the file")


def read_bytes_bounded(path: str | Path, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; every failure is a LogError naming the file.

    The file is opened without blocking (a FIFO does not hang), checked with
    ``fstat`` to be a regular file no larger than the limit, and read for at
    most ``limit + 1`` bytes (a file growing while it is read is refused too),
    by :func:`launchopt.reading.read_bounded`.
    """
    return read_bounded(path, limit, _LOG_REFUSALS)


def read_text(path: str | Path) -> str:
    """Read a log file as text (bounded, see :func:`read_bytes_bounded`); every failure is a LogError naming the file."""
    path = Path(path)
    data = read_bytes_bounded(path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if path.suffix.lower() == ".igc":  # IGC is ASCII, but H records of some recorders carry Latin-1 names
            return data.decode("latin-1")
        line = data[: exc.start].count(b"\n") + 1
        raise LogError(f"expected UTF-8 text, got byte 0x{data[exc.start]:02x}", path, line) from None


def text_lines(text: str):
    """(line number, line) of a text, numbered as editors do: lines end at \\n (a \\r before it dropped)."""
    for number, line in enumerate(text.split("\n"), start=1):
        yield number, line[:-1] if line.endswith("\r") else line


# A decimal number in ASCII, as a logger writes it (Python's float() also takes '2_5' as 25 and
# non-ASCII digits such as full-width or Arabic-Indic ones: both are refused).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def parse_number(text: str, file: str | Path, line: int, name: str, low: float = -math.inf, high: float = math.inf, unit: str = "") -> float:
    """A finite float in [low, high] from a field in plain ASCII decimal notation, or a LogError naming line and field."""
    stripped = text.strip(" \t\r\n")
    if _NUMBER.fullmatch(stripped) is None:
        if _NON_FINITE.fullmatch(stripped):
            raise LogError(f"expected a finite number, got {_shown(stripped)}", file, line, name)
        if not stripped.isascii():
            why = " (only the ASCII digits 0-9 are numbers here)"
        elif "_" in stripped:
            why = " (underscores between digits are not allowed)"
        else:
            why = ""
        raise LogError(f"expected a number, got {_shown(stripped)}{why}", file, line, name)
    value = float(stripped)
    if not math.isfinite(value):
        raise LogError(f"expected a finite number, got {_shown(stripped)}", file, line, name)
    if not low <= value <= high:
        raise LogError(f"expected a value in [{low:g}, {high:g}] {unit}".rstrip() + f", got {stripped}", file, line, name)
    return value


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
        from .csvlog import read_csv_log

        return read_csv_log(path)
    if format is LogFormat.GPX:
        from .gpx import read_gpx_log

        return read_gpx_log(path)
    from .igc import read_igc_log

    return read_igc_log(path, altitude=igc_altitude)
