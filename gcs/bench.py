"""End-to-end measurements for docs/benchmarks.md ("## End to end"):

    python -m skyspec.gcs.bench [--runs 20] [--wind 5] [--out DIR]

1. Search and rescue through the whole station (`gcs.pipeline.run` on the SAR mission:
   translate when a model is installed, else the mission's STL; plan, compile, upload, fly in
   the SITL, verify, log), per stage, against the mission's own duration (the real-time baseline).
2. N Monte-Carlo verification runs with wind, turbulence 1 and 0.3 m GPS noise on the same
   compiled mission, against N times the first run (the per-run cost) and against real time.
Prints a markdown block.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from skyspec.missions.world import load_mission

from .pipeline import Request, run
from .plot import result_png
from .verify import SITL_SPEED, monte_carlo, verify

SAR = Path(__file__).resolve().parent.parent / "missions" / "examples" / "sar.mission.yaml"


def main(argv=None) -> int:
    """Measure the SAR mission end to end and the Monte-Carlo verification runs; print the markdown block."""
    ap = argparse.ArgumentParser(prog="python -m skyspec.gcs.bench")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--wind", type=float, default=5.0)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", default="/tmp/skyspec-bench")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    m = load_mission(SAR)
    translated = True
    try:
        from skyspec import translator
        translator.translate(m.instruction, m.world)
    except Exception as e:  # noqa: BLE001 - reported in the table, the rest still measured
        translated, why = False, str(e).split("(")[0].strip()
    t0 = time.perf_counter()
    res = run(Request(m.world, m.instruction, None if translated else m.stl, log=out / "sar.mcap",
                      plan_file=out / "sar.plan", time_limit=a.time_limit))
    wall = time.perf_counter() - t0
    result_png(out / "sar.png", res)
    v = res.verification
    mission_s = res.spec.horizon * res.spec.world.dt
    lines = ["### Search and rescue, end to end (`gcs.pipeline.run`, SITL at "
             f"{SITL_SPEED:.0f}x real time)", "",
             "| stage | wall s |", "|---|---|"]
    lines += [f"| {k[:-2]} | {v_:.2f} |" for k, v_ in res.timings.items()]
    lines += [f"| **total** | **{wall:.2f}** |", "",
              f"translator: {'model' if translated else 'not available (' + why + '); STL from the mission file'}; "
              f"plan {res.plan.status}, robustness {res.plan.robustness:.2f} m; {len(res.compiled.mission.items)} "
              f"mission items; verification {v.verdict} ({v.mode}) with a flown margin of {v.worst.robustness:.2f} m; "
              f"the {mission_s:.0f} s mission took {wall:.1f} s wall = {wall / mission_s:.2f} x its own duration.",
              ""]
    # Monte-Carlo on the compiled mission (or the stream the pipeline settled on).
    from skyspec.missions.compile import offboard_stream
    stream = offboard_stream(res.plan, res.spec.world) if v.mode == "offboard" else None
    dist = monte_carlo(a.runs, a.wind, seed=1)
    t1 = time.perf_counter()
    walls = []
    mc = verify(res.spec, None if stream else res.compiled, stream, dist, plan=res.plan,
                on_run=lambda i, r: walls.append(r.wall_s))
    mc_wall = time.perf_counter() - t1
    lines += [f"### {a.runs} Monte-Carlo runs, wind {a.wind:.0f} m/s +-20% from random directions, turbulence 1, "
              f"GPS noise 0.3 m ({mc.mode})", "",
              "| runs | passed | worst margin m | total wall s | per run s (min/max) | vs real time |",
              "|---|---|---|---|---|---|",
              f"| {a.runs} | {mc.pass_fraction:.0%} | {mc.worst.robustness:.2f} | {mc_wall:.1f} | "
              f"{min(walls):.1f} / {max(walls):.1f} | {a.runs * mission_s / mc_wall:.1f}x |", ""]
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
