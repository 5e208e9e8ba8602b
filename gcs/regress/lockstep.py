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

import numpy as np

from missions import mission_items as mi
from missions.compile import Compiled
from missions.geodesy import GeoPoint
from missions.spec import Spec

from ..flight import Flight
from ..verify import START_ALT_TOL, Disturbance, Run, evaluate_flight, flight_clearance

SAMPLE_S = 0.1         # vehicle seconds between recorded telemetry rows
_RELATIVE = (mi.Frame.GLOBAL_RELATIVE_ALT, mi.Frame.GLOBAL_RELATIVE_ALT_INT)


class Refused(Exception):
    """The vehicle refused the mission or the arming (what PX4 would say)."""


def _enu(vehicle, lat: float, lon: float, alt: float) -> tuple[float, float, float]:
    return tuple(float(c) for c in vehicle.frame.to_enu(lat, lon, alt))


def _home_amsl(vehicle) -> float:
    return float(vehicle.frame.from_enu(np.asarray(vehicle.home, dtype=float))[2])


def sitl_items(vehicle, mission: mi.WaypointMission) -> list:
    """The mission as the endpoint stores an upload (sitl.mavlink_endpoint ``_item``): from the
    MISSION_ITEM_INT fields (lat/lon in 1e-7 degrees), ENU positions, None where an item leaves
    lat/lon (zero) or the altitude (NaN) open."""
    from sitl.mission import WITH_POSITION, Item
    home_amsl = _home_amsl(vehicle)
    hlat, hlon, _ = (float(c) for c in vehicle.frame.from_enu(np.asarray(vehicle.home, dtype=float)))
    out = []
    for seq, it in enumerate(mission.items):
        m = it.to_mavlink(seq)
        x = y = z = None
        if m["command"] in WITH_POSITION:
            alt = None if not np.isfinite(m["z"]) else (home_amsl + m["z"] if m["frame"] in _RELATIVE else m["z"])
            if m["x"] == 0 and m["y"] == 0:
                z = None if alt is None else _enu(vehicle, hlat, hlon, alt)[2]
            else:
                e = _enu(vehicle, m["x"] / 1e7, m["y"] / 1e7, alt if alt is not None else home_amsl)
                x, y, z = e[0], e[1], (e[2] if alt is not None else None)
        out.append(Item(seq, m["command"], (m["param1"], m["param2"], m["param3"], m["param4"]), x, y, z,
                        bool(m["autocontinue"])))
    return out


def sitl_fence(vehicle, fence: mi.Geofence):
    """The fence as the endpoint stores it (``_fence``), from the FENCE items' 1e-7 degrees."""
    from sitl.geofence import FenceCircle, FencePolygon, Geofence
    alt = _home_amsl(vehicle)

    def local(lat: float, lon: float) -> tuple[float, float]:
        return _enu(vehicle, round(lat * 1e7) / 1e7, round(lon * 1e7) / 1e7, alt)[:2]
    polys = [FencePolygon(tuple(local(lat, lon) for lat, lon in p.vertices), p.inclusion) for p in fence.polygons]
    circles = [FenceCircle(local(*c.center), float(c.radius), c.inclusion) for c in fence.circles]
    return Geofence(polys, circles)


def load(vehicle, mission: mi.WaypointMission) -> None:
    """Mission, fence and rally points into the vehicle, refused as PX4 refuses an upload."""
    from sitl.mission import check, feasible
    items = sitl_items(vehicle, mission)
    for it in items:
        why = check(it)
        if why is not None:
            raise Refused(f"mission item {it.seq}: {why}")
    home_amsl = _home_amsl(vehicle)

    def height(it) -> float:
        x = it.x if it.x is not None else vehicle.home[0]
        y = it.y if it.y is not None else vehicle.home[1]
        return float(vehicle.frame.from_enu(np.array([x, y, it.z]))[2]) - home_amsl

    p = vehicle.params
    why = feasible(items, vehicle.home, height, p["MIS_DIST_1WP"], p["MIS_DIST_WPS"], p["GF_MAX_VER_DIST"])
    if why is not None:
        raise Refused(f"Mission rejected: {why}")
    vehicle.upload_mission(items)
    vehicle.commander.fence = sitl_fence(vehicle, mission.geofence)
    vehicle.commander.rally = [_enu(vehicle, r.lat, r.lon, home_amsl + r.alt) for r in mission.rally]


class _Telemetry:
    """The rows a MAVSDK recorder would hold: position estimate, velocity, modes, status texts."""

    def __init__(self, vehicle):
        self.v = vehicle
        self.home_amsl = _home_amsl(vehicle)
        lat, lon, _ = vehicle.frame.from_enu(np.asarray(vehicle.home, dtype=float))
        self.home = GeoPoint(float(lat), float(lon), self.home_amsl)
        self.rows: list[tuple] = []
        self.modes: list[tuple] = []
        self.status: list[tuple] = []

    def sample(self) -> None:
        s, c = self.v.state, self.v.commander
        lat, lon, alt = self.v.frame.from_enu(np.asarray(s.p, dtype=float))
        ve, vn, vu = (float(x) for x in s.v)
        self.rows.append((float(s.t), float(lat), float(lon), float(alt) - self.home_amsl, vn, ve, -vu))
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
    from sitl.vehicle import Vehicle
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
