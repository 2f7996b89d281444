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
from dataclasses import dataclass, field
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


def _altitude_choice(altitude: IgcAltitude | str) -> IgcAltitude:
    try:
        return IgcAltitude(altitude)
    except ValueError:
        raise ValueError(f"igc_altitude: expected one of {', '.join(a.value for a in IgcAltitude)}, got {altitude!r}") from None


@dataclass
class _Records:
    """What the records of an IGC file said: the valid fixes in increasing time, the date, what was skipped."""

    fixes: list[dict] = field(default_factory=list)
    date: dt.date | None = None
    invalid: int = 0  #: B fixes marked V (no 3-D fix)
    repeated: int = 0  #: B fixes repeating the time of the previous one
    day_offset: float = 0.0  #: Added to the B times after a pass through midnight UTC. [s]

    def add(self, fix: dict, record: str, path: Path, line: int) -> None:
        """Keep a valid fix after the last one; count one marked V or repeating its time; refuse time going backwards."""
        if not fix["valid"]:
            self.invalid += 1
            return
        fix["time"] += self.day_offset
        last = self.fixes[-1] if self.fixes else None
        if last is not None and fix["time"] < last["time"] - 43200.0:  # earlier by more than 12 h: midnight UTC
            self.day_offset += 86400.0
            fix["time"] += 86400.0
        if last is not None and fix["time"] <= last["time"]:
            if fix["time"] == last["time"]:
                self.repeated += 1
                return
            raise LogError(f"expected a time after the fix at line {last['line']}, got {record[1:7]}", path, line, "time")
        self.fixes.append(fix)

    def notes(self) -> list[str]:
        notes = []
        if self.invalid:
            notes.append(f"skipped {self.invalid} B fix(es) marked V (no 3-D fix)")
        if self.repeated:
            notes.append(f"skipped {self.repeated} B fix(es) repeating the time of the previous one")
        return notes


def _read_records(path: Path) -> _Records:
    """The I (extensions), date and B records of the file, in order; other records are ignored."""
    records, extensions = _Records(), {}
    for number, raw in text_lines(read_text(path)):
        record = raw.rstrip("\r\n ")
        if record.startswith("I"):
            extensions = _extensions(record, path, number)
        elif record.startswith("HFDTE") or record.startswith("HPDTE"):
            records.date = _date("HFDTE" + record[5:], path, number)
        elif record.startswith("B"):
            records.add(_fix(record, path, number, extensions), record, path, number)
    return records


def _altitudes(fixes: list[dict], altitude: IgcAltitude, notes: list[str]) -> tuple[np.ndarray, AltitudeKind]:
    """The altitudes chosen by ``altitude`` and their kind; with ``auto``, a note saying which."""
    pressure = np.array([f["pressure"] for f in fixes])
    use_pressure = altitude is IgcAltitude.PRESSURE or (altitude is IgcAltitude.AUTO and np.any(pressure != 0.0))
    if altitude is IgcAltitude.AUTO:
        notes.append("altitude: pressure altitude of the B records" if use_pressure else "altitude: GNSS (the pressure altitude is zero throughout)")
    if use_pressure:
        return pressure, AltitudeKind.PRESSURE
    return np.array([f["gnss"] for f in fixes]), AltitudeKind.ELEVATION


def _start_time(date: dt.date | None, seconds: float) -> str | None:
    """UTC time (ISO 8601, ``Z``) ``seconds`` after the start of ``date``; None without a date."""
    if date is None:
        return None
    first = dt.datetime.combine(date, dt.time(), tzinfo=dt.timezone.utc) + dt.timedelta(seconds=seconds)
    return first.isoformat().replace("+00:00", "Z")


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
    altitude = _altitude_choice(altitude)
    records = _read_records(path)
    fixes = records.fixes
    if len(fixes) < 2:
        raise LogError(f"expected at least 2 valid B fixes, got {len(fixes)} ({records.invalid} without a 3-D fix)", path)
    notes = records.notes()
    values, kind = _altitudes(fixes, altitude, notes)
    t0 = fixes[0]["time"]
    return FlightLog(
        source=str(path),
        format=LogFormat.IGC,
        time=np.array([f["time"] - t0 for f in fixes]),
        altitude=values,
        altitude_kind=kind,
        line_numbers=np.array([f["line"] for f in fixes]),
        latitude=np.array([f["lat"] for f in fixes]),
        longitude=np.array([f["lon"] for f in fixes]),
        start_time=_start_time(records.date, t0),
        notes=tuple(notes),
    )
