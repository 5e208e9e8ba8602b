"""The vehicle link: MAVSDK (4.x, native binding) to a PX4 vehicle or the project's SITL.

Every step runs with a timeout and a bounded number of retries, so a silent or lost vehicle
ends in a ``LinkError`` that says which step failed, never in a hang. Telemetry goes into a
``Recorder`` stamped with the vehicle's own clock (MAVLink time_boot_ms, read through the
MavlinkDirect plugin), so a SITL running faster than real time records true trajectories.
The same code talks to a real vehicle: nothing here knows about the simulator.
"""
from __future__ import annotations

import collections
import json
import math
import threading
import time
from dataclasses import dataclass
from typing import Callable
from urllib.parse import urlparse

import numpy as np
from mavsdk import ComponentType, Configuration, Mavsdk, MavsdkError
from mavsdk.plugins.action import Action
from mavsdk.plugins.mavlink_direct import MavlinkDirect
from mavsdk.plugins.mission_raw import MissionItem as RawItem, MissionRaw
from mavsdk.plugins.offboard import Offboard, PositionNedYaw, VelocityNedYaw
from mavsdk.plugins.telemetry import Telemetry

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import SetpointStream
from skyspec.missions.errors import InputError, SkyspecError
from skyspec.missions.geodesy import GeoPoint

from .flight import Recorder

PROGRESS = "mission item"   # prefix of progress events (a display may overwrite these in place)
POSITION_HZ = 50.0          # GLOBAL_POSITION_INT rate asked of the vehicle (wall clock)
SCHEMES = ("udp", "udpin", "udpout", "tcp", "tcpin", "tcpout", "serial")


class LinkError(SkyspecError):
    """The vehicle did not answer, refused, or went silent (exit code 1)."""


class LinkLost(LinkError):
    """The vehicle fell silent (no telemetry for ``Timeouts.silence``) or the link was closed mid-step."""
    pass


def check_url(url: str) -> str:
    """A MAVSDK connection URL: udpin://0.0.0.0:14540, udpout://host:port, tcpout://host:port,
    serial:///dev/ttyUSB0:57600 (udp:// and tcp:// as older MAVSDK wrote them)."""
    u = urlparse(url)
    if u.scheme not in SCHEMES:
        raise InputError(f"unsupported connection URL {url!r}", where="--connect",
                         expected="udpin://HOST:PORT, udpout://HOST:PORT, tcpout://HOST:PORT or serial:///DEV:BAUD")
    if u.scheme == "serial":
        if not u.path or ":" not in u.path:
            raise InputError(f"serial URL {url!r} lacks a device or baud rate", where="--connect",
                             expected="serial:///dev/ttyUSB0:57600")
    elif not u.netloc or u.port is None:
        raise InputError(f"URL {url!r} lacks a port", where="--connect", expected=f"{u.scheme}://HOST:PORT")
    return url


def link_options(connect: str | None, signing_key: str | None) -> bytes | None:
    """The command line's --connect URL checked and its --signing-key read (the key, or None)."""
    if connect:
        check_url(connect)
    if signing_key and not connect:
        raise InputError("--signing-key signs the link to a vehicle at a URL", where="--signing-key",
                         expected="--connect URL with it")
    if not signing_key:
        return None
    from skyspec.sitl.signing import load_key
    return load_key(signing_key)


@dataclass(frozen=True)
class Timeouts:
    """How long each link step may take, and how many times a failed step is tried again."""
    connect: float = 15.0       # wall seconds to discover the autopilot
    step: float = 10.0          # one command (arm, mode change, upload, ...)
    healthy: float = 30.0       # until the vehicle is armable with a position fix
    silence: float = 5.0        # no telemetry for this long: the link is lost
    retries: int = 2            # extra attempts for a step that failed or timed out


