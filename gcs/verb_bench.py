"""Interactive planning speed (issue 21), this checkout side by side with a baseline checkout:

    python -m skyspec.gcs.verb_bench --baseline ../wt-base --out docs/benchmarks.md

1. The CLI verbs the operator waits for (`plan --help`, `plan` and `repair` of Task 3, `plan` of
   the feasible examples): each run in a fresh process, baseline and this checkout alternating,
   ``--runs`` times; medians of the wall clock and of the CPU seconds (user + system of the
   process and its children), and their ratios baseline / this.
2. `planner.diagnose` (method auto, as `skyspec repair` runs it) on the 22 repair cases, each
   case ``--runs`` times in a fresh process per checkout (the two one after the other); median
   per case, and whether the two checkouts found the same groups and earliest bounds.
3. The repair loop (`planner.repair`, rules advisor) once per case and checkout: same repaired
   spec and same gamma (within the certified gap).
4. Each idea on its own, in this checkout, by its flag (CPU seconds, medians, the two settings
   alternating in one process): the deadline proof (PlanOptions.fast_path) on `plan` of the
   repair cases; feasibility questions without the coarse warm start; the later rounds' flags
   (_ablation_repair, _ablation_proof, ablation_filter; ``--parts filter`` runs the last alone).
Each checkout runs with its own code first on PYTHONPATH and the same interpreter.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from skyspec.missions.markdown import replace_section

HEADING = "## Interactive planning speed (issue 21)"
VERBS = [("plan --help", ["plan", "--help"]),
         ("plan task3 (infeasible + diagnosis)", ["plan", "--mission", "missions/examples/task3.mission.yaml", "--json"]),
         ("repair task3", ["repair", "--mission", "missions/examples/task3.mission.yaml", "--json"]),
         ("plan trivial", ["plan", "--mission", "missions/examples/task3.mission.yaml", "--spec", "F[0:30](R_g)", "--json"]),
         ("plan sar", ["plan", "--mission", "missions/examples/sar.mission.yaml", "--json"]),
         ("plan task1", ["plan", "--mission", "missions/examples/task1.mission.yaml", "--json"]),
         ("plan task2", ["plan", "--mission", "missions/examples/task2.mission.yaml", "--json"])]

# Runs inside each checkout (so only APIs both have): diagnosis and repair of the repair cases.
_WORKER = r"""
import json, resource, sys, time
from skyspec.planner.repair_cases import cases
from skyspec.planner.diagnosis import diagnose
from skyspec.planner.repair import repair
runs, do_repair, names = int(sys.argv[1]), sys.argv[2] == "1", sys.argv[3:]
out = {}
for c in cases():
    if names and c.name not in names:
        continue
    spec = c.spec
    secs, cpu = [], []
    def used():
        return sum(getattr(resource.getrusage(w), f) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
                   for f in ("ru_utime", "ru_stime"))
    for _ in range(runs):
        t, c0 = time.perf_counter(), used()
        d = diagnose(spec, method="auto", time_limit=30.0)
        secs.append(time.perf_counter() - t)
        cpu.append(used() - c0)
    row = {"secs": secs, "cpu": cpu, "method": d.method, "groups": list(d.groups), "earliest": d.earliest}
    if do_repair:
        t = time.perf_counter()
        r = repair(spec, instruction=c.instruction)
        row.update(repair_s=time.perf_counter() - t, status=r.status,
                   repaired=r.repaired.dataset if r.repaired is not None else None,
                   gamma=r.plan.gamma if r.plan is not None else None,
                   gap=r.plan.gap if r.plan is not None else None)
    out[c.name] = row
print(json.dumps(out))
"""


def _env(checkout: Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(checkout), "QT_QPA_PLATFORM": "offscreen"}


def _timed(cmd: list[str], checkout: Path) -> tuple[float, float, int]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    rc = subprocess.run(cmd, cwd=checkout, env=_env(checkout), stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL).returncode
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), rc


def _cli_module(checkout: Path) -> str:
    """The CLI's module in ``checkout``: before the rooms moved under `skyspec` it was the top-level `gcs`
    (and `-m skyspec.gcs` there would run the installed checkout's code instead)."""
    return "skyspec.gcs" if (checkout / "skyspec" / "__init__.py").exists() else "gcs"


def verbs(base: Path, this: Path, runs: int) -> list[dict]:
    """Median wall and CPU time of each verb, baseline and this checkout alternately, ``runs`` times."""
    rows = []
    for label, args in VERBS:
        got = {"baseline": [], "this": []}
        for _ in range(runs):
            for side, checkout in (("baseline", base), ("this", this)):
                got[side].append(_timed([sys.executable, "-m", _cli_module(checkout), *args], checkout))
        row = {"verb": label, "command": "skyspec " + " ".join(args)}
        for side, res in got.items():
            row[side] = {"wall": statistics.median(r[0] for r in res), "cpu": statistics.median(r[1] for r in res),
                         "rc": sorted({r[2] for r in res})}
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def _worker(checkout: Path, runs: int, do_repair: bool, name: str) -> dict:
    script = _WORKER if _cli_module(checkout) == "skyspec.gcs" else _WORKER.replace("skyspec.", "")
    p = subprocess.run([sys.executable, "-c", script, str(runs), "1" if do_repair else "0", name], cwd=checkout,
                       env=_env(checkout), stdout=subprocess.PIPE, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])[name]


