"""Flight modes with PX4's names and semantics, the mission executor and the failsafes.

One ``tick`` per control step turns the vehicle's state into a controller setpoint (or idle
motors). Everything is in the local ENU frame; the ground is at z = ground.
Events (mission progress, status texts) are queued for the MAVLink endpoint in ``events``.
"""
from __future__ import annotations

import math
from collections import deque

from skyspec.missions.px4 import Leg, Limits, speed_at_waypoint

from .controller import Setpoint
from .geofence import Geofence
from .mission import (
    DO_CHANGE_SPEED,
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_TIME,
    NAV_RETURN_TO_LAUNCH,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    Item,
)
from .params import Params

MODES = ("HOLD", "TAKEOFF", "MISSION", "RTL", "LAND", "OFFBOARD")


class Commander:
    def __init__(self, home, params: Params, ground: float = 0.0):
        self.home = tuple(home)          # ENU, on the ground
        self.ground = ground
        self.params = params
        self.mode = "HOLD"
        self.armed = False
        self.landed = True
        self.mission: list[Item] = []
        self.current = 0                 # mission item being flown
        self.mission_done = False
        self.mission_done_at: float | None = None    # simulated time the last item completed
        self.fence = Geofence()
        self.rally: list[tuple[float, float, float]] = []
        self.events: deque = deque()
        self.offboard_sp: Setpoint | None = None
        self.offboard_time = -math.inf   # link clock of the last offboard setpoint
        self.t = 0.0
        self._legs: deque[Leg] = deque()
        self._hold_sp: Setpoint | None = None
        self._phase = ""                 # sub-state of RTL/LAND/mission items
        self._timer = 0.0
        self._ground_since = None
        self._idle_since = 0.0
        self._fence_breached = False
        self._speed = None               # DO_CHANGE_SPEED override of the cruise speed
        self._last_sp: Setpoint | None = None
        self._bat_level = 0
        self._link_failsafe = False
        self._disarm_at = math.inf
        self._takeoff_alt = ground + params["MIS_TAKEOFF_ALT"]
        self.t_link = 0.0                # link clock (wall time with a GCS), set by the vehicle

    @property
    def landing(self) -> bool:
        """Descending to touch down (LAND, or the last phase of RTL or a mission landing)."""
        return not self.landed and (self.mode == "LAND" or self._phase == "landing")

    # ------------------------------------------------------------------ commands (return None or a reason)
    def arm(self, state, gps_ok: bool = True, battery: float = 1.0) -> str | None:
        """PX4's pre-arm checks that apply here: on the ground, a position fix, battery above low,
        inside the geofence."""
        if self.armed:
            return None
        if not state.on_ground:
            return "not on the ground"
        if not gps_ok:
            return "no position fix"
        if battery < self.params["BAT_LOW_THR"]:
            return "battery low"
        if not self.fence.empty and self.fence.breached(state.p[0], state.p[1]):
            return "outside the geofence"
        self.armed, self.landed = True, True
        self._idle_since = self.t_link
        self.text(6, "Armed")
        return None

    def disarm(self, force: bool = False) -> str | None:
        if self.armed and not self.landed and not force:
            return "in the air"
        self.armed = False
        self.landed = True
        self.text(6, "Disarmed")
        return None

    def set_mode(self, mode: str, state) -> str | None:
        if mode not in MODES:
            return f"unknown mode {mode}"
        if mode == "OFFBOARD" and (self.offboard_sp is None
                                   or self.t_link - self.offboard_time > self.params["COM_OF_LOSS_T"]):
            return "no recent offboard setpoint"      # PX4: the stream must be running before the switch
        if mode == "MISSION" and not self.mission:
            return "no mission"
        if mode == "MISSION" and self.mission_done and self.landed:
            self.set_current(0)              # a finished mission flown again from the ground restarts
        if mode == "TAKEOFF":
            return self.takeoff(state)
        self._enter(mode, state)
        return None

    def takeoff(self, state, altitude: float | None = None) -> str | None:
        if not self.armed:
            return "not armed"
        if not self.landed:
            return "already flying"
        if altitude is not None:
            self._takeoff_alt = altitude
        else:
            self._takeoff_alt = self.ground + self.params["MIS_TAKEOFF_ALT"]
        self._enter("TAKEOFF", state, keep_alt=True)
        return None

    def reposition(self, state, target, speed: float | None = None) -> None:
        """PX4's DO_REPOSITION: fly to ``target`` (ENU) and hold there, in HOLD."""
        self._enter("HOLD", state)
        start = self._ref(state)
        self._legs.append(Leg(start, target, speed or self._cruise(), **self._limits(), v_start=self._legs_speed()))
        self._hold_sp = self._legs[0].hold()

    def set_speed(self, speed: float) -> None:
        """DO_CHANGE_SPEED: the cruise speed for the legs that follow."""
        self._speed = speed

    def set_offboard(self, sp: Setpoint, link_time: float) -> None:
        self.offboard_sp, self.offboard_time = sp, link_time

    def set_mission(self, items: list[Item]) -> None:
        self.mission = list(items)
        self.current = 0
        self.mission_done = False
        self.events.append(("current", 0))
        if self.mode == "MISSION":
            self._phase = ""

    def set_current(self, seq: int) -> bool:
        if not 0 <= seq < max(len(self.mission), 1):
            return False
        self.current, self.mission_done, self._phase = seq, False, ""
        self.events.append(("current", seq))
        return True

    def text(self, severity: int, msg: str) -> None:
        self.events.append(("text", severity, msg))

    # ------------------------------------------------------------------ per-step
    def tick(self, s, dt: float, link_lost: bool, gps_ok: bool, battery: float) -> Setpoint | None:
        """Setpoint for the controller, or None for motors off/idle on the ground."""
        self.t = s.t
        if not self.armed:
            return None
        self._failsafes(s, link_lost, gps_ok, battery)
        sp = getattr(self, "_tick_" + self.mode.lower())(s, dt)
        self._update_landed(s, sp)
        if not self.armed:
            return None
        self._last_sp = sp
        return sp

    def _update_landed(self, s, sp) -> None:
        p = self.params
        if self.landed:
            # take-off detected once the gear has left the ground under a climbing setpoint
            if sp is not None and s.p[2] > self.ground + 0.3:
                self.landed = False
                self._ground_since = None
            elif sp is None or (sp.p is not None and sp.p[2] <= self.ground + 0.1):
                # on the ground and not asked to climb: auto-disarm after COM_DISARM_PRFLT, counted on
                # the link clock because it waits for the operator (wall time when a GCS is connected)
                if p["COM_DISARM_PRFLT"] > 0 and self.t_link - self._idle_since > p["COM_DISARM_PRFLT"]:
                    self.disarm()
            return
        if s.on_ground and abs(s.v[2]) < 0.15 and self._descending(sp):
            if self._ground_since is None:
                self._ground_since = self.t
            elif self.t - self._ground_since > 0.5:
                self.landed = True
                self.text(6, "Landing detected")
                if self.mode in ("LAND", "RTL") or (self.mode == "MISSION" and self._phase == "landing"):
                    self._after_landing()
        else:
            self._ground_since = None

    def _descending(self, sp) -> bool:
        return sp is None or (sp.p is not None and sp.p[2] < self.ground + 0.05)

    def _after_landing(self) -> None:
        if self.mode == "MISSION" and self.current < len(self.mission):
            self._reached(self.current)
            self.current = len(self.mission)
            self.mission_done, self.mission_done_at = True, self.t
        self._idle_since = self.t_link
        if self.params["COM_DISARM_LAND"] >= 0:
            self._disarm_at = self.t + self.params["COM_DISARM_LAND"]
        else:
            self._disarm_at = math.inf

    # ------------------------------------------------------------------ failsafes
    def _failsafes(self, s, link_lost: bool, gps_ok: bool, battery: float) -> None:
        p = self.params
        if self.landed:
            return
        if link_lost and self.mode not in ("RTL", "LAND"):
            act = int(p["NAV_DLL_ACT"])
            if act and not self._link_failsafe:
                self._link_failsafe = True
                self.text(3, "Failsafe: no connection to ground control station")
                self._enter({1: "HOLD", 2: "RTL", 3: "LAND"}[act], s)
        if not link_lost:
            self._link_failsafe = False
        if self.mode == "OFFBOARD" and self.t_link - self.offboard_time > p["COM_OF_LOSS_T"]:
            self.text(3, "Failsafe: offboard setpoints lost, holding")
            self._enter("HOLD", s)
        if not gps_ok and self.mode not in ("LAND",):
            self.text(2, "Failsafe: position estimate lost, landing")
            self._enter("LAND", s)
        level = 3 if battery < p["BAT_EMERGEN_THR"] else 2 if battery < p["BAT_CRIT_THR"] else \
            1 if battery < p["BAT_LOW_THR"] else 0
        if level > self._bat_level:
            self._bat_level = level
            if level == 1:
                self.text(4, "Low battery")
            elif level == 2 and self.mode not in ("RTL", "LAND"):
                self.text(2, "Critical battery, returning")
                self._enter("RTL", s)
            elif level == 3 and self.mode != "LAND":
                self.text(1, "Emergency battery, landing")
                self._enter("LAND", s)
        breached = not self.fence.empty and (
            self.fence.breached(s.p[0], s.p[1])
            or (p["GF_MAX_VER_DIST"] > 0 and s.p[2] - self.ground > p["GF_MAX_VER_DIST"]))
        if breached and not self._fence_breached:
            act = int(p["GF_ACTION"])
            if act:
                self.text(2, "Geofence breached")
            if act == 2 and self.mode not in ("HOLD", "RTL", "LAND"):
                self._enter("HOLD", s)
            elif act == 3 and self.mode not in ("RTL", "LAND"):
                self._enter("RTL", s)
            elif act == 4:
                self.disarm(force=True)
            elif act == 5 and self.mode != "LAND":
                self._enter("LAND", s)
        self._fence_breached = breached

    # ------------------------------------------------------------------ modes
    def _enter(self, mode: str, s, keep_alt: bool = False) -> None:
        if mode != self.mode:
            self.text(6, f"Mode {mode}")
        self.mode = mode
        self._legs.clear()
        self._phase = ""
        self._hold_sp = None
        if mode == "TAKEOFF" and not keep_alt:
            self._takeoff_alt = self.ground + self.params["MIS_TAKEOFF_ALT"]

    def _limits(self):
        p = self.params
        return dict(accel=p["MPC_ACC_HOR"], v_up=p["MPC_Z_V_AUTO_UP"], v_down=p["MPC_Z_V_AUTO_DN"],
                    jerk=p["MPC_JERK_AUTO"])

    def _cruise(self) -> float:
        """MPC_XY_CRUISE, or the DO_CHANGE_SPEED override; PX4 caps either at MPC_XY_VEL_MAX."""
        return min(self._speed if self._speed else self.params["MPC_XY_CRUISE"], self.params["MPC_XY_VEL_MAX"])

    def _ref(self, s):
        """Where new legs start: the last reference while flying (continuity), else the vehicle."""
        if self._last_sp is not None and self._last_sp.p is not None and not self.landed:
            return self._last_sp.p
        return s.p

    def _stop_point(self, s):
        """PX4 HOLD: brake to a stop and hold where the vehicle comes to rest."""
        a = self.params["MPC_ACC_HOR"]
        vh = math.hypot(s.v[0], s.v[1])
        d = vh / (2 * a) if vh > 0 else 0.0
        return (s.p[0] + s.v[0] * d, s.p[1] + s.v[1] * d, s.p[2])

    def _follow(self, dt: float) -> Setpoint:
        leg = self._legs[0]
        sp = leg.step(dt)
        if leg.done and len(self._legs) > 1:
            self._legs.popleft()
        return sp

    def _tick_hold(self, s, dt):
        if self.landed:
            return None
        if self._hold_sp is None:
            stop = self._stop_point(s)
            self._legs.append(Leg(s.p, stop, max(math.hypot(s.v[0], s.v[1]), 0.1), **self._limits(),
                                  v_start=math.hypot(s.v[0], s.v[1])))
            self._hold_sp = Setpoint(p=stop, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0))
        return self._follow(dt) if self._legs else self._hold_sp

    def _tick_takeoff(self, s, dt):
        if not self._legs:
            start = (s.p[0], s.p[1], s.p[2])
            self._legs.append(Leg(start, (s.p[0], s.p[1], self._takeoff_alt), self.params["MPC_TKO_SPEED"],
                                  **self._limits()))
        sp = self._follow(dt)
        if self._legs[0].done and abs(s.p[2] - self._takeoff_alt) < 0.3:
            self._enter("HOLD", s)        # PX4: takeoff finishes in HOLD (auto loiter)
            self._hold_sp = self._legs[0].hold() if self._legs else sp
        return sp

    def _tick_land(self, s, dt):
        if self.landed:
            return self._landed_tick()
        if not self._legs:
            self._land_legs(s.p)
        return self._follow(dt)

    def _land_legs(self, start) -> None:
        p = self.params
        x, y, z = start
        slow = self.ground + 5.0
        if z > slow + 0.1:
            self._legs.append(Leg((x, y, z), (x, y, slow), p["MPC_Z_V_AUTO_DN"], **self._limits(),
                                  v_end=p["MPC_LAND_SPEED"]))
            z = slow
        lim = dict(self._limits(), v_down=p["MPC_LAND_SPEED"])
        self._legs.append(Leg((x, y, z), (x, y, self.ground - 1.0), p["MPC_LAND_SPEED"], **lim,
                              v_start=p["MPC_LAND_SPEED"] if self._legs else 0.0, v_end=p["MPC_LAND_SPEED"]))

    def _landed_tick(self):
        if self.t >= self._disarm_at:
            self._disarm_at = math.inf
            self.disarm()
        return None

    def _tick_rtl(self, s, dt):
        if self.landed:
            return self._landed_tick()
        if not self._legs:
            p = self.params
            ref = s.p
            alt = max(ref[2], self.ground + p["RTL_RETURN_ALT"])
            hx, hy = self.rally_or_home(ref)
            far = math.hypot(hx - ref[0], hy - ref[1]) > p["NAV_ACC_RAD"]
            pts = [ref]
            if far:
                pts += [(ref[0], ref[1], alt), (hx, hy, alt)]
            descend = self.ground + p["RTL_DESCEND_ALT"]
            if pts[-1][2] > descend:
                pts.append((hx, hy, descend))
            for a, b in zip(pts, pts[1:]):
                if math.dist(a, b) > 0.01:
                    self._legs.append(Leg(a, b, self._cruise(), **self._limits()))
            self._phase = "return"
            if not self._legs:               # already above home and low: land here
                self._land_legs(ref)
                self._phase = "landing"
        return self._return_then_land(dt)

    def _return_then_land(self, dt):
        """Follow the return legs; once they are flown, descend and land where they end."""
        if self._phase == "return" and self._legs[-1].done:
            end = self._legs[-1].end
            self._legs.clear()
            self._land_legs(end)
            self._phase = "landing"
        return self._follow(dt)

    def rally_or_home(self, p):
        """RTL destination: the closest of home and the rally points (horizontal)."""
        best = self.home
        for r in self.rally:
            if math.hypot(r[0] - p[0], r[1] - p[1]) < math.hypot(best[0] - p[0], best[1] - p[1]):
                best = r
        return best[0], best[1]

    def _tick_offboard(self, s, dt):
        sp = self.offboard_sp
        if self.landed and (sp is None or sp.p is None or sp.p[2] <= self.ground + 0.3):
            if sp is not None and sp.v is not None and sp.p is None and sp.v[2] > 0.1:
                return sp
            return None
        return sp

    # ------------------------------------------------------------------ mission
    def _reached(self, seq: int) -> None:
        self.events.append(("reached", seq))

    def _advance(self) -> None:
        self._reached(self.current)
        self.current += 1
        self._phase = ""
        if self.current >= len(self.mission):
            self.mission_done, self.mission_done_at = True, self.t
            self.text(6, "Mission finished")
        else:
            self.events.append(("current", self.current))

    def _next_nav(self, after: int) -> Item | None:
        for it in self.mission[after + 1:]:
            if it.command == NAV_WAYPOINT:
                return it
            if it.command != DO_CHANGE_SPEED:
                return None
        return None

    def _next_cruise(self, after: int) -> float:
        """The cruise speed of the leg after item ``after``: the last DO_CHANGE_SPEED before the
        next waypoint, or the current one."""
        speed = self._speed
        for it in self.mission[after + 1:]:
            if it.command != DO_CHANGE_SPEED:
                break
            if it.params[1] > 0:
                speed = it.params[1]
        return min(speed if speed else self.params["MPC_XY_CRUISE"], self.params["MPC_XY_VEL_MAX"])

    def _target(self, it: Item, ref):
        return (ref[0] if it.x is None else it.x, ref[1] if it.y is None else it.y,
                ref[2] if it.z is None else it.z)

    def _tick_mission(self, s, dt):
        p = self.params
        if self.landed and self.mission_done:
            return self._landed_tick()
        for _ in range(len(self.mission) + 1):     # instantaneous items (speed changes) in one tick
            if self.mission_done or self.current >= len(self.mission):
                self.mission_done = True
                if self._hold_sp is None:
                    self._legs.clear()
                    self._hold_sp = Setpoint(p=self._ref(s), v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0))
                return self._hold_sp if not self.landed else None
            it = self.mission[self.current]
            if it.command == DO_CHANGE_SPEED:
                if it.params[1] > 0:
                    self.set_speed(it.params[1])
                self._advance()
                continue
            break
        if self._phase == "":
            self._hold_sp = None
            self._start_item(it, s)
        if self._phase == "climb":                    # PX4: a mission started on the ground climbs first
            sp = self._follow(dt)
            if self._legs[0].done and s.p[2] > self._legs[0].end[2] - 0.5:
                self._legs.clear()
                self._phase = ""
                if it.command == NAV_TAKEOFF:
                    self._advance()
            return sp
        if self._phase == "fly":
            sp = self._follow(dt)
            leg = self._legs[-1]
            if leg.done:
                if leg.v_end > 0:                     # fly-through: passed at speed
                    self._advance()
                elif math.dist(s.p[:2], leg.end[:2]) <= it.acceptance_radius(p["NAV_ACC_RAD"]) \
                        and abs(s.p[2] - leg.end[2]) < p["NAV_MC_ALT_RAD"]:
                    self._phase, self._timer = "wait", self.t + it.hold_time()
                    self._hold_sp = leg.hold()
            return sp
        if self._phase == "wait":
            if self.t >= self._timer:
                self._advance()
            return self._hold_sp
        if self._phase in ("return", "landing"):
            return self._return_then_land(dt)
        return self._hold_sp

    def _start_item(self, it: Item, s) -> None:
        p = self.params
        ref = self._ref(s)
        lim = self._limits()
        self._legs.clear()
        if self.landed:
            alt = self.ground + p["MIS_TAKEOFF_ALT"]
            if it.z is not None and it.command in (NAV_TAKEOFF, NAV_WAYPOINT, NAV_LOITER_TIME):
                alt = max(alt, it.z)
            self._legs.append(Leg(s.p, (s.p[0], s.p[1], alt), p["MPC_TKO_SPEED"], **lim))
            self._phase = "climb"
            return
        if it.command == NAV_TAKEOFF:
            tgt = (ref[0], ref[1], it.z)
            if tgt[2] <= ref[2] + 0.5:
                self._phase = "wait"
                self._timer = self.t
                self._hold_sp = Setpoint(p=ref, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0))
                return
            self._legs.append(Leg(ref, tgt, p["MPC_TKO_SPEED"], **lim))
            self._phase = "climb"
        elif it.command in (NAV_WAYPOINT, NAV_LOITER_TIME):
            tgt = self._target(it, ref)
            v_end = 0.0
            nxt = self._next_nav(self.current)
            if it.command == NAV_WAYPOINT and it.hold_time() == 0 and nxt is not None and it.params[0] == 0:
                # PX4's speed at a waypoint (missions.px4.speed_at_waypoint), and no faster than
                # the speed the next leg was commanded (a DO_CHANGE_SPEED between the two)
                v_end = min(speed_at_waypoint(ref, tgt, self._target(nxt, tgt), self._cruise(),
                                              Limits.from_params(p), it.acceptance_radius(p["NAV_ACC_RAD"])),
                            self._next_cruise(self.current))
            v0 = self._legs_speed()
            self._legs.append(Leg(ref, tgt, self._cruise(), **lim, v_start=v0, v_end=v_end,
                                  yaw=math.radians(it.params[3]) if it.params[3] == it.params[3] and
                                  it.command == NAV_WAYPOINT and it.params[3] != 0 else None))
            self._phase = "fly"
        elif it.command == NAV_DELAY:
            self._phase, self._timer = "wait", self.t + it.hold_time()
            self._hold_sp = Setpoint(p=ref, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0))
        elif it.command == NAV_LAND:
            tgt = self._target(it, ref)
            tgt = (tgt[0], tgt[1], ref[2])
            if math.dist(tgt, ref) > 0.05:
                self._legs.append(Leg(ref, tgt, self._cruise(), **lim, v_start=self._legs_speed()))
            self._phase = "return"
            if not self._legs:
                self._land_legs(ref)
                self._phase = "landing"
        elif it.command == NAV_RETURN_TO_LAUNCH:
            alt = max(ref[2], self.ground + p["RTL_RETURN_ALT"])
            hx, hy = self.rally_or_home(ref)
            pts = [ref, (ref[0], ref[1], alt), (hx, hy, alt)]
            for a, b in zip(pts, pts[1:]):
                if math.dist(a, b) > 0.01:
                    self._legs.append(Leg(a, b, self._cruise(), **lim))
            self._phase = "return"
            if not self._legs:
                self._land_legs(ref)
                self._phase = "landing"

    def _legs_speed(self) -> float:
        sp = self._last_sp
        return math.sqrt(sum(c * c for c in sp.v)) if sp is not None and sp.v is not None and not self.landed else 0.0
