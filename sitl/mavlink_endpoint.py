"""PX4's MAVLink face (MAVLink 2, common dialect) for the simulated vehicle, over UDP.

``udpout:HOST:PORT`` sends to HOST:PORT and answers whoever talks back (PX4 SITL's way: MAVSDK
listens with ``udpin://0.0.0.0:PORT``); ``udpin:HOST:PORT`` binds and answers the last sender.
Positions are converted at this boundary only: LOCAL_POSITION_NED is the world's ENU frame
turned NED (its origin, sent as GPS_GLOBAL_ORIGIN, is the world origin); lat/lon go through
missions.geodesy (exact WGS84); every altitude a peer sees or sends is above mean sea level
(EGM96, missions.geoid), as MAVLink's global frames define it, except GPS_RAW_INT's
alt_ellipsoid. Telemetry streams and all GCS timeouts run on wall time.
Nothing a peer sends can raise out of ``service``: bad input gets its NACK or is dropped.
"""
from __future__ import annotations

import math
import socket
import sys
import time

import numpy as np
from pymavlink.dialects.v20 import common as mav

from skyspec.missions.errors import InputError
from skyspec.missions.geodesy import enu_to_ned, ned_to_enu
from skyspec.missions.geoid import amsl_to_ellipsoid, undulation

from .controller import Setpoint
from .geofence import FenceCircle, FencePolygon, Geofence
from .mission import (
    FENCE_CIRCLE_EXCLUSION,
    FENCE_CIRCLE_INCLUSION,
    FENCE_POLYGON_EXCLUSION,
    FENCE_POLYGON_INCLUSION,
    NAV_RALLY_POINT,
    WITH_POSITION,
    Item,
    check,
    feasible,
)
from .params import INT32, REAL32
from .signing import sign

SYS, COMP = 1, 1
# PX4 custom modes: main mode in bits 16..23, sub mode in bits 24..31.
MAIN_AUTO, MAIN_OFFBOARD = 4, 6
AUTO_SUB = {"TAKEOFF": 2, "HOLD": 3, "MISSION": 4, "RTL": 5, "LAND": 6}
SUB_MODE = {v: k for k, v in AUTO_SUB.items()}
SUB_MODE[1] = "HOLD"          # AUTO.READY
PX4_VERSION = (1 << 24) | (15 << 16) | (0 << 8) | 255      # 1.15.0 release
CAPABILITIES = (mav.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | mav.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
                | mav.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | mav.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
                | mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mav.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
                | mav.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY)
SENSORS = (mav.MAV_SYS_STATUS_SENSOR_3D_GYRO | mav.MAV_SYS_STATUS_SENSOR_3D_ACCEL | mav.MAV_SYS_STATUS_SENSOR_3D_MAG
           | mav.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE | mav.MAV_SYS_STATUS_SENSOR_GPS
           | mav.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL | mav.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
           | mav.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL | mav.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
           | mav.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS | mav.MAV_SYS_STATUS_AHRS
           | mav.MAV_SYS_STATUS_SENSOR_BATTERY | mav.MAV_SYS_STATUS_PREARM_CHECK)
# Default streams, Hz of wall time (what a GCS sees), as PX4's "normal" MAVLink mode roughly does.
STREAMS = {
    mav.MAVLINK_MSG_ID_HEARTBEAT: 1.0, mav.MAVLINK_MSG_ID_SYS_STATUS: 2.0,
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 2.0, mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 10.0,
    mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 10.0, mav.MAVLINK_MSG_ID_ATTITUDE: 10.0,
    mav.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 10.0, mav.MAVLINK_MSG_ID_GPS_RAW_INT: 2.0,
    mav.MAVLINK_MSG_ID_BATTERY_STATUS: 1.0, mav.MAVLINK_MSG_ID_VFR_HUD: 4.0,
    mav.MAVLINK_MSG_ID_HOME_POSITION: 0.5, mav.MAVLINK_MSG_ID_MISSION_CURRENT: 1.0,
    mav.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: 0.2,
}
MAX_RATE = 50.0
MAX_ITEMS = 1000
RETRY_S, RETRIES = 0.3, 8       # mission-transfer item re-requests (wall time)
CMD_FORCE = 21196               # ARM_DISARM param2: force


def parse_listen(listen: str) -> tuple[str, str, int]:
    """'udpout:HOST:PORT' | 'udpin:HOST:PORT' (a '//' after the colon is accepted) -> (kind, host, port)."""
    try:
        kind, rest = listen.split(":", 1)
        rest = rest.lstrip("/")
        host, port = rest.rsplit(":", 1)
        port_n = int(port)
    except ValueError:
        raise InputError(f"bad --listen {listen!r}", expected="udpout:HOST:PORT or udpin:HOST:PORT") from None
    if kind not in ("udpout", "udpin") or not 0 < port_n < 65536:
        raise InputError(f"bad --listen {listen!r}", expected="udpout:HOST:PORT or udpin:HOST:PORT")
    return kind, host or "0.0.0.0", port_n


class _Transfer:
    """An upload in progress: the items received so far and when the next was asked for."""

    def __init__(self, mission_type: int, count: int, peer):
        self.type, self.count, self.peer = mission_type, count, peer
        self.items: list = []
        self.asked_at = 0.0
        self.tries = 0


