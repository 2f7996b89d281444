"""Log readers (CSV, GPX, IGC) on small hand-written files in tests/data/logs/, and log -> measurements."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from launchopt.errors import LaunchoptError
from launchopt.fit import AltitudeKind, LogError, LogFormat, measurements_from_log, read_log

LOGS = Path(__file__).resolve().parent / "data" / "logs"


# -- CSV ---------------------------------------------------------------------------------------
def test_csv_distance_log():
    log = read_log(LOGS / "flight.csv")
    assert log.format is LogFormat.CSV and log.altitude_kind is AltitudeKind.ABOVE_LAUNCH
    np.testing.assert_array_equal(log.time, [0, 1, 2, 3, 4])
    np.testing.assert_array_equal(log.distance, [0.0, 0.3, 1.2, 2.6, 4.4])
    np.testing.assert_array_equal(log.altitude, [0.0, 0.4, 1.1, 2.0, 3.1])
    assert np.isnan(log.envelope_temperature[2]) and log.envelope_temperature[0] == 381.2  # empty field: missing
    np.testing.assert_array_equal(log.burner_fraction, [0.5, 0.5, 0, 0, 0])
    np.testing.assert_array_equal(log.line_numbers, [4, 5, 6, 7, 8])  # after two comment lines and the header
    assert log.latitude is None


def test_csv_lat_lon_log_with_spaces():
    log = read_log(LOGS / "flight_latlon.csv")
    assert log.has_lat_lon and log.distance is None
    np.testing.assert_allclose(log.longitude, [7.45, 7.4500131, 7.4500524, 7.4501179])


@pytest.mark.parametrize(
    "name, line, field, text",
    [
        ("bad_number.csv", 4, "altitude_m", "expected a number, got 'abc'"),
        ("bad_fields.csv", 5, None, "expected 3 fields (time_s,distance_m,altitude_m), got 2"),
        ("bad_time_order.csv", 4, "time_s", "expected a time after 1 s (line 3), got 1 s"),
        ("bad_header.csv", 1, "height_m", "unknown column 'height_m'; valid columns: time_s, distance_m"),
        ("bad_fraction.csv", 3, "burner_fraction", "expected a value in [0, 1], got 1.5"),
    ],
)
def test_csv_malformed_lines_name_line_and_field(name, line, field, text):
    with pytest.raises(LogError) as info:
        read_log(LOGS / name)
    error = info.value
    assert (error.line, error.field) == (line, field)
    assert text in str(error)
    assert str(error).startswith(str(LOGS / name)) and f"line {line}" in str(error)
    assert isinstance(error, ValueError) and isinstance(error, LaunchoptError)


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "no header line"),
        ("time_s,distance_m\n0,0\n1,1\n", "missing required column 'altitude_m'"),
        ("time_s,lat_deg,altitude_m\n0,1,0\n1,1,1\n", "missing column 'lon_deg'"),
        ("time_s,distance_m,lat_deg,lon_deg,altitude_m\n", "expected either distance_m or lat_deg + lon_deg, got both"),
        ("time_s,distance_m,altitude_m,altitude_m\n", "duplicate column"),
        ("time_s,distance_m,altitude_m\n0,0,0\n", "expected at least 2 fixes, got 1"),
        ("time_s,distance_m,altitude_m\n0,0,0\n1,nan,0\n", "expected a finite number, got 'nan'"),
        ("time_s,distance_m,altitude_m\n0,0,0\n1,,0\n", "empty field"),
        ("time_s,lat_deg,lon_deg,altitude_m\n0,91,0,0\n1,1,1,1\n", "expected a value in [-90, 90] deg, got 91"),
    ],
)
def test_csv_bad_headers_and_values(tmp_path, text, message):
    path = tmp_path / "log.csv"
    path.write_text(text)
    with pytest.raises(LogError, match=None) as info:
        read_log(path)
    assert message in str(info.value)


def test_unreadable_files(tmp_path):
    with pytest.raises(LogError, match="file not found"):
        read_log(tmp_path / "missing.csv")
    with pytest.raises(LogError, match="cannot tell the log format"):
        read_log(tmp_path / "flight.txt")
    with pytest.raises(LogError, match="expected one of csv, gpx, igc"):
        read_log(LOGS / "flight.csv", format="kml")
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"time_s,distance_m,altitude_m\n0,0,0\n\xff\xfe\n")
    with pytest.raises(LogError, match="line 3: expected UTF-8 text, got byte 0xff"):
        read_log(binary)


# -- GPX ---------------------------------------------------------------------------------------
def test_gpx_track_points_namespaces_segments_and_time_zones():
    log = read_log(LOGS / "flight.gpx")
    assert log.format is LogFormat.GPX and log.altitude_kind is AltitudeKind.ELEVATION
    np.testing.assert_array_equal(log.time, [0.0, 1.0, 2.0])  # 09:12:02+02:00 is 07:12:02Z; the repeated fix skipped
    np.testing.assert_array_equal(log.altitude, [540.0, 540.5, 541.4])
    np.testing.assert_array_equal(log.line_numbers, [8, 9, 13])  # the waypoint is not a track point
    assert log.start_time == "2024-05-01T07:12:00Z"
    assert any("repeating the time" in note for note in log.notes)


@pytest.mark.parametrize(
    "name, line, field, text",
    [
        ("bad_lat.gpx", 5, "lat", "expected a number, got 'north'"),
        ("missing_ele.gpx", 5, "ele", "track point without <ele>"),
        ("broken.gpx", 6, None, "malformed XML: mismatched tag"),
        ("bad_time.gpx", 5, "time", "expected an ISO 8601 time"),
    ],
)
def test_gpx_malformed(name, line, field, text):
    with pytest.raises(LogError) as info:
        read_log(LOGS / name)
    assert (info.value.line, info.value.field) == (line, field)
    assert text in str(info.value)


def test_gpx_refuses_entities(tmp_path):
    path = tmp_path / "bomb.gpx"
    path.write_text('<?xml version="1.0"?>\n<!DOCTYPE gpx [<!ENTITY a "aaaa">]>\n<gpx><trk><trkseg></trkseg></trk></gpx>\n')
    with pytest.raises(LogError, match="document type declarations are not allowed"):
        read_log(path)


# -- IGC ---------------------------------------------------------------------------------------
def test_igc_b_records_tds_validity_duplicates():
    log = read_log(LOGS / "flight.igc")
    assert log.format is LogFormat.IGC and log.altitude_kind is AltitudeKind.PRESSURE
    np.testing.assert_array_equal(log.time, [0.0, 1.5, 3.5, 4.5])  # TDS tenths; the V fix and the repeated fix skipped
    np.testing.assert_array_equal(log.altitude, [540.0, 541.0, 542.0, 543.0])
    np.testing.assert_allclose(log.latitude, 46.95)  # 46 deg 57.000 min
    np.testing.assert_allclose(log.longitude, 7.45 + np.array([0, 1, 5, 7]) / 60000.0)  # thousandths of a minute
    np.testing.assert_array_equal(log.line_numbers, [5, 6, 9, 11])
    assert log.start_time == "2024-05-01T07:12:00Z"
    assert sum("skipped 1 B fix" in note for note in log.notes) == 2


def test_igc_altitude_choice():
    gnss = read_log(LOGS / "flight.igc", igc_altitude="gnss")
    assert gnss.altitude_kind is AltitudeKind.ELEVATION
    np.testing.assert_array_equal(gnss.altitude, [560.0, 560.0, 562.0, 563.0])
    auto = read_log(LOGS / "gnss_only.igc")  # no barometer: pressure altitude zero throughout
    assert auto.altitude_kind is AltitudeKind.ELEVATION and auto.altitude[0] == 560.0


@pytest.mark.parametrize(
    "name, line, field, text",
    [
        ("bad_latitude.igc", 4, "latitude", "expected 5 digits (columns 10-14), got '570O0'"),
        ("short_record.igc", 3, None, "expected a B record of at least 35 characters, got 30"),
        ("bad_hemisphere.igc", 3, "latitude", "expected hemisphere N or S (column 15), got 'X'"),
    ],
)
def test_igc_malformed(name, line, field, text):
    with pytest.raises(LogError) as info:
        read_log(LOGS / name)
    assert (info.value.line, info.value.field) == (line, field)
    assert text in str(info.value)


def test_igc_midnight_and_backwards(tmp_path):
    path = tmp_path / "midnight.igc"
    path.write_text("AXXX\nB2359594657000N00727000EA0054000560\nB0000014657000N00727000EA0054000560\n")
    np.testing.assert_array_equal(read_log(path).time, [0.0, 2.0])
    path.write_text("AXXX\nB0712054657000N00727000EA0054000560\nB0712014657000N00727000EA0054000560\n")
    with pytest.raises(LogError, match="line 3, field 'time': expected a time after the fix at line 2"):
        read_log(path)


# -- log -> measurements -------------------------------------------------------------------------
def test_measurements_from_lat_lon_log():
    m = measurements_from_log(read_log(LOGS / "flight_latlon.csv"), launch_elevation=540.0)
    np.testing.assert_array_equal(m.time, [0, 1, 2, 3])  # since the first fix (log time 10 s)
    np.testing.assert_allclose(m.height, [0.0, 0.5, 1.4, 2.6], atol=1e-12)
    # 1e-7 deg of longitude at 46.95 deg is 111319.49 m * cos(lat) / 1e7 (WGS-84 equatorial degree).
    np.testing.assert_allclose(m.distance, 111319.49 * np.cos(np.radians(46.95)) * np.array([0, 131, 524, 1179]) * 1e-7, rtol=2e-3)
    assert m.track_bearing == pytest.approx(90.0, abs=1e-3)
    assert m.distance_offset_unknown and m.height_offset_unknown  # GPS fixes


def test_msl_altitude_without_elevation_is_refused():
    with pytest.raises(LogError, match="line 3, field 'altitude_m': the log starts 540.0 m above the launch point"):
        measurements_from_log(read_log(LOGS / "flight_latlon.csv"))


def test_release_window_and_burner_steps():
    m = measurements_from_log(read_log(LOGS / "flight.csv"), release_time=0.5, end_time=3.0)
    np.testing.assert_array_equal(m.time, [0.5, 1.5, 2.5])
    assert not m.distance_offset_unknown and not m.height_offset_unknown  # a CSV distance log states its zeros
    assert m.burner_fraction(0.0, 0.5) == 0.5  # before the first kept fix: the fix before the release
    assert m.burner_fraction(0.0, 2.5) == pytest.approx((0.5 * 1.5 + 0.0) / 2.5)
    assert np.isnan(m.envelope_temperature[1])
    with pytest.raises(LogError, match="expected at least 2 fixes"):
        measurements_from_log(read_log(LOGS / "flight.csv"), release_time=3.5)


def test_pressure_altitude_scaled_by_temperature():
    m = measurements_from_log(read_log(LOGS / "flight.igc"), ambient_temperature=293.15)
    # 1 m of ISA pressure altitude at 540 m (T_ISA = 288.15 - 0.0065 * 540 = 284.64 K) is 293.15 / 284.64 m at 20 degC.
    np.testing.assert_allclose(m.height, np.arange(4) * 293.15 / 284.64, rtol=1e-9)
    with pytest.raises(LogError, match="cannot be used with a pressure altitude"):
        measurements_from_log(read_log(LOGS / "flight.igc"), launch_elevation=540.0)
