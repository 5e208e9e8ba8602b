"""PX4's multicopter waypoint following, as one model that the SITL flies and the compiler predicts.

From PX4-Autopilot (read for this module, not copied):
- src/lib/motion_planning/TrajectoryConstraints.hpp, ``computeStartXYSpeedFromWaypoints`` /
  ``computeXYSpeedFromWaypoints``: the speed allowed at a waypoint is the least of the speed of
  a tangent circle through the acceptance radius at a centripetal acceleration of
  MPC_XY_TRAJ_P * MPC_ACC_HOR (``computeMaxSpeedInWaypoint``), the speed from which the vehicle
  can still stop at the waypoint after it (``computeMaxSpeedFromDistance`` with the jerk
  MPC_JERK_AUTO), and the cruise speed;
- src/lib/motion_planning/PositionSmoothing.cpp / VelocitySmoothing.cpp: the setpoint moves
  along the legs with acceleration limited to MPC_ACC_HOR and jerk to MPC_JERK_AUTO;
- src/lib/mathlib/math/TrajMath.hpp: the two speed formulas below.

A ``Leg`` is one straight leg of that setpoint: a carrot whose acceleration ramps at most
``jerk`` per second toward +accel (to the cruise speed), 0 or -accel (to arrive with ``v_end``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

CREEP = 0.2      # m/s: the carrot never stalls short of its end when the braking estimate was conservative


class Setpoint(NamedTuple):
    """What the auto modes hand the position controller (ENU; None = not controlled)."""

    p: tuple | None = None
    v: tuple | None = None
    a: tuple | None = None
    yaw: float | None = None


@dataclass(frozen=True)
class Limits:
    """The PX4 parameters the waypoint follower reads, with the SITL's values (PX4's default
    where it differs is in sitl/README.md)."""

    cruise: float = 5.0        # MPC_XY_CRUISE, m/s
    vel_max: float = 12.0      # MPC_XY_VEL_MAX, m/s: a DO_CHANGE_SPEED above it is capped
    accel: float = 2.0         # MPC_ACC_HOR, m/s^2
    jerk: float = 4.0          # MPC_JERK_AUTO, m/s^3
    traj_p: float = 0.5        # MPC_XY_TRAJ_P: share of MPC_ACC_HOR used as centripetal acceleration
    acc_rad: float = 2.0       # NAV_ACC_RAD, m (a mission item's param 2 overrides it)
    v_up: float = 3.0          # MPC_Z_V_AUTO_UP
    v_down: float = 1.5        # MPC_Z_V_AUTO_DN
    tko_speed: float = 1.5     # MPC_TKO_SPEED
    land_speed: float = 0.7    # MPC_LAND_SPEED
    takeoff_alt: float = 2.5   # MIS_TAKEOFF_ALT, m above home

    @classmethod
    def from_params(cls, p) -> "Limits":
        """From a parameter table indexed by PX4 names (sitl.params.Params or a dict)."""
        return cls(p["MPC_XY_CRUISE"], p["MPC_XY_VEL_MAX"], p["MPC_ACC_HOR"], p["MPC_JERK_AUTO"], p["MPC_XY_TRAJ_P"],
                   p["NAV_ACC_RAD"], p["MPC_Z_V_AUTO_UP"], p["MPC_Z_V_AUTO_DN"], p["MPC_TKO_SPEED"],
                   p["MPC_LAND_SPEED"], p["MIS_TAKEOFF_ALT"])


def max_speed_from_distance(jerk: float, accel: float, distance: float, final_speed: float) -> float:
    """TrajMath computeMaxSpeedFromDistance: the largest speed from which a jerk-limited
    deceleration reaches ``final_speed`` within ``distance``."""
    b = 4.0 * accel * accel / jerk
    c = -2.0 * accel * max(distance, 0.0) - final_speed * final_speed
    return 0.5 * (-b + math.sqrt(b * b - 4.0 * c))


def max_speed_in_waypoint(alpha: float, accel: float, radius: float) -> float:
    """TrajMath computeMaxSpeedInWaypoint: the speed of the tangent circle joining two legs at
    the interior angle ``alpha`` (pi: straight on) through the acceptance radius."""
    return math.sqrt(accel * radius * math.tan(alpha / 2.0))


def speed_at_waypoint(start, target, nxt, cruise: float, lim: Limits, radius: float) -> float:
    """TrajectoryConstraints computeStartXYSpeedFromWaypoints for the waypoint ``target`` between
    ``start`` and ``nxt`` (PX4 looks one waypoint ahead and plans to stop at it)."""
    if nxt is None:
        return 0.0
    tn = math.hypot(nxt[0] - target[0], nxt[1] - target[1])
    ts = math.hypot(target[0] - start[0], target[1] - start[1])
    if tn <= 1e-3 or tn < radius or ts <= 1e-9:
        return 0.0
    dot = ((target[0] - start[0]) * (target[0] - nxt[0]) + (target[1] - start[1]) * (target[1] - nxt[1])) / (ts * tn)
    alpha = min(max(math.acos(max(-1.0, min(1.0, dot))), 0.0), math.pi - 1e-6)
    turn = max_speed_in_waypoint(alpha, lim.traj_p * lim.accel, radius)
    stop_next = max_speed_from_distance(lim.jerk, lim.accel, tn, 0.0)
    return min(turn, stop_next, cruise)


class Leg:
    def __init__(self, start, end, speed: float, accel: float, v_up: float, v_down: float,
                 v_start: float = 0.0, v_end: float = 0.0, yaw: float | None = None, jerk: float = 4.0):
        self.start = tuple(start)
        self.end = tuple(end)
        d = [e - s for s, e in zip(self.start, self.end)]
        self.length = math.sqrt(sum(c * c for c in d))
        self.dir = tuple(c / self.length for c in d) if self.length > 1e-9 else (0.0, 0.0, 0.0)
        vz = self.dir[2]
        cap = speed
        if vz > 1e-9:
            cap = min(cap, v_up / vz)
        elif vz < -1e-9:
            cap = min(cap, v_down / -vz)
        self.cruise = max(cap, 0.05)
        self.accel = accel
        self.jerk = jerk
        self.v_end = min(v_end, self.cruise)
        self.s = 0.0
        self.v = min(max(v_start, 0.0), self.cruise)
        self.a = 0.0
        self.yaw = yaw

    @property
    def done(self) -> bool:
        """Whether the carrot has reached the end of the leg."""
        return self.s >= self.length - 1e-9

    def _brake_distance(self) -> float:
        """Distance of the jerk-limited slow-down from v (accel a) to v_end: an S-curve whose
        time is dv/A + A/J (dv/A < A/J: 2 sqrt(dv/J)) at the mean of the two speeds, after the
        ramp of a positive a down to zero (VelocitySmoothing's time-optimal profile)."""
        A, J, a = self.accel, self.jerk, max(self.a, 0.0)
        ramp_t = a / J
        v0 = self.v + a * ramp_t / 2.0
        d0 = (self.v + a * ramp_t / 3.0) * ramp_t
        dv = max(v0 - self.v_end, 0.0)
        t = dv / A + A / J if dv >= A * A / J else 2.0 * math.sqrt(dv / J)
        return d0 + 0.5 * (v0 + self.v_end) * t

    def step(self, dt: float) -> Setpoint:
        """Advance the carrot by ``dt`` seconds along the speed profile; the setpoint there."""
        if self.done:
            self.s, self.v, self.a = self.length, self.v_end, 0.0
        else:
            A, J = self.accel, self.jerk
            floor = max(self.v_end, CREEP) if self.length - self.s > 1e-3 else self.v_end
            if self.a < 0 and self.v - self.a * self.a / (2.0 * J) + 2.0 * self.a * dt <= floor:
                target = 0.0                  # ease off the brake so as to meet the floor speed smoothly
            elif self.length - self.s <= self._brake_distance() and self.v > self.v_end:
                target = -A
            elif self.v + max(self.a, 0.0) ** 2 / (2.0 * J) < self.cruise:
                target = A
            else:
                target = 0.0 if self.v <= self.cruise else -A
            a = self.a + max(-J * dt, min(J * dt, target - self.a))
            v = self.v + a * dt
            if v < floor and a < 0:           # discretisation: hold the floor, keep easing off
                v = floor
            v = min(v, self.cruise)
            self.s += 0.5 * (self.v + v) * dt
            self.v, self.a = v, a
            if self.s >= self.length:
                self.s, self.v, self.a = self.length, self.v_end, 0.0
        d = self.dir
        return Setpoint(p=tuple(s + c * self.s for s, c in zip(self.start, d)),
                        v=tuple(c * self.v for c in d), a=tuple(c * self.a for c in d), yaw=self.yaw)

    def hold(self) -> Setpoint:
        """The setpoint that holds the end of the leg."""
        return Setpoint(p=self.end, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0), yaw=self.yaw)