class Endpoint:
    """``signing_key``: sign what is sent, refuse every frame not signed with it. ``any_peer``:
    answer whoever spoke last; by default the endpoint talks only to the first peer it heard a
    valid frame from, and drops every datagram from elsewhere (another port cannot take over)."""

    def __init__(self, vehicle, listen: str, signing_key: bytes | None = None, any_peer: bool = False):
        self.v = vehicle
        kind, host, port = parse_listen(listen)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        if kind == "udpin":
            self.sock.bind((host, port))
            self.peer = None
        else:
            self.sock.bind(("0.0.0.0", 0))
            self.peer = (host, port)
        self.mav = mav.MAVLink(self, srcSystem=SYS, srcComponent=COMP)
        self.any_peer = any_peer
        self.station = None              # the peer heard first: the only one answered unless any_peer
        self.foreign = 0                 # datagrams dropped because they came from another peer
        # One signing state for every datagram's parser: its per-link timestamps refuse replays.
        self.verify = mav.MAVLink(None).signing
        if signing_key is not None:
            sign(self.mav, signing_key)
            self.verify.secret_key = signing_key
            self.verify.allow_unsigned_callback = None
        self.rates = dict(STREAMS)
        self.next_send = {m: 0.0 for m in STREAMS}
        self.last_heard = None           # wall time of the last GCS heartbeat
        self.last_poll = 0.0
        self.t0 = time.monotonic()
        self.upload: _Transfer | None = None
        # what was uploaded, as received (downloads return it unchanged), per mission type
        self.stored = {mav.MAV_MISSION_TYPE_MISSION: [], mav.MAV_MISSION_TYPE_FENCE: [],
                       mav.MAV_MISSION_TYPE_RALLY: []}
        self._last_current = None
        self.received = 0
        self.rejected = 0

    # ------------------------------------------------------------------ transport
    def write(self, buf: bytes) -> None:
        if self.peer is None or not self.v.link_up():
            return
        try:
            self.sock.sendto(buf, self.peer)
        except OSError:
            pass                        # nobody listening yet: datagrams are simply lost

    def close(self) -> None:
        self.sock.close()

    def link_lost(self) -> bool:
        """A GCS was heard before and has been silent for COM_DL_LOSS_T (wall) seconds."""
        return self.last_heard is not None and time.monotonic() - self.last_heard > self.v.params["COM_DL_LOSS_T"]

    def service(self) -> None:
        now = time.monotonic()
        if now - self.last_poll < 0.001:
            return
        self.last_poll = now
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            if not self.v.link_up():
                continue                 # injected link drop: lost on the way in too
            if self.station is not None and addr != self.station and not self.any_peer:
                self.foreign += 1
                continue
            # A datagram holds whole frames: a fresh parser per datagram keeps a truncated or
            # garbage frame from swallowing the next datagram's messages.
            parser = mav.MAVLink(None)
            parser.robust_parsing = True
            parser.signing = self.verify
            try:
                msgs = parser.parse_buffer(data) or []
            except Exception:            # a malformed frame is dropped, never fatal
                self.rejected += 1
                continue
            valid = [m for m in msgs if m.get_type() != "BAD_DATA"]
            self.rejected += len(msgs) - len(valid)
            if not valid:
                continue                 # garbage or a bad signature never claims the link
            self.station = self.station or addr
            self.peer = addr             # answer the station (or, with any_peer, whoever spoke)
            for m in valid:
                self._dispatch(m)
        self._events()
        self._streams(now)
        self._upload_retry(now)

    def _dispatch(self, m) -> None:
        name = m.get_type()
        if name == "BAD_DATA":
            self.rejected += 1
            return
        self.received += 1
        h = getattr(self, "_on_" + name.lower(), None)
        if h is None:
            return
        try:
            h(m)
        except Exception as e:           # never let a peer crash the vehicle
            self.rejected += 1
            print(f"sitl: rejected {name}: {type(e).__name__}: {e}", file=sys.stderr)
            if name in ("COMMAND_LONG", "COMMAND_INT"):
                self._ack(m.command, mav.MAV_RESULT_FAILED, m)

    # ------------------------------------------------------------------ helpers
    def boot_ms(self) -> int:
        return int(self.v.time * 1000) & 0xFFFFFFFF

    def _for_us(self, m) -> bool:
        ts, tc = getattr(m, "target_system", 0), getattr(m, "target_component", 0)
        return ts in (0, SYS) and tc in (0, COMP)

    def _ack(self, command: int, result: int, m=None) -> None:
        self.mav.command_ack_send(command, result, 0, 0, getattr(m, "_header").srcSystem if m else 0,
                                  getattr(m, "_header").srcComponent if m else 0)

    def text(self, severity: int, msg: str) -> None:
        self.mav.statustext_send(severity, msg[:50].encode())

    def _geo(self, p):
        """Local ENU -> (lat, lon, altitude above mean sea level)."""
        lat, lon, h = self.v.frame.from_enu(np.asarray(p, dtype=float))
        return float(lat), float(lon), float(h) - undulation(float(lat), float(lon))

    def _enu(self, lat: float, lon: float, alt: float):
        """(lat, lon, altitude above mean sea level) -> local ENU."""
        return tuple(float(c) for c in self.v.frame.to_enu(lat, lon, amsl_to_ellipsoid(lat, lon, alt)))

    @property
    def home_amsl(self) -> float:
        return self._geo(self.v.home)[2]

    # ------------------------------------------------------------------ telemetry
    def _streams(self, now: float) -> None:
        for msg_id, hz in self.rates.items():
            if hz <= 0 or now < self.next_send[msg_id]:
                continue
            self.next_send[msg_id] = now + 1.0 / hz
            self.send_message(msg_id)

    def send_message(self, msg_id: int) -> bool:
        """Send one message now (a stream's or a requested one); False when the vehicle has no such message."""
        sender = self._SENDERS.get(msg_id)
        if sender is None:
            return False
        sender(self)
        return True

    def _send_heartbeat(self) -> None:
        v = self.v
        c = v.commander
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_STABILIZE_ENABLED | \
            mav.MAV_MODE_FLAG_GUIDED_ENABLED | mav.MAV_MODE_FLAG_AUTO_ENABLED
        if c.armed:
            base |= mav.MAV_MODE_FLAG_SAFETY_ARMED
        status = mav.MAV_STATE_ACTIVE if c.armed else mav.MAV_STATE_STANDBY
        self.mav.heartbeat_send(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, base, custom_mode(c.mode), status)

    def _send_sys_status(self) -> None:
        v = self.v
        health = SENSORS
        if not v.estimator.gps_ok:
            health &= ~(mav.MAV_SYS_STATUS_SENSOR_GPS | mav.MAV_SYS_STATUS_PREARM_CHECK)
        if v.battery.remaining < v.params["BAT_LOW_THR"]:
            health &= ~(mav.MAV_SYS_STATUS_SENSOR_BATTERY | mav.MAV_SYS_STATUS_PREARM_CHECK)
        self.mav.sys_status_send(SENSORS, SENSORS, health, 200, int(v.battery.voltage * 1000),
                                 int(v.current_a * 100), int(v.battery.remaining * 100), 0, 0, 0, 0, 0, 0)

    def _send_extended_sys_state(self) -> None:
        v = self.v
        c = v.commander
        if c.landed:
            landed = mav.MAV_LANDED_STATE_ON_GROUND
        elif c.mode == "TAKEOFF":
            landed = mav.MAV_LANDED_STATE_TAKEOFF
        elif c.landing:
            landed = mav.MAV_LANDED_STATE_LANDING
        else:
            landed = mav.MAV_LANDED_STATE_IN_AIR
        self.mav.extended_sys_state_send(mav.MAV_VTOL_STATE_MC, landed)

    def _send_global_position(self) -> None:
        v = self.v
        s = v.state
        lat, lon, alt = self._geo(s.p)
        vn = enu_to_ned(s.v)
        self.mav.global_position_int_send(self.boot_ms(), int(round(lat * 1e7)), int(round(lon * 1e7)),
                                          int(alt * 1000), int((s.p[2] - v.home[2]) * 1000),
                                          int(vn[0] * 100), int(vn[1] * 100), int(vn[2] * 100),
                                          int(math.degrees(s.rpy[2]) % 360 * 100))

    def _send_local_position(self) -> None:
        v = self.v
        s = v.state
        pn, vn = enu_to_ned(s.p), enu_to_ned(s.v)
        self.mav.local_position_ned_send(self.boot_ms(), *(float(x) for x in pn), *(float(x) for x in vn))

    def _send_attitude(self) -> None:
        v = self.v
        s = v.state
        r, p, y = s.rpy
        self.mav.attitude_send(self.boot_ms(), r, p, math.remainder(y, 2 * math.pi), *s.rates)

    def _send_attitude_quaternion(self) -> None:
        v = self.v
        s = v.state
        self.mav.attitude_quaternion_send(self.boot_ms(), *quaternion(*s.rpy), *s.rates)

    def _send_gps_raw(self) -> None:
        v = self.v
        s = v.state
        lat, lon, alt = self._geo(s.p)
        ok = v.estimator.gps_ok
        vh = math.hypot(s.v[0], s.v[1])
        cog = int(math.degrees(math.atan2(s.v[0], s.v[1])) % 360 * 100) if vh > 0.2 else 65535
        self.mav.gps_raw_int_send(int(v.time * 1e6), 3 if ok else 1, int(round(lat * 1e7)), int(round(lon * 1e7)),
                                  int(alt * 1000), 80 if ok else 9999, 120 if ok else 9999, int(vh * 100), cog,
                                  16 if ok else 0, int(amsl_to_ellipsoid(lat, lon, alt) * 1000))

    def _send_battery(self) -> None:
        v = self.v
        b = v.battery
        cells = [min(int(b.voltage * 1000), 65534)] + [65535] * 9
        self.mav.battery_status_send(0, mav.MAV_BATTERY_FUNCTION_ALL, mav.MAV_BATTERY_TYPE_LIPO, 32767, cells,
                                     int(v.current_a * 100), int((b.capacity_wh - b.energy_wh) / b.v_full * 1000),
                                     int((b.capacity_wh - b.energy_wh) * 36), int(b.remaining * 100))

    def _send_vfr_hud(self) -> None:
        v = self.v
        s = v.state
        _, _, alt = self._geo(s.p)
        w = v.env.wind
        air = math.hypot(s.v[0] - w[0], s.v[1] - w[1])
        thr = int(100 * sum(v.throttle) / max(len(v.throttle), 1))
        self.mav.vfr_hud_send(air, math.hypot(s.v[0], s.v[1]), int(math.degrees(s.rpy[2]) % 360), thr, alt, s.v[2])

    def _send_home_position(self) -> None:
        v = self.v
        lat, lon, alt = self._geo(v.home)
        hn = enu_to_ned(v.home)
        self.mav.home_position_send(int(round(lat * 1e7)), int(round(lon * 1e7)), int(alt * 1000),
                                    *(float(x) for x in hn), [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, int(v.time * 1e6))

    def _send_gps_origin(self) -> None:
        v = self.v
        o = v.frame.origin
        self.mav.gps_global_origin_send(int(round(o.lat * 1e7)), int(round(o.lon * 1e7)), int(o.amsl * 1000),
                                        int(v.time * 1e6))

    def _send_autopilot_version(self) -> None:
        v = self.v
        self.mav.autopilot_version_send(CAPABILITIES, PX4_VERSION, PX4_VERSION, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                                        0x26AC, 0x0011, 0x5354_4C00 + v.seed % 256)

    def _send_current(self) -> None:
        c = self.v.commander
        n = len(c.mission)
        if n == 0:
            state = mav.MISSION_STATE_NO_MISSION
        elif c.mission_done:
            state = mav.MISSION_STATE_COMPLETE
        elif c.mode == "MISSION":
            state = mav.MISSION_STATE_ACTIVE
        else:
            state = mav.MISSION_STATE_NOT_STARTED if c.current == 0 else mav.MISSION_STATE_PAUSED
        seq = min(c.current, max(n - 1, 0))
        self.mav.mission_current_send(seq, n, state, 1 if c.mode == "MISSION" else 0)

    _SENDERS = {
        mav.MAVLINK_MSG_ID_HEARTBEAT: _send_heartbeat,
        mav.MAVLINK_MSG_ID_SYS_STATUS: _send_sys_status,
        mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: _send_extended_sys_state,
        mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: _send_global_position,
        mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED: _send_local_position,
        mav.MAVLINK_MSG_ID_ATTITUDE: _send_attitude,
        mav.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: _send_attitude_quaternion,
        mav.MAVLINK_MSG_ID_GPS_RAW_INT: _send_gps_raw,
        mav.MAVLINK_MSG_ID_BATTERY_STATUS: _send_battery,
        mav.MAVLINK_MSG_ID_VFR_HUD: _send_vfr_hud,
        mav.MAVLINK_MSG_ID_HOME_POSITION: _send_home_position,
        mav.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: _send_gps_origin,
        mav.MAVLINK_MSG_ID_MISSION_CURRENT: _send_current,
        mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION: _send_autopilot_version,
    }

    def _events(self) -> None:
        ev = self.v.commander.events
        while ev:
            e = ev.popleft()
            if e[0] == "reached":
                self.mav.mission_item_reached_send(e[1])
            elif e[0] == "current":
                self._send_current()
            elif e[0] == "text":
                self.text(e[1], e[2])

    # ------------------------------------------------------------------ GCS messages
    def _on_heartbeat(self, m) -> None:
        if m.type == mav.MAV_TYPE_GCS or m.autopilot == mav.MAV_AUTOPILOT_INVALID:
            self.last_heard = time.monotonic()

    def _on_timesync(self, m) -> None:
        if m.tc1 == 0:
            self.mav.timesync_send(int(time.monotonic() * 1e9), m.ts1)

    def _on_command_long(self, m) -> None:
        if not self._for_us(m):
            return
        self._command(m, m.command, (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7), None)

    def _on_command_int(self, m) -> None:
        if not self._for_us(m):
            return
        self._command(m, m.command, (m.param1, m.param2, m.param3, m.param4, m.x, m.y, m.z), m.frame)

    def _command(self, m, cmd: int, p, frame) -> None:
        r = self._run_command(cmd, p, frame)
        self._ack(cmd, r, m)
        if r == mav.MAV_RESULT_ACCEPTED and cmd == mav.MAV_CMD_REQUEST_MESSAGE:
            self.send_message(int(p[0]))
        elif r == mav.MAV_RESULT_ACCEPTED and cmd == mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            self.send_message(mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION)

    def _run_command(self, cmd: int, p, frame) -> int:
        """The MAV_RESULT of a COMMAND_LONG/COMMAND_INT; UNSUPPORTED for a command the vehicle does not know."""
        handler = self._COMMANDS.get(cmd)
        return mav.MAV_RESULT_UNSUPPORTED if handler is None else handler(self, p, frame)

    def _result(self, reason: str | None) -> int:
        """ACCEPTED, or DENIED with the reason sent as a STATUSTEXT."""
        return mav.MAV_RESULT_ACCEPTED if reason is None else self._deny(reason)

    def _cmd_request_message(self, p, frame) -> int:
        mid = p[0]
        if not _finite(mid) or int(mid) not in STREAMS and int(mid) != mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            return mav.MAV_RESULT_UNSUPPORTED
        return mav.MAV_RESULT_ACCEPTED

    def _cmd_request_autopilot_capabilities(self, p, frame) -> int:
        return mav.MAV_RESULT_ACCEPTED

    def _cmd_set_message_interval(self, p, frame) -> int:
        mid, us = p[0], p[1]
        if not (_finite(mid) and _finite(us)) or int(mid) not in STREAMS:
            return mav.MAV_RESULT_UNSUPPORTED if _finite(mid) else mav.MAV_RESULT_DENIED
        mid = int(mid)
        if us == -1:
            self.rates[mid] = 0.0
        elif us == 0:
            self.rates[mid] = STREAMS[mid]
        elif us > 0:
            self.rates[mid] = min(1e6 / us, MAX_RATE)
        else:
            return mav.MAV_RESULT_DENIED
        self.next_send[mid] = 0.0
        return mav.MAV_RESULT_ACCEPTED

    def _cmd_component_arm_disarm(self, p, frame) -> int:
        v = self.v
        c = v.commander
        if p[0] == 1:
            return self._result(v.arm())
        if p[0] == 0:
            with v.lock:
                return self._result(c.disarm(force=p[1] == CMD_FORCE))
        return mav.MAV_RESULT_DENIED

    def _cmd_do_set_mode(self, p, frame) -> int:
        v = self.v
        if not (_finite(p[0]) and _finite(p[1])) or not int(p[0]) & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return mav.MAV_RESULT_DENIED
        main, sub = int(p[1]), int(p[2]) if _finite(p[2]) else 0
        if main == MAIN_OFFBOARD:
            return self._result(v.set_mode("OFFBOARD"))
        if main == MAIN_AUTO and sub in SUB_MODE:
            if SUB_MODE[sub] == "TAKEOFF":
                return self._result(v.takeoff())
            return self._result(v.set_mode(SUB_MODE[sub]))
        return mav.MAV_RESULT_UNSUPPORTED     # manual/position modes need an RC we do not have

    def _cmd_nav_takeoff(self, p, frame) -> int:
        v = self.v
        alt = None
        if _finite(p[6]):
            z = self._enu(*self._geo(v.home)[:2], p[6])[2]
            if not v.state.p[2] + 1.0 <= z <= v.home[2] + 500.0:
                return mav.MAV_RESULT_DENIED
            alt = z
        return self._result(v.takeoff(alt))

    def _cmd_nav_land(self, p, frame) -> int:
        v = self.v
        c = v.commander
        return self._result(v.set_mode("LAND") if not c.landed else "landed")

    def _cmd_nav_return_to_launch(self, p, frame) -> int:
        v = self.v
        c = v.commander
        return self._result(v.set_mode("RTL") if not c.landed else "landed")

    def _cmd_mission_start(self, p, frame) -> int:
        v = self.v
        c = v.commander
        first = p[0]
        if _finite(first) and first > 0:
            with v.lock:
                if not c.set_current(int(first)):
                    return mav.MAV_RESULT_DENIED
        return self._result(v.set_mode("MISSION"))

    def _cmd_do_set_mission_current(self, p, frame) -> int:
        v = self.v
        c = v.commander
        if not _finite(p[0]):
            return mav.MAV_RESULT_DENIED
        with v.lock:
            return mav.MAV_RESULT_ACCEPTED if c.set_current(int(p[0])) else mav.MAV_RESULT_DENIED

    def _cmd_do_change_speed(self, p, frame) -> int:
        v = self.v
        c = v.commander
        if not _finite(p[1]) or not (p[1] == -1 or 0 < p[1] <= v.params["MPC_XY_VEL_MAX"]):
            return mav.MAV_RESULT_DENIED
        if p[1] > 0:
            with v.lock:
                c.set_speed(p[1])
        return mav.MAV_RESULT_ACCEPTED

    def _deny(self, reason: str) -> int:
        self.text(mav.MAV_SEVERITY_WARNING, f"Command denied: {reason}")
        return mav.MAV_RESULT_DENIED

    def _reposition(self, p, frame) -> int:
        """PX4: go to the position (lat/lon/alt) in HOLD."""
        v = self.v
        if frame is None:
            lat, lon = p[4], p[5]
        else:
            lat, lon = p[4] / 1e7, p[5] / 1e7
        if not (_finite(lat) and _finite(lon) and -90 <= lat <= 90 and -180 <= lon <= 180):
            return mav.MAV_RESULT_DENIED
        if not v.commander.armed or v.commander.landed:
            return mav.MAV_RESULT_DENIED
        if _finite(p[6]):
            rel = frame in (mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
            alt = self.home_amsl + p[6] if rel else p[6]
        else:
            alt = self._geo(v.state.p)[2]
        tgt = self._enu(lat, lon, alt)
        with v.lock:
            v.commander.reposition(v.state, tgt, p[0] if _finite(p[0]) and p[0] > 0 else None)
        return mav.MAV_RESULT_ACCEPTED

    _COMMANDS = {
        mav.MAV_CMD_REQUEST_MESSAGE: _cmd_request_message,
        mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: _cmd_request_autopilot_capabilities,
        mav.MAV_CMD_SET_MESSAGE_INTERVAL: _cmd_set_message_interval,
        mav.MAV_CMD_COMPONENT_ARM_DISARM: _cmd_component_arm_disarm,
        mav.MAV_CMD_DO_SET_MODE: _cmd_do_set_mode,
        mav.MAV_CMD_NAV_TAKEOFF: _cmd_nav_takeoff,
        mav.MAV_CMD_NAV_LAND: _cmd_nav_land,
        mav.MAV_CMD_NAV_RETURN_TO_LAUNCH: _cmd_nav_return_to_launch,
        mav.MAV_CMD_MISSION_START: _cmd_mission_start,
        mav.MAV_CMD_DO_SET_MISSION_CURRENT: _cmd_do_set_mission_current,
        mav.MAV_CMD_DO_CHANGE_SPEED: _cmd_do_change_speed,
        mav.MAV_CMD_DO_REPOSITION: _reposition,
    }

    # ---- offboard

    def _on_set_position_target_local_ned(self, m) -> None:
        if not self._for_us(m) or m.coordinate_frame != mav.MAV_FRAME_LOCAL_NED:
            return
        sp = _setpoint(m.type_mask, (m.x, m.y, m.z), (m.vx, m.vy, m.vz), (m.afx, m.afy, m.afz), m.yaw)
        if sp is not None:
            self.v.set_offboard(sp)

    def _on_set_position_target_global_int(self, m) -> None:
        if not self._for_us(m) \
                or m.coordinate_frame not in (mav.MAV_FRAME_GLOBAL_INT, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
            return
        pos = None
        if not m.type_mask & 0b111:
            lat, lon = m.lat_int / 1e7, m.lon_int / 1e7
            if not (-90 <= lat <= 90 and -180 <= lon <= 180 and _finite(m.alt)):
                return
            alt = m.alt + (self.home_amsl if m.coordinate_frame == mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT else 0.0)
            pos = tuple(enu_to_ned(self._enu(lat, lon, alt)))
        sp = _setpoint(m.type_mask | (0b111 if pos is None else 0), pos or (0.0, 0.0, 0.0),
                       (m.vx, m.vy, m.vz), (m.afx, m.afy, m.afz), m.yaw)
        if sp is not None:
            self.v.set_offboard(sp)

    # ---- parameters
    def _on_param_request_list(self, m) -> None:
        if self._for_us(m):
            for i, name in enumerate(self.v.params.names):
                self._param_value(name, i)

    def _param_value(self, name: str, index: int | None = None) -> None:
        P = self.v.params
        if index is None:
            index = P.names.index(name)
        self.mav.param_value_send(name.encode(), P.encode(name), P.defs[name].type, len(P.names), index)

    def _on_param_request_read(self, m) -> None:
        if not self._for_us(m):
            return
        P = self.v.params
        name = _param_name(m.param_id)
        if m.param_index >= 0:
            if m.param_index < len(P.names):
                self._param_value(P.names[m.param_index], m.param_index)
            else:
                self.mav.param_error_send(0, 0, m.param_id.encode() if isinstance(m.param_id, str) else m.param_id,
                                          m.param_index, mav.MAV_PARAM_ERROR_DOES_NOT_EXIST)
        elif name in P.defs:
            self._param_value(name)
        else:
            self.mav.param_error_send(0, 0, name.encode(), -1, mav.MAV_PARAM_ERROR_DOES_NOT_EXIST)

    def _on_param_set(self, m) -> None:
        if not self._for_us(m):
            return
        P = self.v.params
        name = _param_name(m.param_id)
        if name not in P.defs:
            self.mav.param_error_send(0, 0, name.encode(), -1, mav.MAV_PARAM_ERROR_DOES_NOT_EXIST)
            return
        want = P.defs[name].type
        if m.param_type not in (want, 0) and not (want == REAL32 and m.param_type == mav.MAV_PARAM_TYPE_REAL32):
            self.mav.param_error_send(0, 0, name.encode(), -1, mav.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE)
            return
        value = P.decode(name, m.param_value, INT32 if want == INT32 else REAL32)
        with self.v.lock:
            accepted = P.set(name, value)
        if not accepted:
            self.mav.param_error_send(0, 0, name.encode(), -1, mav.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE)
            self.text(mav.MAV_SEVERITY_WARNING, f"{name}: {value:g} out of range")
        self._param_value(name)

    # ---- mission protocol (mission, fence, rally)
    def _on_mission_count(self, m) -> None:
        if not self._for_us(m):
            return
        t = m.mission_type
        if t not in self.stored:
            self._mission_ack(m, mav.MAV_MISSION_UNSUPPORTED, t)
            return
        if m.count > MAX_ITEMS:
            self._mission_ack(m, mav.MAV_MISSION_NO_SPACE, t)
            return
        if m.count == 0:
            result = self._commit(t, [])
            self._mission_ack(m, result, t)
            return
        self.upload = _Transfer(t, m.count, (m._header.srcSystem, m._header.srcComponent))
        self._request_next(time.monotonic())

    def _request_next(self, now: float) -> None:
        u = self.upload
        u.asked_at = now
        self.mav.mission_request_int_send(u.peer[0], u.peer[1], len(u.items), u.type)

    def _upload_retry(self, now: float) -> None:
        u = self.upload
        if u is None or now - u.asked_at < RETRY_S:
            return
        u.tries += 1
        if u.tries > RETRIES:
            self.upload = None
            self.mav.mission_ack_send(u.peer[0], u.peer[1], mav.MAV_MISSION_OPERATION_CANCELLED, u.type)
            return
        self._request_next(now)

    def _on_mission_item_int(self, m) -> None:
        if not self._for_us(m):
            return
        u = self.upload
        if u is None or m.mission_type != u.type:
            return
        if m.seq != len(u.items):
            if m.seq > len(u.items):
                self._request_next(time.monotonic())   # out of order: ask again for the one we need
            return
        err = self._check_raw(m)
        if err is not mav.MAV_MISSION_ACCEPTED:
            self.upload = None
            self._mission_ack(m, err, u.type)
            return
        u.items.append(m)
        u.tries = 0
        if len(u.items) < u.count:
            self._request_next(time.monotonic())
            return
        self.upload = None
        self._mission_ack(m, self._commit(u.type, u.items), u.type)

    def _on_mission_item(self, m) -> None:
        """Legacy float items: rejected the way PX4 does with MISSION_INT peers."""
        if self._for_us(m) and self.upload is not None and m.mission_type == self.upload.type:
            u, self.upload = self.upload, None
            self._mission_ack(m, mav.MAV_MISSION_UNSUPPORTED, u.type)

    def _mission_ack(self, m, result: int, mission_type: int) -> None:
        self.mav.mission_ack_send(m._header.srcSystem, m._header.srcComponent, result, mission_type)

    def _check_raw(self, m) -> int:
        M = mav
        for name, code in (("param1", M.MAV_MISSION_INVALID_PARAM1), ("param2", M.MAV_MISSION_INVALID_PARAM2),
                           ("param3", M.MAV_MISSION_INVALID_PARAM3), ("param4", M.MAV_MISSION_INVALID_PARAM4)):
            if math.isinf(getattr(m, name)):
                return code
        if m.mission_type == M.MAV_MISSION_TYPE_MISSION:
            if m.command in WITH_POSITION and m.frame not in GLOBAL_FRAMES:
                return M.MAV_MISSION_UNSUPPORTED_FRAME
        elif m.frame not in GLOBAL_FRAMES:
            return M.MAV_MISSION_UNSUPPORTED_FRAME
        has_pos = m.command in WITH_POSITION or m.mission_type != M.MAV_MISSION_TYPE_MISSION
        if has_pos and (m.x != 0 or m.y != 0):
            if not -900_000_000 <= m.x <= 900_000_000:
                return M.MAV_MISSION_INVALID_PARAM5_X
            if not -1_800_000_000 <= m.y <= 1_800_000_000:
                return M.MAV_MISSION_INVALID_PARAM6_Y
        if has_pos and math.isinf(m.z):
            return M.MAV_MISSION_INVALID_PARAM7
        if m.mission_type == M.MAV_MISSION_TYPE_FENCE:
            if m.command in (FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION) and not (m.param1 >= 3):
                return M.MAV_MISSION_INVALID_PARAM1
            if m.command in (FENCE_CIRCLE_INCLUSION, FENCE_CIRCLE_EXCLUSION) and not (m.param1 > 0):
                return M.MAV_MISSION_INVALID_PARAM1
            if m.command not in (FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION, FENCE_CIRCLE_INCLUSION,
                                 FENCE_CIRCLE_EXCLUSION, 5000):
                return M.MAV_MISSION_UNSUPPORTED
            return M.MAV_MISSION_ACCEPTED
        if m.mission_type == M.MAV_MISSION_TYPE_RALLY:
            return M.MAV_MISSION_ACCEPTED if m.command == NAV_RALLY_POINT else M.MAV_MISSION_UNSUPPORTED
        why = check(self._item(m))
        return {None: M.MAV_MISSION_ACCEPTED, "unsupported command": M.MAV_MISSION_UNSUPPORTED,
                "param1": M.MAV_MISSION_INVALID_PARAM1, "param2": M.MAV_MISSION_INVALID_PARAM2,
                "x": M.MAV_MISSION_INVALID_PARAM5_X, "z": M.MAV_MISSION_INVALID_PARAM7}[why]

    def _position(self, m):
        """ENU of an item's x/y/z (1e7 deg, alt by frame); None components where left open."""
        if m.x == 0 and m.y == 0:
            lat = lon = None
        else:
            lat, lon = m.x / 1e7, m.y / 1e7
        if not _finite(m.z):
            alt = None
        elif m.frame in (mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
            alt = self.home_amsl + m.z
        else:
            alt = m.z
        if lat is None:
            if alt is None:
                return None, None, None
            hlat, hlon, _ = self._geo(self.v.home)
            return None, None, self._enu(hlat, hlon, alt)[2]
        e = self._enu(lat, lon, alt if alt is not None else self.home_amsl)
        return e[0], e[1], (e[2] if alt is not None else None)

    def _height(self, it: Item) -> float:
        """An item's altitude above home."""
        x = it.x if it.x is not None else self.v.home[0]
        y = it.y if it.y is not None else self.v.home[1]
        return self._geo((x, y, it.z))[2] - self.home_amsl

    def _item(self, m) -> Item:
        x, y, z = self._position(m) if m.command in WITH_POSITION else (None, None, None)
        return Item(m.seq, m.command, (m.param1, m.param2, m.param3, m.param4), x, y, z, bool(m.autocontinue))

    def _commit(self, mission_type: int, raw: list) -> int:
        v = self.v
        if mission_type == mav.MAV_MISSION_TYPE_FENCE:
            fence = self._fence(raw)
            if fence is None:
                return mav.MAV_MISSION_INVALID_PARAM1
            with v.lock:
                v.commander.fence = fence
        elif mission_type == mav.MAV_MISSION_TYPE_RALLY:
            with v.lock:
                v.commander.rally = [self._enu(m.x / 1e7, m.y / 1e7, self.home_amsl + m.z
                                               if m.frame in REL_FRAMES else m.z) for m in raw]
        else:
            items = [self._item(m) for m in raw]
            p = v.params
            why = feasible(items, v.home, self._height, p["MIS_DIST_1WP"], p["MIS_DIST_WPS"], p["GF_MAX_VER_DIST"])
            if why is not None:
                self.text(mav.MAV_SEVERITY_CRITICAL, f"Mission rejected: {why}")
                return mav.MAV_MISSION_INVALID_PARAM7 if "altitude" in why else mav.MAV_MISSION_INVALID_PARAM5_X
            v.upload_mission(items)
        self.stored[mission_type] = list(raw)
        return mav.MAV_MISSION_ACCEPTED

    def _fence(self, raw: list) -> Geofence | None:
        fence = Geofence()
        i = 0
        while i < len(raw):
            m = raw[i]
            if m.command in (FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION):
                n = int(m.param1)
                group = raw[i:i + n]
                if len(group) != n or any(g.command != m.command or int(g.param1) != n for g in group):
                    return None
                verts = tuple(self._enu(g.x / 1e7, g.y / 1e7, self.home_amsl)[:2] for g in group)
                fence.polygons.append(FencePolygon(verts, m.command == FENCE_POLYGON_INCLUSION))
                i += n
                continue
            if m.command in (FENCE_CIRCLE_INCLUSION, FENCE_CIRCLE_EXCLUSION):
                c = self._enu(m.x / 1e7, m.y / 1e7, self.home_amsl)
                fence.circles.append(FenceCircle((c[0], c[1]), float(m.param1), m.command == FENCE_CIRCLE_INCLUSION))
            i += 1
        return fence

    def _on_mission_request_list(self, m) -> None:
        if not self._for_us(m):
            return
        if m.mission_type not in self.stored:
            self._mission_ack(m, mav.MAV_MISSION_UNSUPPORTED, m.mission_type)
            return
        self.mav.mission_count_send(m._header.srcSystem, m._header.srcComponent, len(self.stored[m.mission_type]),
                                    m.mission_type)

    def _on_mission_request_int(self, m) -> None:
        if not self._for_us(m):
            return
        items = self.stored.get(m.mission_type)
        if items is None or not 0 <= m.seq < len(items):
            self._mission_ack(m, mav.MAV_MISSION_INVALID_SEQUENCE, m.mission_type)
            return
        it = items[m.seq]
        cur = 1 if m.mission_type == mav.MAV_MISSION_TYPE_MISSION and m.seq == self.v.commander.current else 0
        self.mav.mission_item_int_send(m._header.srcSystem, m._header.srcComponent, it.seq, it.frame, it.command, cur,
                                       it.autocontinue, it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z,
                                       m.mission_type)

    _on_mission_request = _on_mission_request_int

    def _on_mission_clear_all(self, m) -> None:
        if not self._for_us(m):
            return
        types = list(self.stored) if m.mission_type == mav.MAV_MISSION_TYPE_ALL else [m.mission_type]
        if any(t not in self.stored for t in types):
            self._mission_ack(m, mav.MAV_MISSION_UNSUPPORTED, m.mission_type)
            return
        for t in types:
            self._commit(t, [])
        self._mission_ack(m, mav.MAV_MISSION_ACCEPTED, m.mission_type)

    def _on_mission_set_current(self, m) -> None:
        if self._for_us(m):
            with self.v.lock:
                self.v.commander.set_current(m.seq)
            self._send_current()

    def _on_mission_ack(self, m) -> None:
        pass      # the end of a download; nothing to do


GLOBAL_FRAMES = {mav.MAV_FRAME_GLOBAL, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_FRAME_GLOBAL_INT,
                 mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}
REL_FRAMES = {mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}


def custom_mode(mode: str) -> int:
    if mode == "OFFBOARD":
        return MAIN_OFFBOARD << 16
    return (MAIN_AUTO << 16) | (AUTO_SUB[mode] << 24)


def quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _param_name(raw) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return raw.split("\x00", 1)[0]


def _setpoint(mask: int, p_ned, v_ned, a_ned, yaw) -> Setpoint | None:
    """SET_POSITION_TARGET type_mask -> an ENU setpoint; None when a used field is not finite."""
    use_p, use_v, use_a = not mask & 0b111, not mask & 0b111000, not mask & 0b111000000
    if mask & (1 << 9):         # force setpoints are not supported
        return None
    fields = [(use_p, p_ned), (use_v, v_ned), (use_a, a_ned)]
    if any(u and not all(_finite(c) for c in f) for u, f in fields):
        return None
    if not (use_p or use_v or use_a):
        return None
    use_yaw = not mask & (1 << 10) and _finite(yaw)
    def conv(f) -> tuple[float, float, float]:
        x, y, z = ned_to_enu(f)
        return float(x), float(y), float(z)

    return Setpoint(p=conv(p_ned) if use_p else None, v=conv(v_ned) if use_v else None,
                    a=conv(a_ned) if use_a else None, yaw=float(yaw) if use_yaw else None)
