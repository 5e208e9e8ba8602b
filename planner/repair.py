"""Repair of an infeasible mission (paper Sec. V-D): never a safety constraint.

    diagnose -> advisor (temporal | predicate per task event) -> relaxed MILP (encoder's slack,
    objective eq. repair_objective) -> repaired STL without slack -> exact re-plan ->
    independent robustness check -> minimality check (one step / a little less slack fails).

Repaired STL:
  * temporal: new bounds (F, U: upper bound extended by tau; G: window shortened by tau);
  * predicate: a region atom grown by s metres on every facet is written as the conjunction of
    its facet inequalities with the shifted thresholds (``x >= 82.5 & x <= 97.5 & ...``), the
    same robustness as the region grown by s, so the repaired text stands on the original
    world without a new region; a negated (task) region shrinks the same way; a linear
    predicate gets its threshold moved.
Safety "always" windows that ended at the mission's horizon move with a longer horizon (a
strengthening: the vehicle avoids them for the whole new mission too).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Literal

from skyspec.missions import stl
from skyspec.missions.errors import InputError, SkyspecError
from skyspec.missions.robustness import Report, evaluate
from skyspec.missions.spec import Spec, bind
from skyspec.missions.trajectory import Plan, check_status

from .advisor import AdviceRequest, Advisor, Choice, RuleAdvisor
from .diagnosis import (
    Diagnosis,
    diagnose,
    extends,
    geometric_diagnosis,
    is_feasible,
    min_relaxation,
    stretch_safety,
    with_bound,
)

SLACK_RESOLUTION = 0.001   # metres: slacks are rounded up to this before reconstruction
SLACK_PROBE = 0.01         # metres: minimality probe, "a slack this much smaller fails"
DEFAULT_LAMBDA = 100.0     # per step / per metre: larger than any margin gamma can gain
CERTIFY_PROBES = True      # the relaxed solve's certified optimum answers the temporal probes (issue 21)
REPLAN_CUT_ROUNDS: int | None = 1   # root separation rounds of the repair's re-plan; None: SCIP's default (issue 21)
COARSE_REPLAN = False      # True: the re-plan of the repaired spec keeps the coarse warm start (issue 21)


@dataclass(frozen=True)
class Change:
    node_id: str
    what: str            # 'deadline' | 'window' | 'region' | 'threshold' | 'safety_window'
    before: str          # dataset notation of the node before
    after: str
    amount: float        # seconds for time, metres (or predicate units) for thresholds
    unit: str
    steps: int | None
    text: str

    def to_dict(self) -> dict:
        """The change as plain JSON values."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Minimality:
    node_id: str
    value: float                # the repaired tau (steps) or slack (m)
    probe: float                # one step less / SLACK_PROBE less
    probe_feasible: bool | None  # False: minimal as claimed
    refined_from: float | None  # the optimiser's value when a smaller one turned out feasible
    bound: int | None = None    # temporal: the repaired bound (steps); the probe is one step tighter
    answered_by: str = "solve"  # 'solve': the probe was planned; else what proved it (certified_minimal)

    def to_dict(self) -> dict:
        """The minimality check as plain JSON values."""
        return dataclasses.asdict(self)


# feasible: nothing to repair; repaired: a relaxed spec with a plan; unrepairable: no repair (exit 3)
RepairStatus = Literal["feasible", "repaired", "unrepairable"]


@dataclass(frozen=True)
class RepairResult:
    """What a repair did: the original and repaired spec, the changes and the plan that flies."""

    status: RepairStatus
    original: Spec
    diagnosis: Diagnosis | None
    choices: tuple[Choice, ...]
    repaired: Spec | None
    changes: tuple[Change, ...]
    plan: Plan | None
    check: Report | None            # robustness of the plan against the repaired spec
    safety_check: dict              # original safety conjunct id -> robustness on the new plan
    minimality: tuple[Minimality, ...]
    message: str
    timings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_status(self.status, RepairStatus, "repair")

    @property
    def exit_code(self) -> int:
        """The CLI's exit code: 3 when unrepairable, else 0."""
        return 3 if self.status == "unrepairable" else 0

    def to_dict(self) -> dict:
        """The repair as plain JSON values."""
        return {
            "status": self.status,
            "original_stl": self.original.dataset,
            "conflicts": [c.to_dict() for c in self.diagnosis.conflicts] if self.diagnosis else [],
            "diagnosis": ({k: v for k, v in self.diagnosis.to_dict().items() if k != "conflicts"}
                          if self.diagnosis else None),
            "choices": [c.to_dict() for c in self.choices],
            "repaired_stl": self.repaired.dataset if self.repaired else None,
            "changes": [c.to_dict() for c in self.changes],
            "plan": self.plan.to_dict() if self.plan else None,
            "check": ({"robustness": self.check.robustness, "satisfied": self.check.satisfied}
                      if self.check else None),
            "safety_check": self.safety_check,
            "minimality": [m.to_dict() for m in self.minimality],
            "message": self.message,
            "timings": self.timings,
        }


