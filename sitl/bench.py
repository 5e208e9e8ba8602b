"""SITL benchmarks: `python -m skyspec.sitl.bench [--out docs/benchmarks.md]`.

1. Real-time factor with the controller in the loop (a waypoint mission, as fast as possible),
   against the bare JSBSim airframe stepped with fixed throttle (the engine's own cost).
2. Tracking error of 1 s-sampled plans (|v| <= 5 m/s, |a| <= 1 m/s^2) streamed as offboard
   setpoints with feed-forward (p, v, a), calm and in 8 m/s wind, against position-only
   setpoints (the baseline without feed-forward).
3. A ~60 s mission uploaded and flown through MAVSDK over loopback, wall time, against the
   same mission flown through the Python API (no MAVLink).
The MAVSDK import lives here only: this is a measurement harness, not part of the vehicle.
"""
from __future__ import annotations

import argparse
import asyncio
import platform
import socket
import time
from pathlib import Path

import numpy as np

from skyspec.missions.markdown import replace_section

from .environment import Environment
from .mission import NAV_TAKEOFF, NAV_WAYPOINT, Item
from .physics import Physics
from .reference import demo_plan, fly_offboard
from .vehicle import Vehicle

NAN = float("nan")
LEG = 60.0      # metres per side of the benchmark mission square


def square(v: Vehicle):
    h = v.home
    return [(h[0] + LEG, h[1], 10.0), (h[0] + LEG, h[1] + LEG, 10.0), (h[0], h[1] + LEG, 10.0), (h[0], h[1], 10.0)]


def rtf() -> dict:
    v = Vehicle(seed=1)
    pts = square(v)
    v.upload_mission([Item(0, NAV_TAKEOFF, (0, 0, 0, 0), None, None, 10.0)] +
                     [Item(i + 1, NAV_WAYPOINT, (0, 0, 0, NAN), *p) for i, p in enumerate(pts)])
    v.arm()
    v.set_mode("MISSION")
    t0 = time.perf_counter()
    while not v.commander.mission_done and v.time < 600:
        v.run_for(1.0)
    wall = time.perf_counter() - t0
    sim = v.time
    ph = Physics(v.frame, v.home)
    n = int(sim / ph.dt)
    t1 = time.perf_counter()
    for _ in range(n):
        ph.step([0.47] * 4)
    bare = time.perf_counter() - t1
    return {"sim_s": sim, "wall_s": wall, "rtf": sim / wall, "bare_rtf": sim / bare}


def tracking(wind: tuple[float, float], feed_forward: bool, seed: int, turbulence: int = 0) -> tuple[float, float]:
    v = Vehicle(seed=seed, env=Environment(wind=wind, turbulence=turbulence))
    v.arm()
    v.takeoff(10.0)
    v.run_until(lambda v: v.mode == "HOLD" and not v.commander.landed, 30)
    v.run_for(5)
    plan = demo_plan((v.truth.p[0], v.truth.p[1], 10.0), seconds=60, seed=seed)
    e = fly_offboard(v, plan, feed_forward)
    return float(np.sqrt(np.mean(e * e))), float(e.max())


async def _mavsdk_mission(speed: float | None) -> dict:
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.action import ActionAsync
    from mavsdk.asyncio.plugins.mission import MissionAsync
    from mavsdk.plugins.mission import MissionItem, MissionPlan
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    v = Vehicle(listen=f"udpout:127.0.0.1:{port}", speed=speed, seed=1).start()
    try:
        async with Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION)) as m:
            await m.add_any_connection(f"udpin://0.0.0.0:{port}")
            system = await m.first_autopilot(timeout_s=15)
            mission, action = MissionAsync(system), ActionAsync(system)
            items = []
            for x, y, z in square(v):
                lat, lon, _ = v.frame.from_enu(np.array([x, y, 0.0]))
                items.append(MissionItem(latitude_deg=float(lat), longitude_deg=float(lon), relative_altitude_m=z,
                                         speed_m_s=5.0, is_fly_through=True, acceptance_radius_m=2.0,
                                         loiter_time_s=0.0, yaw_deg=NAN))
            t0 = time.perf_counter()
            await mission.upload_mission(MissionPlan(items))
            t_up = time.perf_counter() - t0
            await action.arm()
            sim0 = v.time
            await mission.start_mission()
            while not await mission.is_mission_finished():
                await asyncio.sleep(0.02)
            return {"upload_s": t_up, "wall_s": time.perf_counter() - t0, "sim_s": v.commander.mission_done_at - sim0}
    finally:
        v.stop()


