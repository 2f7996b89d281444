"""GPX (GPS Exchange Format 1.0 / 1.1) track logs.

Every ``<trkpt lat=".." lon="..">`` of every track and segment, in file order,
with its ``<ele>`` (altitude above mean sea level [m]) and ``<time>`` (ISO
8601). Other elements (waypoints, routes, extensions) are ignored. The file
is parsed with expat directly so that every error names its line; document
type declarations (and with them entity expansion) are refused.
"""

from __future__ import annotations

import datetime as dt
import re
from pathlib import Path
from xml.parsers import expat

import numpy as np

from .logs import AltitudeKind, FlightLog, LogError, LogFormat, parse_number, read_text

__all__ = ["read_gpx_log", "parse_utc_time"]

_DATE_TIME = re.compile(r"[0-9]{4}-?[0-9]{2}-?[0-9]{2}[T ][0-9][0-9:.,]*(?:Z|[+-][0-9:]+)?")  # a date and a time of day, ASCII


def parse_utc_time(text: str, file: str | Path, line: int, name: str) -> dt.datetime:
    """An ISO 8601 date and time of day (ASCII) as an aware UTC datetime; a time without zone is taken as UTC."""
    text = text.strip()
    try:
        if _DATE_TIME.fullmatch(text) is None:
            raise ValueError(text)
        value = dt.datetime.fromisoformat(text)
    except ValueError:
        shown = repr(text if len(text) <= 40 else text[:40] + "...")
        raise LogError(f"expected an ISO 8601 time such as 2024-05-01T07:12:03Z, got {shown}", file, line, name) from None
    if value.tzinfo is None:
        value = value.replace(tzinfo=dt.timezone.utc)
    return value.astimezone(dt.timezone.utc)


def _local(name: str) -> str:
    """Element name without its namespace (expat reports 'uri name' with namespace_separator ' ')."""
    return name.rsplit(" ", 1)[-1]


_TRACK_PATH = ("gpx", "trk", "trkseg")  # where a <trkpt> belongs


class _Collector:
    """expat handlers collecting the track points; malformed structure is a LogError naming the line.

    Only ``gpx/trk/trkseg/trkpt`` is a track point, and only its own ``<ele>`` and
    ``<time>`` children count (not a ``time`` inside its extensions). A
    ``<trkpt>`` anywhere else, a second ``<ele>`` or ``<time>`` in one point, or
    an element inside ``<ele>``/``<time>`` is refused: read on, such a file
    would silently swap or merge fixes.
    """

    def __init__(self, path: Path, parser):
        self.path, self.parser = path, parser
        self.points: list[dict] = []
        self.current: dict | None = None
        self.text_of: str | None = None
        self.text: list[str] = []
        self.stack: list[str] = []

    def _malformed(self, message: str, field: str | None = None):
        return LogError(f"malformed GPX: {message}", self.path, self.parser.CurrentLineNumber, field)

    def start(self, name, attributes):
        tag, line = _local(name), self.parser.CurrentLineNumber
        if self.text_of is not None:
            raise self._malformed(f"<{tag}> inside <{self.text_of}> (it holds a number or a time, not elements)", self.text_of)
        if not self.stack and tag != "gpx":
            raise self._malformed(f"expected the root element <gpx>, got <{tag}>")
        if tag == "trkpt":
            if self.current is not None:
                raise self._malformed(f"<trkpt> inside the <trkpt> of line {self.current['line']}", "trkpt")
            if tuple(self.stack) != _TRACK_PATH:
                raise self._malformed(f"<trkpt> in {'/'.join(self.stack)}; a track point belongs in {'/'.join(_TRACK_PATH)}", "trkpt")
            values = {"line": line}
            for key in ("lat", "lon"):
                attribute = next((v for k, v in attributes.items() if _local(k) == key), None)
                if attribute is None:
                    raise LogError(f"missing attribute {key!r} of <trkpt>", self.path, line, key)
                low, high = (-90.0, 90.0) if key == "lat" else (-180.0, 180.0)
                values[key] = parse_number(attribute, self.path, line, key, low, high, "deg")
            self.current = values
        elif self.current is not None and self.stack[-1] == "trkpt" and tag in ("ele", "time"):
            if tag in self.current:
                raise self._malformed(f"a second <{tag}> in the <trkpt> of line {self.current['line']} (the first on line {self.current[tag + '_line']})", tag)
            self.text_of, self.text = tag, []
            self.current[f"{tag}_line"] = line
        self.stack.append(tag)

    def characters(self, data):
        if self.text_of is not None:
            self.text.append(data)

    def end(self, name):
        tag = _local(name)
        self.stack.pop()
        if self.current is None:
            return
        if tag == self.text_of:  # (elements inside <ele>/<time> are refused at their start)
            line = self.current[f"{tag}_line"]
            text = "".join(self.text).strip()
            if tag == "ele":
                self.current["ele"] = parse_number(text, self.path, line, "ele", -1000.0, 20000.0, "m")
            else:
                self.current["time"] = parse_utc_time(text, self.path, line, "time")
            self.text_of = None
        elif tag == "trkpt":  # (a <trkpt> inside one is refused at its start)
            for key in ("time", "ele"):
                if key not in self.current:
                    raise LogError(f"track point without <{key}>", self.path, self.current["line"], key)
            self.points.append(self.current)
            self.current = None

    def refuse_doctype(self, *args):
        raise LogError("document type declarations are not allowed in GPX logs", self.path, self.parser.CurrentLineNumber)