# --------------------------------------------------------------------------- helpers


def region_rows(spec: Spec, name: str, grow: float) -> stl.Formula:
    """The region grown by ``grow`` metres (shrunk when negative) as facet inequalities."""
    A, b = spec.region(name).shape.halfspaces(spec.world.dims)
    rows: list[stl.Linear] = []
    for a, bi in zip(A, b):
        rhs = bi + grow
        nz = [(v, float(c)) for v, c in zip("xyz", a) if abs(c) > 1e-12]
        if len(nz) == 1 and abs(abs(nz[0][1]) - 1) < 1e-12:
            v, c = nz[0]
            rows.append(stl.Linear(((v, 1.0),), "<=", _clean(rhs)) if c > 0 else
                        stl.Linear(((v, 1.0),), ">=", _clean(-rhs)))
        else:
            rows.append(stl.Linear(tuple(nz), "<=", _clean(rhs)))
    # x before y before z, lower bound first: '77.7 <= x <= 102.3' reads as two neighbours
    rows.sort(key=lambda r: (r.terms[0][0], len(r.terms), r.op != ">="))
    return stl.And(tuple(rows))


def _clean(x: float) -> float:
    return float(round(x, 6))


def move_threshold(node: stl.Linear, s: float, negated: bool) -> stl.Linear:
    """Make the predicate easier by s (its satisfied side grows); under a negation the other way."""
    easier = -s if node.op == ">=" else s
    return stl.Linear(node.terms, node.op, _clean(node.rhs - easier if negated else node.rhs + easier))


@dataclass(frozen=True)
class _Amounts:
    taus: dict          # temporal node id -> steps
    slacks: dict        # atom node id -> metres (rounded up)


def reconstruct(spec: Spec, amounts: _Amounts) -> tuple[Spec, list[Change]]:
    """The repaired spec, without slack, and what changed per node."""
    f = spec.formula
    w = spec.world
    changes: list[Change] = []
    for nid, tau in sorted(amounts.taus.items()):
        if tau <= 0:
            continue
        op = stl.temporal_at(f, nid)
        ext = extends(spec.formula, nid)
        new_op = with_bound(op, op.b + tau if ext else op.b - tau)
        f = stl.replace_at(f, nid, new_op)
        what = "deadline" if ext else "window"
        verb = "extended" if ext else "shortened"
        changes.append(Change(nid, what, stl.to_dataset(op), stl.to_dataset(new_op), w.seconds(tau), "s", tau,
                              f"{'upper bound' if ext else 'hold window'} of {stl.to_dataset(op)} {verb} from "
                              f"{_s(w.seconds(op.b))} s to {_s(w.seconds(new_op.b))} s "
                              f"({'+' if ext else '-'}{_s(w.seconds(tau))} s)"))
    for nid, s in sorted(amounts.slacks.items()):
        if s <= 0:
            continue
        node = stl.node_at(f, nid)
        neg = stl.under_negation(spec.formula, nid)
        if isinstance(node, stl.Atom):
            new = region_rows(spec, node.name, -s if neg else s)
            unit, what = "m", "region"
            desc = (f"region {node.name} {'shrunk' if neg else 'grown'} by {_s(s)} m on every side "
                    f"(written as {stl.to_dataset(new)})")
        elif isinstance(node, stl.Linear):
            new = move_threshold(node, s, neg)
            unit, what = ("m" if _metric(node) else "units of the predicate"), "threshold"
            desc = f"threshold of {stl.linear_text(node)} moved by {_s(s)} {unit} to {stl.linear_text(new)}"
        else:
            raise TypeError(f"slack on node {nid}: {type(node).__name__} has no region or threshold to move")
        f = stl.replace_at(f, nid, new)
        changes.append(Change(nid, what, stl.to_dataset(node), stl.to_dataset(new), s, unit, None, desc))
    moved_f, moved = stretch_safety(spec, f, stl.horizon(f))
    for nid in moved:
        before, after = stl.temporal_at(f, nid), stl.temporal_at(moved_f, nid)
        changes.append(Change(nid, "safety_window", stl.to_dataset(before), stl.to_dataset(after),
                              w.seconds(after.b - before.b), "s", after.b - before.b,
                              f"safety window {stl.to_dataset(before)} follows the longer mission to "
                              f"{_s(w.seconds(after.b))} s (strengthened, not relaxed)"))
    repaired = bind(moved_f, w, horizon=max(spec.horizon, stl.horizon(moved_f)))
    return repaired, changes


