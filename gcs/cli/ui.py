"""skyspec ui --world FILE | --mission FILE: the mission review window."""
from __future__ import annotations

from missions.world import load_mission, load_world


def register(sub) -> None:
    p = sub.add_parser("ui", help="mission review window: STL, plan, diagnosis, repair choices with operator override")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--world")
    g.add_argument("--mission")
    p.add_argument("--spec", help="STL text (overrides the mission's)")
    p.set_defaults(handler=run)


def run(args) -> int:
    from gcs import ui
    if args.mission:
        m = load_mission(args.mission)
        return ui.run(m.world, args.spec or m.stl or "", m.instruction or "")
    return ui.run(load_world(args.world), args.spec or "")
