"""Latitude and longitude to metres: a local tangent plane (east, north) on the WGS84 ellipsoid.

A point's geodetic coordinates ``(lat, lon)`` (at height 0 on the ellipsoid) go to Earth-centred
Cartesian coordinates, and those are rotated into the east-north-up frame of the origin; the
east and north components are the map coordinates. The transformation is exact; what is
approximate is only using the tangent plane as a map: a short segment at a distance ``d`` from
the origin is foreshortened by at most ``d^2 / (2 R^2)`` of its length (``R`` the Earth's radius),
1.2e-8 at 1 km, 1.2e-6 at 10 km, 3e-5 at 50 km. A 4 m bump 10 km from the origin is off by 5 µm.
"""

from __future__ import annotations

import math

import numpy as np

# WGS84
A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)


def _ecef(lat_deg, lon_deg):
    """Earth-centred coordinates (m) of points on the ellipsoid, shape ``(3, n)``."""
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    n = A / np.sqrt(1 - E2 * np.sin(lat) ** 2)  # prime-vertical radius of curvature
    return np.array([n * np.cos(lat) * np.cos(lon), n * np.cos(lat) * np.sin(lon),
                     n * (1 - E2) * np.sin(lat)])  # fmt: skip


def enu(lat_deg, lon_deg, origin: tuple[float, float]) -> np.ndarray:
    """East and north (m) of the points ``(lat_deg, lon_deg)`` (degrees, WGS84) in the tangent
    plane at ``origin = (lat0, lon0)``; shape ``(n, 2)``."""
    lat0, lon0 = origin
    d = _ecef(lat_deg, lon_deg) - _ecef([lat0], [lon0])
    p, q = math.radians(lat0), math.radians(lon0)
    east = -math.sin(q) * d[0] + math.cos(q) * d[1]
    north = -math.sin(p) * math.cos(q) * d[0] - math.sin(p) * math.sin(q) * d[1] + math.cos(p) * d[2]
    return np.column_stack([east, north])


def describe(origin: tuple[float, float]) -> str:
    """The frame's name as :attr:`LaneletMap.frame` gives it."""
    return f"enu: WGS84 tangent plane at lat {origin[0]:.9f}, lon {origin[1]:.9f}"