def cases(base: Path, this: Path, runs: int, do_repair: bool) -> tuple[dict, dict]:
    """Each case in a fresh process per checkout, the two checkouts one after the other."""
    from skyspec.planner.repair_cases import cases as all_cases
    b, t = {}, {}
    for c in all_cases():
        b[c.name] = _worker(base, runs, do_repair, c.name)
        t[c.name] = _worker(this, runs, do_repair, c.name)
        print(json.dumps({c.name: {"baseline": b[c.name], "this": t[c.name]}}), flush=True)
    return b, t


def ablation(runs: int) -> list[dict]:
    """Each idea of this checkout measured alone against its flag, in this process."""
    import dataclasses

    from skyspec.missions.trajectory import Plan
    from skyspec.planner import PlanOptions, diagnosis as D, plan
    from skyspec.planner.deadlines import prove_unreachable
    from skyspec.planner.repair_cases import cases as all_cases

    def cpu(fn):
        c = time.process_time()
        out = fn()
        return time.process_time() - c, out

    def pair(label, off, on, same):
        a, b = [], []
        for _ in range(runs):
            ta, ra = cpu(off)
            tb, rb = cpu(on)
            a.append(ta)
            b.append(tb)
        return {"idea": label, "off": statistics.median(a), "on": statistics.median(b), "same": same(ra, rb)}

    rows = []
    proven = [c for c in all_cases() if prove_unreachable(c.spec, PlanOptions()) is not None]
    status = lambda r: getattr(r, "status", None)
    for c in proven:
        o = PlanOptions(objective="gamma", time_limit=60.0)
        rows.append(pair(f"deadline proof: plan `{c.stl}` ({c.name})",
                         lambda: plan(c.world, c.spec, dataclasses.replace(o, fast_path=False)),
                         lambda: plan(c.world, c.spec, o), lambda x, y: status(x) == status(y) == "infeasible"))
    questions = [D.spec_without(c.spec, {g}) for c in all_cases() for g in D.conjuncts(c.spec.formula) + [D.VEHICLE]]
    ask = lambda ws: [isinstance(plan(q.world, q, dataclasses.replace(
        D._feasibility_options(PlanOptions(), 30.0), warm_start=ws)), Plan) for q in questions]
    rows.append(pair(f"feasibility questions without the coarse warm start ({len(questions)} filter trials, "
                     "all 22 cases, total)", lambda: ask("coarse"), lambda: ask(False), lambda x, y: x == y))
    rows += _ablation_repair(pair, runs)
    rows += _ablation_proof(runs)
    rows += ablation_filter(runs)
    for r in rows:
        print(json.dumps(r), flush=True)
    return rows


