"""skyspec plan --world FILE (--spec TEXT | --mission FILE) [--encoding E] [--time-limit S]
              [--json] [--out plan.json] [--plot plan.png]

Plans a trajectory for an STL specification (problem P1, SCIP). Exit codes: 0 plan found
(optimal, feasible, or the incumbent at the time limit), 2 bad input (before any solve),
3 proven infeasible (try `skyspec repair`), 1 time limit without any trajectory."""
from __future__ import annotations

import dataclasses
import json
import math

from skyspec.missions.errors import InputError

from . import emit, spec_inputs
from .numbers import SEED, TIME_LIMIT


def register(sub) -> None:
    """Add `skyspec plan`: the mission or world and STL, the encoding and solver limits, outputs."""
    p = sub.add_parser("plan", help="plan a trajectory satisfying an STL specification (MILP in SCIP)")
    p.add_argument("--world", help="world file (or a mission file's world); overrides the mission's world")
    p.add_argument("--spec", help="STL specification (paper or dataset notation); overrides the mission's")
    p.add_argument("--mission", help="mission file: world and STL")
    p.add_argument("--encoding", choices=("compact", "standard"), default="compact",
                   help="compact: fewer binaries (default); standard: a binary per predicate per step (baseline)")
    p.add_argument("--objective", choices=("quadratic", "l1", "gamma"), default="quadratic")
    p.add_argument("--limits", choices=("polygon", "box"), default="polygon",
                   help="speed/acceleration limits: inscribed polygons of the Euclidean norm (default) or per axis")
    p.add_argument("--time-limit", type=TIME_LIMIT, default=60.0, help="CPU seconds of the planner (default 60): a busy machine answers the same, later")
    p.add_argument("--seed", type=SEED, default=0)
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the plan (or the infeasibility) as JSON to this file")
    p.add_argument("--plot", help="write a PNG of the plan")
    p.set_defaults(handler=run)


def run(args) -> int:
    """Plan the STL on the world with SCIP and print the plan; exit 3 when it is infeasible."""
    from skyspec.missions.trajectory import Plan
    from skyspec.planner import PlanOptions, plan
    if not (args.time_limit > 0 and math.isfinite(args.time_limit)):
        raise InputError(f"time limit {args.time_limit}", where="--time-limit", expected="seconds > 0")
    _, world, spec = spec_inputs(args, "plan")
    if args.out or args.plot:   # gcs.cli.verify loads the mission compiler: only when writing files
        from .verify import check_outputs
        check_outputs(args, "out", "plot")
    options = PlanOptions(encoding=args.encoding, objective=args.objective, limits=args.limits,
                          time_limit=args.time_limit, seed=args.seed)
    result = plan(world, spec, options)
    if isinstance(result, Plan):
        payload = result.to_dict()
        if args.plot:
            from skyspec.planner.plot import save_png
            save_png(world, result, args.plot)
        text = (f"plan {result.status}: gamma {result.gamma:.3f} m, robustness {result.robustness:.3f} m "
                f"(independent check), {result.solve_time_s:.2f} s"
                + (f", first trajectory after {result.first_feasible_s:.2f} s" if result.first_feasible_s is not None else "")
                + f", gap {result.gap if result.gap is not None else float('nan'):.2%}, {result.binaries} binaries, "
                f"{len(result.trajectory)} samples of {world.dt:g} s")
        code = 0
    else:
        if result.status == "infeasible":   # the diagnosis room's conflict tuples and explanation
            from skyspec.planner import diagnose
            result = dataclasses.replace(result, diagnosis=diagnose(spec, options, time_limit=args.time_limit))
        payload = result.to_dict()
        if result.status == "infeasible":
            payload["hint"] = "run `skyspec repair` with the same --world/--mission/--spec to diagnose and repair it"
            text = (f"infeasible: {result.reason} ({result.solve_time_s:.2f} s).\n"
                    f"diagnosis: {result.diagnosis.explanation}\n"
                    f"hint: {payload['hint']}")
            code = 3
        else:
            text = f"timeout: {result.reason}"
            code = 1
    if args.out:
        try:
            with open(args.out, "w") as fh:
                json.dump(payload, fh, indent=1)
        except OSError as e:
            raise InputError(f"cannot write the plan: {e.strerror or e}", where="--out") from None
    emit(args, payload, text)
    return code

