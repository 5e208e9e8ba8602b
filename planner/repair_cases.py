"""Infeasible missions with known minimal repairs, found by brute force.

Each case is a planar 100 m x 100 m world (the paper's setting: dt 1 s, v_max 5 m/s,
a_max 1 m/s^2), an STL specification that is infeasible, the operator's instruction (which
decides the advisor's choice) and the relaxation the rules are expected to pick. The brute
force does not use the encoder's slack: it re-plans the reconstructed specification with
the bound or threshold moved, bisecting (one node) or scanning one node and bisecting the
other (two nodes, minimal total), and so gives the reference minimum the repair must match.

    python -m skyspec.planner.repair_cases [--cases a,b] [--out FILE]   (the benchmark, docs/benchmarks.md)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.regions import Prism, Region
from skyspec.missions.spec import Spec, bind
from skyspec.missions.world import PROFILES, State, World

ORIGIN = GeoPoint(22.5886, 113.9706, 30.0)
ALT = 10.0
SLACK_TOL = 0.005        # metres: bisection tolerance of the brute force
MATCH_TOL = 0.011        # metres: repair and brute force agree within this (probe + rounding)


def world(name: str, regions: Sequence[tuple[str, str, tuple[float, float, float, float]]],
          start=(5.0, 50.0), v0=(0.0, 0.0)) -> World:
    """A 100 m x 100 m planar test world with the given box regions."""
    regs = tuple(Region(n, kind, Prism.box(*box, 0.0, 50.0)) for n, kind, box in regions)
    return World(name, ORIGIN, (0.0, 0.0, 0.0), (100.0, 100.0, 50.0), 1.0, State((*start, ALT), (*v0, 0.0)),
                 PROFILES["m300_sim"], regs, ALT, source=f"<repair case {name}>")


@dataclass(frozen=True)
class Case:
    name: str
    family: str
    world: World
    stl: str
    instruction: str
    expect: dict            # PlanOptions.relax the rules advisor should choose: node id -> mode

    @property
    def spec(self) -> Spec:
        """The case's STL bound to its world."""
        return bind(self.stl, self.world)


_T3 = [("R_o", "obstacle", (35, 65, 25, 75)), ("R_g", "goal", (85, 95, 45, 55))]
_PART1 = [("T", "target", (60, 80, 40, 60)), ("N", "no_fly", (50, 75, 30, 70))]
_PART2 = [("T", "target", (40, 60, 70, 90)), ("N", "no_fly", (35, 65, 60, 85))]
_CORR = [("O1", "obstacle", (30, 70, 0, 45)), ("O2", "obstacle", (30, 70, 55, 100)), ("G", "goal", (85, 95, 45, 55))]


