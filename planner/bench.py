"""Planner benchmarks: `python -m skyspec.planner.bench --out docs/benchmarks.md` (what `make bench` runs).

Every instance of shared/benchmarks/planning.md (parts A and B), the example missions and the
scaling families, each solved in the same run by the baseline (standard encoding: a binary per
predicate per step, both big-M directions, SCIP defaults, no presolve of ours, no warm start)
and by the best configuration (compact encoding, reachability presolve, coarse-to-fine and
robustness-first warm starts). Each solve runs in a fresh process so that its peak memory is
its own. SCIP's clock is set to CPU time: the development machine is shared, and CPU seconds of
one core are what a solve costs; the wall time of the whole call is recorded as well.
"""
from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import platform
import re
import resource
import time
from pathlib import Path

from skyspec.missions.markdown import replace_section

# the paper: samples only
BASELINE = {"encoding": "standard", "prune": False, "warm_start": False, "continuous": False}
BEST = {"encoding": "compact", "prune": True, "warm_start": True}
# One idea added at a time (objective P1), on the instances where they matter.
ABLATION = [("baseline", BASELINE), ("compact", {"encoding": "compact", "prune": False, "warm_start": False}),
            ("+ reach presolve", {"encoding": "compact", "prune": True, "warm_start": False}),
            ("+ warm start (tour or coarse grid)", {"encoding": "compact", "prune": True, "warm_start": "coarse"}),
            ("+ robustness first (best)", BEST)]
# Continuous-time safety (segments between samples clear of keep-outs) against the samples only.
SAMPLED = {**BEST, "continuous": False}
CONTINUOUS_GROUPS = ("A", "examples")
ABLATION_SET = [("A", "sar3"), ("A", "reach_avoid_disj"), ("A", "until_auth"), ("examples", "task2"),
                ("B", "NarrowPassage"), ("B", "DoorPuzzle")]
# Issue 21, scale: each idea alone on the tour missions (objective P1), against the best
# configuration without it; the instances each row runs on (None: all of SCALE_SET).
BEST_BEFORE = {**BEST, "timed_tour": False}
LARGE = ("random_20t_5z", "random_10t_10z", "random_20t_10z")
SCALE_ABLATION = [("best before (stitched tour seed)", BEST_BEFORE, None),
                  ("+ timed tour seed (the best now)", {**BEST, "timed_tour": True}, None),
                  ("+ timed tour seed with 3 targets too",
                   {**BEST, "timed_tour": True, "warmstart.TIMED_MIN_TARGETS": 0}, ("sar3", "sar3_T90", "sar3_T120")),
                  ("+ timed tour seed, its zones all built",
                   {**BEST, "timed_tour": True, "warmstart.TIMED_LAZY": False}, LARGE),
                  ("+ lazy zones in the whole model", {**BEST_BEFORE, "lazy_zones": True}, LARGE)]
SCALE_SET = [("A", "sar3"), ("scaling", "sar3_T90"), ("scaling", "sar3_T120"), ("scaling", "random_5t_5z"),
             ("scaling", "random_10t_5z"), ("scaling", "random_20t_5z"), ("scaling", "random_5t_10z"),
             ("scaling", "random_10t_10z"), ("scaling", "random_20t_10z")]


def _run(conn, group: str, name: str, config: dict, objective: str, time_limit: float) -> None:
    from skyspec.missions.trajectory import Plan
    from skyspec.planner import PlanOptions, plan, warmstart
    inst = _instance(group, name)
    for key in [k for k in config if k.startswith("warmstart.")]:   # a module constant of an ablation row
        setattr(warmstart, key.split(".", 1)[1], config[key])
    config = {k: v for k, v in config.items() if not k.startswith("warmstart.")}
    kw = {**inst.options, **config, "objective": objective, "time_limit": time_limit,
          "scip_params": {"timing/clocktype": 1}}
    c0, w0 = time.process_time(), time.perf_counter()
    r = plan(inst.world, inst.stl, PlanOptions(**kw))
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    out: dict[str, object] = {"status": r.status, "cpu_s": cpu, "wall_s": wall, "solve_s": r.solve_time_s,
           "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    if isinstance(r, Plan):
        out.update(gamma=r.gamma, robustness=r.robustness, first_s=r.first_feasible_s, gap=r.gap,
                   binaries=r.binaries, rows=r.rows, steps=r.extra.get("steps"), warm=r.extra.get("warm_start"))
    conn.send(out)


def _instance(group: str, name: str):
    from skyspec.planner import instances
    return {i.name: i for i in _all(instances)[group]}[name]


def _all(instances) -> dict:
    return {"A": instances.part_a(), "B": instances.part_b(), "examples": instances.example_missions(),
            "scaling": instances.scaling()}


def measure(group: str, name: str, config: dict, objective: str, time_limit: float) -> dict:
    """One plan of the named instance in a fresh process: status, CPU and wall seconds, peak memory, gamma."""
    ctx = mp.get_context("spawn")
    a, b = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_run, args=(b, group, name, config, objective, time_limit))
    p.start()
    b.close()
    try:
        res = a.recv()
    except EOFError:   # the solver process died (SCIP aborted): recorded, not hidden
        res = None
    p.join()
    return res if res is not None else {"status": f"crashed (exit {p.exitcode})", "cpu_s": math.nan,
                                        "wall_s": math.nan, "peak_mb": math.nan}


