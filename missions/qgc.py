"""QGroundControl mission files: ``.plan`` (JSON: mission, geoFence, rallyPoints) and
``.waypoints`` (QGC WPL 110, tab-separated). Format references:
docs.qgroundcontrol.com "Plan File Format" and mavlink.io "File Formats".

The geoFence and rallyPoints blocks are always written, empty when there is nothing to put in
them: MAVSDK's importer refuses a plan without them. NaN parameters are JSON null, as
QGroundControl writes them.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from . import mission_items as mi
from .errors import InputError
from .geodesy import GeoPoint

_FIRMWARE_PX4 = 12
_VEHICLE_MULTIROTOR = 2
_ALT_MODE_RELATIVE = 1
_ALT_MODE_AMSL = 2


class MissionFileError(InputError):
    pass


# --------------------------------------------------------------------------- .plan

def to_plan(mission: mi.WaypointMission) -> dict:
    items = [_simple_item(it, i + 1) for i, it in enumerate(mission.items)]
    home = mission.home
    fence = mission.geofence
    return {
        "fileType": "Plan",
        "geoFence": {
            "circles": [{"circle": {"center": list(c.center), "radius": c.radius}, "inclusion": c.inclusion,
                         "version": 1} for c in fence.circles],
            "polygons": [{"inclusion": p.inclusion, "polygon": [list(v) for v in p.vertices], "version": 1}
                         for p in fence.polygons],
            "version": 2,
        },
        "groundStation": "skyspec",
        "mission": {
            "cruiseSpeed": mission.cruise_speed,
            "firmwareType": _FIRMWARE_PX4,
            "globalPlanAltitudeMode": _ALT_MODE_RELATIVE,
            "hoverSpeed": mission.hover_speed,
            "items": items,
            "plannedHomePosition": [home.lat, home.lon, home.alt] if home else [0, 0, 0],
            "vehicleType": _VEHICLE_MULTIROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [[r.lat, r.lon, r.alt] for r in mission.rally], "version": 2},
        "version": 1,
    }


def _simple_item(it: mi.MissionItem, jump_id: int) -> dict:
    d = {"autoContinue": it.autocontinue, "command": int(it.command), "doJumpId": jump_id,
         "frame": int(it.frame), "params": [_num(p) for p in it.params] + [it.lat, it.lon, it.alt],
         "type": "SimpleItem"}
    if it.positional:
        d.update({"AMSLAltAboveTerrain": None, "Altitude": it.alt,
                  "AltitudeMode": _ALT_MODE_AMSL if it.frame == mi.Frame.GLOBAL else _ALT_MODE_RELATIVE})
    else:
        d["params"][4:] = [0, 0, 0]
    return d


def _num(x: float):
    return None if isinstance(x, float) and math.isnan(x) else x


MAX_MISSION_BYTES = 16 << 20   # a .plan of the largest mission PX4 holds is a few MB


def write_plan(mission: mi.WaypointMission, path: str | Path) -> Path:
    path = Path(path)
    path.write_text(json.dumps(to_plan(mission), indent=4) + "\n")
    return path


def read_plan(path: str | Path) -> mi.WaypointMission:
    path = Path(path)
    try:
        if path.stat().st_size > MAX_MISSION_BYTES:
            raise MissionFileError(f"file of {path.stat().st_size} bytes", where=str(path),
                                   expected=f"a .plan file under {MAX_MISSION_BYTES} bytes")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except RecursionError:
        raise MissionFileError("JSON nested too deeply", where=str(path), expected="a QGroundControl .plan file") from None
    except OSError as e:
        raise MissionFileError(f"cannot read {path}: {e.strerror}", where=str(path)) from None
    except UnicodeDecodeError:
        raise MissionFileError("not a text file", where=str(path), expected="a QGroundControl .plan file") from None
    except json.JSONDecodeError as e:
        raise MissionFileError(f"not JSON: {e.msg}", where=f"{path}:{e.lineno}:{e.colno}",
                               expected="a QGroundControl .plan file") from None
    return from_plan(doc, str(path))


def from_plan(doc: dict, source: str = "<plan>") -> mi.WaypointMission:
    def fail(field: str, msg: str, expected: str | None = None) -> MissionFileError:
        return MissionFileError(f"{field}: {msg}", where=source, expected=expected)

    if not isinstance(doc, dict) or doc.get("fileType") != "Plan":
        raise fail("fileType", f"expected 'Plan', got {doc.get('fileType') if isinstance(doc, dict) else doc!r}")
    m = doc.get("mission")
    if not isinstance(m, dict) or not isinstance(m.get("items"), list):
        raise fail("mission.items", "missing", expected="a list of mission items")
    home = m.get("plannedHomePosition")
    if home is not None and not (isinstance(home, list) and len(home) == 3 and all(_is_num(x) for x in home)):
        raise fail("mission.plannedHomePosition", f"got {home!r}", expected="[lat, lon, alt]")
    items = [_from_simple(it, f"mission.items[{i}]", fail) for i, it in enumerate(m["items"])]
    for block in ("geoFence", "rallyPoints"):
        if not isinstance(doc.get(block, {}), dict):
            raise fail(block, f"got {doc[block]!r}", expected="an object")
    fence = _fence(doc.get("geoFence", {}), fail)
    rally = doc.get("rallyPoints", {}).get("points", [])
    if not isinstance(rally, list):
        raise fail("rallyPoints.points", f"got {rally!r}", expected="a list of [lat, lon, alt]")
    for i, r in enumerate(rally):
        if not (isinstance(r, list) and len(r) == 3 and all(_is_num(x) for x in r)):
            raise fail(f"rallyPoints.points[{i}]", f"got {r!r}", expected="[lat, lon, alt]")
    return mi.WaypointMission(tuple(items), GeoPoint(*map(float, home)) if home else None, fence,
                              tuple(mi.RallyPoint(*map(float, r)) for r in rally),
                              float(m.get("cruiseSpeed", 5.0)), float(m.get("hoverSpeed", 5.0)))


def _is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _from_simple(d: dict, field: str, fail) -> mi.MissionItem:
    if not isinstance(d, dict):
        raise fail(field, f"got {d!r}", expected="a mission item object")
    if d.get("type") != "SimpleItem":
        raise fail(field, f"{d.get('type')} {d.get('complexItemType', '')!r} is not supported".replace(" ''", ""),
                   expected="SimpleItem (convert patterns to waypoints in QGroundControl first)")
    params = d.get("params")
    if not (isinstance(params, list) and len(params) == 7 and all(p is None or _is_num(p) for p in params)):
        raise fail(field + ".params", f"got {params!r}", expected="7 numbers (null for NaN)")
    if not _is_num(d.get("command")) or not _is_num(d.get("frame")):
        raise fail(field, "missing command or frame", expected="integer command and frame")
    p = [math.nan if x is None else float(x) for x in params]
    lat, lon, alt = (0.0 if math.isnan(x) else x for x in p[4:])
    return mi.MissionItem(int(d["command"]), tuple(p[:4]), lat, lon, alt, int(d["frame"]),
                          bool(d.get("autoContinue", True)))


def _fence(g: dict, fail) -> mi.Geofence:
    polys, circles = [], []
    for key in ("polygons", "circles"):
        if not isinstance(g.get(key, []), list):
            raise fail(f"geoFence.{key}", f"got {g[key]!r}", expected="a list")
    for i, p in enumerate(g.get("polygons", [])):
        verts = p.get("polygon") if isinstance(p, dict) else None
        if not (isinstance(verts, list) and len(verts) >= 3
                and all(isinstance(v, list) and len(v) == 2 and all(_is_num(x) for x in v) for v in verts)):
            raise fail(f"geoFence.polygons[{i}]", "bad polygon", expected="at least 3 [lat, lon] vertices")
        polys.append(mi.FencePolygon(tuple((float(a), float(b)) for a, b in verts), bool(p.get("inclusion", True))))
    for i, c in enumerate(g.get("circles", [])):
        circ = c.get("circle") if isinstance(c, dict) else None
        if not (isinstance(circ, dict) and isinstance(circ.get("center"), list) and len(circ["center"]) == 2
                and _is_num(circ.get("radius"))):
            raise fail(f"geoFence.circles[{i}]", "bad circle", expected="{circle: {center: [lat, lon], radius}}")
        circles.append(mi.FenceCircle(tuple(map(float, circ["center"])), float(circ["radius"]),
                                      bool(c.get("inclusion", True))))
    return mi.Geofence(tuple(polys), tuple(circles))


# --------------------------------------------------------------------------- .waypoints

WPL_HEADER = "QGC WPL 110"


def to_wpl(mission: mi.WaypointMission) -> str:
    """Row 0 is home (absolute altitude); the mission items follow from row 1."""
    home = mission.home or GeoPoint(0.0, 0.0, 0.0)
    rows = [WPL_HEADER, _row(0, 1, mi.MissionItem(mi.Cmd.NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0), home.lat, home.lon,
                                                  home.alt, mi.Frame.GLOBAL))]
    rows += [_row(i + 1, 0, it) for i, it in enumerate(mission.items)]
    return "\n".join(rows) + "\n"


def _row(i: int, current: int, it: mi.MissionItem) -> str:
    cols = [i, current, int(it.frame), int(it.command), *it.params, it.lat, it.lon, it.alt, int(it.autocontinue)]
    return "\t".join(repr(float(c)) if isinstance(c, float) else str(c) for c in cols)


def from_wpl(text: str, source: str = "<waypoints>") -> mi.WaypointMission:
    lines = [ln for ln in text.splitlines()]
    if not lines or lines[0].strip() != WPL_HEADER:
        raise MissionFileError(f"first line is {lines[0].strip() if lines else ''!r}", where=f"{source}:1",
                               expected=WPL_HEADER)
    home, items = None, []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cols = line.split("\t") if "\t" in line else line.split()
        if len(cols) != 12:
            raise MissionFileError(f"{len(cols)} columns", where=f"{source}:{n}",
                                   expected="12 tab-separated columns: index current frame command p1..p4 lat lon alt autocontinue")
        try:
            idx, current, frame, cmd = (int(c) for c in cols[:4])
            nums = [float(c) for c in cols[4:11]]
            auto = int(cols[11])
        except ValueError as e:
            raise MissionFileError(f"not a number ({e})", where=f"{source}:{n}") from None
        if idx != len(items) + (home is not None):
            raise MissionFileError(f"row index {idx} out of order", where=f"{source}:{n}",
                                   expected=f"index {len(items) + (home is not None)}")
        item = mi.MissionItem(cmd, tuple(nums[:4]), nums[4], nums[5], nums[6], frame, bool(auto))
        if idx == 0:
            home = GeoPoint(item.lat, item.lon, item.alt)
        else:
            items.append(item)
    return mi.WaypointMission(tuple(items), home)


def write_wpl(mission: mi.WaypointMission, path: str | Path) -> Path:
    path = Path(path)
    path.write_text(to_wpl(mission))
    return path


def read_wpl(path: str | Path) -> mi.WaypointMission:
    path = Path(path)
    try:
        return from_wpl(path.read_text(), str(path))
    except OSError as e:
        raise MissionFileError(f"cannot read {path}: {e.strerror}", where=str(path)) from None
    except UnicodeDecodeError:
        raise MissionFileError("not a text file", where=str(path), expected=WPL_HEADER) from None


def read_mission_file(path: str | Path) -> mi.WaypointMission:
    """A .plan or a .waypoints file, by its content."""
    path = Path(path)
    if not path.is_file():
        raise MissionFileError(f"no such file {path}", where=str(path), expected="a .plan or .waypoints file")
    with open(path, "rb") as f:
        head = f.read(16)
    return read_wpl(path) if head.lstrip().startswith(b"QGC WPL") else read_plan(path)
