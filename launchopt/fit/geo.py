"""Latitude/longitude -> local east/north -> downwind distance along the mean track.

Pure functions on arrays. East/north are the coordinates in the local tangent
plane at an origin fix (exact WGS-84 ECEF -> ENU rotation of points on the
ellipsoid, so no map projection error; the launch covers at most a few km).
The model is two-dimensional, so the horizontal track is reduced to the
distance along its mean direction, the principal axis of the fixes; what is
left across that axis is reported as the cross-track deviation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["WGS84_SEMI_MAJOR_AXIS", "WGS84_FLATTENING", "local_east_north", "Track", "mean_track", "lat_lon_from_east_north"]

WGS84_SEMI_MAJOR_AXIS = 6378137.0  #: a, NIMA TR8350.2 (WGS 84) [m]
WGS84_FLATTENING = 1.0 / 298.257223563  #: f, NIMA TR8350.2 (WGS 84) [-]
_E2 = WGS84_FLATTENING * (2.0 - WGS84_FLATTENING)  # first eccentricity squared


def _ecef(lat_deg, lon_deg) -> np.ndarray:
    """Earth-centred, earth-fixed coordinates of points on the ellipsoid (height 0). [m]"""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    prime_vertical = WGS84_SEMI_MAJOR_AXIS / np.sqrt(1.0 - _E2 * np.sin(lat) ** 2)
    return np.stack([
        prime_vertical * np.cos(lat) * np.cos(lon),
        prime_vertical * np.cos(lat) * np.sin(lon),
        prime_vertical * (1.0 - _E2) * np.sin(lat),
    ])


def local_east_north(lat_deg, lon_deg, origin_lat_deg: float, origin_lon_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """East and north of each fix in the tangent plane at the origin.

    Parameters
    ----------
    lat_deg, lon_deg : array_like
        WGS-84 latitude and longitude of the fixes. [deg]
    origin_lat_deg, origin_lon_deg : float
        The origin (e.g. the release point). [deg]

    Returns
    -------
    east, north : numpy.ndarray
        Local coordinates. [m]
    """
    delta = _ecef(lat_deg, lon_deg) - _ecef(origin_lat_deg, origin_lon_deg)[:, None]
    lat0, lon0 = math.radians(origin_lat_deg), math.radians(origin_lon_deg)
    east_axis = np.array([-math.sin(lon0), math.cos(lon0), 0.0])
    north_axis = np.array([-math.sin(lat0) * math.cos(lon0), -math.sin(lat0) * math.sin(lon0), math.cos(lat0)])
    return east_axis @ delta, north_axis @ delta


def lat_lon_from_east_north(east, north, origin_lat_deg: float, origin_lon_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`local_east_north` (to well below a millimetre over a few km). [deg]

    Used to write synthetic logs. Newton iteration on the first-order inverse.
    """
    east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
    lat0 = math.radians(origin_lat_deg)
    meridional = WGS84_SEMI_MAJOR_AXIS * (1.0 - _E2) / (1.0 - _E2 * math.sin(lat0) ** 2) ** 1.5
    prime_vertical = WGS84_SEMI_MAJOR_AXIS / math.sqrt(1.0 - _E2 * math.sin(lat0) ** 2)
    lat = origin_lat_deg + np.degrees(north / meridional)
    lon = origin_lon_deg + np.degrees(east / (prime_vertical * math.cos(lat0)))
    for _ in range(4):
        e, n = local_east_north(lat, lon, origin_lat_deg, origin_lon_deg)
        lat = lat + np.degrees((north - n) / meridional)
        lon = lon + np.degrees((east - e) / (prime_vertical * np.cos(np.radians(lat))))
    return lat, lon


@dataclass(frozen=True)
class Track:
    """A horizontal track reduced to one dimension."""

    bearing: float  #: Direction of travel, clockwise from true north (wind from bearing + 180). [deg]
    along: np.ndarray  #: Distance of each fix from the first along the bearing. [m]
    cross: np.ndarray  #: Signed distance from the mean line (positive to the right of travel). [m]

    @property
    def cross_track_rms(self) -> float:
        """Root mean square of the cross-track deviation. [m]"""
        return float(np.sqrt(np.mean(self.cross**2)))


def mean_track(east, north) -> Track:
    """Distance along the mean direction of a track, measured from its first fix.

    Parameters
    ----------
    east, north : array_like
        Local coordinates of the fixes, in time order. [m]

    Returns
    -------
    Track
        The mean direction is the principal axis of the fixes (total least
        squares line), oriented from the first fix towards the last.
    """
    points = np.column_stack([np.asarray(east, dtype=float), np.asarray(north, dtype=float)])
    relative = points - points[0]
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    direction = vt[0]
    if relative[-1] @ direction < 0.0:
        direction = -direction
    along = relative @ direction
    cross = centred @ np.array([direction[1], -direction[0]])  # from the mean line; right of travel: (n, -e)
    bearing = math.degrees(math.atan2(direction[0], direction[1])) % 360.0
    return Track(bearing=bearing, along=along, cross=cross)
