"""The SITL's link security and PX4's mission feasibility checks, against raw pymavlink peers
over loopback: with a signing key the vehicle refuses unsigned, wrongly signed and replayed
commands; it talks only to the station it first heard from; absurd waypoints are refused."""
import os
import time

import pytest
from pymavlink.dialects.v20 import common as mav

from skyspec.missions.errors import InputError
from skyspec.sitl import Vehicle
from skyspec.sitl.signing import load_key, sign, timestamp_now

from mavlink_peer import Peer, ack

pytestmark = pytest.mark.sitl

KEY = bytes(range(32))


def signed_peer(key: bytes | None) -> Peer:
    peer = Peer()
    if key is not None:
        sign(peer.mav, key)
        peer.mav.signing.allow_unsigned_callback = lambda *_: True    # the peer reads whatever comes
    return peer


@pytest.fixture
def vehicle_with_key():
    station = signed_peer(KEY)
    v = Vehicle(listen=f"udpout:127.0.0.1:{station.port}", speed=10.0, seed=2, signing_key=KEY).start()
    hb = station.recv("HEARTBEAT")
    yield v, station, hb
    v.stop()
    station.sock.close()
    assert v.error is None


def arm(peer: Peer) -> None:
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)


def test_a_signing_vehicle_signs_and_accepts_only_the_key(vehicle_with_key):
    v, station, hb = vehicle_with_key
    assert hb.get_signed() and hb._link_id == 0                        # what the vehicle sends is signed
    checker = mav.MAVLink(None)
    checker.signing.secret_key = KEY
    assert checker.check_signature(hb.get_msgbuf(), 1, 1)              # ... with this key

    station.mav.signing.sign_outgoing = False                          # unsigned
    arm(station)
    time.sleep(0.5)
    assert not v.armed
    sign(station.mav, os.urandom(32))                                   # signed with another key
    arm(station)
    time.sleep(0.5)
    assert not v.armed
    sign(station.mav, KEY)
    arm(station)
    assert ack(station, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_ACCEPTED and v.armed


def test_a_replayed_signed_frame_is_refused(vehicle_with_key):
    v, station, _ = vehicle_with_key
    sent = []
    station.write, real = (lambda buf: sent.append(buf)), station.write
    arm(station)
    station.write = real
    station.raw(sent[0])
    assert ack(station, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_ACCEPTED
    station.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0)   # disarm
    assert ack(station, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_ACCEPTED and not v.armed
    station.raw(sent[0])                                                # the same ARM again: a replay
    time.sleep(0.5)
    assert not v.armed


def test_another_port_cannot_take_the_link():
    station = Peer()
    v = Vehicle(listen=f"udpout:127.0.0.1:{station.port}", speed=10.0, seed=2).start()
    try:
        station.recv("HEARTBEAT")
        station.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)   # the station speaks first
        time.sleep(0.2)
        other = Peer()
        other.addr = station.addr
        for _ in range(5):
            other.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        arm(other)
        time.sleep(0.5)
        assert not v.armed and v.endpoint.foreign >= 6
        with pytest.raises(AssertionError):
            other.recv("HEARTBEAT", timeout=1.5)                        # telemetry did not follow it
        station.recv("HEARTBEAT")                                       # it still goes to the station
        other.sock.close()
    finally:
        v.stop()
        station.sock.close()


def test_the_key_file_is_checked_and_never_echoed(tmp_path):
    good, hexed, bad = tmp_path / "k.bin", tmp_path / "k.hex", tmp_path / "bad.key"
    good.write_bytes(KEY)
    hexed.write_text(KEY.hex() + "\n")
    bad.write_text("secret-words-of-the-operator")
    assert load_key(good) == KEY == load_key(hexed)
    with pytest.raises(InputError) as e:
        load_key(bad)
    assert "secret" not in str(e.value) and "28 bytes" in str(e.value)
    assert timestamp_now() > 0


def _upload(peer: Peer, items) -> int:
    peer.mav.mission_count_send(1, 1, len(items), mav.MAV_MISSION_TYPE_MISSION)
    for seq, (cmd, lat, lon, alt) in enumerate(items):
        peer.recv("MISSION_REQUEST_INT", where=lambda m, s=seq: m.seq == s)
        peer.mav.mission_item_int_send(1, 1, seq, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, cmd, 0, 1, 0, 0, 0, 0,
                                       lat, lon, alt, mav.MAV_MISSION_TYPE_MISSION)
    return peer.recv("MISSION_ACK").type


@pytest.mark.parametrize("north_m, alt, result", [
    (50.0, 10.0, mav.MAV_MISSION_ACCEPTED),
    (1_000_000.0, 10.0, mav.MAV_MISSION_INVALID_PARAM5_X),     # 1,000 km from home: MIS_DIST_1WP
    (50.0, 3e38, mav.MAV_MISSION_INVALID_PARAM7),              # above any multirotor's ceiling
    (50.0, -20.0, mav.MAV_MISSION_INVALID_PARAM7),             # below home
])
def test_absurd_waypoints_are_refused_like_px4(north_m, alt, result):
    station = Peer()
    v = Vehicle(listen=f"udpout:127.0.0.1:{station.port}", speed=10.0, seed=2).start()
    try:
        station.recv("HEARTBEAT")
        h = v.frame.from_enu([v.home[0], v.home[1], 0.0])
        wp = v.frame.from_enu([v.home[0], v.home[1] + north_m, 0.0])
        lat, lon = (int(round(float(wp[0]) * 1e7)), int(round(float(wp[1]) * 1e7)))
        items = [(mav.MAV_CMD_NAV_TAKEOFF, int(round(float(h[0]) * 1e7)), int(round(float(h[1]) * 1e7)), 10.0),
                 (mav.MAV_CMD_NAV_WAYPOINT, lat, lon, alt)]
        assert _upload(station, items) == result
        assert (len(v.commander.mission) == 2) == (result == mav.MAV_MISSION_ACCEPTED)
    finally:
        v.stop()
        station.sock.close()
