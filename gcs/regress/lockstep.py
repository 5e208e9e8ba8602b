"""One regression flight: the compiled mission flown by the SITL vehicle in lockstep.

A MAVLink flight at a speed factor is paced by the wall clock (when the upload, the arm and
the start arrive, how often telemetry comes), so two flights of one seed differ by a few
centimetres. A regression suite needs a flight's result to depend only on its mission, cell
and seed, so here the vehicle is stepped in the caller's thread (``Vehicle.run_for``, bit for
bit repeatable for a seed) and is given the mission the way its MAVLink endpoint stores an
upload: items in the local frame, the fence, the rally points, PX4's feasibility checks. What
the vehicle reports (its estimate, not its truth) is recorded every 0.1 s of vehicle time and
judged by gcs.verify exactly as a MAVSDK verification flight is. The MAVLink path itself is what
``skyspec verify`` flies.
"""
from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import Compiled
from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.spec import Spec

from ..flight import Flight
from ..verify import START_ALT_TOL, Disturbance, Run, evaluate_flight, flight_clearance

SAMPLE_S = 0.1         # vehicle seconds between recorded telemetry rows
_RELATIVE = (mi.Frame.GLOBAL_RELATIVE_ALT, mi.Frame.GLOBAL_RELATIVE_ALT_INT)


class Refused(Exception):
    """The vehicle refused the mission or the arming (what PX4 would say)."""


class _Upload:
    """The MAVLink endpoint's own conversion of an upload (sitl.mavlink_endpoint.Endpoint: lat/lon
    in 1e-7 degrees, altitudes above mean sea level, the fence), without its socket: what the
    vehicle stores is exactly what a MAVSDK upload would leave it with."""

    from skyspec.sitl.mavlink_endpoint import Endpoint as _E
    _geo, _enu, home_amsl, _position, _item, _height, _fence = (
        _E._geo, _E._enu, _E.home_amsl, _E._position, _E._item, _E._height, _E._fence)
    del _E

    def __init__(self, vehicle):
        self.v = vehicle

    def items(self, mission: mi.WaypointMission) -> list:
        return [self._item(SimpleNamespace(**it.to_mavlink(i))) for i, it in enumerate(mission.items)]

    def fence(self, fence: mi.Geofence):
        return self._fence([SimpleNamespace(**it.to_mavlink(i, mi.MissionType.FENCE))
                            for i, it in enumerate(fence.items())])

    def rally(self, mission: mi.WaypointMission) -> list:
        raw = [SimpleNamespace(**it.to_mavlink(i, mi.MissionType.RALLY)) for i, it in enumerate(mission.rally_items())]
        return [self._enu(m.x / 1e7, m.y / 1e7, self.home_amsl + m.z if m.frame in _RELATIVE else m.z) for m in raw]


def sitl_items(vehicle, mission: mi.WaypointMission) -> list:
    """The mission as the SITL vehicle receives it in an upload (its MAVLink items)."""
    return _Upload(vehicle).items(mission)


def sitl_fence(vehicle, fence: mi.Geofence):
    """The geofence as the SITL vehicle receives it in an upload."""
    return _Upload(vehicle).fence(fence)


def load(vehicle, mission: mi.WaypointMission) -> None:
    """Mission, fence and rally points into the vehicle, refused as PX4 refuses an upload."""
    from skyspec.sitl.mission import check, feasible
    up = _Upload(vehicle)
    items = up.items(mission)
    for it in items:
        why = check(it)
        if why is not None:
            raise Refused(f"mission item {it.seq}: {why}")
    p = vehicle.params
    why = feasible(items, vehicle.home, up._height, p["MIS_DIST_1WP"], p["MIS_DIST_WPS"], p["GF_MAX_VER_DIST"])
    if why is not None:
        raise Refused(f"Mission rejected: {why}")
    fence = up.fence(mission.geofence)
    if fence is None:
        raise Refused("geofence rejected")
    vehicle.upload_mission(items)
    vehicle.commander.fence = fence
    vehicle.commander.rally = up.rally(mission)


class _Telemetry:
    """The rows a MAVSDK recorder would hold: position estimate, velocity, modes, status texts."""

    def __init__(self, vehicle):
        self.v = vehicle
        self.geo = _Upload(vehicle)._geo              # the endpoint's: altitudes above mean sea level
        lat, lon, amsl = self.geo(vehicle.home)
        self.home = GeoPoint.from_amsl(lat, lon, amsl)   # as gcs.link reads HOME_POSITION
        self.rows: list[tuple] = []
        self.modes: list[tuple] = []
        self.status: list[tuple] = []

    def sample(self) -> None:
        s, c = self.v.state, self.v.commander
        lat, lon, _ = self.geo(s.p)
        ve, vn, vu = (float(x) for x in s.v)
        rel_alt = float(s.p[2] - self.v.home[2])       # GLOBAL_POSITION_INT.relative_alt, as the endpoint sends it
        self.rows.append((float(s.t), lat, lon, rel_alt, vn, ve, -vu))
        if not self.modes or self.modes[-1][1] != c.mode:
            self.modes.append((float(s.t), c.mode))
        for ev in c.events:
            if ev[0] == "text":
                self.status.append((float(s.t), ev[1], ev[2]))
        c.events.clear()

    def flight(self, t_start: float | None) -> Flight:
        a = np.asarray(self.rows, dtype=float).reshape(-1, 7)
        truth = np.array([(t, *p[:3]) for t, p, _, _ in self.v.track], dtype=float).reshape(-1, 4)
        return Flight(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4:7], self.home, modes=tuple(self.modes),
                      status=tuple(self.status), t_start=t_start, truth=truth)


def fly(spec: Spec, compiled: Compiled, env, seed: int, max_vehicle_s: float | None = None) -> Flight:
    """Fly ``compiled`` in ``env`` (a sitl.environment.Environment) until the STL's horizon is
    recorded, a failsafe landed it, or the time limit passed (as gcs.verify does)."""
    from skyspec.sitl.vehicle import Vehicle
    v = Vehicle(spec.world, env=env, seed=seed)
    tel = _Telemetry(v)
    load(v, compiled.mission)
    alt = float(compiled.mission.items[0].alt)
    why = v.arm() or v.set_mode("MISSION")
    if why:
        raise Refused(why)
    duration = float(compiled.predicted.t[-1])
    limit = max_vehicle_s or duration * 2 + 120.0
    t_start = None
    tel.sample()
    while v.time < limit:
        v.run_for(SAMPLE_S)
        tel.sample()
        t, rel_alt = tel.rows[-1][0], tel.rows[-1][3]
        if t_start is None and rel_alt >= alt - START_ALT_TOL:
            t_start = t                          # gcs.verify.takeoff_time, as the rows arrive
        if (t_start is not None and t >= t_start + duration + 0.5) or (not v.armed and v.time > 1.0):
            break
    return tel.flight(t_start)


def run(spec: Spec, compiled: Compiled, env, d: Disturbance) -> Run:
    """One judged flight, as gcs.verify judges a verification run."""
    t0 = time.perf_counter()
    try:
        flight = fly(spec, compiled, env, d.seed)
    except Refused as e:
        return Run(d, None, None, None, str(e), time.perf_counter() - t0)
    flown, report, err = evaluate_flight(spec, flight)
    return Run(d, flight, flown, report, err, time.perf_counter() - t0, flight_clearance(spec, flight))