def _metric(node: stl.Linear) -> bool:
    return all(v in ("x", "y", "z") for v, _ in node.terms) and abs(math.hypot(*[c for _, c in node.terms]) - 1) < 1e-9


def _s(x: float) -> str:
    return f"{x:.6g}"


# --------------------------------------------------------------------------- the loop

def relax_of(choices) -> dict[str, str]:
    """PlanOptions.relax from the advisor's choices."""
    relax: dict[str, str] = {}
    for ch in choices:
        for t in ch.targets:
            relax[t] = ch.mode
    return relax


def _amounts(plan: Plan) -> _Amounts:
    rel = plan.extra.get("relaxation", {}) or {}
    taus, slacks = {}, {}
    for nid, v in rel.items():
        if "tau" in v:
            taus[nid] = int(round(v["tau"]))
        elif "slack" in v and v["slack"] > 1e-7:
            slacks[nid] = math.ceil(v["slack"] / SLACK_RESOLUTION - 1e-6) * SLACK_RESOLUTION
    return _Amounts(taus, slacks)


def certified_minimal(spec: Spec, relaxed: Plan) -> str | None:
    """What already proves every one-step-tighter probe infeasible, or None (each is solved):
    'deadline proof' (and probes) when the relaxed plan's bounds come from
    diagnosis._earliest_by_proof (the proof, or the diagnosis' own solves on the repaired spec's
    model, refute each bound a step shorter); 'relaxed optimum' when the relaxed solve relaxed time bounds only,
    SCIP proved its minimum total extension optimal (gap 0), and its model is the original
    formula on the original horizon (no safety window stretched, no step added), so with one
    tau a step shorter and the others kept it is the probe's model exactly, at a cost
    lambda_t lower than the proven minimum (a tau at its PlanOptions.tau_min: the step below
    was refuted by the deadline proof or the diagnosis' solve on the same model)."""
    if not CERTIFY_PROBES:
        return None
    rel = relaxed.extra.get("relaxation", {})
    if relaxed.extra.get("minimal_by", "").startswith("deadline proof"):
        return relaxed.extra["minimal_by"]
    if (relaxed.status == "optimal" and relaxed.gap is not None and relaxed.gap <= 1e-9
            and bool(rel) and all("tau" in r for r in rel.values())
            and relaxed.extra.get("steps") == spec.horizon and relaxed.spec_text == stl.to_dataset(spec.formula)):
        return "relaxed optimum"
    return None


def check_minimal(spec: Spec, amounts: _Amounts, options, time_limit: float,
                  certified: str | None = None) -> tuple[_Amounts, list[Minimality]]:
    """Each relaxed node one notch tighter (others fixed) must be infeasible; when it is not,
    the amount is lowered until it is (bisection, in steps or to SLACK_PROBE / 2 metres).
    ``certified`` (certified_minimal): what proves the temporal probes infeasible; none is solved."""
    taus, slacks = dict(amounts.taus), dict(amounts.slacks)
    out = []

    def feasible_tau(nid, t):
        return is_feasible(reconstruct(spec, _Amounts({**taus, nid: t}, slacks))[0], options, time_limit) is True

    for nid in sorted(taus):
        t0 = taus[nid]
        if t0 <= 0:
            continue
        t = t0
        if not certified and feasible_tau(nid, t - 1):   # not minimal (a time-limited relaxed solve): bisect below
            lo, t = -1, t - 1             # lo infeasible (or below range), t feasible
            while t - lo > 1:
                mid = (lo + t) // 2
                if mid >= 0 and feasible_tau(nid, mid):
                    t = mid
                else:
                    lo = mid
        taus[nid] = t
        probe_ok = None if t == 0 else False
        node = stl.temporal_at(spec.formula, nid)
        bound = node.b + t if extends(spec.formula, nid) else node.b - t
        out.append(Minimality(nid, t, t - 1, probe_ok, None if t == t0 else t0, bound,
                              certified or "solve"))
    for nid in sorted(slacks):
        s0 = slacks[nid]
        probe: float = max(0.0, s0 - SLACK_PROBE)
        trial = reconstruct(spec, _Amounts(taus, {**slacks, nid: probe}))[0]
        feas = is_feasible(trial, options, time_limit)
        s: float = s0
        if feas:
            low, high = 0.0, probe          # high feasible; find the smallest feasible to SLACK_PROBE / 2
            if is_feasible(reconstruct(spec, _Amounts(taus, {**slacks, nid: 0.0}))[0], options, time_limit):
                high = 0.0
            while high - low > SLACK_PROBE / 2:
                half = round((low + high) / 2, 4)
                if is_feasible(reconstruct(spec, _Amounts(taus, {**slacks, nid: half}))[0], options, time_limit):
                    high = half
                else:
                    low = half
            s = high
            slacks[nid] = s
            probe = max(0.0, s - SLACK_PROBE)
            feas = None if s == 0 else is_feasible(reconstruct(spec, _Amounts(taus, {**slacks, nid: probe}))[0],
                                                    options, time_limit)
        out.append(Minimality(nid, s, probe, feas, None if s == s0 else s0))
    return _Amounts(taus, slacks), out


