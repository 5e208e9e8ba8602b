"""Mission items as the vehicle flies them: MAVLink command ids and parameters, positions already
in the local ENU frame (the endpoint converts lat/lon at the boundary)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from missions.mission_items import Cmd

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