def api_mission() -> dict:
    v = Vehicle(seed=1)
    pts = square(v)
    t0 = time.perf_counter()
    v.upload_mission([Item(i, NAV_WAYPOINT, (0, 0, 0, NAN), *p) for i, p in enumerate(pts)])
    v.arm()
    v.set_mode("MISSION")
    sim0 = v.time
    while not v.commander.mission_done:
        v.run_for(0.1)
    return {"wall_s": time.perf_counter() - t0, "sim_s": v.time - sim0}


def report() -> str:
    r = rtf()
    lines = ["## SITL", "",
             f"Measured with `nice -n 10 .venv/bin/python -m skyspec.sitl.bench --out docs/benchmarks.md` "
             f"({platform.processor() or platform.machine()}, shared 2-core machine, "
             f"{time.strftime('%Y-%m-%d', time.gmtime())}). Vehicle: sitl/aircraft/m300 (6.3 kg), 100 Hz lockstep.", "",
             "**Real-time factor**, a 4-waypoint mission (60 m square at 10 m, 5 m/s) flown as fast as possible "
             "through the Python API:", "",
             "| run | simulated | wall | real-time factor |", "|---|---|---|---|",
             f"| vehicle: JSBSim + estimator + commander + cascaded controller | {r['sim_s']:.1f} s "
             f"| {r['wall_s']:.2f} s "
             f"| **{r['rtf']:.0f}x** |",
             f"| baseline: bare JSBSim airframe, fixed throttle | {r['sim_s']:.1f} s "
             f"| {r['sim_s'] / r['bare_rtf']:.2f} s "
             f"| {r['bare_rtf']:.0f}x |", "",
             f"The controller in the loop costs {r['bare_rtf'] / r['rtf']:.1f}x the bare engine; "
             "the target was >= 50x.", "",
             "**Tracking a 1 s-sampled plan** (60 s, |v| <= 5 m/s, |a| <= 1 m/s^2, random turns; `sitl.reference."
             "demo_plan`, seeds 1-3) streamed as offboard setpoints at 100 Hz, horizontal error of the true position "
             "against the plan's continuous reference:", "",
             "| air | setpoints | RMS (mean of 3 plans) | worst max |", "|---|---|---|---|"]
    air = (((0.0, 0.0), 0, "calm"), ((8.0, 0.0), 0, "8 m/s wind (east)"),
           ((8.0, 0.0), 3, "8 m/s wind + JSBSim MIL-F-8785C turbulence, severity 3"))
    for wind, turb, label in air:
        for ff, name in ((True, "p + v + a feed-forward"), (False, "baseline: position only")):
            res = [tracking(wind, ff, seed, turb) for seed in (1, 2, 3)]
            rms, worst = np.mean([a for a, _ in res]), max(b for _, b in res)
            lines.append(f"| {label} | {name} | {rms:.3f} m | {worst:.3f} m |")
    lines += ["", "Target: RMS <= 0.3 m horizontal in calm air.", ""]
    api = api_mission()
    runs = [(speed, asyncio.run(_mavsdk_mission(speed))) for speed in (10.0, 20.0, None)]
    lines += [f"**A {api['sim_s']:.0f} s mission through MAVSDK** (the same square, fly-through waypoints, 5 m/s, "
              "the mission climbing from the ground first: upload with MAVSDK's mission plugin over UDP loopback, "
              "arm, start, wait for `is_mission_finished`; simulated flight = arm to the last MISSION_ITEM_REACHED):",
              "", "| run | simulated flight | upload | wall total |", "|---|---|---|---|"]
    for speed, m in runs:
        lines.append(f"| MAVSDK, speed {'max' if speed is None else f'{speed:g}x'} | {m['sim_s']:.1f} s | "
                     f"{m['upload_s']:.2f} s | **{m['wall_s']:.2f} s** |")
    lines += [f"| baseline: Python API, no MAVLink, as fast as possible | {api['sim_s']:.1f} s | - "
              f"| {api['wall_s']:.2f} s |",
              "", "Target: <= 10 s wall. The vehicle's GCS-facing timers (telemetry rates, link loss) run on wall "
              "time, so MAVSDK sees normal rates at any speed factor.", ""]
    return "\n".join(lines)


def write_section(path: Path, text: str) -> None:
    replace_section(path, "## SITL", text)


def main() -> None:
    p = argparse.ArgumentParser(prog="python -m skyspec.sitl.bench")
    p.add_argument("--out", default=None, help="replace the '## SITL' section of this markdown file")
    args = p.parse_args()
    text = report()
    print(text)
    if args.out:
        write_section(Path(args.out), text)


if __name__ == "__main__":
    main()