def _t(r: dict, key: str, limit: float) -> str:
    v = r.get(key)
    if key == "opt":
        return f"{r['cpu_s']:.2f}" if r["status"] in ("optimal", "infeasible") else f">{limit:g}"
    return "-" if v is None else f"{v:.2f}"


def _ratio(base: dict, best: dict, limit: float) -> str:
    solved = ("optimal", "infeasible")
    if best["status"] not in solved:
        return "-"
    if base["status"] in solved:
        return f"{base['cpu_s'] / best['cpu_s']:.1f}x"
    return f">{limit / best['cpu_s']:.0f}x"


def _row(name: str, base: dict, best: dict, limit: float) -> str:
    def cell(r):
        g = f"{r['gamma']:.3f}" if "gamma" in r else "-"
        return (f"{r['status']} | {_t(r, 'first_s', limit)} | {_t(r, 'opt', limit)} | {g} | "
                f"{r.get('binaries', '-')} | {r['peak_mb']:.0f}")
    return f"| {name} | {cell(base)} | {cell(best)} | {_ratio(base, best, limit)} |"


HEADER = ("| instance | baseline status | first feasible s | optimal s | gamma | binaries | peak MB "
          "| best status | first feasible s | optimal s | gamma | binaries | peak MB | speed-up |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def run(groups: list[str], objectives: list[str], limit: float, only: str | None, log) -> dict:
    """Every instance of the groups under each objective, baseline and best configuration."""
    from skyspec.planner import instances
    table: dict = {}
    for group in groups:
        for inst in _all(instances)[group]:
            if only and not re.search(only, inst.name):
                continue
            for obj in objectives:
                if group == "scaling" and obj != "quadratic":
                    continue
                base = measure(group, inst.name, BASELINE, obj, limit)
                best = measure(group, inst.name, BEST, obj, limit)
                table[(group, inst.name, obj)] = (base, best)
                log.write(json.dumps({"group": group, "instance": inst.name, "objective": obj,
                                      "baseline": base, "best": best}) + "\n")
                log.flush()
                print(_row(f"{inst.name} [{obj}]", base, best, limit), flush=True)
    return table


def ablation(limit: float, only: str | None, log) -> dict:
    """The ablation: one idea added at a time on the instances where it matters."""
    out: dict = {}
    for group, name in ABLATION_SET:
        if only and not re.search(only, name):
            continue
        for label, config in ABLATION:
            r = measure(group, name, config, "quadratic", limit)
            out[(name, label)] = r
            log.write(json.dumps({"ablation": label, "instance": name, "result": r}) + "\n")
            log.flush()
            print(f"ablation {name} {label}: {r['status']} "
                  f"first {_t(r, 'first_s', limit)} optimal {_t(r, 'opt', limit)}", flush=True)
    return out


def scale_ablation(limit: float, only: str | None, log, runs: int = 3) -> dict:
    """Issue 21's scale ideas, each alone (SCALE_ABLATION), on the tour missions; a configuration
    is run ``runs`` times unless its first run hits the limit (a time-out repeats)."""
    out: dict = {}
    for group, name in SCALE_SET:
        if only and not re.search(only, name):
            continue
        for label, config, names in SCALE_ABLATION:
            if names is not None and name not in names:
                continue
            rs = [measure(group, name, config, "quadratic", limit)]
            while len(rs) < runs and rs[0]["status"] in ("optimal", "infeasible"):
                rs.append(measure(group, name, config, "quadratic", limit))
            out[(name, label)] = rs
            log.write(json.dumps({"scale": label, "instance": name, "results": rs}) + "\n")
            log.flush()
            print(f"scale {name} {label}: " + "; ".join(f"{r['status']} {_t(r, 'opt', limit)}" for r in rs), flush=True)
    return out


def _median(rs: list[dict], key: str) -> float | None:
    vals = sorted(r[key] for r in rs if r.get(key) is not None)
    return vals[len(vals) // 2] if vals else None


def scale_report(res: dict, limit: float) -> list[str]:
    """The markdown table of the scale ablation: per instance and configuration, the median CPU
    seconds to first feasible and to optimal, gamma, the objective's gap, and the ratio to the
    configuration before (empty when not measured)."""
    if not res:
        return []
    lines = ["### Issue 21, scale: each idea on its own (objective P1; CPU s, median of the runs)", "",
             "| instance | configuration | runs | status | first feasible s | optimal s | gamma | gap | "
             "before / this |", "|---|---|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(n for n, _ in res):
        before = res.get((name, SCALE_ABLATION[0][0]))
        for label, _, _ in SCALE_ABLATION:
            rs = res.get((name, label))
            if rs is None:
                continue
            solved = all(r["status"] in ("optimal", "infeasible") for r in rs)
            cpu = _median(rs, "cpu_s")
            first, gamma, gap = _median(rs, "first_s"), _median(rs, "gamma"), _median(rs, "gap")
            ratio = "-"
            base = None if before is None else _median(before, "cpu_s")
            if base is not None and solved and label != SCALE_ABLATION[0][0] and cpu:
                b_ok = all(r["status"] in ("optimal", "infeasible") for r in before or [])
                ratio = f"{base / cpu:.2f}x" if b_ok else f">{limit / cpu:.1f}x"
            cells = [name, label, str(len(rs)), rs[0]["status"], "-" if first is None else f"{first:.2f}",
                     f"{cpu:.2f}" if solved else f">{limit:g}", "-" if gamma is None else f"{gamma:.3f}",
                     "-" if gap is None else f"{100 * gap:.2f} %", ratio]
            lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def continuous_cost(limit: float, only: str | None, log) -> dict:
    """Each Part A and example instance solved by the best configuration with the samples-only
    encoding and with continuous-time safety, in the same run (objective P1)."""
    from skyspec.planner import instances
    out: dict = {}
    for group in CONTINUOUS_GROUPS:
        for inst in _all(instances)[group]:
            if only and not re.search(only, inst.name):
                continue
            pair = (measure(group, inst.name, SAMPLED, "quadratic", limit),
                    measure(group, inst.name, BEST, "quadratic", limit))
            out[inst.name] = pair
            log.write(json.dumps({"continuous": inst.name, "sampled": pair[0], "continuous_time": pair[1]}) + "\n")
            log.flush()
            print(f"continuous {inst.name}: sampled {_t(pair[0], 'opt', limit)} s, "
                  f"continuous {_t(pair[1], 'opt', limit)} s", flush=True)
    return out


def continuous_report(res: dict, limit: float) -> list[str]:
    """The markdown table of the continuous-time safety cost (empty when not measured)."""
    if not res:
        return []
    lines = ["### Continuous-time safety: cost against the samples-only encoding (best configuration, (P1))", "",
             "Every segment between consecutive samples under a G keeps a keep-out region outside one face "
             "(both ends and the Bezier control point; PlanOptions.continuous). CPU s to optimal; ratio = "
             "continuous / sampled.", "",
             "| instance | sampled status | sampled s | sampled rows | continuous status | continuous s | "
             "continuous rows | ratio |", "|---|---|---|---|---|---|---|---|"]
    ratios = []
    for name, (a, b) in res.items():
        ok = a["status"] in ("optimal", "infeasible") and b["status"] in ("optimal", "infeasible")
        ratio = b["cpu_s"] / a["cpu_s"] if ok else math.nan
        if ok:
            ratios.append(ratio)
        lines.append(f"| {name} | {a['status']} | {_t(a, 'opt', limit)} | {a.get('rows', '-')} | {b['status']} | "
                     f"{_t(b, 'opt', limit)} | {b.get('rows', '-')} | {'-' if not ok else f'{ratio:.2f}x'} |")
    if ratios:
        geo = math.exp(sum(math.log(r) for r in ratios) / len(ratios))
        lines += ["", f"Geometric mean ratio {geo:.2f}x, largest {max(ratios):.2f}x over {len(ratios)} instances."]
    return lines + [""]


def ablation_report(res: dict, limit: float) -> list[str]:
    """The markdown table of the ablation (empty when not measured)."""
    if not res:
        return []
    names = list(dict.fromkeys(n for n, _ in res))
    head = "| configuration | " + " | ".join(names) + " |"
    lines = ["### Each idea on its own (objective P1; CPU s to first feasible / to optimal)", "", head,
             "|---|" + "---|" * len(names)]
    for label, _ in ABLATION:
        cells = [f"{_t(res[(n, label)], 'first_s', limit)} / {_t(res[(n, label)], 'opt', limit)}"
                 if (n, label) in res else "-" for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + [""]


def report(table: dict, limit: float, command: str, abl: dict | None = None, cont: dict | None = None,
           scale: dict | None = None) -> str:
    """The planner section of docs/benchmarks.md: the command, the tables and what they measure."""
    lines = [f"Command: `{command}` ({time.strftime('%Y-%m-%d', time.gmtime())}, {platform.machine()}, "
             f"{mp.cpu_count()} cores shared with other jobs; times are CPU seconds of one core for the whole "
             f"`planner.plan` call, SCIP's clock set to CPU time, limit {limit:g} s per solve).",
             "",
             "Baseline: standard encoding (a binary per predicate per step, both big-M directions of the paper's "
             "eq. bigm_predicate, tight per-predicate big-M from the workspace), SCIP defaults. Best: compact "
             "encoding (binaries only for disjunctions, flattened), reachability presolve (per-step bounds, "
             "unreachable disjuncts dropped), warm start from a visit-order tour (tour missions) or a 2*dt "
             "grid solve, robustness-first seeding of (P1). 'optimal' = certified gap <= 1 %; infeasible = proven. "
             "Speed-up = baseline / best time "
             "to optimal (or to the proof of infeasibility); '>' when the baseline hit the limit.", ""]
    titles = {"gamma": "robustness-optimal (objective -gamma)",
              "quadratic": "(P1): -gamma + 1e-3 sum |u|^2 (the planner's default)"}
    for group, title in (("A", "Part A: UAV instances"), ("B", "Part B: stlpy scenarios"),
                         ("examples", "Example missions"), ("scaling", "Scaling (P1 objective)")):
        for obj in ("gamma", "quadratic"):
            rows = [_row(n, base, best, limit) for (g, n, o), (base, best) in table.items()
                    if g == group and o == obj]
            if rows:
                lines += [f"### {title}, {titles[obj]}", "", HEADER, *rows, ""]
    lines += ablation_report(abl or {}, limit)
    lines += scale_report(scale or {}, limit)
    lines += continuous_report(cont or {}, limit)
    return "\n".join(lines)


def write_section(path: Path, body: str) -> None:
    """Replace the '## Planner' section of the markdown file at ``path`` with ``body``."""
    replace_section(path, "## Planner\n", f"## Planner\n\n{body}")


def main(argv=None) -> int:
    """``python -m skyspec.planner.bench``: measure, print and write the planner benchmarks."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="markdown file whose '## Planner' section is replaced with the results")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--groups", default="A,B,examples,scaling,ablation,continuous,scale")
    ap.add_argument("--objectives", default="gamma,quadratic")
    ap.add_argument("--only", help="regular expression on instance names")
    ap.add_argument("--log", default="build/planner-bench.jsonl", help="raw results, one JSON object per line")
    a = ap.parse_args(argv)
    Path(a.log).parent.mkdir(parents=True, exist_ok=True)
    groups = a.groups.split(",")
    with open(a.log, "w") as log:
        table = run([g for g in groups if g not in ("ablation", "continuous", "scale")], a.objectives.split(","),
                    a.time_limit, a.only, log)
        abl = ablation(a.time_limit, a.only, log) if "ablation" in groups else {}
        cont = continuous_cost(a.time_limit, a.only, log) if "continuous" in groups else {}
        scale = scale_ablation(a.time_limit, a.only, log) if "scale" in groups else {}
    default = argv is None and a.out == "docs/benchmarks.md" and a.groups == ap.get_default("groups")
    cmd = "make bench" if default \
        else "python -m skyspec.planner.bench " + " ".join(f"--{k.replace('_', '-')} {v}"
                                                            for k, v in vars(a).items() if v)
    body = report(table, a.time_limit, cmd, abl, cont, scale)
    if a.out:
        write_section(Path(a.out), body)
    else:
        print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
