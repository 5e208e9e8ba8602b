"""Run a vehicle until stopped: the body of `skyspec sitl` and `python -m skyspec.sitl`, and
``spawn`` to start one as a subprocess (what a GCS test harness or the desktop UI uses)."""
from __future__ import annotations

import math
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from skyspec.missions.errors import InputError
from skyspec.missions.world import load_world

from .mavlink_endpoint import parse_listen
from .physics import AIRCRAFT_ROOT
from .signing import load_key
from .vehicle import DEFAULT_WORLD, Vehicle

DEFAULT_LISTEN = "udpout:127.0.0.1:14540"


def add_arguments(p) -> None:
    p.add_argument("--world", default=str(DEFAULT_WORLD), help="world or mission file; home = its start position")
    p.add_argument("--listen", default=DEFAULT_LISTEN,
                   help="udpout:HOST:PORT (send to a GCS listening there, PX4's way) or udpin:HOST:PORT")
    p.add_argument("--speed", default="1", help="real-time factor N (> 0), or 'max' for as fast as possible")
    p.add_argument("--wind", default="0,0", help="mean wind E,N in m/s (the direction the air moves toward)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--aircraft", default="m300", help="airframe file sitl/aircraft/NAME/NAME.xml")
    p.add_argument("--duration", type=float, default=None, help="stop after this many simulated seconds")
    p.add_argument("--log", default=None, help="write 10 Hz ground-truth telemetry to this CSV file")
    p.add_argument("--signing-key", default=None,
                   help="MAVLink 2 signing: a file of 32 bytes (or 64 hex digits); sign everything sent and refuse "
                        "unsigned or wrongly signed frames")
    p.add_argument("--any-peer", action="store_true",
                   help="answer whoever spoke last (default: only the station heard first)")


def system_address(listen: str) -> str:
    """The MAVSDK connection string that talks to a vehicle started with ``listen``."""
    kind, host, port = parse_listen(listen)
    return f"udpin://0.0.0.0:{port}" if kind == "udpout" else f"udpout://{host}:{port}"


def parse_speed(text: str) -> float | None:
    if str(text).lower() in ("max", "inf", "0"):
        return None
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"--speed {text!r}", expected="a positive real-time factor or 'max'")
    return v


def parse_wind(text: str) -> tuple[float, float]:
    try:
        e, n = (float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"--wind {text!r}", expected="E,N in m/s, e.g. 3,-1.5") from None
    if not (math.isfinite(e) and math.isfinite(n)):
        raise InputError(f"--wind {text!r}", expected="finite E,N in m/s")
    return e, n


def build(args) -> Vehicle:
    if not 0 <= args.seed < 2**32:
        raise InputError(f"--seed {args.seed}", where="--seed", expected="0..4294967295")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError(f"--duration {args.duration}", where="--duration", expected="simulated seconds > 0")
    world = load_world(args.world)
    parse_listen(args.listen)
    known = sorted(d.name for d in (AIRCRAFT_ROOT / "aircraft").iterdir() if (d / f"{d.name}.xml").is_file())
    if args.aircraft not in known:
        raise InputError(f"--aircraft {args.aircraft!r}: no such airframe", expected="one of " + ", ".join(known))
    try:
        key = load_key(args.signing_key) if args.signing_key else None
        return Vehicle(world, listen=args.listen, speed=parse_speed(args.speed), wind=parse_wind(args.wind),
                       seed=args.seed, log=args.log, aircraft=args.aircraft, signing_key=key, any_peer=args.any_peer)
    except OSError as e:
        raise InputError(f"cannot open {args.listen}: {e.strerror}", expected="a free UDP port") from None


def serve(vehicle: Vehicle, duration: float | None = None) -> dict:
    """Run until ``duration`` simulated seconds, SIGTERM or Ctrl-C; returns a summary."""
    stop = {"now": False}

    def on_term(*_):
        stop["now"] = True
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, on_term)
    wall0 = time.perf_counter()
    vehicle.start()
    try:
        while not stop["now"] and vehicle.error is None:
            if duration is not None and vehicle.time >= duration:
                break
            time.sleep(0.02)
    except KeyboardInterrupt:
        pass
    finally:
        vehicle.stop()
    wall = time.perf_counter() - wall0
    return {"sim_time_s": round(vehicle.time, 3), "wall_time_s": round(wall, 3),
            "real_time_factor": round(vehicle.time / wall, 2) if wall > 0 else None,
            "mode": vehicle.mode, "armed": vehicle.armed, "error": repr(vehicle.error) if vehicle.error else None}


def spawn(world: str | Path | None = None, listen: str = DEFAULT_LISTEN, speed: float | str = 1,
          wind: tuple[float, float] = (0.0, 0.0), seed: int = 0, log: str | Path | None = None,
          duration: float | None = None, aircraft: str = "m300") -> subprocess.Popen:
    """Start a vehicle in a subprocess (`python -m skyspec.sitl ...`); stop it with ``.terminate()``."""
    cmd = [sys.executable, "-m", "skyspec.sitl", "--world", str(world or DEFAULT_WORLD), "--listen", listen,
           "--speed", str(speed), "--wind", f"{wind[0]},{wind[1]}", "--seed", str(seed), "--aircraft", aircraft]
    if log:
        cmd += ["--log", str(log)]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    return subprocess.Popen(cmd, cwd=Path(__file__).resolve().parent.parent)
