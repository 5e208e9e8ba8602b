"""`python -m skyspec.sitl ...`: the same vehicle as `skyspec sitl`, without the gcs package."""
import argparse
import json
import sys

from skyspec.missions.errors import SkyspecError

from .serve import add_arguments, build, serve, system_address


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m skyspec.sitl", description="JSBSim SITL vehicle speaking PX4's MAVLink")
    add_arguments(p)
    args = p.parse_args(argv)
    try:
        v = build(args)
    except SkyspecError as e:
        print(f"sitl: error: {e}", file=sys.stderr)
        return e.exit_code
    print(f"sitl: {v.airframe.name} at the home of {v.world.name!r}; MAVSDK: {system_address(args.listen)}",
          file=sys.stderr)
    print(json.dumps(serve(v, args.duration)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
