"""QGroundControl mission files: ``.plan`` (JSON: mission, geoFence, rallyPoints) and
``.waypoints`` (QGC WPL 110, tab-separated). Format references:
docs.qgroundcontrol.com "Plan File Format" and mavlink.io "File Formats".

The geoFence and rallyPoints blocks are always written, empty when there is nothing to put in
them: MAVSDK's importer refuses a plan without them. NaN parameters are JSON null, as
QGroundControl writes them.
"""
from __future__ import annotations

import dataclasses
import json
import math
from enum import IntEnum
from pathlib import Path

from . import mission_items as mi
from .errors import InputError
from .geodesy import GeoPoint

_FIRMWARE_PX4 = 12
_VEHICLE_MULTIROTOR = 2


class AltMode(IntEnum):
    """QGroundControl's altitude modes (``AltitudeMode`` of an item, ``globalPlanAltitudeMode``
    of the plan: Mixed when the items differ)."""

    MIXED = 0
    RELATIVE = 1              # MAV_FRAME_GLOBAL_RELATIVE_ALT
    AMSL = 2                  # MAV_FRAME_GLOBAL
    CALC_ABOVE_TERRAIN = 3    # entered above terrain, sent as AMSL (MAV_FRAME_GLOBAL) from QGC's terrain data
    TERRAIN_FRAME = 4         # MAV_FRAME_GLOBAL_TERRAIN_ALT
    NONE = 5                  # not an altitude (e.g. a distance to a structure)


_FRAME_OF_MODE = {AltMode.RELATIVE: mi.Frame.GLOBAL_RELATIVE_ALT, AltMode.AMSL: mi.Frame.GLOBAL,
                  AltMode.CALC_ABOVE_TERRAIN: mi.Frame.GLOBAL, AltMode.TERRAIN_FRAME: mi.Frame.GLOBAL_TERRAIN_ALT}
_MODE_OF_FRAME: dict[int, AltMode] = {mi.Frame.GLOBAL_RELATIVE_ALT: AltMode.RELATIVE, mi.Frame.GLOBAL: AltMode.AMSL,
                  mi.Frame.GLOBAL_TERRAIN_ALT: AltMode.TERRAIN_FRAME}


class MissionFileError(InputError):
    pass


# --------------------------------------------------------------------------- .plan

def to_plan(mission: mi.WaypointMission) -> dict:
    """The mission as a QGroundControl .plan document. Home is written above mean sea level,
    as QGC's plannedHomePosition is; DO_JUMP targets become the target's doJumpId."""
    items = [_simple_item(it, i, mission.items) for i, it in enumerate(mission.items)]
    modes = {d["AltitudeMode"] for d in items if "AltitudeMode" in d}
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
            "globalPlanAltitudeMode": int(modes.pop() if len(modes) == 1 else
                                          AltMode.MIXED if modes else AltMode.RELATIVE),
            "hoverSpeed": mission.hover_speed,
            "items": items,
            "plannedHomePosition": [home.lat, home.lon, home.amsl] if home else [0, 0, 0],
            "vehicleType": _VEHICLE_MULTIROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [[r.lat, r.lon, r.alt] for r in mission.rally], "version": 2},
        "version": 1,
    }


def _simple_item(it: mi.MissionItem, i: int, items) -> dict:
    """Item ``i`` gets doJumpId i + 1 (QGC numbers from 1, home being 0)."""
    params = [_num(p) for p in it.params] + [it.lat, it.lon, it.alt]
    if it.command == mi.Cmd.DO_JUMP:
        target = it.params[0]
        if not (math.isfinite(target) and target == int(target) and 0 <= target < len(items)):
            raise ValueError(f"item {i}: DO_JUMP to sequence number {target}, the mission has {len(items)} items")
        params[0] = int(target) + 1
    d = {"autoContinue": it.autocontinue, "command": int(it.command), "doJumpId": i + 1,
         "frame": int(it.frame), "params": params, "type": "SimpleItem"}
    mode = _MODE_OF_FRAME.get(it.frame) if it.positional else None
    if mode is not None:
        d.update({"AMSLAltAboveTerrain": None, "Altitude": it.alt, "AltitudeMode": int(mode)})
    return d