def cases() -> list[Case]:
    """The repair benchmark's cases, each with the relaxation it should take."""
    c: list[Case] = []
    add = c.append
    # -- deadlines too tight (temporal: the goal is a place to reach)
    add(Case("task3", "deadline", world("task3", _T3), "G[0:40](~R_o) & F[0:20](R_g)",
             "The UAV must always avoid the obstacle region R_o and reach the goal region R_g within 20 s.",
             {"0.1": "temporal"}))
    add(Case("deadline_20", "deadline", world("deadline_20", [], start=(0.0, 50.0)), "F[0:20](x >= 90)",
             "Fly east until x >= 90 within 20 s.", {"0": "temporal"}))
    add(Case("far_goal", "deadline", world("far_goal", [("T", "target", (85, 95, 45, 55))]), "F[0:12](T)",
             "Fly to the target T within 12 s.", {"0": "temporal"}))
    add(Case("wall_top", "deadline", world("wall_top", [("W", "obstacle", (45, 55, 0, 70)),
                                                        ("G", "goal", (85, 95, 45, 55))]),
             "G[0:40](~W) & F[0:18](G)", "Avoid the wall W and reach the goal G within 18 s.", {"0.1": "temporal"}))
    add(Case("slalom", "deadline", world("slalom", [("O1", "obstacle", (25, 35, 20, 100)),
                                                    ("O2", "obstacle", (60, 70, 0, 80)),
                                                    ("G", "goal", (85, 95, 45, 55))]),
             "G[0:50](~O1) & G[0:50](~O2) & F[0:25](G)",
             "Weave past the obstacles O1 and O2 and reach the goal G within 25 s.", {"0.2": "temporal"}))
    add(Case("corridor", "deadline", world("corridor", _CORR), "G[0:30](~O1) & G[0:30](~O2) & F[0:15](G)",
             "Fly through the corridor between O1 and O2, then reach G within 15 s.", {"0.2": "temporal"}))
    add(Case("l_detour", "deadline", world("l_detour", [("W", "obstacle", (20, 30, 20, 100)),
                                                        ("G", "goal", (85, 95, 80, 90))], start=(5.0, 80.0)),
             "G[0:40](~W) & F[0:20](G)", "Go around the wall W and reach G within 20 s.", {"0.1": "temporal"}))
    add(Case("diagonal_nfz", "deadline", world("diagonal_nfz", [("N1", "no_fly", (20, 50, 20, 50)),
                                                                ("N2", "no_fly", (55, 80, 50, 80)),
                                                                ("G", "goal", (85, 95, 85, 95))], start=(5.0, 5.0)),
             "G[0:40](~N1) & G[0:40](~N2) & F[0:22](G)",
             "Keep out of the no-fly zones N1 and N2 and reach the goal G within 22 s.", {"0.2": "temporal"}))
    # -- targets partly inside no-fly zones
    add(Case("partial_nfz_east", "partial_nfz", world("partial_nfz_east", _PART1), "G[0:40](~N) & F[0:12](T)",
             "Never enter the no-fly zone N; reach the target T within 12 s.", {"0.1": "temporal"}))
    add(Case("partial_nfz_north", "partial_nfz", world("partial_nfz_north", _PART2), "G[0:40](~N) & F[0:10](T)",
             "Never enter the no-fly zone N; reach the target T within 10 s.", {"0.1": "temporal"}))
    # -- targets too far apart (two deadlines; the minimal total extension)
    add(Case("far_apart", "far_targets", world("far_apart", [("A", "target", (85, 95, 85, 95)),
                                                             ("B", "target", (85, 95, 5, 15))]),
             "F[0:25](A) & F[0:25](B)", "Visit target A and target B, each within 25 s.",
             {"0.0": "temporal", "0.1": "temporal"}))
    add(Case("two_sites", "far_targets", world("two_sites", [("T1", "target", (85, 91, 40, 46)),
                                                             ("T2", "target", (10, 16, 85, 91))], start=(5.0, 5.0)),
             "F[0:30](T1) & F[0:30](T2)", "Inspect site T1 and site T2 within 30 s each.",
             {"0.0": "temporal", "0.1": "temporal"}))
    add(Case("sequence", "far_targets", world("sequence", [("A", "target", (45, 55, 80, 90)),
                                                           ("B", "target", (85, 95, 10, 20))]),
             "F[0:20](A & F[0:10](B))", "Reach A within 20 s and from there B within 10 s.",
             {"0": "temporal", "0.0.1": "temporal"}))
    # -- holds too long for what follows
    add(Case("hold_then_goal", "hold", world("hold_then_goal", [("S", "search", (20, 30, 45, 55)),
                                                                ("G", "goal", (85, 95, 45, 55))]),
             "F[0:10](G[0:15](S)) & F[0:30](G)",
             "Stay in the search area S for at least 15 s, starting within 10 s, then reach the goal G within 30 s.",
             {"0.0": "temporal", "0.1": "temporal"}))
    add(Case("long_loiter", "hold", world("long_loiter", [("S", "search", (40, 50, 70, 80)),
                                                          ("H", "home", (0, 10, 0, 10))]),
             "F[0:15](G[0:20](S)) & F[0:40](H)",
             "Loiter over the search area S for at least 20 s, arriving within 15 s, and be back home H within 40 s.",
             {"0.0": "temporal", "0.1": "temporal"}))
    # -- until orders that cannot both be met in time
    add(Case("until_auth", "until", world("until_auth", [("G", "goal", (85, 95, 45, 55)),
                                                         ("Auth", "authorization", (5, 15, 85, 95))]),
             "(~G U[0:40] Auth) & F[0:25](G)",
             "Do not enter the goal G until you have reached the authorization point Auth, and reach G within 25 s.",
             {"0.0": "temporal", "0.1": "temporal"}))
    add(Case("until_tight", "until", world("until_tight", [("A", "target", (60, 70, 45, 55)),
                                                           ("B", "goal", (85, 95, 45, 55))]),
             "(~B U[0:10] A) & F[0:40](B)",
             "Keep out of B until you reach A within 10 s, and reach B within 40 s.",
             {"0.0": "temporal"}))
    # -- firm time bounds (predicate: the region or threshold gives way)
    add(Case("task3_firm", "firm_deadline", world("task3_firm", _T3), "G[0:40](~R_o) & F[0:20](R_g)",
             "The UAV must always avoid the obstacle region R_o and reach the goal region R_g no later than 20 s.",
             {"0.1.0": "predicate"}))
    add(Case("deadline_20_firm", "firm_deadline", world("deadline_20_firm", [], start=(0.0, 50.0)), "F[0:20](x >= 90)",
             "Fly east until x >= 90 within 20 s at the latest.", {"0.0": "predicate"}))
    add(Case("far_goal_firm", "firm_deadline", world("far_goal_firm", [("T", "target", (85, 95, 45, 55))]),
             "F[0:12](T)", "The UAV must reach the target T within 12 s.", {"0.0": "predicate"}))
    add(Case("partial_nfz_firm", "firm_deadline", world("partial_nfz_firm", _PART1), "G[0:40](~N) & F[0:12](T)",
             "Never enter the no-fly zone N; reach the target T strictly within 12 s.", {"0.1.0": "predicate"}))
    add(Case("corridor_firm", "firm_deadline", world("corridor_firm", _CORR),
             "G[0:30](~O1) & G[0:30](~O2) & F[0:15](G)",
             "Fly through the corridor between O1 and O2 and reach G no later than 15 s.", {"0.2.0": "predicate"}))
    return c


