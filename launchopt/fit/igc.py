"""IGC flight-recorder files (FAI, "Technical Specification for IGC-approved GNSS flight recorders").

Read here:

- ``B`` fixes: ``B HHMMSS DDMMmmm{N|S} DDDMMmmm{E|W} {A|V} PPPPP GGGGG [extensions]``,
  time UTC, latitude/longitude in degrees and thousandths of minutes, fix
  validity (A: 3-D fix; V: 2-D or no fix, skipped), pressure altitude
  (ISA, 1013.25 hPa datum) and GNSS altitude, both in metres;
- the ``I`` record, for the ``TDS`` extension (tenths of a second of the time);
- the ``HFDTE`` date record (``HFDTEDDMMYY`` or ``HFDTEDATE:DDMMYY,NN``; any other form is refused).

Other records (A, H, L, E, F, G, ...) are ignored. A time earlier than the
previous fix by more than 12 h is taken as a pass through midnight UTC.
"""

from __future__ import annotations

import datetime as dt
import re
from enum import Enum
from pathlib import Path

import numpy as np

from .logs import AltitudeKind, FlightLog, LogError, LogFormat, read_text, text_lines

__all__ = ["read_igc_log", "IgcAltitude"]

_B_LENGTH = 35
_DATE = re.compile(r"^HFDTE(?:DATE)?:?([0-9]{2})([0-9]{2})([0-9]{2})")


class IgcAltitude(str, Enum):
    """Which altitude of the B records to use."""

    AUTO = "auto"  #: pressure altitude when the recorder wrote one (not all zero), else GNSS
    PRESSURE = "pressure"  #: barometric: smoother, but an ISA pressure altitude
    GNSS = "gnss"  #: GNSS altitude above the WGS-84 ellipsoid or geoid


def _digits(record: str, start: int, stop: int, path: Path, line: int, name: str, signed: bool = False) -> int:
    text = record[start:stop]
    digits = text[1:] if signed and text[:1] == "-" else text
    if not (digits.isascii() and digits.isdigit()):  # isdigit() alone takes superscripts and full-width digits
        raise LogError(f"expected {stop - start} digits (columns {start + 1}-{stop}), got {text!r}", path, line, name)
    return int(text)


def _angle(record: str, start: int, degree_digits: int, hemispheres: str, path: Path, line: int, name: str) -> float:
    stop = start + degree_digits + 5
    degrees = _digits(record, start, start + degree_digits, path, line, name)
    milli_minutes = _digits(record, start + degree_digits, stop, path, line, name)
    hemisphere = record[stop]
    if hemisphere not in hemispheres:
        raise LogError(f"expected hemisphere {' or '.join(hemispheres)} (column {stop + 1}), got {hemisphere!r}", path, line, name)
    if milli_minutes >= 60000:
        raise LogError(f"expected minutes below 60, got {milli_minutes / 1000:.3f}", path, line, name)
    value = degrees + milli_minutes / 60000.0
    if value > (90.0 if degree_digits == 2 else 180.0):
        raise LogError(f"expected at most {90 if degree_digits == 2 else 180} degrees, got {value:.5f}", path, line, name)
    return -value if hemisphere in "SW" else value


def _extensions(record: str, path: Path, line: int) -> dict[str, tuple[int, int]]:
    """Columns (0-based start, stop) of each B-record extension declared by an I record."""
    count = _digits(record, 1, 3, path, line, "extension count")
    if len(record) < 3 + 7 * count:
        raise LogError(f"expected {count} extension definitions of 7 characters, got {record[3:]!r}", path, line, "extensions")
    out = {}
    for k in range(count):
        item = record[3 + 7 * k : 10 + 7 * k]
        start = _digits(item, 0, 2, path, line, f"extension {k + 1} start")
        stop = _digits(item, 2, 4, path, line, f"extension {k + 1} end")
        out[item[4:7]] = (start - 1, stop)
    return out


def _fix(record: str, path: Path, line: int, extensions: dict[str, tuple[int, int]]) -> dict:
    if len(record) < _B_LENGTH:
        raise LogError(f"expected a B record of at least {_B_LENGTH} characters, got {len(record)}", path, line)
    hours = _digits(record, 1, 3, path, line, "time")
    minutes = _digits(record, 3, 5, path, line, "time")
    seconds = _digits(record, 5, 7, path, line, "time")
    if hours > 23 or minutes > 59 or seconds > 59:
        raise LogError(f"expected a time HHMMSS, got {record[1:7]!r}", path, line, "time")
    time = 3600.0 * hours + 60.0 * minutes + seconds
    if "TDS" in extensions:
        start, stop = extensions["TDS"]
        if stop > len(record):
            raise LogError(f"expected the TDS extension in columns {start + 1}-{stop}, but the record is {len(record)} characters long", path, line, "TDS")
        time += _digits(record, start, stop, path, line, "TDS") / 10.0 ** (stop - start)
    validity = record[24]
    if validity not in "AV":
        raise LogError(f"expected fix validity A or V (column 25), got {validity!r}", path, line, "fix validity")
    return {
        "line": line,
        "time": time,
        "lat": _angle(record, 7, 2, "NS", path, line, "latitude"),
        "lon": _angle(record, 15, 3, "EW", path, line, "longitude"),
        "valid": validity == "A",
        "pressure": float(_digits(record, 25, 30, path, line, "pressure altitude", signed=True)),
        "gnss": float(_digits(record, 30, 35, path, line, "GNSS altitude", signed=True)),
    }


