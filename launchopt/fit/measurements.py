"""From a flight log to measurements in the model's frame: time since release, downwind distance, height.

This is the edge where a recorder's conventions end: lat/lon become a
downwind distance along the mean track (:mod:`launchopt.fit.geo`), altitudes
become heights above the launch point, the log is cut to the window from
release to the end time, and the burner column becomes a step function of
time. Everything after is SI in the model's frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from ..atmosphere import isa_temperature
from .geo import local_east_north, mean_track
from .logs import AltitudeKind, FlightLog, LogError
from .window import MAX_FIT_SPAN, span_count, span_note

__all__ = ["Channel", "Measurements", "measurements_from_log", "CHANNEL_UNITS"]


class Channel(str, Enum):
    """A measured quantity and the model state it observes."""

    DISTANCE = "distance"  #: downwind distance, state x (+ distance_offset)
    HEIGHT = "height"  #: height above the launch point, state z (+ altitude_offset)
    ENVELOPE_TEMPERATURE = "envelope_temperature"  #: state Tg


#: SI unit of each channel.
CHANNEL_UNITS = {Channel.DISTANCE: "m", Channel.HEIGHT: "m", Channel.ENVELOPE_TEMPERATURE: "K"}
#: Model state each channel observes.
CHANNEL_STATES = {Channel.DISTANCE: "x", Channel.HEIGHT: "z", Channel.ENVELOPE_TEMPERATURE: "Tg"}


def _readonly(value):
    if value is None:
        return None
    array = np.array(value, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Measurements:
    """Measured samples in the model's frame, SI; NaN marks a missing value.

    ``burner_times``/``burner_values`` are the burner fraction as a step
    function (value from each time to the next; None: use the scenario's
    schedule).
    """

    time: np.ndarray  #: Time since release, increasing, >= 0. [s]
    distance: np.ndarray  #: Downwind distance from the release point. [m]
    height: np.ndarray  #: Height above the launch point. [m]
    envelope_temperature: np.ndarray | None = None  #: [K]
    burner_times: np.ndarray | None = None  #: [s]
    burner_values: np.ndarray | None = None  #: [-]
    distance_offset_unknown: bool = False  #: The distance zero is a GPS fix, not known exactly.
    height_offset_unknown: bool = False  #: The height zero is a fix of the log, or the altitudes are GPS (biased).
    source: str | None = None
    line_numbers: np.ndarray | None = None
    track_bearing: float | None = None  #: Mean direction of travel, from true north. [deg]
    cross_track_rms: float | None = None  #: [m]
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self):
        for name in ("time", "distance", "height", "envelope_temperature", "burner_times", "burner_values", "line_numbers"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        n = self.time.size
        if n < 2 or np.any(np.diff(self.time) <= 0.0) or self.time[0] < 0.0:
            raise ValueError("Measurements need at least 2 samples at increasing times >= 0")
        for name in ("distance", "height", "envelope_temperature"):
            value = getattr(self, name)
            if value is not None and value.shape != (n,):
                raise ValueError(f"Measurements.{name}: expected {n} samples, got shape {value.shape}")
        if self.burner_times is not None:  # the integral of the burner step function up to each of its times
            cumulative = np.concatenate([[0.0], np.cumsum(self.burner_values[:-1] * np.diff(self.burner_times))])
            object.__setattr__(self, "_burner_cumulative", cumulative)

    def values(self, channel: Channel) -> np.ndarray | None:
        """Samples of a channel (None when the log does not have it)."""
        return {Channel.DISTANCE: self.distance, Channel.HEIGHT: self.height, Channel.ENVELOPE_TEMPERATURE: self.envelope_temperature}[channel]

    @property
    def channels(self) -> tuple[Channel, ...]:
        """Channels with at least one finite sample."""
        return tuple(c for c in Channel if self.values(c) is not None and np.any(np.isfinite(self.values(c))))

    def burner_fraction(self, t0: float, t1: float) -> float | None:
        """Mean logged burner fraction over [t0, t1], or None without a burner log (O(log n) a call). [-]"""
        if self.burner_times is None or t1 <= t0:
            return None
        return (self._burner_integral(t1) - self._burner_integral(t0)) / (t1 - t0)

    def _burner_integral(self, t: float) -> float:
        """Integral of the burner step function from its first time to t (0 before it). [s]"""
        times, values = self.burner_times, self.burner_values
        k = int(np.searchsorted(times, t, side="right")) - 1
        if k < 0:
            return 0.0
        return float(self._burner_cumulative[k] + values[k] * (t - times[k]))


_MAX_START_HEIGHT = 30.0  # [m] a log "above the launch point" that starts higher is in another datum


def _heights(log: FlightLog, keep: np.ndarray, launch_elevation: float | None, ambient_temperature: float | None, notes: list) -> np.ndarray:
    altitude = log.altitude[keep]
    if log.altitude_kind is AltitudeKind.PRESSURE:
        if launch_elevation is not None:
            raise LogError(
                "a launch elevation cannot be used with a pressure altitude (1013.25 hPa datum); heights are taken from the first fix", log.source
            )
        reference = altitude[0]
        if ambient_temperature is None:
            notes.append("heights: pressure-altitude differences, not corrected for temperature")
            return altitude - reference
        scale = ambient_temperature / isa_temperature(reference)
        notes.append(f"heights: pressure-altitude differences x {scale:.4f} (site temperature over ISA at {reference:.0f} m)")
        return (altitude - reference) * scale
    if launch_elevation is not None:
        return altitude - launch_elevation
    if log.altitude_kind is AltitudeKind.ABOVE_LAUNCH:
        if abs(altitude[0]) > _MAX_START_HEIGHT:
            line = int(log.line_numbers[keep][0])
            raise LogError(
                f"the log starts {altitude[0]:.1f} m above the launch point; if altitude_m is above sea level, give the launch elevation",
                log.source, line, "altitude_m",
            )
        return altitude
    notes.append(f"heights: above the first fix ({altitude[0]:.1f} m above sea level); give the launch elevation to fix the zero")
    return altitude - altitude[0]


def _window(log: FlightLog, start: float, stop: float, max_span: float, notes: list) -> np.ndarray:
    """Which fixes are kept: from the release ``start`` to ``stop`` (log times), and within ``max_span`` of the release."""
    keep = (log.time >= start - 1e-9) & (log.time <= stop + 1e-9)
    if np.count_nonzero(keep) < 2:
        raise LogError(f"expected at least 2 fixes between the release at {start:g} s and the end at {stop:g} s (log time), got {np.count_nonzero(keep)}", log.source)
    dropped_before = int(np.count_nonzero(log.time < start - 1e-9))
    if dropped_before:
        notes.append(f"dropped {dropped_before} fix(es) before the release at log time {start:g} s")
    window = np.nonzero(keep)[0]
    beyond = span_note(log.time[window] - start, log.line_numbers[window], log.source, max_span)
    if beyond is not None:
        notes.append(beyond)
        keep[window[span_count(log.time[window] - start, max_span):]] = False
    return keep


def _distances(log: FlightLog, keep: np.ndarray, notes: list) -> tuple[np.ndarray, float | None, float | None]:
    """Downwind distance of the kept fixes, with the mean track's bearing and cross-track RMS (None for a distance column)."""
    if log.distance is not None:
        return log.distance[keep], None, None
    lat, lon = log.latitude[keep], log.longitude[keep]
    east, north = local_east_north(lat, lon, lat[0], lon[0])
    track = mean_track(east, north)
    distance, bearing, cross = track.along, track.bearing, track.cross_track_rms
    notes.append(f"track: mean direction {bearing:.1f} deg from north (wind from {(bearing + 180.0) % 360.0:.0f} deg), cross-track RMS {cross:.2f} m")
    if abs(distance[-1]) < 3.0 * max(cross, 1e-3):
        notes.append("the track has no clear direction (the balloon hardly moved horizontally): the distance is mostly GPS noise")
    return distance, bearing, cross