def repair(spec: Spec, instruction: str | None = None, advisor: Advisor | None = None, options=None,
           method: str = "auto", lambda_p: float = DEFAULT_LAMBDA, lambda_t: float = DEFAULT_LAMBDA,
           tau_max: int | None = None, time_limit: float = 60.0, check_minimality: bool = True) -> RepairResult:
    """Repair an infeasible spec: diagnose it, let the advisor choose what to relax (never a safety
    constraint), solve for the minimal relaxation and check the repaired plan against the original safety."""
    from . import plan as planner_plan
    from .options import PlanOptions
    base = (options or PlanOptions()).validate()
    advisor = advisor or RuleAdvisor()
    timings: dict = {}
    t0 = time.perf_counter()
    geo = geometric_diagnosis(spec)
    if geo is not None:    # a task region no path reaches: no solve needed, and no repair
        timings["diagnosis_s"] = geo.seconds
        timings["diagnosis_method"] = geo.method
        return _blocked(spec, geo, timings, t0)
    # a feasibility question first: proving infeasibility without the effort terms is faster
    feasible = is_feasible(spec, base, time_limit)
    if feasible is not False:
        first = planner_plan(spec.world, spec, base)
        timings["plan_s"] = round(time.perf_counter() - t0, 4)
        if isinstance(first, Plan):
            return RepairResult("feasible", spec, None, (), spec, (), first, evaluate(spec, first.trajectory), {},
                                (), "the mission is feasible as given; nothing to repair", timings)
        if first.status != "infeasible":
            raise SkyspecError(f"the planner gave no answer ({first.status}: {first.reason}); infeasibility is "
                               f"not proven, so nothing is relaxed", where="planner", expected="a larger time limit")
    timings["feasibility_s"] = round(time.perf_counter() - t0, 4)
    t1 = time.perf_counter()
    diag = diagnose(spec, base, method=method, time_limit=min(time_limit, 30.0))
    timings["diagnosis_s"] = round(time.perf_counter() - t1, 4)
    timings["diagnosis_method"] = diag.method

    def unrepairable(msg: str, choices=()) -> RepairResult:
        timings["total_s"] = round(time.perf_counter() - t0, 4)
        return RepairResult("unrepairable", spec, diag, tuple(choices), None, (), None, None, {}, (), msg, timings)

    safety_names = _safety_names(diag)
    if diag.safety_only:
        return unrepairable(f"no repair exists: only safety constraints conflict ({safety_names}); "
                            f"safety constraints are never relaxed")
    if diag.blocked:
        return _blocked(spec, diag, timings, t0)
    request = AdviceRequest(instruction, spec.dataset, diag.task)
    choices = tuple(advisor.choose(request))
    _validate_choices(choices, diag)
    relax = relax_of(choices)
    t2 = time.perf_counter()
    if relax == {n: "temporal" for n in diag.earliest} and diag.earliest_plan is not None:
        relaxed = diag.earliest_plan       # the diagnosis already solved exactly this relaxation
    else:
        relaxed = min_relaxation(spec, relax, base, tau_max, lambda_p, lambda_t, min(time_limit, 10.0))
    timings["relaxed_solve_s"] = round(time.perf_counter() - t2, 4)
    if not isinstance(relaxed, Plan):
        return unrepairable(f"no repair with these choices ({relaxed.status} even with the relaxations "
                            f"{', '.join(f'{k}={v}' for k, v in relax.items())}); conflicting safety constraints: "
                            f"{safety_names}. Another choice per event may help (--advisor NODE=MODE)", choices)
    amounts = _amounts(relaxed)
    t3 = time.perf_counter()
    minimal: list[Minimality] = []
    if check_minimality:
        amounts, minimal = check_minimal(spec, amounts, base, min(time_limit, 30.0), certified_minimal(spec, relaxed))
    timings["minimality_s"] = round(time.perf_counter() - t3, 4)
    repaired, changes = reconstruct(spec, amounts)
    t4 = time.perf_counter()
    final = planner_plan(spec.world, repaired, _replan_options(base))
    timings["replan_s"] = round(time.perf_counter() - t4, 4)
    timings["total_s"] = round(time.perf_counter() - t0, 4)
    if not isinstance(final, Plan):
        return unrepairable(f"the reconstructed specification {repaired.dataset} did not re-plan "
                            f"({final.status}); this is a bug in the repair, nothing was flown", choices)
    report = evaluate(repaired, final.trajectory)
    safety = _safety_robustness(spec, final)
    msg = "; ".join(c.text for c in changes if c.what != "safety_window") or "no change needed"
    return RepairResult("repaired", spec, diag, choices, repaired, tuple(changes), final, report, safety,
                        tuple(minimal), msg, timings)