def _num(x: float):
    return None if isinstance(x, float) and math.isnan(x) else x


MAX_MISSION_BYTES = 16 << 20   # a .plan of the largest mission PX4 holds is a few MB


def write_plan(mission: mi.WaypointMission, path: str | Path) -> Path:
    """Write the mission as a QGroundControl .plan file; returns its path."""
    path = Path(path)
    path.write_text(json.dumps(to_plan(mission), indent=4) + "\n")
    return path


def read_plan(path: str | Path) -> mi.WaypointMission:
    """Read a QGroundControl .plan file (MissionFileError names the field when it is not one)."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_MISSION_BYTES:
            raise MissionFileError(f"file of {path.stat().st_size} bytes", where=str(path),
                                   expected=f"a .plan file under {MAX_MISSION_BYTES} bytes")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except RecursionError:
        raise MissionFileError("JSON nested too deeply", where=str(path),
                               expected="a QGroundControl .plan file") from None
    except OSError as e:
        raise MissionFileError(f"cannot read {path}: {e.strerror}", where=str(path)) from None
    except UnicodeDecodeError:
        raise MissionFileError("not a text file", where=str(path), expected="a QGroundControl .plan file") from None
    except json.JSONDecodeError as e:
        raise MissionFileError(f"not JSON: {e.msg}", where=f"{path}:{e.lineno}:{e.colno}",
                               expected="a QGroundControl .plan file") from None
    return from_plan(doc, str(path))


def from_plan(doc: dict, source: str = "<plan>") -> mi.WaypointMission:
    """A .plan document -> mission (home above the ellipsoid, DO_JUMP to sequence numbers).
    Reads the item layouts QGroundControl still loads: 7 params; 4 params + coordinate;
    param1..param4 + coordinate."""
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
    if home is not None and not (-90 <= home[0] <= 90 and -180 <= home[1] <= 180):
        raise fail("mission.plannedHomePosition", f"latitude/longitude {home[:2]} out of range",
                   expected="[lat -90..90, lon -180..180, alt]")
    read = [_from_simple(it, f"mission.items[{i}]", fail) for i, it in enumerate(m["items"])]
    items = _jumps_to_sequence(read, fail)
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
    return mi.WaypointMission(tuple(items), GeoPoint.from_amsl(*home) if home else None, fence,
                              tuple(mi.RallyPoint(*map(float, r)) for r in rally),
                              float(m.get("cruiseSpeed", 5.0)), float(m.get("hoverSpeed", 5.0)))


def _is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _params(d: dict, field: str, fail) -> list:
    """The 7 params of any of QGC's item layouts (null for NaN)."""
    def num(p) -> bool:
        return p is None or _is_num(p)

    params = d.get("params")
    if params is None and "param1" in d:
        params = [d.get(f"param{k}") for k in range(1, 5)]
        if not all(_is_num(p) for p in params):
            raise fail(field, f"param1..param4 are {params!r}", expected="4 numbers")
    if isinstance(params, list) and len(params) == 4 and "coordinate" in d:
        c = d["coordinate"]
        if not (isinstance(c, list) and len(c) == 3 and all(_is_num(x) for x in c)):
            raise fail(field + ".coordinate", f"got {c!r}", expected="[lat, lon, alt]")
        params = params + c
    elif "coordinate" in d:
        raise fail(field, "both a coordinate and 7 params" if isinstance(params, list) else f"params {params!r}",
                   expected="4 params with a coordinate, or 7 params")
    if not (isinstance(params, list) and len(params) == 7 and all(map(num, params))):
        raise fail(field + ".params", f"got {params!r}", expected="7 numbers (null for NaN)")
    return [math.nan if x is None else float(x) for x in params]