def _ablation_proof(runs: int) -> list[dict]:
    """The third round of issue 21, each idea by its flag; CPU seconds of this process and its
    children (the race forks), since the ideas trade the race's second core for fewer solves."""
    from skyspec.missions.trajectory import Plan
    from skyspec.planner import PlanOptions, diagnosis as D, plan
    from skyspec.planner.deadlines import prove_unreachable
    from skyspec.planner.repair_cases import cases as all_cases

    def cpu(fn):
        used = lambda: sum(getattr(resource.getrusage(w), f) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
                           for f in ("ru_utime", "ru_stime"))
        c = used()
        out = fn()
        return used() - c, out

    def flagged(flag, value, fn):
        def run():
            old = getattr(D, flag)
            setattr(D, flag, value)
            try:
                return fn()
            finally:
                setattr(D, flag, old)
        return run

    def pair(label, flag, fn, same, idea=True):   # idea: the flag's value that turns the idea on
        a, b = [], []
        for _ in range(runs):
            ta, ra = cpu(flagged(flag, not idea, fn))
            tb, rb = cpu(flagged(flag, idea, fn))
            a.append(ta)
            b.append(tb)
        return {"idea": label, "off": statistics.median(a), "on": statistics.median(b), "same": same(ra, rb)}

    rows = []
    proven = [(c, prove_unreachable(c.spec, PlanOptions())) for c in all_cases()]
    proven = [(c, p) for c, p in proven if p is not None]
    same_diag = lambda x, y: set(x.groups) == set(y.groups) and x.earliest == y.earliest
    for c, _ in proven:
        rows.append(pair(f"diagnosis from the deadline proof's groups: diagnose ({c.name})", "PROOF_DIAGNOSIS",
                         lambda c=c: D.diagnose(c.spec, method="auto"), same_diag))
    for c, p in proven:
        rows.append(pair(f"earliest bound from the deadline proof: earliest_bounds ({c.name}, {p.node_id})",
                         "PROOF_EARLIEST", lambda c=c, p=p: D.earliest_bounds(c.spec, [p.node_id], None, 10.0)[0],
                         lambda x, y: x == y))
    questions = [D.spec_without(c.spec, {g}) for c in all_cases() for g in D.conjuncts(c.spec.formula) + [D.VEHICLE]]
    ask = lambda: [isinstance(plan(q.world, q, D._feasibility_options(PlanOptions(), 30.0)), Plan) for q in questions]
    rows.append(pair(f"feasibility questions without cutting planes ({len(questions)} filter trials, all 22 cases, "
                     "total)", "FEASIBILITY_CUTS", ask, lambda x, y: x == y, idea=False))
    return rows


def ablation_filter(runs: int) -> list[dict]:
    """The fourth round of issue 21 (branch diag21): the deletion filter's trials without SCIP's
    presolve, over the 22 repair cases (CPU s of this process and its children, and wall s, of the
    whole sweep; same groups in each case)."""
    from skyspec.planner import diagnosis as D
    from skyspec.planner.repair_cases import cases as all_cases

    def used():
        return sum(getattr(resource.getrusage(w), f) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
                   for f in ("ru_utime", "ru_stime"))

    def sweep():
        return [sorted(D.deletion_filter(c.spec, None, 30.0)[0]) for c in all_cases()]

    cpu: dict = {False: [], True: []}
    wall: dict = {False: [], True: []}
    same, default = True, D.FILTER_PRESOLVE
    for _ in range(runs):
        got = {}
        for on in (False, True):          # on: the idea, trials without presolve
            D.FILTER_PRESOLVE = not on
            t, c = time.perf_counter(), used()
            try:
                got[on] = sweep()
            finally:
                D.FILTER_PRESOLVE = default
            wall[on].append(time.perf_counter() - t)
            cpu[on].append(used() - c)
        same = same and got[False] == got[True]
    rows = []
    for unit, xs in (("CPU s", cpu), ("wall s", wall)):
        rows.append({"idea": f"deletion filter's trials without SCIP's presolve: 22 cases, total ({unit})",
                     "off": statistics.median(xs[False]), "on": statistics.median(xs[True]), "same": same})
        print(json.dumps(rows[-1]), flush=True)
    return rows


# repaired specs of the repair cases (the "Diagnosis and repair" table) whose re-plan the ablation times
REPLANS = [("task3", "G[0:40](~R_o)&F[0:23](R_g)"), ("diagonal_nfz", "G[0:40](~N1)&G[0:40](~N2)&F[0:29](G)"),
           ("sequence", "F[0:20](A&F[0:14](B))"), ("l_detour", "G[0:40](~W)&F[0:36](G)")]


