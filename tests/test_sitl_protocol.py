"""The MAVLink endpoint against a raw pymavlink peer: result codes for bad input, never a crash."""
import struct
import time

import pytest
from pymavlink.dialects.v20 import common as mav

from skyspec.missions.errors import InputError
from skyspec.sitl import Vehicle
from skyspec.sitl.mavlink_endpoint import custom_mode, parse_listen

from mavlink_peer import Peer, ack

pytestmark = pytest.mark.sitl


@pytest.fixture
def link():
    peer = Peer()
    v = Vehicle(listen=f"udpout:127.0.0.1:{peer.port}", speed=10.0, seed=2).start()
    peer.recv("HEARTBEAT")
    yield v, peer
    v.stop()
    peer.sock.close()
    assert v.error is None


def test_heartbeat_is_a_px4_quadrotor_in_hold(link):
    v, peer = link
    hb = peer.recv("HEARTBEAT")
    assert hb.autopilot == mav.MAV_AUTOPILOT_PX4 and hb.type == mav.MAV_TYPE_QUADROTOR
    assert hb.base_mode & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED and not hb.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.custom_mode == (4 << 16) | (3 << 24)          # AUTO.LOITER
    assert hb.get_header().srcSystem == 1 and hb.get_header().srcComponent == 1
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_REQUEST_MESSAGE, 0, mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION, *[0] * 6)
    assert ack(peer, mav.MAV_CMD_REQUEST_MESSAGE) == mav.MAV_RESULT_ACCEPTED
    av = peer.recv("AUTOPILOT_VERSION")
    for cap in (mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT, mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2,
                mav.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE, mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT):
        assert av.capabilities & cap


def test_bad_commands_get_the_right_result_codes(link):
    v, peer = link
    nan = float("nan")
    peer.mav.command_long_send(1, 1, 31999, 0, 0, 0, 0, 0, 0, 0, 0)
    assert ack(peer, 31999) == mav.MAV_RESULT_UNSUPPORTED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 7, 0, 0, 0, 0, 0, 0)
    assert ack(peer, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_DENIED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, nan, nan, nan, nan, nan, nan, nan)
    assert ack(peer, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_DENIED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_DO_SET_MODE, 0, 1, 3, 0, 0, 0, 0, 0)      # POSCTL: needs RC
    assert ack(peer, mav.MAV_CMD_DO_SET_MODE) == mav.MAV_RESULT_UNSUPPORTED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_DO_SET_MODE, 0, 1, 4, 4, 0, 0, 0, 0)      # MISSION, none uploaded
    assert ack(peer, mav.MAV_CMD_DO_SET_MODE) == mav.MAV_RESULT_DENIED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, nan, nan, nan, nan)   # not armed
    assert ack(peer, mav.MAV_CMD_NAV_TAKEOFF) == mav.MAV_RESULT_DENIED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_SET_MESSAGE_INTERVAL, 0, nan, 1000, 0, 0, 0, 0, 0)
    assert ack(peer, mav.MAV_CMD_SET_MESSAGE_INTERVAL) == mav.MAV_RESULT_DENIED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_DO_CHANGE_SPEED, 0, 1, 500, -1, 0, 0, 0, 0)
    assert ack(peer, mav.MAV_CMD_DO_CHANGE_SPEED) == mav.MAV_RESULT_DENIED
    # arm, then take off with NaN parameters: MIS_TAKEOFF_ALT applies
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert ack(peer, mav.MAV_CMD_COMPONENT_ARM_DISARM) == mav.MAV_RESULT_ACCEPTED
    peer.mav.command_long_send(1, 1, mav.MAV_CMD_NAV_TAKEOFF, 0, nan, nan, nan, nan, nan, nan, nan)
    assert ack(peer, mav.MAV_CMD_NAV_TAKEOFF) == mav.MAV_RESULT_ACCEPTED
    assert peer.recv("GLOBAL_POSITION_INT", where=lambda m: m.relative_alt > 2000) is not None
    hb = peer.recv("HEARTBEAT")
    assert hb.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.custom_mode in (custom_mode("TAKEOFF"), custom_mode("HOLD"))


