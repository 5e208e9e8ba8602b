"""World and mission files (YAML, see docs/world-format.md) and the values they load into."""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError, UnknownRegionError, WorldError
from .geodesy import GeoPoint, LocalFrame
from .regions import KINDS, Prism, Region, convex_polygon
from .yamlfile import Located, field_name, load_located


@dataclass(frozen=True)
class VehicleProfile:
    """Kinematic envelope the planner must respect (Euclidean norms, SI units)."""

    name: str
    v_max: float          # horizontal speed, m/s
    a_max: float          # horizontal acceleration, m/s^2
    v_up_max: float       # climb rate, m/s
    v_down_max: float     # descent rate, m/s
    a_z_max: float        # vertical acceleration, m/s^2


# The paper's simulation limits (Section VI-B) and the published DJI M300 RTK envelope
# (23 m/s horizontal, 6 m/s up, 5 m/s down; acceleration is not published, 4 m/s^2 is a
# conservative figure for a 9 kg quadrotor).
PROFILES = {
    "m300_sim": VehicleProfile("m300_sim", v_max=5.0, a_max=1.0, v_up_max=2.0, v_down_max=2.0, a_z_max=1.0),
    "m300": VehicleProfile("m300", v_max=23.0, a_max=4.0, v_up_max=6.0, v_down_max=5.0, a_z_max=3.0),
}


@dataclass(frozen=True)
class State:
    p: tuple[float, float, float]
    v: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class World:
    name: str
    origin: GeoPoint
    lo: tuple[float, float, float]    # workspace box, local ENU metres
    hi: tuple[float, float, float]
    dt: float
    start: State
    vehicle: VehicleProfile
    regions: tuple[Region, ...]
    planar_altitude: float | None = None   # fixed-altitude (2-D) planning when set
    source: str = "<world>"

    @property
    def planar(self) -> bool:
        """Whether the world is planar (2-D, at a fixed altitude)."""
        return self.planar_altitude is not None

    @property
    def dims(self) -> int:
        """2 for a planar world, else 3."""
        return 2 if self.planar else 3

    @property
    def frame(self) -> LocalFrame:
        """The local ENU frame about the world's WGS84 origin."""
        return LocalFrame(self.origin)

    def steps(self, seconds: float) -> int:
        """Seconds -> whole steps of dt. Refuses values that are not a whole number of steps."""
        k = seconds / self.dt
        if abs(k - round(k)) > 1e-9:
            raise InputError(f"{seconds} s is not a whole number of steps of dt = {self.dt} s")
        return int(round(k))

    def seconds(self, steps: int) -> float:
        """Steps of dt -> seconds."""
        return steps * self.dt

    def of_kind(self, *kinds: str) -> list[Region]:
        """The regions of the given kinds."""
        return [r for r in self.regions if r.kind in kinds]

    @cached_property
    def _by_key(self) -> dict[str, Region]:
        out: dict[str, Region] = {}
        for r in self.regions:
            for n in (r.name, *r.aliases):
                out.setdefault(name_key(n), r)
        return out

    def find(self, name: str) -> Region | None:
        """The region a name or alias names, else None (no close matches are looked for)."""
        return self._by_key.get(name_key(name))

    def region(self, name: str, where: str | None = None) -> Region:
        """Resolve a name or alias: case, surrounding space and '_'/'-'/' ' do not matter."""
        r = self.find(name)
        if r is not None:
            return r
        key = name_key(name)
        names = [r.name for r in self.regions] + [a for r in self.regions for a in r.aliases]
        close = difflib.get_close_matches(name, names, n=4, cutoff=0.5)
        if not close:
            close = difflib.get_close_matches(key, [name_key(n) for n in names], n=4, cutoff=0.5)
            close = [n for n in names if name_key(n) in close]
        raise UnknownRegionError(name, close, where=where)

    def summary(self) -> dict[str, Any]:
        """Name, frame, dt and regions of the world, for reports and --json."""
        kinds: dict[str, list[str]] = {}
        for r in self.regions:
            kinds.setdefault(r.kind, []).append(r.name)
        return {
            "name": self.name,
            "origin": {"lat": self.origin.lat, "lon": self.origin.lon, "alt": self.origin.alt},
            "workspace": {"lo": list(self.lo), "hi": list(self.hi)},
            "dt": self.dt,
            "planar_altitude": self.planar_altitude,
            "start": {"p": list(self.start.p), "v": list(self.start.v)},
            "vehicle": self.vehicle.name,
            "regions_by_kind": kinds,
        }