def unrepairable_cases() -> list[Case]:
    """Conflicts that involve only safety, or a goal that safety makes unreachable."""
    ring = [("Ow", "obstacle", (15, 20, 35, 65)), ("Oe", "obstacle", (35, 40, 35, 65)),
            ("Os", "obstacle", (15, 40, 35, 40)), ("On", "obstacle", (15, 40, 60, 65)),
            ("G", "goal", (85, 95, 45, 55))]
    return [
        Case("goal_in_nfz", "unrepairable", world("goal_in_nfz", [("N", "no_fly", (70, 100, 30, 70)),
                                                                  ("G", "goal", (80, 90, 45, 55))]),
             "G[0:40](~N) & F[0:30](G)", "Reach the goal G within 30 s and never enter the no-fly zone N.", {}),
        Case("boxed_in", "unrepairable", world("boxed_in", ring, start=(27.5, 50.0)),
             "G[0:40](~Ow) & G[0:40](~Oe) & G[0:40](~Os) & G[0:40](~On) & F[0:30](G)",
             "Avoid all obstacles and reach G within 30 s.", {}),
        Case("no_stopping", "unrepairable", world("no_stopping", [("O", "obstacle", (12, 30, 30, 70)),
                                                                  ("G", "goal", (0, 10, 0, 10))], v0=(5.0, 0.0)),
             "G[0:20](~O) & F[0:20](G)", "Avoid the obstacle O and reach G within 20 s.", {}),
    ]