def _replan_options(base):
    """The re-plan without the coarse warm start: a repaired bound is the least feasible one,
    and the 2*dt grid rounds it down (Task 3's 23 s to 22 s) and holds each input for two
    steps, so the coarse solve mostly proves its own problem infeasible before SCIP starts on
    (P1) (4 of 7 repaired specs; docs/benchmarks.md, issue 21). And REPLAN_CUT_ROUNDS rounds of
    cutting planes at the root, none below it: on the repaired specs SCIP's default rounds cost
    more than they prune (measured, issue 21), the operator's own scip_params kept."""
    if not COARSE_REPLAN and base.warm_start == "coarse":
        base = dataclasses.replace(base, warm_start=False)
    if REPLAN_CUT_ROUNDS is not None:
        params = {"separating/maxroundsroot": REPLAN_CUT_ROUNDS, "separating/maxrounds": 0, **base.scip_params}
        base = dataclasses.replace(base, scip_params=params)
    return base


def _blocked(spec: Spec, diag: Diagnosis, timings: dict, t0: float) -> RepairResult:
    what = "; ".join(f"{_event_name(diag, e)} cannot be reached at any time because of {', '.join(r)}"
                     for e, r in diag.blocked.items())
    timings["total_s"] = round(time.perf_counter() - t0, 4)
    return RepairResult("unrepairable", spec, diag, (), None, (), None, None, {}, (),
                        f"no repair exists: {what}. Reaching it would mean violating a safety constraint "
                        f"({_safety_names(diag)}), and safety constraints are never relaxed", timings)


def _safety_robustness(spec: Spec, plan: Plan) -> dict:
    """Every original safety conjunct on the new plan: never weakened, so each must be >= 0."""
    from skyspec.missions.robustness import robustness

    from .diagnosis import conjuncts
    out = {}
    for nid in conjuncts(spec.formula):
        node = stl.node_at(spec.formula, nid)
        if spec.all_safety(node):
            out[nid] = robustness(Spec(node, spec.world, spec.text, spec.horizon), plan.trajectory)
    return out


def _validate_choices(choices, diag: Diagnosis) -> None:
    task = {c.node_id for c in diag.task}
    seen = set()
    for ch in choices:
        if ch.node_id not in task:
            raise InputError(f"the advisor chose for {ch.node_id}, which is not an infeasible task event",
                             where="advisor", expected="one of " + ", ".join(sorted(task)))
        if ch.node_id in seen:
            raise InputError(f"two repair modes for event {ch.node_id}: never both for one event", where="advisor")
        seen.add(ch.node_id)


def _safety_names(diag: Diagnosis) -> str:
    names = []
    for c in diag.safety:
        label = f"{'avoid ' if c.negated else ''}{c.predicate} ({c.kind.replace('_', '-')})"
        if c.kind == "vehicle":
            label = f"vehicle limits ({c.inequality})"
        if c.kind == "start":
            label = f"initial state ({c.inequality})"
        if label not in names:
            names.append(label)
    return ", ".join(names) or "none named"


def _event_name(diag: Diagnosis, nid: str) -> str:
    c = next((c for c in diag.conflicts if c.node_id == nid), None)
    return f"{c.predicate} ({c.kind}, node {nid})" if c else nid
