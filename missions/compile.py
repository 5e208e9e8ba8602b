"""Plan -> what a PX4 vehicle flies: a waypoint/time mission, an offboard setpoint stream, a geofence.

PX4 missions have no clock. The waypoint mission reproduces the plan's timing with one
DO_CHANGE_SPEED per leg (leg length / leg duration) and NAV_DELAY where the plan waits. Its
waypoints are a subset of the plan's samples (the keyframes): the reduction keeps adding
samples until the path the mission describes (straight legs at the commanded speeds, see
``predict``) stays within ``tolerance`` of the plan at every step and keeps ``keep_margin`` of
the plan's STL robustness, checked with ``missions.robustness``. Missions whose timing a
waypoint mission cannot hold are flown as an offboard stream instead (``offboard_stream``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import mission_items as mi
from . import stl
from .geodesy import GeoPoint, LocalFrame, enu_to_ned
from .robustness import evaluate, robustness
from .spec import Spec
from .trajectory import Plan, Trajectory
from .world import World

_SPEED_STEP = 1e-3        # m/s: closer leg speeds share one DO_CHANGE_SPEED (arrival times stay within ms)


@dataclass(frozen=True)
class CompileOptions:
    tolerance: float = 1.0        # m: largest distance between mission path and plan at any step
    keep_margin: float = 0.8      # the mission path keeps this fraction of the plan's robustness
    acceptance_radius: float = 1.0
    hold_radius: float = 0.5      # m: a leg shorter than this is a wait (NAV_DELAY), not a move
    end: str = "land"             # "land" at the last point, "rtl", or "none" (hover there)
    keep: tuple[int, ...] = ()    # plan steps that must be waypoints (a refinement adds them)

    def __post_init__(self):
        if self.end not in ("land", "rtl", "none"):
            raise ValueError(f"end must be land, rtl or none, got {self.end!r}")


@dataclass(frozen=True)
class Compiled:
    mission: mi.WaypointMission
    keyframes: tuple[int, ...]    # plan steps that became waypoints
    predicted: Trajectory         # the mission's path on the plan's time grid
    robustness: float             # of ``predicted`` (the reduction's check)
    plan_robustness: float
    required: float               # the robustness the reduction had to keep
    deviation: float              # max |predicted - plan| over the steps, metres
    slack_s: float | None = None  # the longest delay of the mission path that still satisfies the STL

    @property
    def holds_margin(self) -> bool:
        return self.robustness >= self.required

    def to_dict(self) -> dict:
        return {"items": len(self.mission.items), "keyframes": list(self.keyframes),
                "robustness": self.robustness, "plan_robustness": self.plan_robustness,
                "required": self.required, "deviation_m": self.deviation, "timing_slack_s": self.slack_s,
                **self.mission.summary()}


def home_of(world: World) -> GeoPoint:
    """Home: the ground point below the start (ENU z = 0 is the ground at the origin)."""
    lat, lon, alt = world.frame.from_enu(np.array([world.start.p[0], world.start.p[1], 0.0]))
    return GeoPoint(float(lat), float(lon), float(alt))


def to_global(world: World, home: GeoPoint, p: np.ndarray) -> tuple[float, float, float]:
    """Local ENU point -> (lat, lon, altitude above home)."""
    lat, lon, alt = world.frame.from_enu(np.asarray(p, dtype=float))
    return float(lat), float(lon), float(alt) - home.alt


def to_local(world: World, home: GeoPoint, lat, lon, rel_alt) -> np.ndarray:
    return world.frame.to_enu(lat, lon, np.asarray(rel_alt, dtype=float) + home.alt)


# --------------------------------------------------------------------------- waypoint mission

def compile_plan(plan: Plan, spec: Spec, options: CompileOptions = CompileOptions()) -> Compiled:
    world = spec.world
    traj = plan.trajectory
    home = home_of(world)
    fence = geofence(world, traj)
    rho_plan = robustness(spec, traj)
    required = options.keep_margin * rho_plan if rho_plan > 0 else rho_plan
    keep = {0, len(traj) - 1} | {k for k in options.keep if 0 <= k < len(traj)}
    while True:
        mission = _mission(traj, sorted(keep), world, home, fence, options)
        pred = predict(mission, world, traj.t)
        dev = np.linalg.norm(pred.p - traj.p, axis=1)
        rho = robustness(spec, pred)
        if (rho >= required and dev.max() <= options.tolerance) or len(keep) == len(traj):
            return Compiled(mission, tuple(sorted(keep)), pred, rho, rho_plan, required, float(dev.max()),
                            timing_slack(spec, pred))
        k = _where_it_fails(spec, traj, pred, keep, required) if rho < required else None
        if k is None:
            k = int(np.argmax(np.where(np.isin(np.arange(len(traj)), list(keep)), -1.0, dev)))
        keep.add(k)


def timing_slack(spec: Spec, traj: Trajectory, longest: float = 10.0, step: float = 0.25) -> float:
    """How late (s) the vehicle may run along ``traj`` and still satisfy the STL: the longest
    delay d <= ``longest`` such that p(t - d) (held at the start) keeps robustness >= 0 for every
    delay up to d. A waypoint vehicle runs behind the plan's clock; this is its budget."""
    if robustness(spec, traj) < 0:
        return 0.0
    ok = 0.0
    for d in np.arange(step, longest + 1e-9, step):
        late = traj.sample(np.clip(traj.t - d, traj.t[0], traj.t[-1]))
        if robustness(spec, Trajectory(traj.t, late.p, late.v)) < 0:
            break
        ok = float(d)
    return ok


