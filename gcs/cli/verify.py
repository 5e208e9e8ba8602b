"""skyspec verify (--mission FILE | --world FILE --stl TEXT) [--qgc FILE] [--offboard] [--repair]
               [--runs N] [--wind E,N | --wind-speed S] [--turbulence K] [--gps-noise M] [--seed S]
               [--log run.mcap] [--png FILE] [--json]

Pre-flight verification: plans the STL (repairs it first with --repair when it is infeasible,
and verifies against the repaired STL; or takes a QGroundControl .plan/.waypoints file with
--qgc), compiles it, flies it in the SITL through MAVSDK and evaluates the flown trajectory's
robustness per subformula. Exit codes: 0 PASS, 4 FAIL, 3 infeasible, 2 bad input."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from skyspec.missions import mission_items as mi, qgc
from skyspec.missions.compile import Compiled, compile_plan, offboard_stream, predict
from skyspec.missions.errors import InputError
from skyspec.missions.feasibility import Limits, require
from skyspec.missions.robustness import robustness
from skyspec.missions.trajectory import Infeasible, Plan

from . import emit, spec_inputs
from .numbers import SEED, TIME_LIMIT, real, whole


def register(sub) -> None:
    """Add `skyspec verify`: the mission, a QGC file to fly instead, disturbances, outputs."""
    p = sub.add_parser("verify", help="fly the mission in the SITL and check the STL on what was flown")
    p.add_argument("--mission", help="mission file: world, instruction and STL")
    p.add_argument("--world", help="world file (overrides the mission's)")
    p.add_argument("--stl", help="STL to verify against (overrides the mission's)")
    p.add_argument("--qgc", help="verify this .plan / .waypoints mission instead of planning one")
    p.add_argument("--offboard", action="store_true", help="fly the plan as an offboard setpoint stream")
    p.add_argument("--repair", action="store_true",
                   help="when the STL is infeasible, repair it (never a safety constraint) and verify the repaired STL")
    p.add_argument("--time-limit", type=TIME_LIMIT, default=30.0, help="planner time limit, s (default 30)")
    add_disturbance_args(p)
    p.add_argument("--log", help="write an MCAP log of the verification")
    p.add_argument("--png", help="write a PNG of planned vs flown")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def add_disturbance_args(p) -> None:
    """The Monte-Carlo flags (runs, wind, turbulence, GPS noise, seed) that verify and fly share."""
    p.add_argument("--runs", type=whole(1, 1000), default=1, help="Monte-Carlo runs (default 1)")
    p.add_argument("--wind", help="mean wind toward east,north in m/s for every run, e.g. 3,0")
    p.add_argument("--wind-speed", type=real(0.0, 50.0), default=0.0,
                   help="Monte-Carlo: wind of this speed (+-20%%) from a random direction per run")
    p.add_argument("--turbulence", type=whole(0, 7), default=None, help="MIL-F-8785C severity 0..7")
    p.add_argument("--gps-noise", type=real(0.0, 100.0), default=None, help="1-sigma horizontal GPS noise, m")
    p.add_argument("--seed", type=SEED, default=0)
    p.add_argument("--speed", type=real(0.0, 1000.0, lo_open=True), default=None, help="SITL real-time factor (default 20; an offboard stream flies at most 5x)")


def disturbances(args) -> list:
    """One seeded disturbance per run from the flags; out-of-range flags are located errors."""
    from skyspec.gcs.verify import Disturbance, monte_carlo
    if args.runs < 1:
        raise InputError(f"--runs {args.runs}", where="--runs", expected="at least 1")
    if args.turbulence is not None and not 0 <= args.turbulence <= 7:
        raise InputError(f"--turbulence {args.turbulence}", where="--turbulence", expected="0..7")
    for name in ("gps_noise", "wind_speed", "speed"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v >= 0 and (name != "speed" or v > 0)):
            raise InputError(f"--{name.replace('_', '-')} {v}", where=f"--{name.replace('_', '-')}",
                             expected="a non-negative number" if name != "speed" else "a positive factor")
    wind = (0.0, 0.0)
    if args.wind:
        try:
            wind = tuple(float(x) for x in args.wind.split(","))
            assert len(wind) == 2 and all(math.isfinite(w) and abs(w) <= 50 for w in wind)
        except (ValueError, AssertionError):
            raise InputError(f"--wind {args.wind!r}", where="--wind", expected="EAST,NORTH in m/s (at most 50 each), e.g. 3,0") from None
    turb = args.turbulence if args.turbulence is not None else (1 if args.runs > 1 else 0)
    gps = args.gps_noise if args.gps_noise is not None else (0.3 if args.runs > 1 else 0.0)
    if args.runs > 1 and not args.wind:
        return monte_carlo(args.runs, args.wind_speed, turb, gps, args.seed)
    return [Disturbance(wind, turb, gps, args.seed + i) for i in range(args.runs)]


def check_outputs(args, *flags: str) -> None:
    """Output files must go to an existing folder: refused before anything flies."""
    for flag in flags:
        value = getattr(args, flag.replace("-", "_"), None)
        if value and not Path(value).resolve().parent.is_dir():
            raise InputError(f"folder {Path(value).parent} does not exist", where=f"--{flag}",
                             expected="a file in an existing folder")


def speed_of(args):
    """The SITL's real-time factor: --speed, else the verification default."""
    from skyspec.gcs.verify import SITL_SPEED
    return args.speed if args.speed is not None else SITL_SPEED