def test_malformed_frames_and_bad_mission_items_never_crash_it(link):
    v, peer = link
    peer.raw(b"\xfd\x09garbage-that-is-not-mavlink" * 20)
    peer.raw(bytes(range(256)))
    frame = bytearray(peer.mav.heartbeat_encode(6, 8, 0, 0, 4).pack(peer.mav))
    frame[-1] ^= 0xFF                                          # bad CRC
    peer.raw(bytes(frame))
    # a mission far too large, then an item with an impossible latitude
    peer.mav.mission_count_send(1, 1, 60000, 0)
    assert peer.recv("MISSION_ACK").type == mav.MAV_MISSION_NO_SPACE
    peer.mav.mission_count_send(1, 1, 1, 0)
    req = peer.recv("MISSION_REQUEST_INT")
    assert req.seq == 0
    peer.mav.mission_item_int_send(1, 1, 0, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 16, 0, 1, 0, 0, 0, 0,
                                   1_000_000_000, 0, 10.0, 0)
    assert peer.recv("MISSION_ACK").type == mav.MAV_MISSION_INVALID_PARAM5_X
    peer.mav.mission_count_send(1, 1, 1, 0)
    peer.recv("MISSION_REQUEST_INT")
    peer.mav.mission_item_int_send(1, 1, 0, mav.MAV_FRAME_LOCAL_NED, 16, 0, 1, 0, 0, 0, 0, 10, 10, 10.0, 0)
    assert peer.recv("MISSION_ACK").type == mav.MAV_MISSION_UNSUPPORTED_FRAME
    peer.mav.mission_count_send(1, 1, 1, mav.MAV_MISSION_TYPE_FENCE)
    peer.recv("MISSION_REQUEST_INT")
    peer.mav.mission_item_int_send(1, 1, 0, mav.MAV_FRAME_GLOBAL_INT, 5001, 0, 1, 2, 0, 0, 0,
                                   225885000, 1139703000, 0.0, mav.MAV_MISSION_TYPE_FENCE)   # a 2-vertex polygon
    assert peer.recv("MISSION_ACK").type == mav.MAV_MISSION_INVALID_PARAM1
    peer.mav.mission_request_int_send(1, 1, 5, 0)
    assert peer.recv("MISSION_ACK").type == mav.MAV_MISSION_INVALID_SEQUENCE
    # out-of-range and unknown parameters are refused and leave the value alone
    peer.mav.param_set_send(1, 1, b"MPC_XY_CRUISE", 500.0, mav.MAV_PARAM_TYPE_REAL32)
    assert peer.recv("PARAM_ERROR").error == mav.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
    assert v.params["MPC_XY_CRUISE"] == 5.0
    peer.mav.param_set_send(1, 1, b"NO_SUCH_PARAM", 1.0, mav.MAV_PARAM_TYPE_REAL32)
    assert peer.recv("PARAM_ERROR").error == mav.MAV_PARAM_ERROR_DOES_NOT_EXIST
    as_float = struct.unpack("<f", struct.pack("<i", 3))[0]       # PX4's byte-wise int encoding
    peer.mav.param_set_send(1, 1, b"GF_ACTION", as_float, mav.MAV_PARAM_TYPE_INT32)
    echo = peer.recv("PARAM_VALUE", where=lambda m: m.param_id == "GF_ACTION")
    assert struct.unpack("<i", struct.pack("<f", echo.param_value))[0] == 3 and v.params["GF_ACTION"] == 3
    # offboard setpoints with NaN in used fields are dropped
    peer.mav.set_position_target_local_ned_send(0, 1, 1, mav.MAV_FRAME_LOCAL_NED, 0b110111111000,
                                                float("nan"), 0, -5, 0, 0, 0, 0, 0, 0, 0, 0)
    time.sleep(0.2)
    assert v.commander.offboard_sp is None
    # still alive and talking
    assert peer.recv("HEARTBEAT") is not None
    assert v.endpoint.rejected >= 1 and v.error is None


def test_listen_strings_are_checked():
    assert parse_listen("udpout:127.0.0.1:14540") == ("udpout", "127.0.0.1", 14540)
    assert parse_listen("udpin://0.0.0.0:14550") == ("udpin", "0.0.0.0", 14550)
    for bad in ("tcp:1.2.3.4:5", "udpout:127.0.0.1", "udpout:127.0.0.1:99999", "udpout:host:port"):
        with pytest.raises(InputError):
            parse_listen(bad)


def test_an_injected_link_drop_silences_both_directions():
    from skyspec.sitl import Environment
    peer = Peer()
    v = Vehicle(listen=f"udpout:127.0.0.1:{peer.port}", speed=10.0, seed=2,
                env=Environment(link_drops=[(3.0, 1e9)])).start()
    try:
        peer.recv("HEARTBEAT")
        while v.time < 3.2:
            time.sleep(0.02)
        with pytest.raises(AssertionError):
            peer.recv("HEARTBEAT", timeout=1.5)          # nothing comes out ...
        before = v.endpoint.received
        peer.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        time.sleep(0.3)
        assert v.endpoint.received == before            # ... and nothing gets in
    finally:
        v.stop()
        peer.sock.close()
