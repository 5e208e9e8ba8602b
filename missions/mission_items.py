"""PX4/MAVLink mission values: items (MISSION_ITEM_INT semantics), geofence, rally points.

Positions are WGS84 degrees; altitudes are metres relative to home (frame
GLOBAL_RELATIVE_ALT), as PX4 and QGroundControl write missions, or above mean sea level (frame
GLOBAL, EGM96) as MAVLink defines it: ``alt_above_home`` reads either. These are the values that
compile produces, the .plan/.waypoints formats read and write, feasibility checks and the
station's link uploads.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from enum import IntEnum

from .geodesy import GeoPoint


class Cmd(IntEnum):
    """MAV_CMD ids (common.xml)."""

    NAV_WAYPOINT = 16
    NAV_LOITER_UNLIM = 17
    NAV_LOITER_TIME = 19
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    NAV_DELAY = 93
    DO_JUMP = 177                 # param1: the target sequence number, param2: repeat count
    DO_CHANGE_SPEED = 178
    NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
    NAV_FENCE_CIRCLE_INCLUSION = 5003
    NAV_FENCE_CIRCLE_EXCLUSION = 5004
    NAV_RALLY_POINT = 5100


class Frame(IntEnum):
    """MAV_FRAME ids used in missions."""

    GLOBAL = 0                    # altitude above mean sea level
    MISSION = 2                   # no position (DO_ commands, delays)
    GLOBAL_RELATIVE_ALT = 3       # altitude above home
    GLOBAL_INT = 5
    GLOBAL_RELATIVE_ALT_INT = 6
    GLOBAL_TERRAIN_ALT = 10       # altitude above the terrain below


class MissionType(IntEnum):
    MISSION = 0
    FENCE = 1
    RALLY = 2


# Commands whose x/y/z are a position (the rest leave them 0 / NaN).
POSITIONAL = frozenset({Cmd.NAV_WAYPOINT, Cmd.NAV_LOITER_UNLIM, Cmd.NAV_LOITER_TIME, Cmd.NAV_LAND,
                        Cmd.NAV_TAKEOFF, Cmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                        Cmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, Cmd.NAV_FENCE_CIRCLE_INCLUSION,
                        Cmd.NAV_FENCE_CIRCLE_EXCLUSION, Cmd.NAV_RALLY_POINT})
SPEED_TYPE_GROUND = 1.0        # DO_CHANGE_SPEED param1


@dataclass(frozen=True)
class MissionItem:
    """One MISSION_ITEM_INT. ``t`` is the plan time (s) at which the vehicle should be here:
    it travels with the item inside skyspec and is not part of MAVLink."""

    command: int
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    lat: float = 0.0
    lon: float = 0.0
    alt: float = 0.0
    frame: int = Frame.GLOBAL_RELATIVE_ALT
    autocontinue: bool = True
    t: float | None = None

    @property
    def name(self) -> str:
        """The MAV_CMD name of the command ('MAV_CMD <number>' when skyspec has no name for it)."""
        try:
            return Cmd(self.command).name
        except ValueError:
            return f"MAV_CMD {self.command}"

    @property
    def positional(self) -> bool:
        """Whether the item has a place (lat, lon, alt) that the vehicle flies to."""
        return self.command in POSITIONAL

    def to_mavlink(self, seq: int, mission_type: int = MissionType.MISSION) -> dict:
        """MISSION_ITEM_INT fields (lat/lon as degE7 integers)."""
        return {"seq": seq, "frame": int(self.frame), "command": int(self.command), "current": int(seq == 0),
                "autocontinue": int(self.autocontinue), "param1": self.params[0], "param2": self.params[1],
                "param3": self.params[2], "param4": self.params[3], "x": int(round(self.lat * 1e7)),
                "y": int(round(self.lon * 1e7)), "z": float(self.alt), "mission_type": int(mission_type)}

    @staticmethod
    def from_mavlink(m: dict) -> "MissionItem":
        """The item of a MISSION_ITEM_INT message given as a dict of its fields."""
        return MissionItem(int(m["command"]), params4(float(m[f"param{i}"]) for i in range(1, 5)),
                           m["x"] * 1e-7, m["y"] * 1e-7, float(m["z"]), _plain_frame(int(m["frame"])),
                           bool(m["autocontinue"]))


def alt_above_home(it: MissionItem, home: GeoPoint | None) -> float:
    """A positional item's altitude above home, whichever altitude frame it is written in
    (GLOBAL: above mean sea level; home: skyspec's GeoPoint, above the ellipsoid)."""
    if it.frame in (Frame.GLOBAL, Frame.GLOBAL_INT):
        if home is None:
            raise ValueError(f"{it.name} has an altitude above mean sea level but the mission has no home")
        return it.alt - home.amsl
    return it.alt


def params4(values: Iterable[float]) -> tuple[float, float, float, float]:
    """param1..param4 of an item, from exactly four numbers."""
    a, b, c, d = values
    return a, b, c, d


_PLAIN_FRAME: dict[int, int] = {Frame.GLOBAL_INT: Frame.GLOBAL,
                               Frame.GLOBAL_RELATIVE_ALT_INT: Frame.GLOBAL_RELATIVE_ALT}


def _plain_frame(frame: int) -> int:
    """GLOBAL_*_INT is how the frame travels on the wire; the value type keeps the plain one."""
    return _PLAIN_FRAME.get(frame, frame)


def takeoff(lat: float, lon: float, alt: float, t: float | None = None) -> MissionItem:
    """NAV_TAKEOFF to ``alt`` metres above home, at (lat, lon)."""
    return MissionItem(Cmd.NAV_TAKEOFF, (0.0, 0.0, 0.0, math.nan), lat, lon, alt, t=t)


def waypoint(lat: float, lon: float, alt: float, hold: float = 0.0, acceptance: float = 1.0,
             t: float | None = None) -> MissionItem:
    """param1 hold (s), param2 acceptance radius (m), param3 pass radius (0: through the point),
    param4 yaw (NaN: keep PX4's heading behaviour)."""
    return MissionItem(Cmd.NAV_WAYPOINT, (float(hold), float(acceptance), 0.0, math.nan), lat, lon, alt, t=t)


def change_speed(speed: float) -> MissionItem:
    """DO_CHANGE_SPEED: ground speed ``speed`` m/s from here on."""
    return MissionItem(Cmd.DO_CHANGE_SPEED, (SPEED_TYPE_GROUND, float(speed), -1.0, 0.0), frame=Frame.MISSION)


def delay(seconds: float, t: float | None = None) -> MissionItem:
    """NAV_DELAY param1 seconds (param2..4 = -1: a relative delay, not a time of day)."""
    return MissionItem(Cmd.NAV_DELAY, (float(seconds), -1.0, -1.0, -1.0), frame=Frame.MISSION, t=t)


def land(lat: float, lon: float, t: float | None = None) -> MissionItem:
    """NAV_LAND at (lat, lon)."""
    return MissionItem(Cmd.NAV_LAND, (0.0, 0.0, 0.0, math.nan), lat, lon, 0.0, t=t)


def return_to_launch() -> MissionItem:
    """NAV_RETURN_TO_LAUNCH: fly home and land."""
    return MissionItem(Cmd.NAV_RETURN_TO_LAUNCH, frame=Frame.MISSION)


@dataclass(frozen=True)
class FencePolygon:
    vertices: tuple[tuple[float, float], ...]     # (lat, lon) degrees
    inclusion: bool
    name: str = ""


@dataclass(frozen=True)
class FenceCircle:
    center: tuple[float, float]                   # (lat, lon) degrees
    radius: float                                 # metres
    inclusion: bool
    name: str = ""


@dataclass(frozen=True)
class Geofence:
    polygons: tuple[FencePolygon, ...] = ()
    circles: tuple[FenceCircle, ...] = ()
    notes: tuple[str, ...] = ()                   # what compile left out, and why

    @property
    def empty(self) -> bool:
        """Whether the fence has no polygon and no circle."""
        return not self.polygons and not self.circles

    def items(self) -> list[MissionItem]:
        """The fence as MAVLink items (mission type FENCE): one vertex item per polygon vertex,
        param1 = the polygon's vertex count; circles carry their radius in param1."""
        out = []
        for poly in self.polygons:
            cmd = Cmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION if poly.inclusion else Cmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
            out += [MissionItem(cmd, (float(len(poly.vertices)), 0.0, 0.0, 0.0), lat, lon, 0.0, Frame.GLOBAL)
                    for lat, lon in poly.vertices]
        for c in self.circles:
            cmd = Cmd.NAV_FENCE_CIRCLE_INCLUSION if c.inclusion else Cmd.NAV_FENCE_CIRCLE_EXCLUSION
            out.append(MissionItem(cmd, (float(c.radius), 0.0, 0.0, 0.0), c.center[0], c.center[1], 0.0, Frame.GLOBAL))
        return out

    @staticmethod
    def from_items(items: list[MissionItem]) -> "Geofence":
        """The fence of MAV_MISSION_TYPE_FENCE items (each polygon: its run of vertex items, param1 = count);
        ValueError for an incomplete polygon."""
        polys, circles, i = [], [], 0
        vertex = (Cmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, Cmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
        while i < len(items):
            it = items[i]
            if it.command in vertex:
                n = int(it.params[0])
                if n < 3 or i + n > len(items) or any(items[j].command != it.command for j in range(i, i + n)):
                    raise ValueError(f"fence item {i}: polygon of {n} vertices is incomplete")
                polys.append(FencePolygon(tuple((items[j].lat, items[j].lon) for j in range(i, i + n)),
                                          it.command == Cmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION))
                i += n
            elif it.command in (Cmd.NAV_FENCE_CIRCLE_INCLUSION, Cmd.NAV_FENCE_CIRCLE_EXCLUSION):
                circles.append(FenceCircle((it.lat, it.lon), it.params[0],
                                           it.command == Cmd.NAV_FENCE_CIRCLE_INCLUSION))
                i += 1
            else:
                raise ValueError(f"fence item {i}: {it.name} is not a fence command")
        return Geofence(tuple(polys), tuple(circles))


@dataclass(frozen=True)
class RallyPoint:
    lat: float
    lon: float
    alt: float                                    # metres relative to home


@dataclass(frozen=True)
class WaypointMission:
    """A complete upload: mission items, geofence, rally points and the home they refer to."""

    items: tuple[MissionItem, ...]
    home: GeoPoint | None                         # altitude: the home's altitude (same datum as the world)
    geofence: Geofence = field(default_factory=Geofence)
    rally: tuple[RallyPoint, ...] = ()
    cruise_speed: float = 5.0
    hover_speed: float = 5.0

    def with_items(self, items) -> "WaypointMission":
        """The same mission with other items."""
        return replace(self, items=tuple(items))

    def rally_items(self) -> list[MissionItem]:
        """The rally points as NAV_RALLY_POINT items (MAV_MISSION_TYPE_RALLY)."""
        return [MissionItem(Cmd.NAV_RALLY_POINT, lat=r.lat, lon=r.lon, alt=r.alt) for r in self.rally]

    def summary(self) -> dict:
        """Counts and commands of the mission, for reports and --json."""
        return {"items": len(self.items),
                "commands": [it.name for it in self.items],
                "fence_polygons": len(self.geofence.polygons), "fence_circles": len(self.geofence.circles),
                "rally_points": len(self.rally)}
