"""Waypoint missions flown in the SITL against the PX4 model's prediction (issue 18):
`python -m skyspec.gcs.waypoint_bench --out docs/benchmarks.md`.

Each mission (the examples sar, task1, task2, the repaired task3, sar3 and random planner
instances) is planned, compiled (re-timed on missions.px4) and flown once as a waypoint mission
through MAVSDK MissionRaw in the SITL without wind, at 5x real time so that telemetry comes
every ~0.1 s of vehicle time. A waypoint's arrival is measured the same way on the prediction
and on the flight: for a fly-through waypoint the closest approach (within 5 s of the predicted
arrival), for a stop the first time within its acceptance radius (or half its leg, when shorter). Then
Monte-Carlo runs in wind.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

import numpy as np

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import Compiled, compile_plan, item_local, model_track
from skyspec.missions.markdown import replace_section
from skyspec.missions.spec import Spec, bind
from skyspec.missions.trajectory import Plan
from skyspec.missions.world import load_mission

from .flight import Flight
from .verify import Disturbance, evaluate_flight, fly, monte_carlo, verify

EXAMPLES = Path(__file__).resolve().parent.parent / "missions" / "examples"
WINDOW_S = 5.0
GUSTS = 2          # discrete gusts per Monte-Carlo run (half the wind speed, 1 s rise, 2 s, 1 s fall)
TAIL_S = 5.0       # s recorded after the horizon: the last waypoint may be reached after it


def _planned(spec: Spec) -> tuple[Spec, Plan | None, bool]:
    """Planned and compiled as the station does (gcs.pipeline): inside the fence's margin,
    repaired when infeasible, a time-robust plan when the PX4 model's margin is short."""
    from skyspec import planner

    from .pipeline import compile_mission, fenced
    asked = fenced(spec)
    options = planner.PlanOptions()
    r, repaired = planner.plan(asked.world, asked, options), False
    if not isinstance(r, Plan):
        rep = planner.repair(asked)
        if rep.plan is None:
            return spec, None, True
        spec, r, repaired = bind(rep.repaired.formula, spec.world, rep.repaired.horizon), rep.plan, True
    spec, r, _, _ = compile_mission(r, spec, asked, options, repaired)
    return spec, r, repaired


def instances(randoms: int, only: str | None = None) -> list[tuple[str, Spec, Plan | None]]:
    """The benchmark's missions: the examples (repaired when infeasible), sar3 and random families, planned."""
    from skyspec.planner import instances as I
    out = []
    for name in ("sar", "task1", "task2", "task3"):
        if only and not re.search(only, name):
            continue
        m = load_mission(EXAMPLES / f"{name}.mission.yaml")
        spec, r, repaired = _planned(bind(m.stl, m.world))
        out.append((name + (" (repaired)" if repaired else ""), spec, r))
    extra = [I.sar3()] + [I.random_family(3, 4, seed) for seed in range(randoms)]
    for i, inst in enumerate(extra):
        name = inst.name if i == 0 else f"random_3t_4z seed {i - 1}"
        if only and not re.search(only, name):
            continue
        spec, r, _ = _planned(bind(inst.stl, inst.world))
        out.append((name, spec, r))
    return out


def waypoints(c: Compiled, world) -> list[tuple[int, np.ndarray, bool, float]]:
    """(item index, ENU position, is a stop, arrival radius) of each waypoint with a plan time. A
    stop's arrival radius is its acceptance radius, or half its leg when that is shorter: a
    vehicle that starts the leg inside the radius would 'arrive' before it set off."""
    items, out = c.mission.items, []
    prev = item_local(world, c.mission.home, items[0])
    for i, it in enumerate(items):
        if it.command != mi.Cmd.NAV_WAYPOINT:
            continue
        q = item_local(world, c.mission.home, it)
        leg, prev = float(np.linalg.norm(q - prev)), q
        if it.t is None:
            continue
        nxt = next((x for x in items[i + 1:] if x.command != mi.Cmd.DO_CHANGE_SPEED), None)
        stop = it.params[0] > 0 or nxt is None or nxt.command != mi.Cmd.NAV_WAYPOINT
        out.append((i, q, stop, min(float(it.params[1]), 0.5 * leg) if stop else float(it.params[1])))
    return out


