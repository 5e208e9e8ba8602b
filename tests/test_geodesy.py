import numpy as np
import pytest

from skyspec.missions.geodesy import (
    WGS84_A,
    WGS84_B,
    WGS84_E2,
    GeoPoint,
    LocalFrame,
    ecef_to_geodetic,
    enu_to_ned,
    geodetic_to_ecef,
    ned_to_enu,
)


@pytest.mark.parametrize("lat,lon,alt,xyz", [
    (0.0, 0.0, 0.0, (WGS84_A, 0.0, 0.0)),
    (0.0, 90.0, 0.0, (0.0, WGS84_A, 0.0)),
    (90.0, 0.0, 0.0, (0.0, 0.0, WGS84_B)),
    (0.0, 180.0, 100.0, (-(WGS84_A + 100.0), 0.0, 0.0)),
    # 45N 45E: closed form with N = a / sqrt(1 - e2 / 2)
    (45.0, 45.0, 0.0, (WGS84_A / np.sqrt(1 - WGS84_E2 / 2) / 2, WGS84_A / np.sqrt(1 - WGS84_E2 / 2) / 2,
                       WGS84_A / np.sqrt(1 - WGS84_E2 / 2) * (1 - WGS84_E2) / np.sqrt(2))),
])
def test_known_points(lat, lon, alt, xyz):
    np.testing.assert_allclose(geodetic_to_ecef(lat, lon, alt), xyz, atol=1e-6)
    la, lo, h = ecef_to_geodetic(np.array(xyz))
    assert abs(la - lat) < 1e-10 and abs(h - alt) < 1e-6
    if abs(lat) < 90:
        assert abs(((lo - lon + 180) % 360) - 180) < 1e-10


def test_enu_round_trip_is_millimetre_good_over_10_km():
    rng = np.random.default_rng(1)
    frame = LocalFrame(GeoPoint(22.5886, 113.9706, 30.0))
    enu = rng.uniform([-10_000, -10_000, -100], [10_000, 10_000, 2_000], size=(2000, 3))
    lat, lon, alt = frame.from_enu(enu)
    back = frame.to_enu(lat, lon, alt)
    assert np.max(np.abs(back - enu)) < 1e-3


def test_enu_axes_point_east_north_up():
    frame = LocalFrame(GeoPoint(45.0, 7.0, 0.0))
    lat, lon, alt = frame.from_enu([0.0, 1000.0, 0.0])
    assert lat > 45.0 and abs(lon - 7.0) < 1e-9
    lat, lon, alt = frame.from_enu([1000.0, 0.0, 0.0])
    assert lon > 7.0
    # 1 km north at 45 deg latitude is 0.008993 deg (meridian radius of curvature 6,367,382 m)
    lat, _, _ = frame.from_enu([0.0, 1000.0, 0.0])
    assert abs((lat - 45.0) - 1000.0 / 6_367_381.8 * 180 / np.pi) < 1e-7


def test_ned_is_enu_swapped():
    v = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(enu_to_ned(v), [2.0, 1.0, -3.0])
    np.testing.assert_array_equal(ned_to_enu(enu_to_ned(v)), v)