def compiled_from_file(path: str, spec) -> Compiled:
    """A mission someone else wrote, with its described path on the STL's time grid."""
    m = qgc.read_mission_file(path)
    if m.home is None:
        raise InputError("the mission file has no home position", where=path, expected="plannedHomePosition")
    if not m.items or m.items[0].command != mi.Cmd.NAV_TAKEOFF:
        raise InputError(f"the mission starts with {m.items[0].name if m.items else 'nothing'}", where=f"{path}: item 0",
                         expected="NAV_TAKEOFF (plan time 0 is the end of the takeoff)")
    times = spec.world.dt * np.arange(spec.horizon + 1)
    pred = predict(m, spec.world, times)
    rho = robustness(spec, pred)
    return Compiled(m, (), pred, rho, rho, 0.0, 0.0)


def run(args) -> int:
    """Plan (or read the QGC file), compile, fly in the SITL and judge the STL on the flight: 0 PASS, 4 FAIL."""
    from skyspec import planner
    from skyspec.gcs.logbook import Logbook
    from skyspec.gcs.verify import verify
    mission, world, spec = spec_inputs(args, "verify", flag="stl")
    check_outputs(args, "log", "png")
    dist = disturbances(args)
    plan, repaired = None, None
    if args.qgc:
        compiled = compiled_from_file(args.qgc, spec)
    else:
        options = planner.PlanOptions(time_limit=args.time_limit)
        plan = planner.plan(world, spec, options)
        if not isinstance(plan, Plan) and args.repair:
            rep = planner.repair(spec, mission.instruction if mission else None, options=options,
                                 time_limit=args.time_limit)
            if rep.status == "repaired":
                if not args.json:
                    print(f"repaired: {rep.message} -> {rep.repaired.dataset}", flush=True)
                spec, plan, repaired = rep.repaired, rep.plan, rep.repaired.dataset
            elif rep.status == "feasible":      # the repair's own solve found a plan (the first one ran out of time)
                plan = rep.plan
            else:
                plan = Infeasible(spec.dataset, rep.status, 0.0, rep.message, rep.diagnosis)
        if not isinstance(plan, Plan):
            emit(args, {"verdict": None, "plan": plan.to_dict()},
                 f"infeasible ({plan.status}): {plan.reason}" + ("" if args.repair else "; try --repair"))
            return 3
        compiled = compile_plan(plan, spec)
    require(compiled.mission, Limits(max_speed=world.vehicle.v_max))      # PX4's pre-upload checks
    stream = offboard_stream(plan, world) if args.offboard and plan is not None else None
    v = verify(spec, None if stream else compiled, stream, dist, speed_of(args), plan=plan,
               on_run=(None if args.json else
                       lambda i, r: print(f"run {i + 1}/{len(dist)}: {'PASS' if r.passed else 'FAIL'} "
                                          f"{r.robustness:+.2f} m" + (f" ({r.error})" if r.error else ""), flush=True)))
    if args.log:
        with Logbook(args.log) as log:
            log.instruction(mission.instruction if mission else None)
            log.stl(spec.dataset, None, spec.paper)
            if plan is not None:
                log.plan(plan.to_dict(), world)
            log.mission(compiled.mission)
            log.scene(world, compiled.mission)
            if v.worst.flight is not None:
                log.telemetry(v.worst.flight, world)
            log.verification(v.to_dict())
    if args.png:
        from skyspec.gcs.plot import planned_vs_flown
        ref = plan.trajectory if plan is not None else compiled.predicted
        planned_vs_flown(args.png, world, ref, [r.flown for r in v.runs if r.flown is not None],
                         title=f"{world.name}: {v.verdict}, worst margin {v.worst.robustness:+.2f} m")
    emit(args, {**v.to_dict(), "repaired_stl": repaired}, text(v))
    return 0 if v.verdict == "PASS" else 4


def text(v) -> str:
    """The verdict, the worst run's margin, and each subformula's margin, for the terminal."""
    from skyspec.gcs.verify import per_subformula_lines
    w = v.worst
    lines = [f"{v.verdict}: {v.spec_text}",
             f"  {v.mode}, {len(v.runs)} run(s), {v.pass_fraction:.0%} passed, worst margin "
             + (f"{w.robustness:+.2f} m" if w.report else f"none ({w.error})")]
    if w.report:
        lines += per_subformula_lines(w.report)
    if v.diagnosis:
        lines.append(f"  why: {v.diagnosis.text}")
    if v.suggestion:
        lines.append(f"  suggestion: {v.suggestion}")
    return "\n".join(lines)
