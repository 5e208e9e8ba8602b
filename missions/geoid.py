"""EGM96 geoid: heights above mean sea level (what MAVLink's global frames and QGroundControl
call AMSL) <-> heights above the WGS84 ellipsoid (what ``missions.geodesy`` works in).

The undulation N (geoid height above the ellipsoid) is interpolated bilinearly in NGA's
15-minute EGM96 grid, shipped in ``data/egm96_15.npz`` (public domain, see ``data/EGM96.md``);
this is how NGA's own interpolation program and PROJ read that grid.
h_ellipsoid = H_amsl + N.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

_GRID = Path(__file__).with_name("data") / "egm96_15.npz"
_STEP = 0.25          # degrees between grid nodes
_LAT0, _LON0 = -90.0, -180.0   # the grid's first node (row 0: the south pole; columns wrap at 180)


@lru_cache(maxsize=1)
def _grid() -> np.ndarray:
    with np.load(_GRID, allow_pickle=False) as z:
        return z["n_cm"].astype(float) / 100.0      # (721 latitudes, 1440 longitudes), metres


def undulation(lat_deg, lon_deg):
    """EGM96 geoid height above the WGS84 ellipsoid (m) at latitude/longitude in degrees
    (scalars or arrays; longitude in either -180..180 or 0..360)."""
    g = _grid()
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon)) and np.all(np.abs(lat) <= 90.0)):
        raise ValueError(f"latitude/longitude out of range: {lat_deg}, {lon_deg}")
    y = (lat - _LAT0) / _STEP
    x = np.mod(lon - _LON0, 360.0) / _STEP
    i = np.minimum(np.floor(y).astype(int), g.shape[0] - 2)
    j = np.floor(x).astype(int) % g.shape[1]
    fy, fx = y - i, x - np.floor(x)
    j1 = (j + 1) % g.shape[1]
    n = ((1 - fy) * ((1 - fx) * g[i, j] + fx * g[i, j1])
         + fy * ((1 - fx) * g[i + 1, j] + fx * g[i + 1, j1]))
    return float(n) if n.ndim == 0 else n


def amsl_to_ellipsoid(lat_deg, lon_deg, amsl_m):
    """Height above mean sea level -> height above the WGS84 ellipsoid (m)."""
    return amsl_m + undulation(lat_deg, lon_deg)


def ellipsoid_to_amsl(lat_deg, lon_deg, ellipsoid_m):
    """Height above the WGS84 ellipsoid -> height above mean sea level (m)."""
    return ellipsoid_m - undulation(lat_deg, lon_deg)
