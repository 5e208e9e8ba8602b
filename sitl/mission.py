"""Mission items as the vehicle flies them: MAVLink command ids and parameters, positions already
in the local ENU frame (the endpoint converts lat/lon at the boundary)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from skyspec.missions.mission_items import Cmd

# The ids are missions.mission_items.Cmd's; the short names are how the executor reads them.
NAV_WAYPOINT = Cmd.NAV_WAYPOINT
NAV_LOITER_TIME = Cmd.NAV_LOITER_TIME
NAV_RETURN_TO_LAUNCH = Cmd.NAV_RETURN_TO_LAUNCH
NAV_LAND = Cmd.NAV_LAND
NAV_TAKEOFF = Cmd.NAV_TAKEOFF
NAV_DELAY = Cmd.NAV_DELAY
DO_CHANGE_SPEED = Cmd.DO_CHANGE_SPEED
NAV_RALLY_POINT = Cmd.NAV_RALLY_POINT
FENCE_POLYGON_INCLUSION = Cmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION
FENCE_POLYGON_EXCLUSION = Cmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
FENCE_CIRCLE_INCLUSION = Cmd.NAV_FENCE_CIRCLE_INCLUSION
FENCE_CIRCLE_EXCLUSION = Cmd.NAV_FENCE_CIRCLE_EXCLUSION

FLOWN = {NAV_WAYPOINT, NAV_LOITER_TIME, NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF, NAV_DELAY, DO_CHANGE_SPEED}
WITH_POSITION = {NAV_WAYPOINT, NAV_LOITER_TIME, NAV_LAND, NAV_TAKEOFF}


@dataclass(frozen=True)
class Item:
    """One mission item. ``x``/``y``/``z`` are ENU metres, None where the item leaves them open
    (PX4: NaN or zero lat/lon means 'here', NaN altitude means 'current altitude')."""

    seq: int
    command: int
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    x: float | None = None
    y: float | None = None
    z: float | None = None
    autocontinue: bool = True

    def hold_time(self) -> float:
        p = self.params[0]
        return p if self.command in (NAV_WAYPOINT, NAV_LOITER_TIME, NAV_DELAY) and math.isfinite(p) and p > 0 else 0.0

    def acceptance_radius(self, default: float) -> float:
        p = self.params[1]
        return p if self.command == NAV_WAYPOINT and math.isfinite(p) and p > 0 else default


MAX_ALT_M = 500.0   # above home: no mission item of a multirotor goes higher unless GF_MAX_VER_DIST says
BELOW_HOME_M = 0.5  # a waypoint lower than home by more than this is refused (PX4: "waypoint below home")


def feasible(items: list[Item], home: tuple[float, float, float], height, dist_1wp: float, dist_wps: float,
             max_ver: float) -> str | None:
    """PX4's mission feasibility checks on a whole mission: the first waypoint away from home no
    farther from it than MIS_DIST_1WP, consecutive waypoints no farther apart than MIS_DIST_WPS
    (0: off), and every altitude within [home - 0.5 m, home + ceiling] (GF_MAX_VER_DIST when set,
    else 500 m); ``height(item)`` is an item's altitude above home's (geodetic, not above the
    local tangent plane, which the earth drops below far away). Why not, naming the item, or None."""
    ceiling = max_ver if max_ver > 0 else MAX_ALT_M
    for it in items:
        if it.z is None:
            continue
        h = height(it)
        if not -BELOW_HOME_M <= h <= ceiling:
            return f"item {it.seq}: altitude {h:.4g} m above home outside [-{BELOW_HOME_M:g}, {ceiling:g}] m"
    placed = [it for it in items if it.x is not None and it.y is not None]
    away = next((it for it in placed if math.hypot(it.x - home[0], it.y - home[1]) > 0.5), None)
    if away is not None and dist_1wp > 0:
        d = math.hypot(away.x - home[0], away.y - home[1])
        if d > dist_1wp:
            return f"item {away.seq}: first waypoint {d:.0f} m from home, farther than MIS_DIST_1WP = {dist_1wp:g} m"
    for a, b in zip(placed, placed[1:]):
        d = math.hypot(b.x - a.x, b.y - a.y)
        if dist_wps > 0 and d > dist_wps:
            return f"item {b.seq}: {d:.0f} m from item {a.seq}, farther than MIS_DIST_WPS = {dist_wps:g} m"
    return None


def check(item: Item) -> str | None:
    """Why the vehicle cannot fly this item (None: it can). Names the bad parameter."""
    if item.command not in FLOWN:
        return "unsupported command"
    p1, p2 = item.params[0], item.params[1]
    if item.command in (NAV_WAYPOINT, NAV_LOITER_TIME) and math.isfinite(p1) and p1 < 0:
        return "param1"
    if item.command == NAV_DELAY and not (math.isfinite(p1) and p1 >= 0):
        return "param1"                # time-of-day delays are not supported
    if item.command == NAV_WAYPOINT and math.isfinite(p2) and p2 < 0:
        return "param2"
    if item.command == DO_CHANGE_SPEED and math.isfinite(p2) and not (p2 == -1 or 0 < p2 <= 23):
        return "param2"
    if item.command in (NAV_WAYPOINT, NAV_LOITER_TIME) and (item.x is None or item.y is None):
        return "x"
    if item.command == NAV_TAKEOFF and item.z is None:
        return "z"
    return None