def _date(record: str, path: Path, line: int) -> dt.date:
    match = _DATE.match(record)
    if match is None:
        raise LogError(f"expected a date DDMMYY in ASCII digits, got {record[5:][:40]!r}", path, line, "date")
    day, month, year = (int(g) for g in match.groups())
    try:
        return dt.date(2000 + year if year < 80 else 1900 + year, month, day)
    except ValueError:
        raise LogError(f"expected a date DDMMYY, got {record[5:]!r}", path, line, "date") from None


def read_igc_log(path: str | Path, altitude: IgcAltitude | str = IgcAltitude.AUTO) -> FlightLog:
    """Read the B fixes of an IGC file.

    Parameters
    ----------
    path : str or Path
        The file.
    altitude : {"auto", "pressure", "gnss"}
        Which altitude to keep; ``auto`` takes the pressure altitude unless
        it is zero throughout (a recorder without a barometer).

    Returns
    -------
    FlightLog
        Valid (``A``) fixes, times in seconds since the first of them;
        ``altitude_kind`` ``pressure`` or ``elevation``.

    Raises
    ------
    LogError
        A malformed B, I or date record (line and field named), time going
        backwards, or fewer than two valid fixes.
    """
    path = Path(path)
    try:
        altitude = IgcAltitude(altitude)
    except ValueError:
        raise ValueError(f"igc_altitude: expected one of {', '.join(a.value for a in IgcAltitude)}, got {altitude!r}") from None
    fixes, extensions, date, invalid, repeated, day_offset = [], {}, None, 0, 0, 0.0
    for number, raw in text_lines(read_text(path)):
        record = raw.rstrip("\r\n ")
        if record.startswith("I"):
            extensions = _extensions(record, path, number)
        elif record.startswith("HFDTE") or record.startswith("HPDTE"):
            date = _date("HFDTE" + record[5:], path, number)
        elif record.startswith("B"):
            fix = _fix(record, path, number, extensions)
            if not fix["valid"]:
                invalid += 1
                continue
            fix["time"] += day_offset
            if fixes and fix["time"] < fixes[-1]["time"] - 43200.0:
                day_offset += 86400.0
                fix["time"] += 86400.0
            if fixes and fix["time"] <= fixes[-1]["time"]:
                if fix["time"] == fixes[-1]["time"]:
                    repeated += 1
                    continue
                raise LogError(f"expected a time after the fix at line {fixes[-1]['line']}, got {record[1:7]}", path, number, "time")
            fixes.append(fix)
    if len(fixes) < 2:
        raise LogError(f"expected at least 2 valid B fixes, got {len(fixes)} ({invalid} without a 3-D fix)", path)
    notes = []
    if invalid:
        notes.append(f"skipped {invalid} B fix(es) marked V (no 3-D fix)")
    if repeated:
        notes.append(f"skipped {repeated} B fix(es) repeating the time of the previous one")
    pressure = np.array([f["pressure"] for f in fixes])
    use_pressure = altitude is IgcAltitude.PRESSURE or (altitude is IgcAltitude.AUTO and np.any(pressure != 0.0))
    if altitude is IgcAltitude.AUTO:
        notes.append("altitude: pressure altitude of the B records" if use_pressure else "altitude: GNSS (the pressure altitude is zero throughout)")
    start_time = None
    if date is not None:
        first = dt.datetime.combine(date, dt.time(), tzinfo=dt.timezone.utc) + dt.timedelta(seconds=fixes[0]["time"])
        start_time = first.isoformat().replace("+00:00", "Z")
    t0 = fixes[0]["time"]
    return FlightLog(
        source=str(path),
        format=LogFormat.IGC,
        time=np.array([f["time"] - t0 for f in fixes]),
        altitude=pressure if use_pressure else np.array([f["gnss"] for f in fixes]),
        altitude_kind=AltitudeKind.PRESSURE if use_pressure else AltitudeKind.ELEVATION,
        line_numbers=np.array([f["line"] for f in fixes]),
        latitude=np.array([f["lat"] for f in fixes]),
        longitude=np.array([f["lon"] for f in fixes]),
        start_time=start_time,
        notes=tuple(notes),
    )
