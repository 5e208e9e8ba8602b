"""skyspec sitl [--world FILE] [--listen udpout:127.0.0.1:14540] [--speed N] [--wind E,N] [--log telemetry.csv]"""
from __future__ import annotations

import sys

from skyspec.sitl.serve import add_arguments, build, serve, system_address

from . import emit


def register(sub) -> None:
    """Add `skyspec sitl` (the vehicle's own arguments, from skyspec.sitl)."""
    p = sub.add_parser("sitl", help="start the JSBSim SITL vehicle (PX4 over MAVLink) at the world's home")
    add_arguments(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def run(args) -> int:
    """Run the SITL vehicle at the world's home until interrupted, saying where MAVSDK connects."""
    v = build(args)
    addr = system_address(args.listen)
    lat, lon, alt = (float(c) for c in v.frame.from_enu(v.home))
    print(f"sitl: {v.airframe.name} ({v.airframe.mass:.1f} kg) at {lat:.7f}, {lon:.7f}, {alt:.1f} m "
          f"(home of world {v.world.name!r}), speed {'max' if v.speed is None else f'{v.speed:g}x'}; connect MAVSDK with "
          f"system_address={addr!r}. Ctrl-C stops.", file=sys.stderr)
    summary = serve(v, args.duration)
    summary.update(world=v.world.name, listen=args.listen, system_address=addr, log=args.log)
    emit(args, summary, f"sitl: stopped after {summary['sim_time_s']} s simulated in {summary['wall_time_s']} s "
                        f"({summary['real_time_factor']}x), mode {summary['mode']}")
    return 1 if summary["error"] else 0