def _in_thread(fn: Callable, timeout: float, running: set | None = None):
    """Run a blocking MAVSDK call with a deadline. A daemon thread: a call the vehicle never
    answers cannot keep the station from exiting. A call still running at its deadline stays in
    ``running`` until it returns (it holds its plugin, which must not outlive Mavsdk)."""
    box: dict = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as e:  # noqa: BLE001 - handed back to the caller's thread
            box["error"] = e
        finally:
            if running is not None:
                running.discard(threading.current_thread())

    th = threading.Thread(target=run, daemon=True)
    if running is not None:
        running.add(th)
    th.start()
    th.join(timeout)
    if th.is_alive():
        raise TimeoutError
    if "error" in box:
        raise box["error"]
    return box.get("value")


class VehicleLink:
    """One vehicle over MAVSDK: connect, upload, arm, start, commands and telemetry, every step timed out and
    retried."""
    def __init__(self, url: str, timeouts: Timeouts = Timeouts(), on_event: Callable[[str], None] | None = None):
        self.url = check_url(url)
        self.t = timeouts
        self.rec = Recorder()
        self._on_event = on_event or (lambda text: None)
        self._mavsdk = None
        self._system = None
        self._running: set = set()     # step threads past their deadline, still inside MAVSDK
        self._last_rx = 0.0          # wall time of the last position message
        self._progress = (0, 0)
        self._mission_total: int | None = None   # items of the mission this link uploaded
        self._armed = self._was_armed = False
        self._home_local = None      # home in the vehicle's local NED frame (HOME_POSITION x, y, z)
        self._clock = collections.deque(maxlen=50)   # (wall, vehicle) time pairs
        self.heartbeat: dict | None = None            # the vehicle's last HEARTBEAT fields (type, autopilot)
        self._closed = False

    # ------------------------------------------------------------------ steps

    def _step(self, name: str, fn: Callable, timeout: float | None = None, retries: int | None = None):
        retries = self.t.retries if retries is None else retries
        last = None
        for attempt in range(retries + 1):
            self._check_alive(name)
            try:
                return _in_thread(fn, timeout or self.t.step, self._running)
            except TimeoutError:
                last = f"no answer within {timeout or self.t.step:.0f} s"
            except MavsdkError as e:
                last = str(e)
            if attempt < retries:
                self._on_event(f"{name}: {last}; retrying ({attempt + 1}/{retries})")
                time.sleep(0.2)
        raise LinkError(f"{name} failed after {retries + 1} attempts: {last}", where=self.url)

    def _check_alive(self, during: str) -> None:
        if self._closed:         # closed by another thread (the station ending): nothing can answer
            raise LinkLost(f"the link was closed during {during}", where=self.url)
        if self._system is not None and self._last_rx and time.monotonic() - self._last_rx > self.t.silence:
            raise LinkLost(f"link lost during {during}: no telemetry for {time.monotonic() - self._last_rx:.1f} s",
                           where=self.url)

    # ------------------------------------------------------------------ connect

    def connect(self) -> "VehicleLink":
        """Discover the autopilot at the URL and start its telemetry; a failure closes the link and says why."""
        from .interrupt import held
        try:
            with held():
                return self._connect()
        except BaseException as e:
            # an interrupt or a failure half-way: `with` never calls __exit__ for it. The frames the
            # traceback keeps hold plugins (a bound set_rate_...), which must go before Mavsdk does.
            e.__traceback__ = None
            self.close()
            raise e

    def _connect(self) -> "VehicleLink":
        self._mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        try:
            self._mavsdk.add_any_connection(self.url)
        except Exception as e:  # noqa: BLE001 - MAVSDK reports a bad port or device this way
            raise LinkError(f"cannot open {self.url}: {e}", where=self.url) from None
        # (no local keeps the System: a frame held by an exception's traceback would outlive close())
        self._system = self._mavsdk.first_autopilot(self.t.connect)
        if self._system is None:
            raise LinkError(f"no autopilot answered within {self.t.connect:.0f} s", where=self.url,
                            expected="a PX4 vehicle (or `skyspec sitl`) sending HEARTBEAT")
        self.telemetry = Telemetry(self._system)
        self.action = Action(self._system)
        self.mission_raw = MissionRaw(self._system)
        self.offboard = Offboard(self._system)
        self.direct = MavlinkDirect(self._system)
        self._subscribe()
        self._last_rx = time.monotonic()
        self._rates()
        return self

    def _rates(self) -> None:
        """Ask for position at 50 Hz and attitude at 10 Hz (best effort: a vehicle may refuse)."""
        for name, fn, hz in (("position rate", self.telemetry.set_rate_position, POSITION_HZ),
                             ("attitude rate", self.telemetry.set_rate_attitude_quaternion, 10.0)):
            try:
                self._step(name, lambda: fn(hz), retries=0)
            except LinkError as e:
                self._on_event(f"{name} not set: {e.message}")

    def _subscribe(self) -> None:
        rec = self.rec

        def position(msg, _ud=None):
            f = json.loads(msg.fields_json)
            self._last_rx = time.monotonic()
            self._clock.append((self._last_rx, f["time_boot_ms"] / 1e3))
            rec.add("rows", (f["time_boot_ms"] / 1e3, f["lat"] / 1e7, f["lon"] / 1e7, f["relative_alt"] / 1e3,
                             f["vx"] / 100.0, f["vy"] / 100.0, f["vz"] / 100.0))

        def home(msg, _ud=None):
            f = json.loads(msg.fields_json)
            self._home_local = np.array([f["x"], f["y"], f["z"]], dtype=float)

        def attitude(msg, _ud=None):
            f = json.loads(msg.fields_json)
            rec.add("attitude", (f["time_boot_ms"] / 1e3, f["q1"], f["q2"], f["q3"], f["q4"]))

        def now() -> float:
            return rec.last_time or 0.0

        def battery(b, _ud=None):
            remaining = b.remaining_percent / 100.0 if b.remaining_percent == b.remaining_percent else math.nan
            rec.add("battery", (now(), float(b.voltage_v), remaining))

        def mode(m, _ud=None):
            if not rec.modes or rec.modes[-1][1] != m.name:
                rec.add("modes", (now(), m.name))

        def status(s, _ud=None):
            rec.add("status", (now(), 7 - int(s.type), s.text))     # StatusTextType is MAV_SEVERITY reversed
            self._on_event(f"vehicle: {s.text}")

        def progress(p, _ud=None):
            # MAVSDK's total is the count of the last transfer of any kind (the geofence after
            # the mission): the mission's own count is the one this link uploaded.
            total = p.total if self._mission_total is None else self._mission_total
            if (p.current, total) != self._progress:
                self._on_event(f"{PROGRESS} {p.current}/{total}")
            self._progress = (p.current, total)
            rec.add("progress", (now(), p.current, total))

        def heartbeat(msg, _ud=None):
            self.heartbeat = json.loads(msg.fields_json)

        def armed(a, _ud=None):
            self._armed = bool(a)
            self._was_armed |= self._armed

        self.direct.subscribe_message("GLOBAL_POSITION_INT", position)
        self.direct.subscribe_message("ATTITUDE_QUATERNION", attitude)
        self.direct.subscribe_message("HOME_POSITION", home)
        self.direct.subscribe_message("HEARTBEAT", heartbeat)
        self.telemetry.subscribe_battery(battery)
        self.telemetry.subscribe_flight_mode(mode)
        self.telemetry.subscribe_status_text(status)
        self.mission_raw.subscribe_mission_progress(progress)
        self.telemetry.subscribe_armed(armed)

    def wait_healthy(self) -> GeoPoint:
        """Until the vehicle reports a global position, a home and that it is armable; returns
        the vehicle's home (its altitude above mean sea level turned into skyspec's ellipsoidal one)."""
        deadline = time.monotonic() + self.t.healthy
        while time.monotonic() < deadline:
            self._check_alive("health check")
            h = self._step("health", self.telemetry.health)
            if h.is_global_position_ok and h.is_home_position_ok and h.is_armable:
                home = self._step("home position", self.telemetry.home)
                return GeoPoint.from_amsl(home.latitude_deg, home.longitude_deg, home.absolute_altitude_m)
            time.sleep(0.1)
        raise LinkError(f"vehicle not ready within {self.t.healthy:.0f} s (needs a position fix, a home, armable)",
                        where=self.url)

    # ------------------------------------------------------------------ mission

    def upload(self, mission: mi.WaypointMission) -> None:
        """Mission, geofence and rally points (each only when present, the fence always replaced)."""
        self.rec.home = mission.home
        items = [_raw(it.to_mavlink(i, mi.MissionType.MISSION)) for i, it in enumerate(mission.items)]
        self._step("mission upload", lambda: self.mission_raw.upload_mission(items), timeout=self.t.step * 3)
        self._mission_total = len(items)
        self.upload_fence(mission.geofence)
        rally = [_raw(it.to_mavlink(i, mi.MissionType.RALLY)) for i, it in enumerate(mission.rally_items())]
        if rally:
            self._step("rally upload", lambda: self.mission_raw.upload_rally_points(rally), timeout=self.t.step * 3)

    def upload_fence(self, geofence: mi.Geofence) -> None:
        """Upload the geofence as MAVLink fence items (nothing when it is empty)."""
        fence = [_raw(it.to_mavlink(i, mi.MissionType.FENCE)) for i, it in enumerate(geofence.items())]
        if fence:
            self._step("geofence upload", lambda: self.mission_raw.upload_geofence(fence), timeout=self.t.step * 3)

    def download(self) -> list[mi.MissionItem]:
        """The mission on the vehicle, read back item by item."""
        raw = self._step("mission download", self.mission_raw.download_mission, timeout=self.t.step * 3)
        return [mi.MissionItem.from_mavlink(vars(r)) for r in raw]

    def arm(self) -> None:
        """Arm the vehicle."""
        self._step("arm", self.action.arm)

    def start_mission(self) -> None:
        """Start the uploaded mission."""
        self._step("mission start", self.mission_raw.start_mission)

    def hold(self) -> None:
        """Hold position (PX4's Hold mode)."""
        self._step("hold", self.action.hold)

    def return_to_launch(self) -> None:
        """Return to the launch point (PX4's Return mode)."""
        self._step("return to launch", self.action.return_to_launch)

    def land(self) -> None:
        """Land where the vehicle is."""
        self._step("land", self.action.land)

    @property
    def progress(self) -> tuple[int, int]:
        """The mission item the vehicle flies now, and how many there are."""
        return self._progress

    @property
    def armed(self) -> bool:
        """Whether the vehicle says it is armed."""
        return self._armed

    @property
    def silence_s(self) -> float:
        """Wall seconds since the vehicle's last position message (a display's last-heard age)."""
        return time.monotonic() - self._last_rx if self._last_rx else math.inf

    def wait_mission(self, max_vehicle_s: float, until: Callable[[], bool] | None = None) -> str:
        """Until ``until()`` holds, or else until the mission ends: the vehicle flew and disarmed
        (PX4 disarms after landing), reports the mission finished while standing still, or
        left MISSION mode on its own (a failsafe: geofence, link, battery). Returns which
        ("until", "disarmed", "finished", "left MISSION for HOLD"); at most ``max_vehicle_s`` of
        vehicle time, LinkLost when telemetry stops."""
        t_begin = self.rec.last_time or 0.0
        next_poll = 0.0
        while True:
            self._check_alive("the mission")
            if until is not None:
                if until():
                    return "until"
            elif self._was_armed and not self._armed:
                return "disarmed"
            elif self._left_mission():
                return f"left MISSION for {self.rec.modes[-1][1]}"
            elif time.monotonic() > next_poll:
                next_poll = time.monotonic() + 0.5
                row = self.rec.last_row()
                still = row is not None and float(np.linalg.norm(row[4:7])) < 0.3
                if still and self._step("mission status", self.mission_raw.is_mission_finished):
                    return "finished"
            if (self.rec.last_time or 0.0) - t_begin > max_vehicle_s:
                cur, total = self._progress
                raise LinkError(f"mission not finished after {max_vehicle_s:.0f} s of vehicle time "
                                f"(at item {cur} of {total})", where=self.url)
            time.sleep(0.01)

    def _left_mission(self) -> bool:
        modes = [m for _, m in self.rec.modes]
        return "MISSION" in modes and modes[-1] not in ("MISSION", "LAND") and self._armed

    # ------------------------------------------------------------------ offboard

    def vehicle_time(self) -> float | None:
        """The vehicle clock now, extrapolated from the last position message at the rate the
        vehicle clock has been running against the wall clock (1 for a real vehicle)."""
        if len(self._clock) < 2:
            return self.rec.last_time
        (w0, v0), (w1, v1) = self._clock[0], self._clock[-1]
        rate = (v1 - v0) / (w1 - w0) if w1 > w0 else 1.0
        return v1 + (time.monotonic() - w1) * rate

    def fly_offboard(self, stream: SetpointStream, takeoff_alt: float) -> float:
        """Take off to ``takeoff_alt`` above home, then follow the stream (NED about home,
        placed in the vehicle's local frame through HOME_POSITION) on the vehicle clock;
        returns the vehicle time at which plan time 0 was. Ends in HOLD at the last point."""
        self.rec.home = stream.home
        deadline = time.monotonic() + self.t.step
        while self._home_local is None:
            if time.monotonic() > deadline:
                raise LinkError("no HOME_POSITION from the vehicle: cannot place offboard setpoints", where=self.url)
            time.sleep(0.01)
        self.upload_fence(stream.fence)   # every flight mode carries the fence
        self._step("set takeoff altitude", lambda: self.action.set_takeoff_altitude(float(takeoff_alt)))
        self.arm()
        self._step("takeoff", self.action.takeoff)
        self.wait_mission(120.0, until=lambda: (self.rec.last_row() or (0, 0, 0, 0))[3] > takeoff_alt - 0.3)
        p, v = stream.at(0.0)
        self._send(p, v)
        self._step("offboard start", self.offboard.start)
        t0 = self.vehicle_time()
        self.rec.t_start = t0
        t_end = float(stream.t[-1])
        while True:
            self._check_alive("offboard flight")
            t_plan = self.vehicle_time() - t0
            p, v = stream.at(t_plan)
            self._send(p, v)
            if t_plan > t_end + 1.0:
                break
            time.sleep(0.002)
        self._step("offboard stop", self.offboard.stop)
        self.hold()
        return t0

    def _send(self, p_ned: np.ndarray, v_ned: np.ndarray) -> None:
        p = self._home_local + p_ned
        self.offboard.set_position_velocity_ned(PositionNedYaw(float(p[0]), float(p[1]), float(p[2]), 0.0),
                                                VelocityNedYaw(float(v_ned[0]), float(v_ned[1]), float(v_ned[2]), 0.0))

    # ------------------------------------------------------------------ teardown

    def close(self) -> None:
        """Release MAVSDK (its plugins first); a step asked after this fails as LinkLost."""
        self._closed = True
        # the plugins hold the System, and MAVSDK aborts the process if one outlives its Mavsdk
        self._system = self.telemetry = self.action = self.mission_raw = self.offboard = self.direct = None
        for th in list(self._running):      # a timed-out call still holds its plugin: let it return first
            th.join(self.t.step)
        if self._mavsdk is not None and not self._running:
            self._mavsdk.destroy()           # releases the system and its plugins first
        elif self._mavsdk is not None:       # destroying it under a call that never returns aborts the process
            self._on_event("a MAVSDK call did not return: its instance is left to the station's exit")
        self._mavsdk = None

    def __enter__(self):
        return self.connect()

    def __exit__(self, *exc):
        self.close()


def _raw(d: dict) -> RawItem:
    return RawItem(**d)
