"""lat/lon -> local east/north -> distance along the mean track."""

from __future__ import annotations

import numpy as np
import pytest

from launchopt.fit.geo import lat_lon_from_east_north, local_east_north, mean_track


def test_one_minute_of_arc_at_45_degrees():
    # WGS-84 lengths at 45 deg (tables of the length of a degree, e.g. NGA, "Latitude"/"Longitude" articles):
    # 1 deg of latitude 111,132.9 m, 1 deg of longitude 78,846.8 m.
    east, north = local_east_north([45.0 + 0.5 / 60.0, 45.0], [0.0, 1.0 / 60.0], 45.0 - 0.5 / 60.0, 0.0)
    assert north[0] == pytest.approx(111132.9 / 60.0, abs=0.05)
    e, n = local_east_north([45.0], [1.0 / 60.0], 45.0, 0.0)
    assert e[0] == pytest.approx(78846.8 / 60.0, abs=0.05)
    assert n[0] == pytest.approx(e[0] ** 2 / (2.0 * 6388838.3), abs=2e-3)  # the parallel leaves the tangent plane: d^2 tan(45) / 2N


def test_inverse_round_trip():
    east, north = np.array([0.0, 120.0, -800.0, 2500.0]), np.array([0.0, -40.0, 900.0, 1500.0])
    lat, lon = lat_lon_from_east_north(east, north, 46.95, 7.45)
    e, n = local_east_north(lat, lon, 46.95, 7.45)
    np.testing.assert_allclose(e, east, atol=1e-6)
    np.testing.assert_allclose(n, north, atol=1e-6)


def test_mean_track_bearing_and_cross_track():
    rng = np.random.default_rng(3)
    along = np.linspace(0.0, 200.0, 41)
    bearing = np.radians(250.0)  # travelling west-south-west
    cross = 0.5 * rng.standard_normal(along.size)
    east = along * np.sin(bearing) - cross * np.cos(bearing)
    north = along * np.cos(bearing) + cross * np.sin(bearing)
    track = mean_track(east, north)
    assert track.bearing == pytest.approx(250.0, abs=0.5)
    np.testing.assert_allclose(track.along, along, atol=2.0)
    assert track.along[-1] > 0.0 and track.cross_track_rms == pytest.approx(np.std(cross), rel=0.1)
    # positive cross-track is to the right of travel: a point east of a northbound track
    right = mean_track([0.0, 0.0, 1.0, 0.0, 0.0], [0.0, 10.0, 20.0, 30.0, 40.0])
    assert right.bearing == pytest.approx(0.0, abs=3.0) and right.cross[2] > 0.5