def _from_simple(d: dict, field: str, fail) -> tuple[mi.MissionItem, int | None]:
    """One item and its doJumpId (None when the file gives none)."""
    if not isinstance(d, dict):
        raise fail(field, f"got {d!r}", expected="a mission item object")
    if d.get("type") not in ("SimpleItem", "missionItem"):
        raise fail(field, f"{d.get('type')} {d.get('complexItemType', '')!r} is not supported".replace(" ''", ""),
                   expected="SimpleItem (convert patterns to waypoints in QGroundControl first)")
    p = _params(d, field, fail)
    if not _is_num(d.get("command")) or not _is_num(d.get("frame")):
        raise fail(field, "missing command or frame", expected="integer command and frame")
    jump_id = d.get("doJumpId")
    if jump_id is not None and not (_is_num(jump_id) and jump_id == int(jump_id)):
        raise fail(field + ".doJumpId", f"got {jump_id!r}", expected="an integer")
    item = mi.MissionItem(int(d["command"]), mi.params4(p[:4]), p[4], p[5], p[6], int(d["frame"]),
                          bool(d.get("autoContinue", True)))
    if item.positional:
        if any(math.isnan(x) for x in p[4:]) and d.get("AltitudeMode") != AltMode.CALC_ABOVE_TERRAIN:
            raise fail(field + ".params", f"{item.name} at {[None if math.isnan(x) else x for x in p[4:]]}",
                       expected="a latitude, longitude and altitude (null: 'here', which skyspec cannot verify)")
        _check_altitude(d, item, field, fail)
    else:
        item = dataclasses.replace(item, lat=_zero_nan(p[4]), lon=_zero_nan(p[5]), alt=_zero_nan(p[6]))
    return item, None if jump_id is None else int(jump_id)


def _zero_nan(x: float) -> float:
    return 0.0 if math.isnan(x) else x


def _check_altitude(d: dict, it: mi.MissionItem, field: str, fail) -> None:
    """QGC's AltitudeMode and Altitude must say what the frame and param7 say: QGC sends
    the vehicle its Altitude in its mode, so a file where they differ flies something else."""
    mode = d.get("AltitudeMode")
    if mode is None:
        return
    if not (_is_num(mode) and int(mode) in _FRAME_OF_MODE):
        raise fail(field + ".AltitudeMode", f"got {mode!r}", expected=", ".join(
            f"{int(m)} ({m.name})" for m in _FRAME_OF_MODE))
    mode = AltMode(int(mode))
    if _FRAME_OF_MODE[mode] != it.frame:
        raise fail(field + ".AltitudeMode", f"{mode.name} but frame {it.frame}",
                   expected=f"frame {int(_FRAME_OF_MODE[mode])} for {mode.name}")
    alt = d.get("AMSLAltAboveTerrain") if mode == AltMode.CALC_ABOVE_TERRAIN else d.get("Altitude")
    if mode == AltMode.CALC_ABOVE_TERRAIN and alt is None:
        raise fail(field + ".AMSLAltAboveTerrain", "no terrain altitude computed for an above-terrain item",
                   expected="the plan saved by QGroundControl with terrain data loaded")
    if alt is not None and not (_is_num(alt) and abs(alt - it.alt) <= 1e-3):
        raise fail(field + (".AMSLAltAboveTerrain" if mode == AltMode.CALC_ABOVE_TERRAIN else ".Altitude"),
                   f"{alt!r} but params[6] is {it.alt!r}", expected="the same altitude")


def _jumps_to_sequence(read: list[tuple[mi.MissionItem, int | None]], fail) -> list[mi.MissionItem]:
    """DO_JUMP's param1 names the target's doJumpId in a .plan; MAVLink wants its sequence number."""
    seq: dict[int, int] = {}
    for i, (_, jump_id) in enumerate(read):
        if jump_id is not None:
            if jump_id in seq:
                raise fail(f"mission.items[{i}].doJumpId", f"{jump_id} is also mission.items[{seq[jump_id]}]'s",
                           expected="a doJumpId per item")
            seq[jump_id] = i
    out = []
    for i, (it, _) in enumerate(read):
        if it.command == mi.Cmd.DO_JUMP:
            target = it.params[0]
            if target not in seq:
                raise fail(f"mission.items[{i}].params[0]", f"DO_JUMP to doJumpId {target}: no item has it",
                           expected="the doJumpId of an item of this plan")
            it = dataclasses.replace(it, params=(float(seq[int(target)]), *it.params[1:]))
        out.append(it)
    return out


