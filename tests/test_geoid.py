"""EGM96 geoid heights (missions.geoid) and the altitudes MAVLink peers see (AMSL)."""
from pathlib import Path

import numpy as np
import pytest

from skyspec.missions import geoid
from skyspec.missions.compile import home_of
from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.world import load_world

# NGA's check points for its EGM96 15' grid interpolation program (OUTINTPT.DAT of INTPT.F,
# earth-info.nga.mil): latitude, longitude (0..360 east), geoid height in metres. NGA
# interpolates with a spline, we bilinearly (as PROJ does): they agree to a few centimetres.
NGA = [(38.6281550, 269.7791550, -31.628),    # Missouri, USA
       (-14.6212170, 305.0211140, -2.969),    # Mato Grosso, Brazil
       (46.8743190, 102.4487290, -43.575),    # Mongolia
       (-23.6174460, 133.8747120, 15.871),    # Northern Territory, Australia
       (38.6254730, 359.9995000, 50.066),     # Spain, by the Greenwich meridian
       (-0.4667440, 0.0023000, 17.329)]       # Gulf of Guinea


@pytest.mark.parametrize("lat, lon, n", NGA)
def test_undulation_matches_nga_check_points(lat, lon, n):
    assert geoid.undulation(lat, lon) == pytest.approx(n, abs=0.1)
    assert geoid.undulation(lat, lon - 360.0) == pytest.approx(geoid.undulation(lat, lon), abs=1e-9)


def test_arrays_poles_and_the_antimeridian():
    lat, lon, n = map(np.array, zip(*NGA))
    assert np.allclose(geoid.undulation(lat, lon), n, atol=0.1)
    # one value at each pole whatever the longitude; continuous across 180 degrees
    assert np.ptp(geoid.undulation(np.full(5, 90.0), np.linspace(-180, 180, 5))) == 0
    assert np.ptp(geoid.undulation(np.full(5, -90.0), np.linspace(-180, 180, 5))) == 0
    assert geoid.undulation(10.0, 179.9999) == pytest.approx(geoid.undulation(10.0, -179.9999), abs=0.01)
    with pytest.raises(ValueError):
        geoid.undulation(91.0, 0.0)


def test_amsl_and_ellipsoid_heights_convert_both_ways():
    p = GeoPoint.from_amsl(46.8743190, 102.4487290, 1500.0)
    assert p.alt == pytest.approx(1500.0 - 43.575, abs=0.1)
    assert p.amsl == pytest.approx(1500.0, abs=1e-9)
    assert geoid.ellipsoid_to_amsl(p.lat, p.lon, geoid.amsl_to_ellipsoid(p.lat, p.lon, 12.5)) == pytest.approx(12.5)


@pytest.mark.sitl
def test_the_sitl_reports_altitudes_above_mean_sea_level():
    from skyspec.sitl import Vehicle

    from mavlink_peer import Peer

    world = load_world(Path(__file__).parents[1] / "missions" / "examples" / "sar.world.yaml")
    home = home_of(world)
    n = geoid.undulation(home.lat, home.lon)
    assert abs(n) > 3.0                         # Shenzhen: the two datums differ by metres
    peer = Peer()
    v = Vehicle(world, listen=f"udpout:127.0.0.1:{peer.port}", speed=10.0, seed=2).start()
    try:
        assert peer.recv("HOME_POSITION", timeout=10.0).altitude / 1e3 == pytest.approx(home.amsl, abs=2e-3)
        pos = peer.recv("GLOBAL_POSITION_INT", timeout=10.0)
        assert pos.alt / 1e3 == pytest.approx(home.amsl, abs=0.05)
        gps = peer.recv("GPS_RAW_INT", timeout=10.0)
        assert (gps.alt_ellipsoid - gps.alt) / 1e3 == pytest.approx(n, abs=2e-3)
        origin = peer.recv("GPS_GLOBAL_ORIGIN", timeout=10.0)
        assert origin.altitude / 1e3 == pytest.approx(world.origin.amsl, abs=2e-3)
    finally:
        v.stop()
        peer.sock.close()
    assert v.error is None