def arrival(t: np.ndarray, p: np.ndarray, q: np.ndarray, stop: bool, radius: float, near: float) -> float:
    """When the flown path reached waypoint ``q`` near time ``near``: entering its radius for a stop, else closest
    approach."""
    win = (t > near - WINDOW_S) & (t < near + WINDOW_S)
    if not win.any():
        return float("nan")
    d = np.linalg.norm(p[win] - q, axis=1)
    if stop:
        inside = np.nonzero(d <= radius)[0]
        return float(t[win][inside[0]]) if len(inside) else float("nan")
    return float(t[win][int(np.argmin(d))])


def arrival_errors(c: Compiled, world, flight: Flight, telemetry: bool = False) -> list[float]:
    """Flown minus predicted arrival (s) at each waypoint, on the SITL's own record of the
    vehicle (Flight.truth, every 0.1 s of vehicle time) when the flight has one, else (or with
    ``telemetry``) on the telemetry the station received, whose gaps under load reach 0.4 s."""
    tp, pp = model_track(c.mission, world)
    if flight.truth is not None and len(flight.truth) and not telemetry:
        tf, p = flight.truth[:, 0] - flight.t_start, flight.truth[:, 1:4]
    else:
        p, _ = flight.local(world)
        tf = np.asarray(flight.t) - flight.t_start
    out = []
    for _, q, stop, radius in waypoints(c, world):
        k = int(np.argmin(np.linalg.norm(pp - q, axis=1)))
        pred = arrival(tp, pp, q, stop, radius, float(tp[k]))
        out.append(arrival(tf, p, q, stop, radius, pred) - pred)
    return out


def _max_abs(errs: list[float]) -> float | None:
    e = np.abs(np.asarray(errs, dtype=float))
    return float(np.nanmax(e)) if len(e) and not np.isnan(e).all() else None


def measure(name: str, spec: Spec, plan: Plan, runs: int, wind: float) -> dict:
    """Compile and fly one mission (and Monte-Carlo runs in wind): arrival errors and verdicts."""
    c = compile_plan(plan, spec)
    alt = float(c.mission.items[0].alt)
    w0 = time.perf_counter()
    flight = fly(spec.world, c, alt, Disturbance(), speed=5.0, tail_s=TAIL_S)
    _, report, err = evaluate_flight(spec, flight)
    errs = arrival_errors(c, spec.world, flight) if flight.t_start is not None else []
    tel = arrival_errors(c, spec.world, flight, telemetry=True) if flight.t_start is not None else []
    row = {"mission": name, "stl": spec.dataset, "waypoints": len(errs), "predicted_robustness": c.robustness,
           "min_margin_s": min((m for _, m in c.margins), default=None),
           "flown_robustness": report.robustness if report else None, "error": err,
           "max_arrival_error_s": _max_abs(errs), "unmeasured": int(np.isnan(errs).sum()) if errs else 0,
           "arrival_errors_s": [round(e, 3) for e in errs], "max_arrival_error_telemetry_s": _max_abs(tel),
           "arrival_errors_telemetry_s": [round(e, 3) for e in tel], "flight_wall_s": time.perf_counter() - w0,
           "modes": sorted({m for _, m in flight.modes})}
    if runs:
        w1 = time.perf_counter()
        v = verify(spec, c, disturbances=monte_carlo(runs, wind, turbulence=1, gps_noise=0.3, seed=1, gusts=GUSTS), plan=plan)
        row.update(mc_runs=runs, mc_pass=sum(r.passed for r in v.runs), mc_worst=v.worst.robustness,
                   mc_wall_s=time.perf_counter() - w1)
    return row