def _burner_steps(log: FlightLog, keep: np.ndarray, time: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The logged burner fraction as a step function of time since release (None, None without a burner column)."""
    if log.burner_fraction is None:
        return None, None
    values = log.burner_fraction[keep]
    if time[0] > 0.0:  # released between two fixes: the burner of the fix before the release
        first = int(np.nonzero(keep)[0][0])
        before = log.burner_fraction[first - 1] if first > 0 else values[0]
        return np.concatenate([[0.0], time]), np.concatenate([[before], values])
    return time, values


def measurements_from_log(
    log: FlightLog,
    release_time: float | None = None,
    end_time: float | None = None,
    launch_elevation: float | None = None,
    ambient_temperature: float | None = None,
    max_span: float = MAX_FIT_SPAN,
) -> Measurements:
    """Turn a flight log into measurements in the model's frame.

    Parameters
    ----------
    log : FlightLog
        From :func:`launchopt.fit.read_log`.
    release_time : float, optional
        Log time of the release (t = 0 of the model); fixes before it are
        dropped. Default: the first fix. [s]
    end_time : float, optional
        Log time after which fixes are dropped (e.g. a touchdown). [s]
    launch_elevation : float, optional
        Altitude of the launch point in the log's altitude datum: the CSV
        altitude column, GPX ``<ele>`` or IGC GNSS altitude then counts from
        it. Without it, a CSV altitude is already above the launch point and
        other logs count from their first kept fix. [m]
    ambient_temperature : float, optional
        Site temperature, to turn IGC pressure-altitude differences into
        heights (hypsometric ratio T / T_ISA). [K]
    max_span : float
        Fixes later than this after the release are dropped, with a note
        naming the file and the first dropped line (see
        :mod:`launchopt.fit.window`). [s]

    Returns
    -------
    Measurements
        Distance from the log's distance column, or along the mean track of
        lat/lon fixes from the first kept fix. Offsets are marked unknown for
        GPS positions and altitudes and for zeros taken from the log, so that
        the fit estimates them.

    Raises
    ------
    LogError
        Fewer than two fixes in the window (also: within ``max_span``), an
        elevation with a pressure altitude, or a CSV altitude "above the launch
        point" that starts more than 30 m above it (an altitude above sea level
        without the elevation).
    """
    notes = list(log.notes)
    start = log.time[0] if release_time is None else float(release_time)
    keep = _window(log, start, np.inf if end_time is None else float(end_time), max_span, notes)
    time = log.time[keep] - start
    time[np.abs(time) < 1e-9] = 0.0
    distance, bearing, cross = _distances(log, keep, notes)
    height = _heights(log, keep, launch_elevation, ambient_temperature, notes)
    # GPS positions and altitudes carry a slowly drifting error: over a launch, an unknown offset.
    # So does a zero taken from the log's own first fix. A CSV distance/altitude log states its zeros.
    gps = log.has_lat_lon
    burner_times, burner_values = _burner_steps(log, keep, time)
    return Measurements(
        time=time,
        distance=distance,
        height=height,
        envelope_temperature=None if log.envelope_temperature is None else log.envelope_temperature[keep],
        burner_times=burner_times,
        burner_values=burner_values,
        distance_offset_unknown=gps,
        height_offset_unknown=gps or log.altitude_kind is not AltitudeKind.ABOVE_LAUNCH,
        source=log.source,
        line_numbers=log.line_numbers[keep],
        track_bearing=bearing,
        cross_track_rms=cross,
        notes=tuple(notes),
    )