def name_key(name: str) -> str:
    """How names compare: case, surrounding space, '_' / '-' / ' ', an apostrophe ('St Mary's' is
    'st_marys') and a space between a word and its number ('area1' is 'area 1') do not matter."""
    key = re.sub(r"(?<=[a-z])(?=\d)|(?<=\d)(?=[a-z])", " ", re.sub(r"['\u2019]", "", name.lower()))
    return " ".join(key.replace("_", " ").replace("-", " ").split())


@dataclass(frozen=True)
class Mission:
    world: World
    instruction: str | None
    stl: str | None
    name: str
    source: str = "<mission>"


# --------------------------------------------------------------------------- loading

MAX_COORD = 100_000.0   # m: a local ENU workspace spans at most 100 km from its origin
MAX_REGIONS = 1000
MAX_VERTICES = 256
DT_RANGE = (0.01, 60.0)  # s
_VEHICLE_LIMIT = 100.0   # m/s and m/s^2: well above any multirotor
_ALT_RANGE = (-500.0, 9000.0)  # m above the ellipsoid for the origin

_WORLD_FIELDS = {"name", "origin", "dt", "workspace", "planar_altitude", "start", "vehicle", "regions", "description"}
_MISSION_FIELDS = {"name", "world", "instruction", "stl", "description"}
_REGION_FIELDS = {"name", "kind", "aliases", "box", "polygon", "polygon_latlon", "z", "description"}


class _Reader:
    def __init__(self, doc: Located, base: tuple = ()):
        self.doc = doc
        self.base = base

    def fail(self, path: tuple, msg: str, expected: str | None = None) -> WorldError:
        full = self.base + path
        return WorldError(f"{field_name(full)}: {msg}", where=self.doc.where(full), expected=expected)

    def get(self, path: tuple) -> Any:
        d = self.doc.data
        for p in self.base + path:
            d = d[p]
        return d

    def mapping(self, path: tuple, allowed: set[str], required: set[str]) -> dict:
        d = self.get(path)
        if not isinstance(d, dict):
            raise self.fail(path, f"expected a mapping, got {type(d).__name__}")
        for k in d:
            if k not in allowed:
                raise self.fail(path + (k,), f"unknown field {k!r}", expected="one of " + ", ".join(sorted(allowed)))
        for k in sorted(required):
            if k not in d:
                raise self.fail(path, f"missing field {k!r}")
        return d

    def number(self, path: tuple, positive: bool = False, limit: float = MAX_COORD) -> float:
        v = self.get(path)
        if isinstance(v, str) and re.fullmatch(r"[-+]?\d+[eE][-+]?\d+", v.strip()):
            raise self.fail(path, f"{v!r} is text in YAML 1.1", expected="a number with a point, e.g. 1.0e+3")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise self.fail(path, f"expected a number, got {v!r}")
        if positive and v <= 0:
            raise self.fail(path, f"must be positive, got {v}")
        if abs(v) > limit:
            raise self.fail(path, f"{v} is out of range", expected=f"a magnitude of at most {limit:g}")
        return float(v)

    def text(self, path: tuple) -> str:
        v = self.get(path)
        if not isinstance(v, str) or not v.strip():
            raise self.fail(path, f"expected non-empty text, got {v!r}")
        return v

    def vector(self, path: tuple, sizes: tuple[int, ...]) -> list[float]:
        v = self.get(path)
        if not isinstance(v, list) or len(v) not in sizes:
            raise self.fail(path, f"expected a list of {' or '.join(map(str, sizes))} numbers, got {v!r}")
        return [self.number(path + (i,)) for i in range(len(v))]

    def interval(self, path: tuple) -> tuple[float, float]:
        a, b = self.vector(path, (2,))
        if not a < b:
            raise self.fail(path, f"empty interval [{a}, {b}]", expected="[min, max] with min < max")
        return a, b


def load_world(path: str | Path) -> World:
    """Load a world file, or the world of a mission file (accepted wherever a world is)."""
    doc = load_located(path)
    if isinstance(doc.data, dict) and "world" in doc.data:
        return _load_mission(path, doc).world
    return _world_from(doc, (), Path(path).parent)


def load_mission(path: str | Path) -> Mission:
    """A mission file: a world (inline or by path) with its instruction and STL."""
    return _load_mission(path, load_located(path))