def _where_it_fails(spec: Spec, plan: Trajectory, pred: Trajectory, keep: set[int], required: float) -> int | None:
    """The step to add for the weakest temporal subformula evaluated at t = 0 that misses the
    required margin: for G, where the mission path comes closest to violating it; for F, where
    the plan satisfies it best."""
    on_pred = {n.node_id: n for n in evaluate(spec, pred).nodes}
    on_plan = {n.node_id: n for n in evaluate(spec, plan).nodes}
    weak = [i for i in _anchored_nodes(spec.formula) if on_pred[i].robustness < required]
    for nid in sorted(weak, key=lambda i: on_pred[i].robustness):
        node = stl.node_at(spec.formula, nid)
        src = on_pred if isinstance(node, stl.Always) else on_plan
        k = src[nid].critical_step
        if k is not None and k not in keep and k < len(plan):
            return k
    return None


def _anchored_nodes(f: stl.Formula) -> list[str]:
    """Ids of G/F nodes reached from the root through And/Or/Not only (their window starts at 0)."""
    out, todo = [], [("0", f)]
    while todo:
        nid, node = todo.pop()
        if isinstance(node, (stl.Always, stl.Eventually)):
            out.append(nid)
        elif isinstance(node, (stl.And, stl.Or, stl.Not)):
            todo += [(f"{nid}.{i}", c) for i, c in enumerate(stl.children(node))]
    return out


def _mission(traj: Trajectory, keys: list[int], world: World, home: GeoPoint, fence: mi.Geofence,
             o: CompileOptions) -> mi.WaypointMission:
    p0 = traj.p[keys[0]]
    items = [mi.takeoff(*to_global(world, home, p0), t=float(traj.t[keys[0]]))]
    pos, speed, top = p0, None, 0.0
    for ka, kb in zip(keys, keys[1:]):
        d = float(np.linalg.norm(traj.p[kb] - pos))
        dur = float(traj.t[kb] - traj.t[ka])
        if d <= o.hold_radius:
            items.append(mi.delay(dur, t=float(traj.t[kb])))
            continue
        v = d / dur
        if speed is None or abs(v - speed) > _SPEED_STEP:
            items.append(mi.change_speed(v))
            speed = v
        items.append(mi.waypoint(*to_global(world, home, traj.p[kb]), acceptance=o.acceptance_radius,
                                 t=float(traj.t[kb])))
        pos, top = traj.p[kb], max(top, v)
    lat, lon, _ = to_global(world, home, pos)
    if o.end == "land":
        items.append(mi.land(lat, lon))
    elif o.end == "rtl":
        items.append(mi.return_to_launch())
    cruise = top if top > 0 else world.vehicle.v_max
    return mi.WaypointMission(tuple(items), home, fence, (), cruise_speed=cruise, hover_speed=cruise)


def predict(mission: mi.WaypointMission, world: World, times: np.ndarray) -> Trajectory:
    """The path the mission describes, sampled at ``times`` (plan time, 0 = takeoff complete):
    straight legs at the last commanded speed, waits for NAV_DELAY, waypoint hold and loiter times.
    Acceleration and corner rounding are the vehicle's business; verification measures them."""
    home = mission.home
    knots_t, knots_p = [], []
    t, pos, speed = 0.0, None, mission.cruise_speed
    for it in mission.items:
        if it.command == mi.Cmd.NAV_TAKEOFF:
            pos = to_local(world, home, it.lat, it.lon, it.alt)
            knots_t.append(t), knots_p.append(pos)
        elif it.command == mi.Cmd.DO_CHANGE_SPEED and it.params[1] > 0:
            speed = it.params[1]
        elif it.command == mi.Cmd.NAV_DELAY and pos is not None:
            t += it.params[0]
            knots_t.append(t), knots_p.append(pos)
        elif it.command in (mi.Cmd.NAV_WAYPOINT, mi.Cmd.NAV_LOITER_TIME) and pos is not None:
            q = to_local(world, home, it.lat, it.lon, it.alt)
            t += float(np.linalg.norm(q - pos)) / speed
            knots_t.append(t), knots_p.append(q)
            pos = q
            if it.params[0] > 0:                  # hold time (waypoint) or loiter time
                t += it.params[0]
                knots_t.append(t), knots_p.append(q)
    if not knots_p:
        raise ValueError("the mission has no takeoff to start from")
    kt, kp = np.asarray(knots_t), np.asarray(knots_p)
    times = np.asarray(times, dtype=float)
    p = np.stack([np.interp(times, kt, kp[:, i]) for i in range(3)], axis=1)
    # Leg velocity: the slope of the segment each time falls in (0 before takeoff completes, after the end).
    seg = np.clip(np.searchsorted(kt, times, side="right") - 1, 0, max(len(kt) - 2, 0))
    v = np.zeros_like(p)
    if len(kt) > 1:
        span = np.maximum(kt[seg + 1] - kt[seg], 1e-9)
        v = (kp[seg + 1] - kp[seg]) / span[:, None]
        v[(times < kt[0]) | (times >= kt[-1])] = 0.0
    return Trajectory(times, p, v)