# --------------------------------------------------------------------------- brute force

def _feasible(spec: Spec, taus: dict, slacks: dict, options=None) -> bool:
    from .diagnosis import is_feasible
    from .repair import _Amounts, reconstruct
    return is_feasible(reconstruct(spec, _Amounts(dict(taus), dict(slacks)))[0], options, 120.0) is True


def _min_tau(spec: Spec, node: str, others: dict, cap: int, options=None) -> int | None:
    """Smallest tau of ``node`` (others fixed) that is feasible; None beyond ``cap``."""
    if not _feasible(spec, {**others, node: cap}, {}, options):
        return None
    lo, hi = -1, cap            # lo infeasible (or below range), hi feasible
    if _feasible(spec, {**others, node: 0}, {}, options):
        return 0
    lo = 0
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _feasible(spec, {**others, node: mid}, {}, options):
            hi = mid
        else:
            lo = mid
    return hi


def _min_slack(spec: Spec, node: str, options=None) -> float | None:
    hi = 1.0
    while not _feasible(spec, {}, {node: hi}, options):
        hi *= 2
        if hi > 200:
            return None
    lo = 0.0
    while hi - lo > SLACK_TOL:
        mid = (lo + hi) / 2
        if _feasible(spec, {}, {node: mid}, options):
            hi = mid
        else:
            lo = mid
    return hi


def brute_force(case: Case, cap: int = 40, options=None) -> dict:
    """{node: minimal amount} for the case's expected relaxation (total tau for two nodes)."""
    spec = case.spec
    nodes = sorted(case.expect)
    if all(case.expect[n] == "predicate" for n in nodes):
        assert len(nodes) == 1, "the brute force handles one slack"
        return {nodes[0]: _min_slack(spec, nodes[0], options)}
    if len(nodes) == 1:
        return {nodes[0]: _min_tau(spec, nodes[0], {}, cap, options)}
    a, b = nodes
    best: float = math.inf
    best_at: dict[str, int | None] | None = None
    t1 = 0
    while t1 <= cap and t1 < best:
        t2 = _min_tau(spec, b, {a: t1}, cap, options)
        if t2 is not None and t1 + t2 < best:
            best, best_at = t1 + t2, {a: t1, b: t2}
        t1 += 1
    return best_at or {a: None, b: None}


# --------------------------------------------------------------------------- benchmark

def run_case(case: Case, brute: bool = True) -> dict:
    """Diagnose and repair one case (and brute-force its minimal relaxation): one benchmark row."""
    from .diagnosis import diagnose
    from .repair import repair
    spec = case.spec
    row: dict = {"case": case.name, "family": case.family, "stl": spec.dataset}
    for m in ("filter", "iis"):
        t0 = time.perf_counter()
        try:
            d = diagnose(spec, method=m, time_limit=10.0)
            row[f"diag_{m}_s"] = round(d.seconds, 3)
        except Exception as e:  # reported in the table, the benchmark goes on
            row[f"diag_{m}_s"] = f"failed: {e}"
        row[f"diag_{m}_wall_s"] = round(time.perf_counter() - t0, 3)
    t0 = time.perf_counter()
    r = repair(spec, case.instruction)
    row["repair_s"] = round(time.perf_counter() - t0, 3)
    row["status"] = r.status
    row["diagnosis_auto"] = r.timings.get("diagnosis_method")
    row["timings"] = r.timings
    row["repaired_stl"] = r.repaired.dataset if r.repaired else None
    row["choices"] = {t: ch.mode for ch in r.choices for t in ch.targets}
    amounts: dict[str, float | None] = {}
    for ch in r.changes:
        if ch.what in ("deadline", "window"):
            amounts[ch.node_id] = ch.steps
        elif ch.what in ("region", "threshold"):
            amounts[ch.node_id] = ch.amount
    row["repair"] = {n: amounts.get(n, 0) for n in case.expect}
    row["minimal_checked"] = all(m.probe_feasible is not True for m in r.minimality)
    row["safety_untouched"] = _safety_untouched(spec, r)
    row["robustness"] = r.check.robustness if r.check else None
    if brute:
        t0 = time.perf_counter()
        bf = brute_force(case)
        row["brute_s"] = round(time.perf_counter() - t0, 3)
        row["brute"] = bf
        row["match"] = _match(case, row["repair"], bf) and row["choices"] == case.expect
    return row