def _ablation_repair(pair, runs: int) -> list[dict]:
    """The second round of issue 21 (branch planspeed2), each idea by its flag."""
    import dataclasses

    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_mission
    from skyspec.planner import PlanOptions, diagnosis as D, plan
    from skyspec.planner.repair import DEFAULT_LAMBDA, _amounts, _replan_options, certified_minimal, check_minimal
    from skyspec.planner.repair_cases import cases as all_cases

    rows = []
    by = {c.name: c for c in all_cases()}
    same_plan = lambda x, y: (getattr(x, "status", None) == getattr(y, "status", None)
                              and abs((x.gamma or 0) - (y.gamma or 0)) <= 1e-6 * max(1.0, abs(x.gamma or 0)))
    mpec_on = PlanOptions(scip_params={"heuristics/mpec/freq": 50})   # SCIP's default
    t3 = load_mission("missions/examples/task3.mission.yaml")
    targets = [("repaired Task 3 `G[0:40](~R_o)&F[0:23](R_g)`", t3.world, bind("G[0:40](~R_o)&F[0:23](R_g)", t3.world))]
    for name in ("sar", "task1", "task2"):
        m = load_mission(f"missions/examples/{name}.mission.yaml")
        targets.append((f"{name} example", m.world, bind(m.stl, m.world)))
    for label, world, spec in targets:
        rows.append(pair(f"mpec heuristic off: plan {label}", lambda: plan(world, spec, mpec_on),
                         lambda: plan(world, spec, PlanOptions()), same_plan))
    # tau ranges: only the cases where the early stop fires differ (elsewhere the same solves run)
    fired: list[bool] = []
    stop = D._beyond_costs_more
    D._beyond_costs_more = lambda *a: fired.append(stop(*a)) or fired[-1]
    for c in all_cases():
        d = D.diagnose(c.spec, method="filter")
        fired.clear()
        D.earliest_bounds(c.spec, list(d.earliest), None, time_limit=10.0)
        if any(fired):
            nodes = list(d.earliest)

            def run(flag, c=c, nodes=nodes):
                D.RANGE_STOP = flag
                try:
                    return D.earliest_bounds(c.spec, nodes, None, time_limit=10.0)[0]
                finally:
                    D.RANGE_STOP = True
            rows.append(pair(f"tau range stops at a certified optimum: earliest bound of {c.name} {nodes}",
                             lambda run=run: run(False), lambda run=run: run(True), lambda x, y: x == y))
    D._beyond_costs_more = stop
    # minimality probes answered by the relaxed optimum (the temporal cases where it applies)
    for c in all_cases():
        if set(c.expect.values()) != {"temporal"}:
            continue
        relaxed = D.min_relaxation(c.spec, c.expect, PlanOptions(), None, DEFAULT_LAMBDA, DEFAULT_LAMBDA, 10.0)
        if not (hasattr(relaxed, "extra") and certified_minimal(c.spec, relaxed)):
            continue
        amounts = _amounts(relaxed)
        probe = lambda cert, c=c, amounts=amounts: check_minimal(c.spec, amounts, PlanOptions(), 30.0, cert)[0]
        rows.append(pair(f"minimality probe answered by the relaxed optimum: {c.name} {amounts.taus}",
                         lambda probe=probe: probe(None), lambda probe=probe: probe("relaxed optimum"), lambda x, y: x == y))
    for name, text in REPLANS:
        world = by[name].world
        spec = bind(text, world)
        replan = _replan_options(PlanOptions())
        rows.append(pair(f"re-plan without the coarse warm start: `{text}` ({name})",
                         lambda spec=spec, world=world, o=replan: plan(world, spec, dataclasses.replace(o, warm_start="coarse")),
                         lambda spec=spec, world=world, o=replan: plan(world, spec, o), same_plan))
        rows.append(pair(f"re-plan with one root round of cutting planes: `{text}` ({name})",
                         lambda spec=spec, world=world, o=replan: plan(world, spec, dataclasses.replace(o, scip_params={})),
                         lambda spec=spec, world=world, o=replan: plan(world, spec, o), same_plan))
    return rows


def _load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def _cases_report(base_cases: dict, this_cases: dict, runs: int) -> list[str]:
    lines = ["", f"### Diagnosis (`planner.diagnose`, method auto) on the 22 repair cases, median of {runs}", "",
              "| case | baseline wall s (method) | this wall s (method) | wall ratio | CPU ratio | same groups and "
              "earliest | repaired (this) | same repair and gamma |", "|---|---|---|---|---|---|---|---|"]
    bs, ts = [], []
    for name, b in base_cases.items():
        t = this_cases[name]
        mb, mt = statistics.median(b["secs"]), statistics.median(t["secs"])
        bs.append(mb)
        ts.append(mt)
        same = b["groups"] == t["groups"] and b["earliest"] == t["earliest"]
        rep = "-"
        if "status" in t:
            gam = (b["gamma"] is None and t["gamma"] is None) or (
                b["gamma"] is not None and t["gamma"] is not None
                and abs(b["gamma"] - t["gamma"]) <= 0.01 * max(abs(b["gamma"]), 1e-9) + 1e-6)
            rep = "yes" if b["repaired"] == t["repaired"] and b["status"] == t["status"] and gam else "**no**"
        cb, ct = statistics.median(b["cpu"]), statistics.median(t["cpu"])
        lines.append(f"| {name} | {mb:.3f} ({b['method']}) | {mt:.3f} ({t['method']}) | {mb / mt:.2f}x | {cb / ct:.2f}x | "
                     f"{'yes' if same else '**no**'} | `{t.get('repaired') or t.get('status', '-')}` | {rep} |")
    lines += ["", f"Diagnosis median {statistics.median(bs):.3f} s -> {statistics.median(ts):.3f} s, largest "
              f"{max(bs):.3f} s -> {max(ts):.3f} s."]
    if all("repair_s" in c for c in this_cases.values()):
        rb = [c["repair_s"] for c in base_cases.values()]
        rt = [c["repair_s"] for c in this_cases.values()]
        lines += [f"Repair loop (one run per case): median {statistics.median(rb):.2f} s -> {statistics.median(rt):.2f} s, "
                  f"largest {max(rb):.2f} s -> {max(rt):.2f} s."]
    return lines


