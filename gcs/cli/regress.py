"""skyspec regress SUITE [--workers N | --ray ADDRESS|local] [--junit FILE] [--out DIR] [--mcap] [--json]

A regression suite (docs/regress.md): every mission planned and compiled once, then flown in
the SITL once per disturbance cell and seed, on local worker processes or a Ray cluster.
Writes JUnit XML, a report with PNG plots (--out) and per-flight MCAP logs (--mcap, into --out).
Exit codes: 0 every case met the pass rule, 4 a case did not, 3 a mission could not be planned,
2 bad input (the suite file, a mission, a flag)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

from skyspec.missions.errors import InputError

from . import emit
from .numbers import TIME_LIMIT, whole


def register(sub) -> None:
    """Add `skyspec regress`: the suite, local workers or Ray, JUnit and report outputs."""
    p = sub.add_parser("regress", help="fly a regression suite: missions x disturbances x seeds, JUnit + report")
    p.add_argument("suite", help="suite file (YAML, docs/regress.md)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=whole(1, 256), default=None,
                        help="local worker processes, one SITL each (default: the CPU count)")
    engine.add_argument("--ray", metavar="ADDRESS",
                        help="run the flights on Ray: a cluster address (ray start --head prints it), or 'local'")
    p.add_argument("--ray-cpus", type=whole(1, 1024), default=None,
                   help="with --ray local: CPUs of the local Ray instance (default: all)")
    p.add_argument("--junit", help="write JUnit XML here (one test case per mission x cell)")
    p.add_argument("--out", help="folder for the report (report.md, margins.png, pass_fraction.png) and logs")
    p.add_argument("--mcap", action="store_true", help="an MCAP log per flight, under OUT/flights/")
    p.add_argument("--time-limit", type=TIME_LIMIT, default=120.0,
                   help="planner time limit per mission, s (default 120: a CI machine is often loaded)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def engine_of(args):
    """The engine the flights fan out on: local worker processes, or Ray (local or a cluster's address)."""
    from skyspec.gcs.regress.engines import LocalEngine, RayEngine
    if args.ray_cpus is not None and args.ray != "local":
        raise InputError("--ray-cpus without --ray local", where="--ray-cpus",
                         expected="--ray local --ray-cpus N (a cluster has its own CPUs)")
    if args.ray:
        try:
            import ray  # noqa: F401
        except ImportError:
            raise InputError("Ray is not installed", where="--ray", expected="pip install 'skyspec[regress]'") from None
        return RayEngine(args.ray, args.ray_cpus)
    return LocalEngine(args.workers or os.cpu_count() or 1)


def run(args) -> int:
    """Fly the suite on its engine, write JUnit and the report when asked; the suite's exit code."""
    from skyspec.gcs.regress import report
    from skyspec.gcs.regress.results import junit
    from skyspec.gcs.regress.runner import run_suite
    from skyspec.gcs.regress.suite import load_suite
    if args.mcap and not args.out:
        raise InputError("--mcap without --out", where="--mcap", expected="--out DIR (the logs go to DIR/flights/)")
    if args.junit and not Path(args.junit).resolve().parent.is_dir():
        raise InputError(f"folder {Path(args.junit).parent} does not exist", where="--junit",
                         expected="a file in an existing folder")
    out = Path(args.out) if args.out else None
    if out is not None and out.exists() and not out.is_dir():
        raise InputError(f"{out} is a file", where="--out", expected="a folder (created when missing)")
    suite = load_suite(args.suite)
    engine = engine_of(args)
    say = (lambda s: None) if args.json else (lambda s: print(s, file=sys.stderr, flush=True))
    say(f"{suite.name}: {len(suite.missions)} missions x {len(suite.cells)} cells x {len(suite.seeds)} seeds = "
        f"{suite.flights} flights")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    result = run_suite(suite, engine, out, args.mcap, not args.no_progress, args.time_limit, say)
    if args.junit:
        junit(result, Path(args.junit))
    payload = result.to_dict()
    payload["junit"] = args.junit
    if out is not None:
        payload["report"] = str(report.write(result, out))
    emit(args, payload, text(result, payload))
    return result.exit_code


def text(result, payload: dict) -> str:
    """The verdict line, then each case that did not pass, then where JUnit and the report went."""
    from skyspec.gcs.regress.results import Status
    lines = [f"{payload['verdict']}: suite {result.suite.name}, {payload['passed']}/{payload['cases']} cases passed, "
             f"{payload['flights']} flights in {payload['wall_s']:.0f} s ({payload['flights_per_min']} per min)"]
    lines += [f"  {c.status.value.upper()}: {c.message()}" for c in result.cases if c.status is not Status.PASSED]
    if payload.get("junit"):
        lines.append(f"  JUnit: {payload['junit']}")
    if payload.get("report"):
        lines.append(f"  report: {payload['report']}")
    return "\n".join(lines)