def _safety_untouched(spec: Spec, r) -> bool:
    """Every original safety conjunct is in the repaired spec unchanged or with a longer window."""
    from skyspec.missions import stl

    from .diagnosis import conjuncts
    if r.repaired is None:
        return True
    for nid in conjuncts(spec.formula):
        node = stl.node_at(spec.formula, nid)
        if not spec.all_safety(node):
            continue
        new = stl.node_at(r.repaired.formula, nid)
        same = new == node or (isinstance(node, stl.Always) and isinstance(new, stl.Always) and new.child == node.child
                               and new.a == node.a and new.b >= node.b)
        if not same:
            return False
    return all(v >= -1e-6 for v in r.safety_check.values())


def _match(case: Case, got: dict, bf: dict) -> bool:
    if any(v is None for v in bf.values()):
        return False
    if all(case.expect[n] == "predicate" for n in case.expect):
        return all(abs(got[n] - bf[n]) <= MATCH_TOL for n in bf)
    if len(bf) == 1:
        return got == bf
    return sum(got.values()) == sum(bf.values())   # minimal total; ties may split differently


def table(rows: list[dict]) -> str:
    """The markdown table of docs/benchmarks.md from the benchmark's rows."""
    out = ["| case | family | diagnosis filter / IIS (s) | auto | repair loop (s) | re-plan (s) | repaired | "
           "repair | brute force | match | minimal | safety kept |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        def f(v):
            return f"{v:.2f}" if isinstance(v, float) else ("fail" if isinstance(v, str) and v != "-" else str(v))
        amounts = ", ".join(f"{k}: {v:g}" for k, v in r.get("repair", {}).items()) or "-"
        brute = ", ".join(f"{k}: {'-' if v is None else format(v, 'g')}" for k, v in r.get("brute", {}).items()) or "-"
        out.append(f"| {r['case']} | {r['family']} | {f(r['diag_filter_s'])} / {f(r['diag_iis_s'])} | "
                   f"{r.get('diagnosis_auto') or '-'} | {r['repair_s']:.2f} | {f(r['timings'].get('replan_s', '-'))} | "
                   f"`{r['repaired_stl'] or r['status']}` | {amounts} | {brute} | "
                   f"{'yes' if r.get('match') else ('-' if 'match' not in r else 'NO')} | "
                   f"{'yes' if r['minimal_checked'] else 'NO'} | {'yes' if r['safety_untouched'] else 'NO'} |")
    return "\n".join(out)


def main(argv=None) -> int:
    """``python -m skyspec.planner.repair_cases``: run the repair benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", help="comma-separated names (default: all)")
    ap.add_argument("--no-brute", action="store_true")
    ap.add_argument("--out", help="write the rows as JSON lines here")
    ap.add_argument("--table", help="print the markdown table of these JSON lines and stop")
    a = ap.parse_args(argv)
    if a.table:
        with open(a.table) as fh:
            print(table([json.loads(line) for line in fh if line.strip()]))
        return 0
    pick = set(a.cases.split(",")) if a.cases else None
    rows = []
    for case in cases() + unrepairable_cases():
        if pick and case.name not in pick:
            continue
        row = run_case(case, brute=not a.no_brute and case.family != "unrepairable")
        rows.append(row)
        print(json.dumps(row), flush=True)
    if a.out:
        with open(a.out, "w") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