# --------------------------------------------------------------------------- offboard

@dataclass(frozen=True)
class SetpointStream:
    """Position + velocity feed-forward setpoints in the vehicle's local NED frame about home."""

    t: np.ndarray          # plan time, s
    p_ned: np.ndarray      # (N, 3) m
    v_ned: np.ndarray      # (N, 3) m/s
    home: GeoPoint
    fence: mi.Geofence = mi.Geofence()   # uploaded before the stream flies, like a mission's

    @property
    def rate_hz(self) -> float:
        return 1.0 / float(np.median(np.diff(self.t))) if len(self.t) > 1 else 0.0

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The setpoint for plan time t (held at the ends)."""
        p = np.array([np.interp(t, self.t, self.p_ned[:, i]) for i in range(3)])
        v = np.array([np.interp(t, self.t, self.v_ned[:, i]) for i in range(3)])
        if t >= self.t[-1]:
            v = np.zeros(3)
        return p, v


def offboard_stream(plan: Plan, world: World, rate_hz: float = 4.0) -> SetpointStream:
    """The plan sampled at ``rate_hz`` (>= 2 Hz). Between plan steps the double integrator is
    exact: p + v tau + u tau^2 / 2 with the step's acceleration (linear when u is absent)."""
    if rate_hz < 2.0:
        raise ValueError(f"offboard setpoints need at least 2 Hz, got {rate_hz}")
    tr = plan.trajectory
    ts = np.arange(0.0, tr.t[-1] + 1e-9, 1.0 / rate_hz)
    k = np.clip(np.searchsorted(tr.t, ts, side="right") - 1, 0, len(tr) - 2)
    tau = (ts - tr.t[k])[:, None]
    if tr.u is not None:
        p = tr.p[k] + tr.v[k] * tau + 0.5 * tr.u[k] * tau ** 2
        v = tr.v[k] + tr.u[k] * tau
    else:
        frac = tau / (tr.t[k + 1] - tr.t[k])[:, None]
        p = tr.p[k] + (tr.p[k + 1] - tr.p[k]) * frac
        v = tr.v[k] + (tr.v[k + 1] - tr.v[k]) * frac
    home = home_of(world)
    lat, lon, alt = world.frame.from_enu(p)
    p_ned = LocalFrame(home).to_ned(lat, lon, alt)
    # Velocity: the same rotation (ENU axes of the world vs home differ by < 1e-5 rad over km).
    v_ned = enu_to_ned(v)
    return SetpointStream(ts, p_ned, v_ned, home, geofence(world, tr))


# --------------------------------------------------------------------------- geofence

def geofence(world: World, trajectory: Trajectory | None = None) -> mi.Geofence:
    """An inclusion polygon for the workspace (or for each region of kind geofence) and an
    exclusion polygon for every obstacle and no-fly zone. PX4 fence polygons have no altitude
    band: a 3-D region the trajectory flies over or under is left out, and the fence says so."""
    frame = world.frame
    polys, notes = [], []

    def latlon(vertices) -> tuple[tuple[float, float], ...]:
        v = np.asarray(vertices, dtype=float)
        lat, lon, _ = frame.from_enu(np.column_stack([v, np.zeros(len(v))]))
        return tuple((float(a), float(b)) for a, b in zip(lat, lon))

    fences = world.of_kind("geofence")
    if fences:
        polys += [mi.FencePolygon(latlon(r.shape.vertices), True, r.name) for r in fences]
    else:
        (x0, y0, _), (x1, y1, _) = world.lo, world.hi
        polys.append(mi.FencePolygon(latlon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]), True, "workspace"))
    for r in world.of_kind("obstacle", "no_fly"):
        if trajectory is not None and not world.planar:
            over = r.shape.contains(trajectory.p, 2) & ~r.shape.contains(trajectory.p, 3)
            if over.any():
                notes.append(f"{r.name}: left out of the fence (the plan passes over or under it; "
                             "PX4 fence polygons have no altitude band)")
                continue
        polys.append(mi.FencePolygon(latlon(r.shape.vertices), False, r.name))
    return mi.Geofence(tuple(polys), (), tuple(notes))