# --------------------------------------------------------------------------- a mission, flown by the model

@dataclass(frozen=True)
class Step:
    """One mission item for the model, in the local ENU frame: 'takeoff' (p), 'speed' (value),
    'waypoint' (p, hold s, acceptance radius m), 'delay' (value s). Anything else ends the model."""

    kind: str
    p: tuple | None = None
    value: float = 0.0
    radius: float = 0.0


@dataclass(frozen=True)
class Timeline:
    """The setpoint the model flies, every ``dt`` of vehicle time from the mission start, and
    when it reached each waypoint (index into the steps -> seconds since the mission start)."""

    t: list
    p: list
    v: list
    reached: dict
    t0: float          # the mission start -> plan time 0: the climb passes the first altitude less START_ALT_TOL


START_ALT_TOL = 0.5    # m: the station counts the takeoff complete this close to the first point's altitude


def fly(steps: list[Step], ground_xy: tuple, ground_z: float, lim: Limits, dt: float = 0.01,
        until: float | None = None) -> Timeline:
    """The PX4 mission executor of sitl.commander on its setpoint alone (the vehicle is where
    its setpoint is): a climb from the ground to max(MIS_TAKEOFF_ALT, takeoff altitude) at
    MPC_TKO_SPEED, then each waypoint leg with PX4's speed at the waypoint, DO_CHANGE_SPEED,
    waypoint holds and NAV_DELAY. ``until``: stop this many seconds after plan time 0."""
    ts, ps, vs, reached = [], [], [], {}
    t, speed = 0.0, None
    first = steps[0].p if steps and steps[0].kind == "takeoff" else None
    if first is None:
        raise ValueError("a mission starts with its takeoff")
    alt = max(ground_z + lim.takeoff_alt, first[2])
    kw = dict(accel=lim.accel, v_up=lim.v_up, v_down=lim.v_down, jerk=lim.jerk)
    leg = Leg((ground_xy[0], ground_xy[1], ground_z), (ground_xy[0], ground_xy[1], alt), lim.tko_speed, **kw)
    t0 = None

    def run(leg) -> Setpoint:
        nonlocal t, t0
        sp = None
        while True:
            sp = leg.step(dt)
            t += dt
            ts.append(t)
            ps.append(sp.p)
            vs.append(sp.v)
            if t0 is None and sp.p[2] >= first[2] - START_ALT_TOL:
                t0 = t
            if leg.done or (until is not None and t0 is not None and t > t0 + until):
                return sp

    def wait(seconds: float, p) -> None:
        nonlocal t
        end = t + seconds
        while t < end - 1e-9 and not (until is not None and t0 is not None and t > t0 + until):
            t += dt
            ts.append(t)
            ps.append(p)
            vs.append((0.0, 0.0, 0.0))

    sp = run(leg)
    ref, v = sp.p, 0.0
    def cruise(s: float | None) -> float:
        return min(s if s else lim.cruise, lim.vel_max)

    for i, st in enumerate(steps[1:], start=1):
        if until is not None and t0 is not None and t > t0 + until:
            break
        if st.kind == "speed":
            if st.value > 0:
                speed = st.value
            continue
        if st.kind == "delay":
            wait(st.value, ref)
            v = 0.0
            continue
        if st.kind != "waypoint":
            break
        nxt, nxt_speed = None, speed
        for later in steps[i + 1:]:
            if later.kind == "speed":
                nxt_speed = later.value if later.value > 0 else nxt_speed
                continue
            nxt = later.p if later.kind == "waypoint" and st.value == 0 else None
            break
        v_end = min(speed_at_waypoint(ref, st.p, nxt, cruise(speed), lim, st.radius), cruise(nxt_speed))
        sp = run(Leg(ref, st.p, cruise(speed), **kw, v_start=v, v_end=v_end))
        ref = sp.p
        assert sp.v is not None                  # a leg always commands a velocity
        v = math.sqrt(sum(c * c for c in sp.v))
        reached[i] = t
        if v_end <= 0:                      # the executor's wait phase: the hold, one tick at least
            wait(max(st.value, dt), ref)
    return Timeline(ts, ps, vs, reached, t0 if t0 is not None else t)
