"""skyspec station [FILE] (alias: skyspec ui): the ground station's desktop window, opened on a
world or mission file, or on the embedded defaults (the SAR mission) with none."""
from __future__ import annotations

import time
from pathlib import Path

from skyspec.missions.errors import InputError
from skyspec.missions.world import load_mission, load_world

DEFAULT = Path(__file__).resolve().parents[2] / "missions" / "examples" / "sar.mission.yaml"


def register(sub) -> None:
    """Add `skyspec station` (alias `ui`): the file to open, the vehicle link, the session log."""
    p = sub.add_parser("station", aliases=["ui"],
                       help="the ground station window: instruction -> STL -> plan -> verify -> fly, with the vehicle")
    p.add_argument("file", nargs="?", help="a world or mission file (default: the embedded SAR mission)")
    p.add_argument("--world", help="a world file")
    p.add_argument("--mission", help="a mission file (world, instruction, STL)")
    p.add_argument("--spec", help="STL text to start from (overrides the mission's)")
    p.add_argument("--connect", help="a vehicle's MAVLink URL (default: the embedded SITL, started by the station)")
    p.add_argument("--no-connect", action="store_true", help="start without a vehicle link")
    p.add_argument("--signing-key", help="with --connect: sign the link (MAVLink 2) with the 32-byte key in this "
                                         "file (raw or 64 hex digits), as skyspec fly does; never shown or logged")
    p.add_argument("--log", help="record the session here (default: skyspec-station-<time>.mcap)")
    p.add_argument("--sitl-speed", type=float, default=1.0, help="the embedded SITL's real-time factor (default 1)")
    p.add_argument("--quit-after", type=float, metavar="SECONDS",
                   help="close the window after SECONDS, as File > Quit does (a smoke test of an installation)")
    p.set_defaults(handler=run)


def _load(path: str):
    """A mission file when it has a mission's fields, else a world file."""
    import yaml
    try:
        doc = yaml.safe_load(Path(path).read_text()) or {}
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}", where=path, expected="a world or mission file") from None
    except yaml.YAMLError:
        doc = {}
    if isinstance(doc, dict) and ("world" in doc or "stl" in doc or "instruction" in doc):
        m = load_mission(path)
        return m.world, m.instruction or "", m.stl or ""
    return load_world(path), "", ""


def run(args) -> int:
    """Open the station window on the file (or the embedded SAR mission) until it is closed; Qt's exit code."""
    from skyspec.gcs.link import link_options
    given = [x for x in (args.file, args.world, args.mission) if x]
    if len(given) > 1:
        raise InputError("more than one file given", where="station", expected="one world or mission file")
    if args.sitl_speed <= 0:
        raise InputError(f"--sitl-speed {args.sitl_speed} is not positive", where="--sitl-speed", expected="> 0")
    if args.quit_after is not None and args.quit_after <= 0:
        raise InputError(f"--quit-after {args.quit_after} is not positive", where="--quit-after", expected="> 0")
    key = link_options(args.connect, args.signing_key)
    if args.world:
        world, instruction, stl = load_world(args.world), "", ""
    else:
        world, instruction, stl = _load(args.mission or args.file or str(DEFAULT))
    log = args.log or f"skyspec-station-{time.strftime('%Y%m%d-%H%M%S')}.mcap"
    from skyspec.gcs import window
    return window.run(world, instruction, args.spec or stl, log, False if args.no_connect else args.connect,
                      args.sitl_speed, key, args.quit_after)