def report(v: list[dict], base_cases: dict, this_cases: dict, runs: int, command: str, loads: tuple,
           abl: list[dict], case_runs: int | None = None, idea_runs: int | None = None) -> str:
    """The markdown section: the command, the machine's load, and each measurement side by side as ratios."""
    lines = [HEADING, "", f"Command: `{command}` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
             f"{platform.machine()}, {os.cpu_count()} cores shared with other engineers' jobs; load average "
             f"(1, 5, 15 min) {loads[0]} before and {loads[1]} after). Baseline: the checkout of `main` this "
             f"work started from, run by the same interpreter. Medians of {runs} runs, baseline and this "
             "checkout alternating; ratio = baseline / this (above 1: faster now).", ""]
    if v:
        lines += ["### The verbs (fresh process each, wall and CPU seconds)", "",
                  "| verb | baseline wall s | this wall s | wall ratio | baseline CPU s | this CPU s | CPU ratio | exit |",
                  "|---|---|---|---|---|---|---|---|"]
    for r in v:
        b, t = r["baseline"], r["this"]
        lines.append(f"| `{r['command']}` | {b['wall']:.2f} | {t['wall']:.2f} | {b['wall'] / t['wall']:.2f}x | "
                     f"{b['cpu']:.2f} | {t['cpu']:.2f} | {b['cpu'] / t['cpu']:.2f}x | "
                     f"{','.join(map(str, b['rc']))} / {','.join(map(str, t['rc']))} |")
    if base_cases:
        lines += _cases_report(base_cases, this_cases, case_runs or runs)
    if abl:
        lines += ["", f"### Each idea on its own (this checkout, by its flag; CPU s, median of {idea_runs or runs})", "",
                  "| idea | off | on | ratio off / on | same answer |", "|---|---|---|---|---|"]
        for r in abl:
            lines.append(f"| {r['idea']} | {r['off']:.3f} | {r['on']:.3f} | {r['off'] / max(r['on'], 1e-9):.1f}x | "
                         f"{'yes' if r['same'] else '**no**'} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Measure the verbs, the planning cases and the ablation against the baseline; print or write the section."""
    ap = argparse.ArgumentParser(prog="python -m skyspec.gcs.verb_bench", description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="checkout of the planner to compare against")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--case-runs", type=int, help="runs per repair case (default: --runs)")
    ap.add_argument("--idea-runs", type=int, help="runs per setting of each idea (default: --runs)")
    ap.add_argument("--no-repair", action="store_true", help="leave out the repair loop of the 22 cases")
    ap.add_argument("--parts", default="verbs,cases,ablation")
    ap.add_argument("--out", help="markdown file whose issue-21 section is replaced")
    ap.add_argument("--log", default="build/verb-bench.json")
    a = ap.parse_args(argv)
    base, this = Path(a.baseline).resolve(), Path(__file__).resolve().parent.parent
    before = _load()
    parts = a.parts.split(",")
    v = verbs(base, this, a.runs) if "verbs" in parts else []
    case_runs = a.case_runs or a.runs
    bc, tc = cases(base, this, case_runs, not a.no_repair) if "cases" in parts else ({}, {})
    abl = ablation(a.idea_runs or a.runs) if "ablation" in parts else []
    if "filter" in parts and "ablation" not in parts:   # the fourth round's rows alone
        abl = ablation_filter(a.idea_runs or a.runs)
    loads = (before, _load())
    Path(a.log).parent.mkdir(parents=True, exist_ok=True)
    Path(a.log).write_text(json.dumps({"verbs": v, "baseline_cases": bc, "this_cases": tc, "ablation": abl,
                                         "loads": loads}, indent=1))
    cmd = "python -m skyspec.gcs.verb_bench " + " ".join(x for x in (argv if argv is not None else sys.argv[1:]))
    body = report(v, bc, tc, a.runs, cmd, loads, abl, case_runs, a.idea_runs or a.runs)
    if a.out:
        replace_section(Path(a.out), HEADING, body)
    print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
