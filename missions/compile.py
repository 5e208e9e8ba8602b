"""Plan -> what a PX4 vehicle flies: a waypoint/time mission, an offboard setpoint stream, a geofence.

PX4 missions have no clock. The waypoint mission reproduces the plan's timing with one
DO_CHANGE_SPEED per leg and NAV_DELAY where the plan waits. Its waypoints are a subset of the
plan's samples (the keyframes): the reduction keeps adding samples until the path the mission
describes stays within ``tolerance`` of the plan at every step and keeps ``keep_margin`` of the
plan's STL robustness, checked with ``missions.robustness``.

Timing: ``predict`` flies the mission with missions.px4, the PX4 waypoint model the SITL flies
(jerk-limited setpoint, PX4's speed at each waypoint, the climb before plan time 0). ``retime``
sets each leg's DO_CHANGE_SPEED so that the model reaches every waypoint at the plan's time for
it (as far as the speed cap allows). No leg flies slower than ``min_speed``: the vehicle ends a
braking ~0.1 m off its setpoint (its attitude loop lags the jerk-limited deceleration), which at
0.2-0.3 m/s moved the time it passed a waypoint by 0.3-0.6 s; a slower leg flies at min_speed and
holds at its waypoint until the plan's time, and a sharp turn into such a leg becomes a stop (the
vehicle overshoots the setpoint's velocity step at the corner). ``deadline_margins`` says per
top-level subformula how late the vehicle may still run on the predicted path. A mission whose margin is short asks the
station for a time-robust plan (deadlines earlier: a strengthening of the STL). Missions whose
timing a waypoint mission cannot hold can be flown as an offboard stream (``offboard_stream``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import mission_items as mi, px4, stl
from .geodesy import GeoPoint, LocalFrame, enu_to_ned
from .robustness import evaluate, robustness
from .spec import Spec
from .trajectory import Plan, Trajectory
from .world import World


@dataclass(frozen=True)
class CompileOptions:
    tolerance: float = 1.0        # m: largest distance between mission path and plan at any step
    keep_margin: float = 0.8      # the mission path keeps this fraction of the plan's robustness
    acceptance_radius: float = 1.0    # m: the least; a turn the plan flies fast gets more (turn_radius)
    max_acceptance_radius: float = 5.0
    turn_dv: float = 1.5          # m/s: the largest velocity step of the setpoint at a fly-through waypoint
    hold_radius: float = 0.5      # m: a leg shorter than this is a wait (NAV_DELAY), not a move
    end: str = "land"             # "land" at the last point, "rtl", or "none" (hover there)
    keep: tuple[int, ...] = ()    # plan steps that must be waypoints (a refinement adds them)
    limits: px4.Limits = px4.Limits()   # the vehicle's PX4 parameters (the SITL's defaults)
    min_margin_s: float = 1.0     # s: a deadline margin below this asks for a time-robust plan
    min_speed: float = 1.0        # m/s: the slowest leg; a slower one is flown at this speed, then holds
    # (the vehicle ends a braking ~0.1 m off its setpoint, the attitude loop's lag: passed at v, a
    # waypoint's time is uncertain by 0.1 m / v, over 0.3 s below 0.33 m/s)

    def __post_init__(self):
        if self.end not in ("land", "rtl", "none"):
            raise ValueError(f"end must be land, rtl or none, got {self.end!r}")


@dataclass(frozen=True)
class Compiled:
    mission: mi.WaypointMission
    keyframes: tuple[int, ...]    # plan steps that became waypoints
    predicted: Trajectory         # the PX4 model's flight of the mission on the plan's time grid
    robustness: float             # of ``predicted``
    plan_robustness: float
    required: float               # the robustness the reduction had to keep
    deviation: float              # max |mission path - plan| over the steps (the mission's own clock), m
    slack_s: float | None = None  # the longest delay of the mission path that still satisfies the STL
    margins: tuple = ()           # (subformula text, s): how late the vehicle may run and still meet it
    arrivals: tuple = ()          # (item index, plan time, predicted time) per waypoint, s
    min_margin_s: float = 1.0

    @property
    def holds_margin(self) -> bool:
        """Whether the predicted flight keeps the robustness the compile options require."""
        return self.robustness >= self.required

    @property
    def short_margin(self) -> float | None:
        """The smallest deadline margin when it is below the required one (else None)."""
        m = min((s for _, s in self.margins), default=None)
        return m if m is not None and m < self.min_margin_s else None

    def to_dict(self) -> dict:
        """The compile result as plain JSON values (predictions, margins, arrivals, the mission's summary)."""
        return {"items": len(self.mission.items), "keyframes": list(self.keyframes),
                "robustness": self.robustness, "plan_robustness": self.plan_robustness,
                "required": self.required, "deviation_m": self.deviation, "timing_slack_s": self.slack_s,
                "deadline_margins_s": [{"subformula": f, "margin_s": m} for f, m in self.margins],
                "arrivals": [{"item": i, "plan_t": round(a, 3), "predicted_t": round(b, 3)}
                             for i, a, b in self.arrivals],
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
    """A geodetic point with its altitude relative to ``home`` in the world's local ENU frame."""
    return world.frame.to_enu(lat, lon, np.asarray(rel_alt, dtype=float) + home.alt)


def item_local(world: World, home: GeoPoint, it: mi.MissionItem) -> np.ndarray:
    """A positional item's place in the local ENU frame (altitude relative to home or AMSL)."""
    return to_local(world, home, it.lat, it.lon, mi.alt_above_home(it, home))


# --------------------------------------------------------------------------- waypoint mission

def compile_plan(plan: Plan, spec: Spec, options: CompileOptions = CompileOptions()) -> Compiled:
    """The plan as a PX4 waypoint mission: the fewest keyframes whose flight keeps the plan's robustness
    margin and path tolerance, legs re-timed on the PX4 model, with the geofence and the predicted flight."""
    world = spec.world
    traj = plan.trajectory
    home = home_of(world)
    fence = geofence(world, traj)
    rho_plan = robustness(spec, traj)
    required = options.keep_margin * rho_plan if rho_plan > 0 else rho_plan
    keep = {0, len(traj) - 1} | {k for k in options.keep if 0 <= k < len(traj)}
    cap = min(options.limits.vel_max, world.vehicle.v_max)
    while True:
        mission = _mission(traj, sorted(keep), world, home, fence, options)
        path = schedule(mission, world, traj.t)
        dev = np.linalg.norm(path.p - traj.p, axis=1)
        rho = robustness(spec, path)
        if (rho >= required and dev.max() <= options.tolerance) or len(keep) == len(traj):
            # the geometry holds; now the clock: legs re-timed on the PX4 model, judged on it
            mission = retime(mission, world, options.limits, cap, options.min_speed)
            pred = predict(mission, world, traj.t, options.limits)
            return Compiled(mission, tuple(sorted(keep)), pred, robustness(spec, pred), rho_plan, required,
                            float(dev.max()), timing_slack(spec, pred),
                            deadline_margins(spec, pred), tuple(arrivals(mission, world, options.limits)),
                            options.min_margin_s)
        k = _where_it_fails(spec, traj, path, keep, required) if rho < required else None
        if k is None:
            k = int(np.argmax(np.where(np.isin(np.arange(len(traj)), list(keep)), -1.0, dev)))
        keep.add(k)


def deadline_margins(spec: Spec, traj: Trajectory) -> tuple[tuple[str, float], ...]:
    """Per top-level conjunct: how late (s) the vehicle may run along ``traj`` and still meet it
    (``timing_slack`` of that conjunct alone)."""
    f = spec.formula
    parts = f.children if isinstance(f, stl.And) else (f,)
    return tuple((stl.to_dataset(c), timing_slack(Spec(c, spec.world, stl.to_dataset(c), spec.horizon), traj))
                 for c in parts)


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
    pos, top = p0, 0.0
    for ka, kb in zip(keys, keys[1:]):
        d = float(np.linalg.norm(traj.p[kb] - pos))
        dur = float(traj.t[kb] - traj.t[ka])
        if d <= o.hold_radius:
            items.append(mi.delay(dur, t=float(traj.t[kb])))
            continue
        v = max(d / dur, o.min_speed)
        hold = dur - d / v if d / dur < o.min_speed else 0.0    # a slow leg: flown at min_speed, then a hold
        items.append(mi.change_speed(v))         # one per leg: retime() sets each leg's own
        later = [k for k in keys if k > kb]
        nxt = traj.p[later[0]] if later else None
        items.append(mi.waypoint(*to_global(world, home, traj.p[kb]), hold=hold, t=float(traj.t[kb]),
                                 acceptance=turn_radius(pos, traj.p[kb], nxt, float(np.linalg.norm(traj.v[kb])), o)))
        pos, top = traj.p[kb], max(top, v)
    lat, lon, _ = to_global(world, home, pos)
    if o.end == "land":
        items.append(mi.land(lat, lon))
    elif o.end == "rtl":
        items.append(mi.return_to_launch())
    cruise = top if top > 0 else world.vehicle.v_max
    return mi.WaypointMission(tuple(items), home, fence, (), cruise_speed=cruise, hover_speed=cruise)


def schedule(mission: mi.WaypointMission, world: World, times: np.ndarray) -> Trajectory:
    """The mission's own clock: straight legs at the commanded speeds from plan time 0, waits
    for NAV_DELAY, holds and loiter times; no acceleration. Before ``retime`` each waypoint is
    reached at its plan time on it: the geometry that the keyframe reduction checks."""
    home = _home(mission)
    knots_t: list[float] = []
    knots_p: list[np.ndarray] = []
    t, pos, speed = 0.0, None, mission.cruise_speed
    for it in mission.items:
        if it.command == mi.Cmd.NAV_TAKEOFF:
            pos = item_local(world, home, it)
            knots_t.append(t)
            knots_p.append(pos)
        elif it.command == mi.Cmd.DO_CHANGE_SPEED and it.params[1] > 0:
            speed = it.params[1]
        elif it.command == mi.Cmd.NAV_DELAY and pos is not None:
            t += it.params[0]
            knots_t.append(t)
            knots_p.append(pos)
        elif it.command in (mi.Cmd.NAV_WAYPOINT, mi.Cmd.NAV_LOITER_TIME) and pos is not None:
            q = item_local(world, home, it)
            t += float(np.linalg.norm(q - pos)) / speed
            knots_t.append(t)
            knots_p.append(q)
            pos = q
            if it.params[0] > 0:                  # hold time (waypoint) or loiter time
                t += it.params[0]
                knots_t.append(t)
                knots_p.append(q)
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


def _home(mission: mi.WaypointMission) -> GeoPoint:
    """The home a mission's relative altitudes refer to; predicting a flight needs one."""
    if mission.home is None:
        raise ValueError("the mission has no home position to fly from")
    return mission.home


def _steps(mission: mi.WaypointMission, world: World) -> list[px4.Step]:
    home, out = _home(mission), []
    for it in mission.items:
        if it.command == mi.Cmd.NAV_TAKEOFF:
            out.append(px4.Step("takeoff", tuple(item_local(world, home, it))))
        elif it.command == mi.Cmd.DO_CHANGE_SPEED:
            out.append(px4.Step("speed", value=float(it.params[1])))
        elif it.command == mi.Cmd.NAV_DELAY:
            out.append(px4.Step("delay", value=float(it.params[0])))
        elif it.command == mi.Cmd.NAV_WAYPOINT:
            out.append(px4.Step("waypoint", tuple(item_local(world, home, it)),
                                float(it.params[0]), float(it.params[1])))
        else:
            out.append(px4.Step(it.name))
    return out


def _fly(mission: mi.WaypointMission, world: World, limits: px4.Limits, until: float | None = None) -> px4.Timeline:
    g = home_of(world)
    ground = world.frame.to_enu(g.lat, g.lon, g.alt)
    return px4.fly(_steps(mission, world), (float(ground[0]), float(ground[1])), float(ground[2]), limits,
                   until=until)


def turn_radius(prev, at, nxt, speed: float, o: CompileOptions) -> float:
    """The acceptance radius at which PX4's speed at this waypoint (missions.px4.speed_at_waypoint:
    a tangent circle through the radius at MPC_XY_TRAJ_P * MPC_ACC_HOR) is the plan's speed there,
    within [acceptance_radius, max_acceptance_radius] and half of either leg."""
    if nxt is None:
        return o.acceptance_radius
    a, b = np.subtract(at, prev)[:2], np.subtract(at, nxt)[:2]
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na < 1e-6 or nb < 1e-6:
        return o.acceptance_radius
    alpha = float(np.arccos(np.clip(a @ b / (na * nb), -1.0, 1.0)))
    lim = o.limits
    # the setpoint turns at the waypoint at once: a velocity step of 2 v sin(turn / 2) that the
    # vehicle takes out with overshoot; it stays below turn_dv
    turn = np.pi - alpha
    if turn > 1e-6:
        speed = min(speed, o.turn_dv / (2.0 * np.sin(turn / 2.0)))
    need = 1.1 * speed * speed / (lim.traj_p * lim.accel * max(np.tan(min(alpha, np.pi - 1e-6) / 2.0), 1e-9))
    cap = max(o.acceptance_radius, min(o.max_acceptance_radius, 0.5 * na, 0.5 * nb))
    return float(np.clip(need, o.acceptance_radius, cap))


def predict(mission: mi.WaypointMission, world: World, times: np.ndarray,
            limits: px4.Limits = px4.Limits()) -> Trajectory:
    """The path the vehicle flies, by the PX4 model of missions.px4 (the SITL's executor on its
    setpoint), sampled at ``times`` of plan time (0 = the climb reaches the first point's
    altitude less 0.5 m, when the station starts the plan's clock)."""
    times = np.asarray(times, dtype=float)
    tl = _fly(mission, world, limits, until=float(times[-1]) + 1.0 if len(times) else None)
    t = np.asarray(tl.t) - tl.t0
    p, v = np.asarray(tl.p, float), np.asarray(tl.v, float)
    return Trajectory(times, np.stack([np.interp(times, t, p[:, i]) for i in range(3)], axis=1),
                      np.stack([np.interp(times, t, v[:, i]) for i in range(3)], axis=1))


def model_track(mission: mi.WaypointMission, world: World, limits: px4.Limits = px4.Limits()):
    """The PX4 model's setpoint every 10 ms: (plan times, positions (N, 3) ENU)."""
    tl = _fly(mission, world, limits)
    return np.asarray(tl.t) - tl.t0, np.asarray(tl.p, float)


def arrivals(mission: mi.WaypointMission, world: World, limits: px4.Limits = px4.Limits()):
    """(item index, plan time, predicted plan time) of every waypoint with a plan time."""
    tl = _fly(mission, world, limits)
    return [(i, float(mission.items[i].t), tl.reached[i] - tl.t0) for i in sorted(tl.reached)
            if mission.items[i].t is not None]


def retime(mission: mi.WaypointMission, world: World, limits: px4.Limits = px4.Limits(),
           cap: float | None = None, floor: float = 1.0, rounds: int = 12, tol: float = 0.02) -> mi.WaypointMission:
    """Each leg's DO_CHANGE_SPEED set so that the PX4 model reaches each waypoint at its plan
    time: a leg that ran long (acceleration, a slow corner, the climb before it) is commanded
    faster, one that ran short slower, leg by leg in a few rounds; speeds stay in [floor, cap].
    A leg still early at ``floor`` holds at its waypoint (param1) until the plan time."""
    cap = cap if cap is not None else limits.vel_max
    items = list(mission.items)
    legs = [(i - 1, i, it.t) for i, it in enumerate(items) if it.command == mi.Cmd.NAV_WAYPOINT and i > 0
            and items[i - 1].command == mi.Cmd.DO_CHANGE_SPEED and it.t is not None]
    if not legs:
        return mission
    for _ in range(rounds):
        tl = _fly(mission.with_items(items), world, limits)
        worst, prev = 0.0, 0.0
        for s_idx, w_idx, plan_t in legs:
            if w_idx not in tl.reached:
                break
            got, hold = tl.reached[w_idx] - tl.t0, items[w_idx].params[0]
            want, took = plan_t - prev, got - prev        # from where this leg really began
            worst = max(worst, abs(got + hold - plan_t))
            speed = items[s_idx].params[1]
            if took > 1e-3:
                # duration ~ 1/speed on the cruise part; damped, as the ends do not scale
                new = cap if want <= 0.05 * took else speed * (took / want) ** 0.8
                speed = float(np.clip(new, floor, cap))
                items[s_idx] = mi.change_speed(speed)
            wait = plan_t - got if speed <= floor + 1e-9 else 0.0
            # a hold makes the waypoint a stop: begun only for a quarter second or more (no flip-flop)
            items[w_idx] = _with_hold(items[w_idx], wait if wait > (0.0 if hold > 0 else MIN_HOLD_S) else 0.0)
            if items[w_idx].params[0] > 0 and _sharp_turn(items, s_idx - 1, w_idx, world, _home(mission)):
                # the hold has time to spare: the leg starts from rest, not out of a turn that the
                # vehicle overshoots by ~0.3 s of the setpoint's velocity step and is still catching up on
                items[s_idx - 1] = _with_hold(items[s_idx - 1], MIN_HOLD_S)
            prev = got + hold                             # when the vehicle left this waypoint
        if worst <= tol:
            break
    return mission.with_items(items)


MIN_HOLD_S = 0.25
SHARP_TURN = np.pi / 2     # rad: a turn sharper than this steps the setpoint's velocity by over 1.4 v


def _sharp_turn(items, at: int, to: int, world: World, home: GeoPoint) -> bool:
    """Whether fly-through waypoint ``at`` turns sharply into the leg to ``to``."""
    it = items[at]
    if it.command != mi.Cmd.NAV_WAYPOINT or it.params[0] > 0:
        return False
    before = next((x for x in reversed(items[:at]) if x.command in (mi.Cmd.NAV_WAYPOINT, mi.Cmd.NAV_TAKEOFF)), None)
    if before is None:
        return False
    a, b, c = (item_local(world, home, x)[:2] for x in (before, it, items[to]))
    u, w = b - a, c - b
    nu, nw = float(np.linalg.norm(u)), float(np.linalg.norm(w))
    return nu > 1e-6 and nw > 1e-6 and float(np.arccos(np.clip(u @ w / (nu * nw), -1.0, 1.0))) > SHARP_TURN


def _with_hold(it: mi.MissionItem, seconds: float) -> mi.MissionItem:
    return replace(it, params=(float(seconds), *it.params[1:]))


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
        """The stream's setpoint rate (from the median spacing of its times; 0 for a single setpoint)."""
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