def report(rows: list[dict], command: str, runs: int, wind: float) -> str:
    """The markdown section of the measurements, with the command that made them."""
    lines = ["## Waypoint missions on the PX4 model (issue 18)", "",
             f"Command: `{command}` ({time.strftime('%Y-%m-%d', time.gmtime())}, 2 cores shared with other jobs). "
             "Each mission planned, compiled (legs re-timed on missions.px4) and flown once as a waypoint mission "
             "(MAVSDK MissionRaw upload, MISSION mode, no offboard) in the SITL without wind at 5x, recorded 5 s past the "
             "horizon; arrival error = flown minus predicted arrival at each waypoint (closest approach; a stop: first "
             "time inside its acceptance radius or half its leg, when shorter), on the SITL's own record of the vehicle "
             "(every 0.1 s of vehicle time) and, in brackets, on the telemetry the station received (~0.1 s, gaps up "
             "to ~0.4 s on this loaded machine). "
             + (f"Monte-Carlo: {runs} runs per mission at 20x in {wind:g} m/s wind (+-20 %, random direction), "
                f"turbulence severity 1, {GUSTS} gusts per run (peak {wind / 2:g} m/s from a random direction at a random "
                "time in 10-60 s of vehicle time; 1 s rise, 2 s, 1 s fall), GPS noise 0.3 m." if runs else ""), "",
             "| mission | waypoints | predicted robustness m | least deadline margin s | flown robustness m | verdict "
             "| max arrival error s (telemetry) | Monte-Carlo pass | worst MC margin m | MC wall s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fr = r["flown_robustness"]
        verdict = "PASS" if fr is not None and fr >= 0 else "FAIL"
        mc = f"{r['mc_pass']}/{r['mc_runs']}" if "mc_runs" in r else "-"
        err = "-" if r["max_arrival_error_s"] is None else f"{r['max_arrival_error_s']:.2f}"
        if r.get("max_arrival_error_telemetry_s") is not None:
            err += f" ({r['max_arrival_error_telemetry_s']:.2f})"
        if r.get("unmeasured"):
            err += f", {r['unmeasured']} not reached in the recording"
        margin = "-" if r["min_margin_s"] is None else f"{r['min_margin_s']:.2f}"
        worst = f"{r['mc_worst']:.2f}" if "mc_worst" in r else "-"
        wall = f"{r['mc_wall_s']:.0f}" if "mc_wall_s" in r else "-"
        lines.append(f"| {r['mission']} | {r['waypoints']} | {r['predicted_robustness']:.2f} | {margin} | "
                     f"{'-' if fr is None else f'{fr:.2f}'} | {verdict} | {err} | {mc} | {worst} | {wall} |")
    return "\n".join(lines) + "\n"


def write_section(path: Path, body: str) -> None:
    """Replace the waypoint section of a markdown file with ``body``."""
    replace_section(path, "## Waypoint missions on the PX4 model", body)


def main(argv=None) -> int:
    """Plan, fly and measure every instance; print or write the section."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out")
    ap.add_argument("--randoms", type=int, default=10)
    ap.add_argument("--runs", type=int, default=20, help="Monte-Carlo runs per mission (0: none)")
    ap.add_argument("--wind", type=float, default=5.0)
    ap.add_argument("--only", help="regular expression on mission names")
    ap.add_argument("--log", default="build/waypoint-bench.jsonl")
    a = ap.parse_args(argv)
    Path(a.log).parent.mkdir(parents=True, exist_ok=True)
    rows = []
    with open(a.log, "w") as log:
        for name, spec, plan in instances(a.randoms, a.only):
            row = measure(name, spec, plan, a.runs, a.wind)
            rows.append(row)
            log.write(json.dumps(row) + "\n")
            log.flush()
            print(json.dumps(row), flush=True)
    body = report(rows, " ".join(["python -m skyspec.gcs.waypoint_bench", *(sys.argv[1:] if argv is None else argv)]), a.runs, a.wind)
    if a.out:
        write_section(Path(a.out), body)
    else:
        print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
