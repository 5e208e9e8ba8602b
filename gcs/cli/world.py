"""skyspec world check FILE"""
from __future__ import annotations

from skyspec.missions.world import load_world

from . import emit


def register(sub) -> None:
    """Add `skyspec world check`."""
    p = sub.add_parser("world", help="world files")
    s = p.add_subparsers(dest="world_verb", required=True)
    c = s.add_parser("check", help="validate a world or mission file and summarise it")
    c.add_argument("file")
    c.add_argument("--json", action="store_true")
    c.set_defaults(handler=check)


def check(args) -> int:
    """Validate a world or mission file and summarise it: origin, workspace, start, vehicle, regions by kind."""
    w = load_world(args.file)
    s = w.summary()
    lines = [f"world {w.name!r}: OK ({args.file})",
             f"  origin {w.origin.lat:.7f}, {w.origin.lon:.7f}, {w.origin.alt:.1f} m above the ellipsoid "
             f"({w.origin.amsl:.1f} m AMSL)",
             f"  workspace x {w.lo[0]}..{w.hi[0]}  y {w.lo[1]}..{w.hi[1]}  z {w.lo[2]}..{w.hi[2]} m, dt {w.dt} s"
             + (f", planar at {w.planar_altitude} m" if w.planar else ""),
             f"  start {list(w.start.p)}  vehicle {w.vehicle.name} (v_max {w.vehicle.v_max} m/s, a_max {w.vehicle.a_max} m/s^2)"]
    for kind, names in s["regions_by_kind"].items():
        lines.append(f"  {kind:14s} {', '.join(names)}")
    emit(args, s, "\n".join(lines))
    return 0