def _load_mission(path: str | Path, doc: Located) -> Mission:
    r = _Reader(doc)
    d = r.mapping((), _MISSION_FIELDS, {"world"})
    w = d["world"]
    if isinstance(w, str):
        wpath = (Path(path).parent / w)
        if not wpath.is_file():
            raise r.fail(("world",), f"world file {w!r} not found next to the mission")
        wdoc = load_located(wpath)
        if isinstance(wdoc.data, dict) and "world" in wdoc.data:   # also breaks a mission naming itself
            raise r.fail(("world",), f"{w!r} is a mission file, not a world file",
                         expected="a world file (a mission's world: names a world, never another mission)")
        world = _world_from(wdoc, (), wpath.parent)
    elif isinstance(w, dict):
        world = _world_from(doc, ("world",), Path(path).parent)
    else:
        raise r.fail(("world",), "expected a relative path or an inline world mapping")
    instruction = r.text(("instruction",)) if "instruction" in d else None
    stl = r.text(("stl",)) if "stl" in d else None
    name = r.text(("name",)) if "name" in d else Path(path).name.split(".")[0]
    return Mission(world, instruction, stl, name, source=str(path))


def _world_from(doc: Located, base: tuple, folder: Path) -> World:
    r = _Reader(doc, base)
    d = r.mapping((), _WORLD_FIELDS, {"name", "origin", "workspace", "start", "regions"})
    name = r.text(("name",))
    o = r.mapping(("origin",), {"lat", "lon", "alt"}, {"lat", "lon"})
    lat, lon = r.number(("origin", "lat")), r.number(("origin", "lon"))
    if not -90 <= lat <= 90:
        raise r.fail(("origin", "lat"), f"latitude {lat} out of range", expected="-90..90 degrees")
    if not -180 <= lon <= 180:
        raise r.fail(("origin", "lon"), f"longitude {lon} out of range", expected="-180..180 degrees")
    alt = r.number(("origin", "alt")) if "alt" in o else 0.0
    if not _ALT_RANGE[0] <= alt <= _ALT_RANGE[1]:
        raise r.fail(("origin", "alt"), f"altitude {alt} out of range", expected="-500..9000 m")
    origin = GeoPoint(lat, lon, alt)
    dt = r.number(("dt",), positive=True) if "dt" in d else 1.0
    if not DT_RANGE[0] <= dt <= DT_RANGE[1]:
        raise r.fail(("dt",), f"time step {dt} s out of range", expected=f"{DT_RANGE[0]:g}..{DT_RANGE[1]:g} s")
    r.mapping(("workspace",), {"x", "y", "z"}, {"x", "y", "z"})
    (x0, x1), (y0, y1), (z0, z1) = (r.interval(("workspace", k)) for k in "xyz")
    lo, hi = (x0, y0, z0), (x1, y1, z1)
    planar = r.number(("planar_altitude",)) if "planar_altitude" in d else None
    if planar is not None and not z0 <= planar <= z1:
        raise r.fail(("planar_altitude",), f"altitude {planar} outside the workspace z range [{z0}, {z1}]")
    vehicle = _vehicle(r, d)
    start = _start(r, d, lo, hi, planar)
    regions = _regions(r, lo, hi, origin)
    return World(name, origin, lo, hi, dt, start, vehicle, regions, planar, source=doc.where(base))


def _vehicle(r: _Reader, d: dict) -> VehicleProfile:
    if "vehicle" not in d:
        return PROFILES["m300_sim"]
    v = d["vehicle"]
    if isinstance(v, str):
        if v not in PROFILES:
            raise r.fail(("vehicle",), f"unknown vehicle profile {v!r}", expected="one of " + ", ".join(PROFILES))
        return PROFILES[v]
    fields = {"name", "base", "v_max", "a_max", "v_up_max", "v_down_max", "a_z_max"}
    m = r.mapping(("vehicle",), fields, set())
    base = PROFILES[m.get("base", "m300_sim")] if m.get("base", "m300_sim") in PROFILES else None
    if base is None:
        raise r.fail(("vehicle", "base"), f"unknown base profile {m['base']!r}",
                     expected="one of " + ", ".join(PROFILES))
    vals = {k: getattr(base, k) for k in ("v_max", "a_max", "v_up_max", "v_down_max", "a_z_max")}
    for k in vals:
        if k in m:
            vals[k] = r.number(("vehicle", k), positive=True, limit=_VEHICLE_LIMIT)
    return VehicleProfile(m.get("name", base.name + "-custom"), **vals)