def read_gpx_log(path: str | Path) -> FlightLog:
    """Read the track points of a GPX file.

    Parameters
    ----------
    path : str or Path
        The GPX 1.0 or 1.1 file; its ``<trkpt>`` elements are read.

    Returns
    -------
    FlightLog
        Latitude/longitude fixes with ``altitude_kind`` ``elevation`` and
        times in seconds since the first fix. Fixes that repeat the time of
        the previous one are skipped (noted in ``notes``).

    Raises
    ------
    LogError
        Malformed XML, a track point without lat/lon/ele/time, an invalid
        number or time, or time going backwards; with the line and field.
    """
    path = Path(path)
    text = read_text(path)
    parser = expat.ParserCreate(namespace_separator=" ")
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    collector = _Collector(path, parser)
    parser.StartElementHandler = collector.start
    parser.EndElementHandler = collector.end
    parser.CharacterDataHandler = collector.characters
    parser.StartDoctypeDeclHandler = collector.refuse_doctype
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise LogError(f"malformed XML: {expat.ErrorString(exc.code)} (column {exc.offset + 1})", path, exc.lineno) from None
    points, notes, skipped = [], [], 0
    for point in collector.points:
        if points and point["time"] <= points[-1]["time"]:
            if point["time"] == points[-1]["time"]:
                skipped += 1
                continue
            raise LogError(
                f"expected a time after {points[-1]['time'].isoformat()} (line {points[-1]['time_line']}), got {point['time'].isoformat()}",
                path, point["time_line"], "time",
            )
        points.append(point)
    if skipped:
        notes.append(f"skipped {skipped} track point(s) repeating the time of the previous one")
    if len(points) < 2:
        raise LogError(f"expected at least 2 track points (<trkpt> with <ele> and <time>), got {len(points)}", path)
    start = points[0]["time"]
    return FlightLog(
        source=str(path),
        format=LogFormat.GPX,
        time=np.array([(p["time"] - start).total_seconds() for p in points]),
        altitude=np.array([p["ele"] for p in points]),
        altitude_kind=AltitudeKind.ELEVATION,
        line_numbers=np.array([p["line"] for p in points]),
        latitude=np.array([p["lat"] for p in points]),
        longitude=np.array([p["lon"] for p in points]),
        start_time=start.isoformat().replace("+00:00", "Z"),
        notes=tuple(notes),
    )
