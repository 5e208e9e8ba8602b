"""Exact WGS84 geodesy: geodetic <-> ECEF <-> local ENU/NED about an origin.

No flat-earth shortcuts: PX4 positions cross the boundary through these functions.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geoid import amsl_to_ellipsoid, ellipsoid_to_amsl

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B = WGS84_A * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)


def geodetic_to_ecef(lat_deg, lon_deg, alt_m) -> np.ndarray:
    """Latitude/longitude in degrees, height above the ellipsoid in metres -> ECEF (..., 3)."""
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    h = np.asarray(alt_m, dtype=float)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    x = (n + h) * np.cos(lat) * np.cos(lon)
    y = (n + h) * np.cos(lat) * np.sin(lon)
    z = (n * (1.0 - WGS84_E2) + h) * np.sin(lat)
    return np.stack([x, y, z], axis=-1)


def ecef_to_geodetic(ecef) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ECEF (..., 3) -> (lat_deg, lon_deg, alt_m). Bowring's start, then Newton iterations
    on the latitude (converges to below 1e-12 rad everywhere off the poles' axis)."""
    ecef = np.asarray(ecef, dtype=float)
    x, y, z = ecef[..., 0], ecef[..., 1], ecef[..., 2]
    lon = np.arctan2(y, x)
    p = np.hypot(x, y)
    theta = np.arctan2(z * WGS84_A, p * WGS84_B)
    lat = np.arctan2(z + WGS84_EP2 * WGS84_B * np.sin(theta) ** 3,
                     p - WGS84_E2 * WGS84_A * np.cos(theta) ** 3)
    for _ in range(3):
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        lat = np.arctan2(z + WGS84_E2 * n * np.sin(lat), p)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    cos_lat = np.cos(lat)
    # Height: use the better-conditioned formula away from the poles.
    alt = np.where(np.abs(cos_lat) > 1e-6,
                   p / np.where(np.abs(cos_lat) > 1e-6, cos_lat, 1.0) - n,
                   np.abs(z) - WGS84_B)
    return np.degrees(lat), np.degrees(lon), alt


def _enu_rotation(lat_deg: float, lon_deg: float) -> np.ndarray:
    """Rows are the E, N, U unit vectors in ECEF."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    return np.array([[-so, co, 0.0],
                     [-sl * co, -sl * so, cl],
                     [cl * co, cl * so, sl]])


def enu_to_ned(enu) -> np.ndarray:
    """ENU (x east, y north, z up) -> NED; works on any leading shape."""
    enu = np.asarray(enu, dtype=float)
    return np.stack([enu[..., 1], enu[..., 0], -enu[..., 2]], axis=-1)


def ned_to_enu(ned) -> np.ndarray:
    """NED (x north, y east, z down) -> ENU; works on any leading shape."""
    ned = np.asarray(ned, dtype=float)
    return np.stack([ned[..., 1], ned[..., 0], -ned[..., 2]], axis=-1)


@dataclass(frozen=True)
class GeoPoint:
    lat: float  # degrees
    lon: float  # degrees
    alt: float  # metres above the WGS84 ellipsoid

    @property
    def amsl(self) -> float:
        """Altitude above mean sea level (EGM96): what MAVLink's global frames and
        QGroundControl call altitude."""
        return float(ellipsoid_to_amsl(self.lat, self.lon, self.alt))

    @staticmethod
    def from_amsl(lat: float, lon: float, amsl: float) -> "GeoPoint":
        """A point whose altitude is given above mean sea level (MAVLink, QGroundControl)."""
        return GeoPoint(float(lat), float(lon), float(amsl_to_ellipsoid(lat, lon, amsl)))


@dataclass(frozen=True)
class LocalFrame:
    """Local tangent plane (ENU, metres) about a WGS84 origin."""

    origin: GeoPoint

    @property
    def _rot(self) -> np.ndarray:
        return _enu_rotation(self.origin.lat, self.origin.lon)

    @property
    def _origin_ecef(self) -> np.ndarray:
        return geodetic_to_ecef(self.origin.lat, self.origin.lon, self.origin.alt)

    def to_enu(self, lat_deg, lon_deg, alt_m) -> np.ndarray:
        """WGS84 latitude, longitude (degrees) and ellipsoidal altitude -> local ENU metres."""
        d = geodetic_to_ecef(lat_deg, lon_deg, alt_m) - self._origin_ecef
        return d @ self._rot.T

    def from_enu(self, enu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Local ENU metres -> (latitude, longitude, ellipsoidal altitude)."""
        ecef = np.asarray(enu, dtype=float) @ self._rot + self._origin_ecef
        return ecef_to_geodetic(ecef)

    def to_ned(self, lat_deg, lon_deg, alt_m) -> np.ndarray:
        """WGS84 latitude, longitude and ellipsoidal altitude -> local NED metres."""
        return enu_to_ned(self.to_enu(lat_deg, lon_deg, alt_m))
