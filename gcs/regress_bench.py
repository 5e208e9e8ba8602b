"""Regression-suite throughput (issue 19): `python -m skyspec.gcs.regress_bench --out docs/benchmarks.md`.

The same flights (the example suite's missions in its first wind cells), planned and flown by one
local worker (the baseline), two local workers and Ray on a local 2-CPU instance (started before
the planning, as `skyspec regress` starts it, and started only when the flights begin), one
after another, in rounds (the best round of each is reported, and every round); flights per
minute of the flying (what is left of the engine's start-up after the planning, and its stop,
included) and the total wall, planning included. The results of every run are compared flight by
flight. Then the whole example suite (5 missions x 4 wind cells x 5 seeds), planning included,
with 2 workers. The machine's load average is recorded around each measurement: the 2 cores
are shared, and a busy neighbour takes what a second worker would have had.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import platform
import sys
import time
from pathlib import Path

from skyspec.missions.markdown import replace_section

from .regress.engines import LocalEngine, RayEngine
from .regress.prepare import prepare
from .regress.runner import run_suite, tasks_of
from .regress.suite import load_suite

EXAMPLE = Path(__file__).resolve().parent.parent / "missions" / "examples" / "examples.suite.yaml"
HEADING = "## Regression suites (issue 19)"


def _load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def throughput(make, suite, early: bool = True) -> dict:
    """Plan the suite's missions and fly them on one engine, entered before the planning (``early``: a local Ray
    instance comes up meanwhile) or not (Ray starts when the flights begin); walls, the load, each result."""
    load0 = _load()
    got = []
    engine = make()
    t0 = time.perf_counter()
    with engine if early else contextlib.nullcontext():
        prepared = [prepare(m) for m in suite.missions]
        t1 = time.perf_counter()
        engine.run(prepared, list(suite.cells), tasks_of(suite, prepared), False, got.append)
        t2 = time.perf_counter()
    t3 = time.perf_counter()
    fly = t3 - t1
    stop = engine.stop_s if isinstance(engine, RayEngine) else t3 - t2     # inside run() when Ray started there
    return {"plan_s": t1 - t0, "fly_s": fly, "startup_s": engine.startup_s, "stop_s": stop, "total_s": t3 - t0,
            "per_min": len(got) / fly * 60, "load": f"{load0} -> {_load()}", "results": {o.task: o.result() for o in got}}


ENGINES = (("local, 1 worker (baseline)", lambda: LocalEngine(1), True),
           ("local, 2 workers", lambda: LocalEngine(2), True),
           ("Ray, local instance, 2 CPUs, started before planning", lambda: RayEngine("local", 2), True),
           ("Ray, local instance, 2 CPUs, started when the flights begin", lambda: RayEngine("local", 2), False))


def main(argv=None) -> int:
    """Measure the engines in rounds and the whole example suite; print (or write) the markdown section."""
    ap = argparse.ArgumentParser(prog="python -m skyspec.gcs.regress_bench", description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="replace the regression section of this markdown file")
    ap.add_argument("--cells", type=int, default=4, help="wind cells of the example suite in the throughput runs")
    ap.add_argument("--seeds", type=int, default=3, help="seeds per cell in the throughput runs")
    ap.add_argument("--repeat", type=int, default=2, help="rounds of the engines (the best of each is shown)")
    ap.add_argument("--no-suite", action="store_true", help="skip the whole example suite")
    ap.add_argument("--report", help="write the whole example suite's report (report.md, PNGs) into this folder")
    a = ap.parse_args(argv)
    suite = load_suite(EXAMPLE)
    small = dataclasses.replace(suite, cells=suite.cells[:a.cells], seeds=suite.seeds[:a.seeds])
    flights = len(small.missions) * len(small.cells) * len(small.seeds)
    # rounds of the engines, one after another: the best round of each is the least disturbed by the neighbours
    rounds = [[throughput(make, small, early) for _, make, early in ENGINES] for _ in range(a.repeat)]
    every = [r for rnd in rounds for r in rnd]
    first = every[0]["results"]
    tasks = sorted({t for r in every for t in r["results"]})
    differ = sorted({t for r in every for t in tasks if r["results"].get(t) != first.get(t)})
    for t in differ:
        print("differs:", t, [r["results"].get(t) for r in every], file=sys.stderr)
    same = not differ
    runs = [max((rnd[i] for rnd in rounds), key=lambda r: r["per_min"]) for i in range(len(ENGINES))]
    base = runs[0]
    whole = None
    if not a.no_suite:
        load0 = _load()
        res = run_suite(suite, LocalEngine(2), progress=False)
        whole = (res, f"{load0} -> {_load()}")
        if a.report:
            from .regress import report
            report.write(res, Path(a.report))
    cmd = f"nice -n {os.nice(0)} python -m skyspec.gcs.regress_bench " + " ".join(argv if argv is not None else sys.argv[1:])
    lines = [HEADING, "",
             f"Command: `{cmd.strip()}` ({time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC, "
             f"{platform.machine()}, {os.cpu_count()} cores shared with other engineers' jobs; load average "
             "1/5/15 min before -> after each row; the kernel's autogroup scheduler gives each login session an "
             "equal share of the CPUs, so while other sessions are busy a second worker of ours mostly takes "
             "the first one's time). "
             f"{flights} flights: the example suite's {len(small.missions)} missions x its first {a.cells} wind "
             f"cells x {a.seeds} seeds; each row plans and compiles the {len(small.missions)} missions, then flies "
             "them; each flight a lockstep SITL flight of a ~50-60 s mission, judged like a verification run.", "",
             f"Best of {a.repeat} rounds per engine (rounds alternate the engines; every round's flights/min in the "
             "last column). Flying: from the end of the planning to the engine's end, what is left of its start-up "
             "(local: until the first worker began its first flight; Ray: waiting for the instance and ray.init "
             "connecting to it) and its stop (Ray: the instance and all its processes) included.", "",
             "| engine | planning s | flying s | of it start-up s | of it stop s | flights/min flying | vs 1 worker "
             "| total s | load before -> after | every round, flights/min |", "|---|---|---|---|---|---|---|---|---|---|"]
    for i, ((name, _, _), r) in enumerate(zip(ENGINES, runs)):
        each = ", ".join(f"{rnd[i]['per_min']:.1f}" for rnd in rounds)
        lines.append(f"| {name} | {r['plan_s']:.1f} | {r['fly_s']:.1f} | {r['startup_s']:.1f} | {r['stop_s']:.1f} "
                     f"| {r['per_min']:.1f} | {r['per_min'] / base['per_min']:.2f}x | {r['total_s']:.1f} | {r['load']} "
                     f"| {each} |")
    lines += ["", f"Results flight by flight (verdict, margin, every top-level subformula's margin): "
              f"{'identical' if same else f'{len(differ)} of {len(tasks)} DIFFERENT'} across the engines and every "
              f"round. Targets: 2 workers >= 1.8x one worker ({runs[1]['per_min'] / base['per_min']:.2f}x); Ray "
              f"within 15 % of 2 local workers ({runs[2]['per_min'] / runs[1]['per_min'] - 1:+.0%} flying, "
              f"{runs[1]['total_s'] / runs[2]['total_s'] - 1:+.0%} in total throughput; started when the flights "
              f"begin: {runs[3]['per_min'] / runs[1]['per_min'] - 1:+.0%} flying)."]
    if whole is not None:
        res, load = whole
        d = res.to_dict()
        plan_s = sum(p.plan_s for p in res.prepared)
        lines += ["", f"The example suite `missions/examples/examples.suite.yaml` ({d['flights']} flights), what "
                  f"`skyspec regress missions/examples/examples.suite.yaml --workers 2` runs: **{d['wall_s']:.0f} s** "
                  f"wall ({plan_s:.0f} s of it planning the 5 missions), {d['passed']}/{d['cases']} cases passed, "
                  f"load {load}. Target: at most 600 s."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        replace_section(Path(a.out), HEADING, text)
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