def _start(r: _Reader, d: dict, lo, hi, planar) -> State:
    r.mapping(("start",), {"position", "velocity"}, {"position"})
    p = r.vector(("start", "position"), (2, 3))
    if len(p) == 2:
        if planar is None:
            raise r.fail(("start", "position"), "a 2-D start needs planar_altitude", expected="[x, y, z]")
        p = p + [planar]
    elif planar is not None:
        p[2] = planar
    v = r.vector(("start", "velocity"), (2, 3)) if "velocity" in d["start"] else [0.0, 0.0, 0.0]
    if len(v) == 2:
        v = v + [0.0]
    if not all(lo[i] <= p[i] <= hi[i] for i in range(3)):
        raise r.fail(("start", "position"), f"start {p} is outside the workspace {list(lo)}..{list(hi)}")
    return State((p[0], p[1], p[2]), (v[0], v[1], v[2]))


def _regions(r: _Reader, lo, hi, origin: GeoPoint) -> tuple[Region, ...]:
    items = r.get(("regions",))
    if not isinstance(items, list):
        raise r.fail(("regions",), "expected a list of regions")
    if len(items) > MAX_REGIONS:
        raise r.fail(("regions",), f"{len(items)} regions", expected=f"at most {MAX_REGIONS}")
    frame = LocalFrame(origin)
    out: list[Region] = []
    seen: dict[str, tuple] = {}
    for i, _ in enumerate(items):
        path = ("regions", i)
        m = r.mapping(path, _REGION_FIELDS, {"name", "kind"})
        name = r.text(path + ("name",))
        kind = r.text(path + ("kind",))
        if kind not in KINDS:
            raise r.fail(path + ("kind",), f"unknown kind {kind!r}", expected="one of " + ", ".join(sorted(KINDS)))
        aliases = m.get("aliases", [])
        if not isinstance(aliases, list) or not all(isinstance(a, str) and a.strip() for a in aliases):
            raise r.fail(path + ("aliases",), "expected a list of names")
        for j, n in enumerate([name] + aliases):
            k = name_key(n)
            fpath = path + (("name",) if j == 0 else ("aliases", j - 1))
            if k in seen and seen[k] != path:     # (one region may spell its name twice: "neighbour's", "neighbours'")
                raise r.fail(fpath, f"name {n!r} is already used by region {field_name(seen[k])}",
                             expected="names and aliases unique across regions")
            seen[k] = path
        shapes = [s for s in ("box", "polygon", "polygon_latlon") if s in m]
        if len(shapes) != 1:
            raise r.fail(path, f"needs exactly one shape, got {shapes or 'none'}",
                         expected="box, polygon or polygon_latlon")
        zr = r.interval(path + ("z",)) if "z" in m else (lo[2], hi[2])
        if shapes[0] == "box":
            r.mapping(path + ("box",), {"x", "y", "z"}, {"x", "y"})
            (bx0, bx1), (by0, by1) = r.interval(path + ("box", "x")), r.interval(path + ("box", "y"))
            if "z" in m["box"]:
                zr = r.interval(path + ("box", "z"))
            shape = Prism.box(bx0, bx1, by0, by1, *zr)
        else:
            pts = m[shapes[0]]
            if not isinstance(pts, list):
                raise r.fail(path + (shapes[0],), "expected a list of vertices")
            if len(pts) > MAX_VERTICES:
                raise r.fail(path + (shapes[0],), f"{len(pts)} vertices", expected=f"at most {MAX_VERTICES}")
            verts = [r.vector(path + (shapes[0], j), (2,)) for j in range(len(pts))]
            if shapes[0] == "polygon_latlon":
                enu = frame.to_enu(np.array([v[0] for v in verts]), np.array([v[1] for v in verts]), origin.alt)
                verts = [[e[0], e[1]] for e in enu]
            try:
                shape = Prism(convex_polygon(verts, where=r.doc.where(r.base + path + (shapes[0],))), *zr)
            except WorldError as e:
                raise WorldError(f"{field_name(r.base + path + (shapes[0],))}: {e.message}", where=e.where,
                                 expected=e.expected) from None
        blo, bhi = shape.bounds()
        tol = 1e-6
        if np.any(blo < np.array(lo) - tol) or np.any(bhi > np.array(hi) + tol):
            raise r.fail(path, f"region {name!r} extends outside the workspace "
                               f"({np.round(blo, 3).tolist()}..{np.round(bhi, 3).tolist()} "
                               f"not within {list(lo)}..{list(hi)})")
        out.append(Region(name, kind, shape, tuple(aliases)))
    return tuple(out)