def _fence(g: dict, fail) -> mi.Geofence:
    if g.get("version", 1) == 1 and not g.get("polygons") and not g.get("circles"):
        # QGroundControl ignores a version-1 fence; a fence is a safety constraint, so one that
        # is not empty is refused rather than dropped.
        if any(v for k, v in g.items() if k != "version"):
            raise fail("geoFence", "a version-1 geofence is not read (QGroundControl ignores it too)",
                       expected="a version-2 geoFence "
                                "(open and save the plan in QGroundControl, then redraw the fence)")
        return mi.Geofence()
    if "breachReturn" in g:
        raise fail("geoFence.breachReturn", "a breach return point is not supported",
                   expected="a geoFence without breachReturn (PX4 returns to launch on a breach)")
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
        lat, lon = map(float, circ["center"])
        circles.append(mi.FenceCircle((lat, lon), float(circ["radius"]),
                                      bool(c.get("inclusion", True))))
    return mi.Geofence(tuple(polys), tuple(circles))


# --------------------------------------------------------------------------- .waypoints

WPL_HEADER = "QGC WPL 110"


def to_wpl(mission: mi.WaypointMission) -> str:
    """Row 0 is home (frame GLOBAL: above mean sea level); the mission items follow from row 1."""
    home = mission.home
    lat, lon, amsl = (home.lat, home.lon, home.amsl) if home else (0.0, 0.0, 0.0)
    rows = [WPL_HEADER, _row(0, 1, mi.MissionItem(mi.Cmd.NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0), lat, lon, amsl,
                                                  mi.Frame.GLOBAL))]
    rows += [_row(i + 1, 0, it) for i, it in enumerate(mission.items)]
    return "\n".join(rows) + "\n"


def _row(i: int, current: int, it: mi.MissionItem) -> str:
    cols = [i, current, int(it.frame), int(it.command), *it.params, it.lat, it.lon, it.alt, int(it.autocontinue)]
    return "\t".join(repr(float(c)) if isinstance(c, float) else str(c) for c in cols)


def from_wpl(text: str, source: str = "<waypoints>") -> mi.WaypointMission:
    """The mission of a QGC WPL 110 text (.waypoints): row 0 is home, the rest are the items."""
    lines = [ln for ln in text.splitlines()]
    if not lines or lines[0].strip() != WPL_HEADER:
        raise MissionFileError(f"first line is {lines[0].strip() if lines else ''!r}", where=f"{source}:1",
                               expected=WPL_HEADER)
    home: GeoPoint | None = None
    items: list[mi.MissionItem] = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cols = line.split("\t") if "\t" in line else line.split()
        if len(cols) != 12:
            raise MissionFileError(f"{len(cols)} columns", where=f"{source}:{n}",
                                   expected="12 tab-separated columns: "
                                            "index current frame command p1..p4 lat lon alt autocontinue")
        try:
            idx, current, frame, cmd = (int(c) for c in cols[:4])
            nums = [float(c) for c in cols[4:11]]
            auto = int(cols[11])
        except ValueError as e:
            raise MissionFileError(f"not a number ({e})", where=f"{source}:{n}") from None
        if idx != len(items) + (home is not None):
            raise MissionFileError(f"row index {idx} out of order", where=f"{source}:{n}",
                                   expected=f"index {len(items) + (home is not None)}")
        item = mi.MissionItem(cmd, mi.params4(nums[:4]), nums[4], nums[5], nums[6], frame, bool(auto))
        if idx == 0:
            if not (-90 <= item.lat <= 90 and -180 <= item.lon <= 180):
                raise MissionFileError(f"home at lat {item.lat}, lon {item.lon}", where=f"{source}:{n}",
                                       expected="latitude -90..90, longitude -180..180")
            home = GeoPoint.from_amsl(item.lat, item.lon, item.alt)
        else:
            items.append(item)
    return mi.WaypointMission(tuple(items), home)


def write_wpl(mission: mi.WaypointMission, path: str | Path) -> Path:
    """Write the mission as a QGC WPL 110 .waypoints file; returns its path."""
    path = Path(path)
    path.write_text(to_wpl(mission))
    return path


def read_wpl(path: str | Path) -> mi.WaypointMission:
    """Read a QGC WPL 110 .waypoints file."""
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
