"""Pre-upload mission checks in the spirit of PX4's MissionFeasibilityChecker: each problem
names the item (its index in the upload, from 0) and says what would have been accepted."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import mission_items as mi
from .errors import InputError
from .geodesy import LocalFrame

# What the station's vehicles (PX4, the project's SITL) execute from a mission.
SUPPORTED = frozenset({mi.Cmd.NAV_WAYPOINT, mi.Cmd.NAV_TAKEOFF, mi.Cmd.NAV_LAND, mi.Cmd.NAV_RETURN_TO_LAUNCH,
                       mi.Cmd.NAV_DELAY, mi.Cmd.NAV_LOITER_TIME, mi.Cmd.NAV_LOITER_UNLIM, mi.Cmd.DO_CHANGE_SPEED})
ALTITUDE_FRAMES = frozenset({mi.Frame.GLOBAL, mi.Frame.GLOBAL_RELATIVE_ALT})
BOUNDARY_TOL = 0.01     # m: a waypoint this close to a fence edge is on it (inside an inclusion, outside an exclusion)


@dataclass(frozen=True)
class Limits:
    max_first_distance: float = 900.0    # m, PX4 MIS_DIST_1WP
    min_takeoff_alt: float = 2.0         # m above home
    max_speed: float | None = None       # m/s, the vehicle's limit when known


@dataclass(frozen=True)
class Problem:
    item: int | None          # index in the mission upload, None for the mission as a whole
    code: str
    message: str

    def __str__(self) -> str:
        where = f"mission item {self.item}" if self.item is not None else "mission"
        return f"{where}: {self.message}"


class MissionCheckError(InputError):
    def __init__(self, problems: list[Problem]):
        self.problems = problems
        first = problems[0]
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        super().__init__(first.message + more,
                         where=f"mission item {first.item}" if first.item is not None else "mission")


def check(mission: mi.WaypointMission, limits: Limits = Limits()) -> list[Problem]:
    """All problems, in item order; an empty list means the mission may be uploaded."""
    problems: list[Problem] = []
    home = mission.home
    frame = LocalFrame(home) if home is not None else None
    positional = []
    for i, it in enumerate(mission.items):
        if it.command not in SUPPORTED:
            problems.append(Problem(i, "unsupported", f"{it.name} is not supported "
                                    f"(supported: {', '.join(sorted(mi.Cmd(c).name for c in SUPPORTED))})"))
            continue
        if it.positional and it.command != mi.Cmd.NAV_LAND and it.frame not in ALTITUDE_FRAMES:
            problems.append(Problem(i, "frame", f"{it.name} uses frame {it.frame}; expected GLOBAL (0) "
                                    "or GLOBAL_RELATIVE_ALT (3)"))
            continue
        if it.positional and home is None and it.frame == mi.Frame.GLOBAL_RELATIVE_ALT:
            problems.append(Problem(i, "no_home", f"{it.name} has an altitude relative to home but the "
                                    "mission has no home position"))
            continue
        if it.positional and not (-90 <= it.lat <= 90 and -180 <= it.lon <= 180):
            problems.append(Problem(i, "position", f"{it.name} at lat {it.lat}, lon {it.lon} is not a position"))
            continue
        if it.command == mi.Cmd.NAV_TAKEOFF and (home is not None or it.frame == mi.Frame.GLOBAL_RELATIVE_ALT):
            rel = mi.alt_above_home(it, home)
            if rel < limits.min_takeoff_alt:
                problems.append(Problem(i, "takeoff_alt", f"takeoff altitude {rel:.1f} m is too low "
                                        f"(at least {limits.min_takeoff_alt:.1f} m above home)"))
        if it.command == mi.Cmd.DO_CHANGE_SPEED:
            v = it.params[1]
            if not v > 0 and v != -1:
                problems.append(Problem(i, "speed", f"speed {v} m/s is not positive"))
            elif limits.max_speed is not None and v > limits.max_speed + 1e-6:
                problems.append(Problem(i, "speed", f"speed {v:.2f} m/s exceeds the vehicle's {limits.max_speed} m/s"))
        if it.command in (mi.Cmd.NAV_DELAY, mi.Cmd.NAV_LOITER_TIME) and not it.params[0] >= 0:
            problems.append(Problem(i, "delay", f"{it.name} of {it.params[0]} s is negative"))
        if it.positional and it.command != mi.Cmd.NAV_LAND and home is not None:
            positional.append((i, it))
    if frame is not None and home is not None and positional:
        i, first = positional[0]
        d = float(np.linalg.norm(frame.to_enu(first.lat, first.lon, home.alt)[:2]))
        if d > limits.max_first_distance:
            problems.append(Problem(i, "first_too_far", f"first waypoint is {d:.0f} m from home "
                                    f"(at most {limits.max_first_distance:.0f} m, PX4 MIS_DIST_1WP)"))
    if not mission.geofence.empty and frame is not None and home is not None:
        for i, it in positional:
            problems += _fence_problems(i, it, mission.geofence, frame, home.alt)
    return sorted(problems, key=lambda p: (-1 if p.item is None else p.item))


def _fence_problems(i: int, it: mi.MissionItem, fence: mi.Geofence, frame: LocalFrame, alt: float) -> list[Problem]:
    q = frame.to_enu(it.lat, it.lon, alt)[:2]
    out = []
    inclusions = [p for p in fence.polygons if p.inclusion]
    if inclusions and not any(_inside(q, p, frame, alt) >= 0 for p in inclusions):
        out.append(Problem(i, "outside_fence", f"{it.name} lies outside the geofence"))
    for p in fence.polygons:
        if not p.inclusion and _inside(q, p, frame, alt) > 0:
            out.append(Problem(i, "in_exclusion", f"{it.name} lies inside the exclusion zone {p.name or 'polygon'}"))
    for c in fence.circles:
        d = float(np.linalg.norm(q - frame.to_enu(c.center[0], c.center[1], alt)[:2]))
        if c.inclusion and d > c.radius:
            out.append(Problem(i, "outside_fence", f"{it.name} lies {d - c.radius:.1f} m outside the fence circle"))
        if not c.inclusion and d < c.radius:
            out.append(Problem(i, "in_exclusion", f"{it.name} lies inside an exclusion circle"))
    return out


def _inside(q: np.ndarray, poly: mi.FencePolygon, frame: LocalFrame, alt: float) -> int:
    """Point in polygon (even-odd rule, local metres; fence polygons need not be convex):
    1 inside, -1 outside, 0 on the boundary (within BOUNDARY_TOL: a plan may ride a fence)."""
    v = frame.to_enu(np.array([a for a, _ in poly.vertices]), np.array([b for _, b in poly.vertices]), alt)[:, :2]
    if min(_seg_distance(q, a, b) for a, b in zip(v, np.roll(v, -1, axis=0))) <= BOUNDARY_TOL:
        return 0
    inside = False
    for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0)):
        if (y1 > q[1]) != (y2 > q[1]) and q[0] < x1 + (q[1] - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return 1 if inside else -1


def _seg_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip((q - a) @ ab / max(ab @ ab, 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(q - (a + t * ab)))


def require(mission: mi.WaypointMission, limits: Limits = Limits()) -> None:
    """Raise MissionCheckError (exit code 2) naming the first problem's item."""
    problems = check(mission, limits)
    if problems:
        raise MissionCheckError(problems)

