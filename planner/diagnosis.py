"""Why a mission is infeasible (paper Sec. V-C).

Two diagnoses, raced against each other (the first to answer wins, the other is stopped):
  * ``iis``:    SCIP's irreducible infeasible subsystem of the MILP, its rows mapped through
                the encoder's traceability records to STL nodes and time steps;
  * ``filter``: an STL-level deletion filter over groups (the top-level conjuncts and the
                vehicle limits): drop a group, re-solve, keep it out while still infeasible.
Before the race, two cheaper answers: ``geometry`` (a task region walled in by safety regions)
and ``deadline`` (planner.deadlines refutes a top-level F: the proof's few groups are filtered
alone, and the F's earliest bound is sought from the proof's least open bound on, in a second
process meanwhile: feasibility solves there, else the relaxed MILP with its taus starting there).
All end in the paper's conflict tuples (mu, sigma, O, R), one per infeasible atomic event, and a
paragraph for the operator. The planner is imported inside functions: planner's own
``__init__`` may import this module.
"""
from __future__ import annotations

import dataclasses
import multiprocessing
import multiprocessing.connection
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from skyspec.missions import stl
from skyspec.missions.errors import SkyspecError
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Plan, check_status
from skyspec.missions.world import VehicleProfile

from .check import with_bound

VEHICLE = "vehicle"          # pseudo node id of the vehicle limits (speed, acceleration)
START = "start"              # pseudo node id of the initial state
WORKSPACE = "workspace"      # pseudo node id of the workspace box
_LIMIT_SCALE = 1000.0        # "no vehicle limits" for the filter: every limit times this
PROOF_DIAGNOSIS = True       # a deadline proof's groups, filtered alone, instead of the race (issue 21)
PROOF_EARLIEST = True        # earliest bounds from the deadline proof: feasibility solves, else the MILP from there
EARLIEST_PROBES = 2          # feasibility solves from the proof's least open bound on, before the MILP (issue 21)
FEASIBILITY_CUTS = False     # separation rounds in feasibility solves (off: issue 21, docs/benchmarks.md)
RANGE_STOP = True            # min_relaxation stops at a range whose optimum no longer range can beat (issue 21)
FILTER_PRESOLVE = False      # SCIP's presolve in the deletion filter's trials (off: issue 21, docs/benchmarks.md)


@dataclass(frozen=True)
class Conflict:
    """One infeasible atomic event: the paper's (mu, sigma, O, R) and where it sits."""

    node_id: str                     # the atom (or Linear) node, or VEHICLE / START / WORKSPACE
    predicate: str                   # mu, short: region name, linear inequality, limit
    inequality: str                  # mu spelled out: the region's half-spaces, the limit's value
    support: tuple[int, int] | None  # sigma: absolute steps at which the event is evaluated
    operator: str | None             # O: the nearest enclosing temporal operator, dataset notation
    operator_id: str | None
    role: str                        # R: 'safety' | 'task'
    kind: str                        # region kind, 'linear', 'vehicle', 'start', 'workspace'
    negated: bool = False
    conjunct: str | None = None      # the top-level conjunct that holds it
    enclosing: tuple[tuple[str, str], ...] = ()   # relaxable temporal ancestors, inner to outer: (id, 'F'|'G'|'U')
    names: tuple[str, ...] = ()      # how the instruction may call it (region name and aliases)
    steps: tuple[int, ...] = ()      # steps whose rows are in the IIS (empty for the filter)
    ops: tuple[str, ...] = ()        # all temporal ancestors' letters, inner to outer

    @property
    def tuple(self) -> tuple[str, tuple[int, int] | None, str | None, str]:
        """The paper's conflict tuple (mu, sigma, O, R)."""
        mu = ("not " if self.negated else "") + self.predicate
        return mu, self.support, self.operator, f"{self.role} ({self.kind})"

    def to_dict(self) -> dict:
        """The conflict as plain JSON values."""
        mu, sigma, op, role = self.tuple
        return {"node_id": self.node_id, "mu": mu, "inequality": self.inequality,
                "sigma": list(sigma) if sigma else None, "operator": op, "operator_id": self.operator_id,
                "role": self.role, "kind": self.kind, "conjunct": self.conjunct,
                "steps": _ranges(self.steps) if self.steps else None}


# geometry: a task region unreachable behind keep-outs, found before any solve; deadline: the groups
# of a deadline proof (planner.deadlines), made irreducible by the deletion filter over them alone;
# otherwise the method of the race (IIS or deletion filter) that answered first
DiagnosisMethod = Literal["geometry", "deadline", "iis", "filter"]


@dataclass(frozen=True)
class Diagnosis:
    """Why a spec is infeasible: the conflicting events, and how they were found."""

    spec_text: str
    method: DiagnosisMethod
    conflicts: tuple[Conflict, ...]
    groups: tuple[str, ...]              # conflicting top-level conjunct ids (+ VEHICLE ...)
    explanation: str
    seconds: float                       # time of the winning method
    timings: dict = field(default_factory=dict)   # method -> seconds or a note (stopped, failed)
    earliest: dict = field(default_factory=dict)  # temporal node id -> smallest feasible upper bound (steps)
    blocked: dict = field(default_factory=dict)   # task event id -> safety regions that make it unreachable
    earliest_plan: Plan | None = None  # the relaxed plan behind ``earliest`` (reused by the repair)
    explain_seconds: float = 0.0

    def __post_init__(self) -> None:
        check_status(self.method, DiagnosisMethod, "diagnosis method")

    @property
    def safety_only(self) -> bool:
        """Whether only safety and vehicle constraints conflict (nothing a repair may relax)."""
        return not any(c.role == "task" for c in self.conflicts)

    @property
    def task(self) -> tuple[Conflict, ...]:
        """The conflicting task events (what a repair may relax)."""
        return tuple(c for c in self.conflicts if c.role == "task")

    @property
    def safety(self) -> tuple[Conflict, ...]:
        """The conflicting safety and vehicle constraints (never relaxed)."""
        return tuple(c for c in self.conflicts if c.role != "task")

    def to_dict(self) -> dict:
        """The diagnosis as plain JSON values."""
        return {"method": self.method, "seconds": self.seconds, "timings": self.timings,
                "groups": list(self.groups), "conflicts": [c.to_dict() for c in self.conflicts],
                "earliest_steps": self.earliest, "blocked": self.blocked,
                "safety_only": self.safety_only, "explanation": self.explanation}


def _ranges(steps) -> list[list[int]]:
    out: list[list[int]] = []
    for k in sorted(set(steps)):
        if out and k == out[-1][1] + 1:
            out[-1][1] = k
        else:
            out.append([k, k])
    return out


# --------------------------------------------------------------------------- events of a spec

def conjuncts(f: stl.Formula, node_id: str = "0") -> list[str]:
    """Ids of the maximal non-And nodes reachable from the root through And nodes."""
    if isinstance(f, stl.And):
        return [g for i, c in enumerate(f.children) for g in conjuncts(c, f"{node_id}.{i}")]
    return [node_id]


def events(spec: Spec) -> dict[str, Conflict]:
    """Every atomic event of the spec (atoms and linear predicates) with its tuple, keyed by node id."""
    out: dict[str, Conflict] = {}
    tops = conjuncts(spec.formula)
    world = spec.world
    # temporal operators with a safety atom below are never relaxed (the encoder refuses them)
    task_op = {nid: not spec.has_safety(node)
               for nid, node in stl.walk(spec.formula) if isinstance(node, stl.Temporal)}

    def rec(node, nid, lo, hi, encl, neg):
        if isinstance(node, (stl.Atom, stl.Linear)):
            top = next((t for t in tops if nid == t or nid.startswith(t + ".")), None)
            op_id = encl[0][0] if encl else None
            op = _op_text(stl.temporal_at(spec.formula, op_id)) if op_id else None
            relaxable = tuple((i, t) for i, t in encl if task_op[i])
            if isinstance(node, stl.Atom):
                reg = spec.region(node.name)
                out[nid] = Conflict(nid, reg.name, region_inequality(reg, world.dims), (lo, hi), op, op_id,
                                    reg.role, reg.kind, neg, top, relaxable, (reg.name, *reg.aliases),
                                    ops=tuple(t for _, t in encl))
            else:
                text = stl.linear_text(node)
                out[nid] = Conflict(nid, text, text, (lo, hi), op, op_id, spec.role(node), "linear", neg, top,
                                    relaxable, (text,), ops=tuple(t for _, t in encl))
            return
        if isinstance(node, stl.Not):
            rec(node.child, f"{nid}.0", lo, hi, encl, not neg)
        elif isinstance(node, (stl.And, stl.Or)):
            for i, c in enumerate(node.children):
                rec(c, f"{nid}.{i}", lo, hi, encl, neg)
        elif isinstance(node, (stl.Always, stl.Eventually)):
            tag = "G" if isinstance(node, stl.Always) else "F"
            rec(node.child, f"{nid}.0", lo + node.a, hi + node.b, [(nid, tag)] + encl, neg)
        elif isinstance(node, stl.Until):
            rec(node.left, f"{nid}.0", lo, hi + node.b, [(nid, "U")] + encl, neg)
            rec(node.right, f"{nid}.1", lo + node.a, hi + node.b, [(nid, "U")] + encl, neg)

    rec(spec.formula, "0", 0, 0, [], False)
    return out


def _op_text(node: stl.TemporalOp) -> str:
    if isinstance(node, stl.Always):
        return f"G[{node.a}:{node.b}]"
    if isinstance(node, stl.Eventually):
        return f"F[{node.a}:{node.b}]"
    return f"U[{node.a}:{node.b}]"


def region_inequality(region, dims: int) -> str:
    """The region as its half-spaces, e.g. '85 <= x <= 95, 45 <= y <= 55' for a box."""
    lo, hi = region.shape.bounds()
    axes = "xyz"[:dims]
    if region.shape.is_box:
        return ", ".join(f"{_n(lo[i])} <= {axes[i]} <= {_n(hi[i])}" for i in range(dims))
    A, b = region.shape.halfspaces(dims)
    rows = []
    for a, bi in zip(A, b):
        terms = " ".join(f"{'+' if c >= 0 else '-'} {abs(c):.4g}*{axes[j]}" for j, c in enumerate(a) if abs(c) > 1e-12)
        rows.append(f"{terms.lstrip('+ ')} <= {bi:.4g}")
    return ", ".join(rows)


def _n(v: float) -> str:
    return f"{v:.6g}"


def vehicle_conflict(vehicle: VehicleProfile, dims: int, horizon: int, steps=()) -> Conflict:
    """The vehicle's speed and acceleration limits as one conflict."""
    text = f"|v| <= {_n(vehicle.v_max)} m/s, |a| <= {_n(vehicle.a_max)} m/s^2"
    if dims == 3:
        text += (f", climb <= {_n(vehicle.v_up_max)} m/s, descent <= {_n(vehicle.v_down_max)} m/s, "
                 f"|a_z| <= {_n(vehicle.a_z_max)} m/s^2")
    return Conflict(VEHICLE, f"vehicle limits of {vehicle.name}", text, (0, horizon), None, None, "safety",
                    "vehicle", steps=tuple(steps))


def start_conflict(spec: Spec) -> Conflict:
    """The initial state as one conflict."""
    s = spec.world.start
    d = spec.world.dims
    text = f"p(0) = {tuple(_r(x) for x in s.p[:d])}, v(0) = {tuple(_r(x) for x in s.v[:d])}"
    return Conflict(START, "initial state", text, (0, 0), None, None, "safety", "start")


def _r(x: float) -> float:
    return float(round(x, 3))


# --------------------------------------------------------------------------- solving helpers

def _feasibility_options(options, time_limit: float | None):
    """The caller's options made a pure feasibility question: margin fixed at gamma_min, no
    effort terms, first solution ends the solve, no coarse warm start (SCIP's own first
    solution comes sooner than the coarse solve's; measured in docs/benchmarks.md, issue 21),
    no cutting-plane rounds unless FEASIBILITY_CUTS."""
    from .options import PlanOptions
    base = options or PlanOptions()
    params = dict(base.scip_params)
    params["limits/solutions"] = 1
    if not FEASIBILITY_CUTS:   # a yes/no question gains little from a tighter bound (issue 21)
        params.setdefault("separating/maxroundsroot", 0)
        params.setdefault("separating/maxrounds", 0)
    return dataclasses.replace(base, objective="gamma", gamma_max=base.gamma_min, time_limit=time_limit,
                               scip_params=params, warm_start=False)


def _filter_options(options):
    """The filter's trials without SCIP's presolve unless FILTER_PRESOLVE: a trial drops a group and
    is mostly a small feasible question, where presolving costs more than it saves (measured on the
    65 trials of the 22 repair cases, issue 21); the operator's own scip_params are kept."""
    from .options import PlanOptions
    base = options or PlanOptions()
    if FILTER_PRESOLVE:
        return base
    return dataclasses.replace(base, scip_params={"presolving/maxrounds": 0, **base.scip_params})


def is_feasible(spec: Spec, options=None, time_limit: float | None = 30.0) -> bool | None:
    """True (a plan exists), False (proven infeasible) or None (time-out without an answer)."""
    from . import plan as planner_plan
    res = planner_plan(spec.world, spec, _feasibility_options(options, time_limit))
    if isinstance(res, Plan):
        return True
    return False if res.status == "infeasible" else None


def spec_without(spec: Spec, drop: set[str]) -> Spec:
    """The spec with the dropped groups left out (conjuncts -> true, VEHICLE -> no limits);
    the horizon stays, so dynamics and the remaining windows are unchanged."""
    keep = [nid for nid in conjuncts(spec.formula) if nid not in drop]
    parts = [stl.node_at(spec.formula, nid) for nid in keep]
    f = parts[0] if len(parts) == 1 else (stl.And(tuple(parts)) if parts else stl.TrueF())
    world = spec.world
    if VEHICLE in drop:
        v = world.vehicle
        world = dataclasses.replace(world, vehicle=VehicleProfile(
            v.name + "-unlimited", *(getattr(v, k) * _LIMIT_SCALE for k in
                                     ("v_max", "a_max", "v_up_max", "v_down_max", "a_z_max"))))
    return Spec(f, world, spec.text, spec.horizon)


# --------------------------------------------------------------------------- the two methods

def deletion_filter(spec: Spec, options=None, time_limit: float = 20.0,
                    within: set[str] | None = None) -> tuple[list[str], int, bool]:
    """Minimal infeasible set of groups (conjunct ids and VEHICLE), the number of solves, and
    whether every group was tested (False: the time limit left some in, not minimal).
    ``within``: an infeasible set of groups already known; the others are left out from the start.

    Task conjuncts are tried first: if a conflict among safety groups alone exists, it is the
    one found, and then no repair of the task can help. The time limit is CPU seconds, as the solves'."""
    deadline = time.process_time() + time_limit
    evs = events(spec)
    tops = conjuncts(spec.formula)
    task = [t for t in tops if any(e.role == "task" for e in evs.values() if e.conjunct == t)]
    order = task + [t for t in tops if t not in task] + [VEHICLE]
    out = set() if within is None else set(order) - within
    order = [g for g in order if g not in out]
    kept = list(order)
    solves = 0
    complete = True
    options = _filter_options(options)
    for g in order:
        left = deadline - time.process_time()
        if left <= 0:
            complete = False   # out of time: the rest stays in (a conflict, maybe not minimal)
            break
        trial = out | (set(order) - set(kept)) | {g}
        solves += 1
        answer = is_feasible(spec_without(spec, trial), options, left)
        if answer is False:
            kept.remove(g)
        elif answer is None:
            complete = False   # a time-out keeps the group in
    return kept, solves, complete


def iis_rows(spec: Spec, options=None, time_limit: float = 20.0) -> tuple[list, bool]:
    """The traceability records of the rows in SCIP's IIS, and whether SCIP made it
    irreducible within the time limit (else it is an infeasible, not minimal, subsystem)."""
    from .encoding import build
    # with the reachability presolve (prune) SCIP's greedy deletion gets much further in the
    # same time; the per-step reachable boxes it adds are variable bounds derived from the
    # vehicle limits and the start, reported as those
    opts = dataclasses.replace(_feasibility_options(options, time_limit), prune=True)
    built = build(spec.world, spec, opts)
    m = built.model
    m.hideOutput()
    m.setParam("iis/time", float(time_limit))
    m.setParam("iis/silent", True)
    # larger first batches for the greedy deletion: task3 becomes irreducible (71 rows) where the
    # default of 16 stays above 1600 rows at the same time limit
    m.setParam("iis/greedy/initbatchsize", 64)
    iis = m.generateIIS()
    if not iis.isSubscipInfeasible():
        raise SkyspecError("SCIP's IIS finder ended without an infeasible subsystem")
    names = [c.name for c in iis.getSubscip().getConss()]
    return [built.records[n] for n in names if n in built.records], bool(iis.isSubscipIrreducible())


def _conflicts_from_records(spec: Spec, records) -> tuple[list[Conflict], list[str]]:
    evs = events(spec)
    steps: dict[str, set[int]] = {}
    touched: set[str] = set()
    vehicle_steps: set[int] = set()
    workspace_steps: set[int] = set()
    start = False
    for r in records:
        nid = r.node_id
        if nid is None:   # the vehicle model's rows: limits, initial state, workspace, dynamics
            if r.kind in ("speed_limit", "accel_limit"):
                vehicle_steps.add(int(r.step or 0))
            elif r.kind == "init":
                start = True
            elif r.kind == "workspace":
                workspace_steps.add(int(r.step or 0))
            continue
        if r.kind == "unreachable":   # the reachability presolve: vehicle limits from the start
            vehicle_steps.add(int(r.step or 0))
            start = True
        if nid in evs:
            steps.setdefault(nid, set()).add(int(r.step))
        else:
            touched.add(nid)
    # an operator row in the IIS without its atoms' rows (e.g. a G whose atoms carry no
    # binaries) stands for all the atoms below it
    for nid in touched:
        below = [e for e in evs if e.startswith(nid + ".")]
        if not any(e in steps for e in below):
            for e in below:
                steps.setdefault(e, set())
    out = [dataclasses.replace(evs[e], steps=tuple(sorted(s)))
           for e, s in sorted(steps.items(), key=lambda kv: _key(kv[0]))]
    if vehicle_steps:
        out.append(vehicle_conflict(spec.world.vehicle, spec.world.dims, spec.horizon, sorted(vehicle_steps)))
    if start:
        out.append(start_conflict(spec))
    if workspace_steps:
        lo, hi = spec.world.lo, spec.world.hi
        d = spec.world.dims
        box = ", ".join(f"{_n(lo[i])} <= {'xyz'[i]} <= {_n(hi[i])}" for i in range(d))
        out.append(Conflict(WORKSPACE, "workspace", box,
                            (0, spec.horizon), None, None, "safety", "workspace", steps=tuple(sorted(workspace_steps))))
    groups = sorted({c.conjunct for c in out if c.conjunct}, key=_key) + ([VEHICLE] if vehicle_steps else [])
    return out, groups


def _conflicts_from_groups(spec: Spec, groups: list[str]) -> list[Conflict]:
    evs = events(spec)
    out = [e for nid, e in sorted(evs.items(), key=lambda kv: _key(kv[0])) if e.conjunct in groups]
    if VEHICLE in groups:
        out.append(vehicle_conflict(spec.world.vehicle, spec.world.dims, spec.horizon))
    return out + [start_conflict(spec)]   # every conflict starts from the given state


def _key(nid: str) -> tuple:
    return tuple(int(p) for p in nid.split(".")) if nid[:1].isdigit() else (1 << 30,)


def _run_method(method: str, spec: Spec, options, time_limit: float) -> tuple[list[Conflict], list[str], str]:
    if method == "iis":
        records, irreducible = iis_rows(spec, options, time_limit)
        conflicts, groups = _conflicts_from_records(spec, records)
        return conflicts, groups, f"{len(records)} rows, " + ("irreducible" if irreducible else
                                                              "not irreducible within the time limit")
    groups, solves, complete = deletion_filter(spec, options, time_limit)
    return (_conflicts_from_groups(spec, groups), groups,
            f"{solves} solves" + ("" if complete else ", time limit: not minimal"))


def _child(conn, method, spec, options, time_limit):
    t0 = time.perf_counter()
    try:
        conflicts, groups, note = _run_method(method, spec, options, time_limit)
        conn.send(("ok", method, conflicts, groups, time.perf_counter() - t0, note))
    except Exception as e:  # reported to the parent, which uses the other method
        conn.send(("error", method, f"{type(e).__name__}: {e}", traceback.format_exc(limit=3),
                   time.perf_counter() - t0))
    finally:
        conn.close()


def race(spec: Spec, options=None, time_limit: float = 20.0, methods=("iis", "filter")):
    """Run the methods in parallel processes; the first usable answer wins and the others are
    stopped. Returns (method, conflicts, groups, seconds, timings). Forking a process that
    runs other threads (a GUI's worker pool) can deadlock the child, so there the methods run
    one after the other in this process, the filter first."""
    if len(methods) > 1 and threading.active_count() > 1:
        timings: dict = {"race": "not raced: this process runs other threads"}
        for m in sorted(methods, key=lambda m: m != "filter"):
            t0 = time.perf_counter()
            try:
                conflicts, groups, note = _run_method(m, spec, options, time_limit)
            except Exception as e:  # the next method answers instead
                timings[m] = f"failed: {type(e).__name__}: {e}"
                continue
            dt = time.perf_counter() - t0
            timings.update({m: round(dt, 4), m + "_note": note})
            return m, conflicts, groups, dt, timings
        raise SkyspecError("no diagnosis method answered: " + "; ".join(f"{k}: {v}" for k, v in timings.items()))
    if len(methods) == 1:
        t0 = time.perf_counter()
        conflicts, groups, note = _run_method(methods[0], spec, options, time_limit)
        dt = time.perf_counter() - t0
        return methods[0], conflicts, groups, dt, {methods[0]: round(dt, 4), methods[0] + "_note": note}
    ctx = multiprocessing.get_context("fork")
    procs, conns = {}, {}
    t0 = time.perf_counter()
    for m in methods:
        recv, send = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_child, args=(send, m, spec, options, time_limit), daemon=True)
        p.start()
        send.close()
        procs[m], conns[m] = p, recv
    timings = {}
    winner = None
    pending = dict(conns)
    while pending and winner is None:
        ready = multiprocessing.connection.wait(list(pending.values()), timeout=time_limit + 5)
        if not ready:
            break
        for answered in ready:
            m = next(k for k, c in pending.items() if c is answered)
            conn = pending.pop(m)
            try:
                msg = conn.recv()
            except EOFError:
                timings[m] = "failed (process ended without an answer)"
                continue
            if msg[0] == "ok" and winner is None:
                winner = msg
                timings[m] = round(msg[4], 4)
                timings[m + "_note"] = msg[5]
            elif msg[0] != "ok":
                timings[m] = f"failed: {msg[2]}"
    for m, p in procs.items():
        if p.is_alive():
            p.terminate()
            timings.setdefault(m, f"stopped after {time.perf_counter() - t0:.3f} s (the other answered first)")
        p.join()
    for c in conns.values():
        c.close()
    if winner is None:
        raise SkyspecError("no diagnosis method answered: " + "; ".join(f"{k}: {v}" for k, v in timings.items()))
    _, method, conflicts, groups, dt, _ = winner
    return method, conflicts, groups, dt, timings


# --------------------------------------------------------------------------- explanation

def extends(f: stl.Formula, nid: str) -> bool:
    """Temporal relaxation extends the upper bound (F, U; G under negation) or shortens the
    window (G; F under negation) - the encoder's convention."""
    node = stl.node_at(f, nid)
    return isinstance(node, stl.Until) or (isinstance(node, stl.Eventually) != stl.under_negation(f, nid))


def stretch_safety(spec: Spec, formula: stl.Formula, horizon: int) -> tuple[stl.Formula, list[str]]:
    """Safety G conjuncts of ``formula`` that end at the spec's horizon ("always"), made to end
    at ``horizon`` when the mission grows longer: a strengthening, never a relaxation."""
    moved: list[str] = []
    if horizon <= spec.horizon:
        return formula, moved
    for nid in conjuncts(formula):
        node = stl.node_at(formula, nid)
        if (isinstance(node, stl.Always) and node.b + stl.horizon(node.child) >= spec.horizon
                and spec.all_safety(node)):
            formula = stl.replace_at(formula, nid, stl.Always(node.a, horizon - stl.horizon(node.child), node.child))
            moved.append(nid)
    return formula, moved


def min_relaxation(spec: Spec, relax: dict[str, str], options=None, tau_cap: int | None = None,
                   lambda_p: float = 100.0, lambda_t: float = 100.0, time_limit: float | None = 10.0,
                   tau_min: dict[str, int] | None = None):
    """The smallest relaxation of the given nodes that makes the spec feasible: the encoder's
    slack with the cost of eq. repair_objective, solved lexicographically (the margin is fixed
    at gamma_min and the effort terms are left out here; the exact re-plan of the repaired
    spec optimises them). The tau range grows (10, 20, 40, ...) up to ``tau_cap`` while the
    model is infeasible or a tau sits at the range's end. The relaxed model already sees the
    safety windows stretched to the longest mission the range allows. At the time limit the
    incumbent is returned (status 'timeout'); the repair's minimality check then lowers it.
    ``tau_min``: proven least taus (PlanOptions.tau_min); ranges below them are skipped."""
    from . import plan as planner_plan
    from .options import PlanOptions
    base = options or PlanOptions()
    cap = tau_cap if tau_cap is not None else max(base.tau_max, 2 * spec.horizon, 30)
    temporal = [n for n, m in relax.items() if m == "temporal"]
    least = dict(tau_min or {})
    ranges = sorted({min(cap, t) for t in (10, 20, 40, 80, 160)} | {cap}) if temporal else [0]
    ranges = [t for t in ranges if t >= max(least.values(), default=0)] or [cap]
    res = None
    for t in ranges:
        longest = spec.formula
        for n in temporal:
            if extends(spec.formula, n):
                node = stl.temporal_at(longest, n)
                longest = stl.replace_at(longest, n, with_bound(node, node.b + t))
        wide_f, _ = stretch_safety(spec, spec.formula, stl.horizon(longest))
        wide = Spec(wide_f, spec.world, spec.text, max(spec.horizon, stl.horizon(wide_f)))
        res = planner_plan(spec.world, wide, dataclasses.replace(
            base, relax=dict(relax), tau_max=t, tau_min=least, lambda_p=lambda_p, lambda_t=lambda_t, encoding="compact",
            objective="gamma", gamma_max=base.gamma_min, mip_gap=0.0, time_limit=time_limit))
        if isinstance(res, Plan):
            rel = res.extra.get("relaxation", {})
            if t == cap or all(rel.get(n, {}).get("tau", 0) < t for n in temporal) or (
                    RANGE_STOP and _beyond_costs_more(res, rel, t, lambda_t, lambda_p)):
                return res
        elif res.status != "infeasible":
            return res
    return res


def _beyond_costs_more(res: Plan, rel: dict, t: int, lambda_t: float, lambda_p: float) -> bool:
    """Whether the optimum over taus <= t is the optimum over any longer range: every solution
    with a tau above t costs at least lambda_t (t + 1), more than this one, and a longer range
    only stretches the safety windows and the horizon further (fewer solutions with taus <= t).
    A single deadline whose earliest bound is exactly t steps away needs no second solve."""
    cost = sum(lambda_t * r.get("tau", 0) + lambda_p * r.get("slack", 0.0) for r in rel.values())
    return res.status == "optimal" and cost < lambda_t * (t + 1) - 1e-6 * lambda_t


def earliest_bounds(spec: Spec, nodes: list[str], options=None, time_limit: float = 20.0):
    """Smallest feasible upper bound of each temporal node, relaxing only those nodes' time
    bounds together (the solver minimises the total extension); and the relaxed plan. Where
    the deadline proof bounds every node from below and those bounds are feasible together,
    one feasibility solve answers instead of the relaxed MILP."""
    if not nodes:
        return {}, None
    least = None
    if PROOF_EARLIEST:
        proven = _earliest_by_proof(spec, nodes, options, time_limit)
        if isinstance(proven, tuple):
            return proven
        least = proven
    res = min_relaxation(spec, {n: "temporal" for n in nodes}, options, time_limit=time_limit, tau_min=least)
    if not isinstance(res, Plan):
        return {}, None
    rel = res.extra.get("relaxation", {})
    return {n: int(rel[n]["bound"]) for n in nodes if n in rel}, res


def _earliest_by_proof(spec: Spec, nodes: list[str], options, time_limit: float):
    """From the deadline proof (planner.deadlines), when each node is a top-level F whose deadline the
    reach argument refutes up to a least open bound: no node can end sooner. (bounds, plan) when all
    nodes at those bounds are feasible together (the least bounds, the smallest total extension); a
    single node is tried a step later too, up to EARLIEST_PROBES solves. The plan's model is the
    repaired spec's (safety windows that ended at the horizon move with it), so the repair's
    minimality probe is answered. Else the least taus the relaxed MILP may start from ({node: tau}:
    past every bound refuted), or None (no proof: the MILP from 0)."""
    from . import plan as planner_plan
    from .deadlines import least_open_bound
    from .options import PlanOptions
    base = options or PlanOptions()
    cap = max(base.tau_max, 2 * spec.horizon, 30)
    bounds = {}
    for n in nodes:
        k = least_open_bound(spec, base, n, stl.temporal_at(spec.formula, n).b + cap)
        if k is None:
            return None
        bounds[n] = k
    deadline = time.process_time() + time_limit
    tries = 0
    while tries < (EARLIEST_PROBES if len(nodes) == 1 else 1) and deadline > time.process_time():
        formula = spec.formula
        for n, k in bounds.items():
            formula = stl.replace_at(formula, n, with_bound(stl.temporal_at(formula, n), k + tries))
        wide_f, _ = stretch_safety(spec, formula, stl.horizon(formula))
        res = planner_plan(spec.world, Spec(wide_f, spec.world, spec.text, max(spec.horizon, stl.horizon(wide_f))),
                           _feasibility_options(base, deadline - time.process_time()))
        if isinstance(res, Plan):
            found = {n: k + tries for n, k in bounds.items()}
            rel = {n: {"tau": k - stl.temporal_at(spec.formula, n).b, "bound": k} for n, k in found.items()}
            how = "deadline proof" if tries == 0 else "deadline proof and probes"
            return found, dataclasses.replace(res, extra={**res.extra, "relaxation": rel, "minimal_by": how})
        if res.status != "infeasible":
            break
        tries += 1
    return {n: min(cap, k + tries - stl.temporal_at(spec.formula, n).b) for n, k in bounds.items()}


def blocked_events(spec: Spec, conflicts, resolution: float | None = None) -> dict[str, list[str]]:
    """Task events whose region no path can reach while the safety regions that are avoided
    throughout are avoided: the region lies inside them, or they wall in the start. Returns
    {event id: [the safety regions responsible]}. Free space is over-approximated (a cell is
    blocked only when it lies wholly inside a safety region), so 'blocked' is never claimed
    for an event that some path could reach."""
    world = spec.world
    evs = events(spec)
    tasks = [c for c in conflicts if c.role == "task" and not c.negated and c.kind != "linear"]
    if not tasks:
        return {}
    # Only regions wall in or fence: a linear safety predicate (a speed limit, a ceiling) is no place.
    hard = [e for e in evs.values() if e.role == "safety" and e.kind != "linear" and e.ops
            and _always_path(spec.formula, e.node_id)]
    avoid = [e for e in hard if e.negated]
    stay = [e for e in hard if not e.negated]
    dims = world.dims
    h = resolution or (0.5 if dims == 2 else 2.0)
    lo, hi = np.array(world.lo[:dims], float), np.array(world.hi[:dims], float)
    axes = [np.arange(lo[i] + h / 2, hi[i], h) for i in range(dims)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    pts = grid.reshape(-1, dims)
    p3 = np.zeros((len(pts), 3))
    p3[:, :dims] = pts
    half = h * np.sqrt(dims) / 2
    out: dict[str, list[str]] = {}
    def spans(e: Conflict, end: int) -> bool:
        return e.support is not None and e.support[0] == 0 and e.support[1] >= end

    for c in tasks:
        if c.support is None:
            continue
        end = c.support[1]
        walls = [e for e in avoid if spans(e, end)]
        fences = [e for e in stay if spans(e, end)]
        blocked = np.zeros(len(pts), bool)
        culprit = np.full(len(pts), -1)
        for i, e in enumerate(walls):
            inside = spec.region(e.predicate).shape.depth(p3, dims) > half
            culprit[inside & ~blocked] = i
            blocked |= inside
        for e in fences:
            outside = spec.region(e.predicate).shape.depth(p3, dims) < -half
            blocked |= outside
        goal = spec.region(c.predicate).shape.depth(p3, dims) >= -half
        start = np.array(world.start.p[:dims])
        reach = _flood(~blocked.reshape(grid.shape[:-1]), tuple(np.clip(((start - lo) // h).astype(int), 0,
                                                                          np.array(grid.shape[:-1]) - 1)))
        if not np.any(reach.reshape(-1) & goal):
            grown = _dilate(reach) & blocked.reshape(grid.shape[:-1])
            near = set(culprit.reshape(grid.shape[:-1])[grown & (culprit.reshape(grid.shape[:-1]) >= 0)].tolist())
            inside_goal = set(culprit[goal & (culprit >= 0)].tolist())
            names = [walls[i].predicate for i in sorted(near | inside_goal)] + [e.predicate for e in fences]
            out[c.node_id] = sorted(set(names)) or ["workspace"]
    return out


def _always_path(f: stl.Formula, nid: str) -> bool:
    """True when the atom at nid holds whenever the spec does: only And and G above it
    (and a Not right above the atom)."""
    node = f
    parts = nid.split(".")[1:]
    for i, p in enumerate(parts):
        last = i == len(parts) - 1
        if not (isinstance(node, (stl.And, stl.Always)) or (isinstance(node, stl.Not) and last)):
            return False
        node = stl.children(node)[int(p)]
    return True


def _dilate(a: np.ndarray) -> np.ndarray:
    out = a.copy()
    for ax in range(a.ndim):
        out[(slice(None),) * ax + (slice(1, None),)] |= a[(slice(None),) * ax + (slice(None, -1),)]
        out[(slice(None),) * ax + (slice(None, -1),)] |= a[(slice(None),) * ax + (slice(1, None),)]
    return out


def _flood(free: np.ndarray, seed: tuple) -> np.ndarray:
    reach = np.zeros_like(free)
    if not free[seed]:
        return reach
    reach[seed] = True
    while True:
        nxt = _dilate(reach) & free
        if nxt.sum() == reach.sum():
            return reach
        reach = nxt


def explain(spec: Spec, conflicts, earliest: dict[str, int], blocked: dict[str, list[str]],
            proven: bool = True) -> str:
    """One paragraph: what cannot be met, against what, and what would be feasible."""
    w = spec.world
    task = [c for c in conflicts if c.role == "task"]
    safety = [c for c in conflicts if c.role == "safety" and c.kind not in ("vehicle", "start")]
    vehicle = next((c for c in conflicts if c.kind == "vehicle"), None)
    start = tuple(_r(x) for x in w.start.p[:w.dims])

    def name(c):
        return ("avoid " if c.negated else "") + c.predicate

    def tops(cs):
        ids = sorted({c.conjunct for c in cs if c.conjunct}, key=_key)
        return ", ".join(stl.to_dataset(stl.node_at(spec.formula, i)) for i in ids)

    parts = []
    if not task:
        against = tops(safety) or "the safety constraints"
        lim = f" under the vehicle limits ({vehicle.inequality})" if vehicle else ""
        parts.append(f"The safety constraints conflict among themselves: {against}{lim} cannot all hold from the "
                     f"start {start}. No task requirement is involved, so no repair exists; safety constraints "
                     f"are never relaxed.")
        return " ".join(parts)
    parts.append(f"The task requirement{'s' if len({c.conjunct for c in task}) > 1 else ''} {tops(task)} "
                 f"cannot be met")
    if safety:
        kinds = sorted({c.kind.replace('_', '-') for c in safety})
        parts[-1] += f" together with {tops(safety)} ({' and '.join(kinds)}, safety)"
    if vehicle:
        parts[-1] += f" under the vehicle limits ({vehicle.inequality})"
    parts[-1] += f", starting from {start}."
    for c in task:
        if c.node_id in blocked:
            parts.append(f"{c.predicate} cannot be reached at any time: it lies inside or behind "
                         f"{', '.join(blocked[c.node_id])}, which must be avoided; "
                         f"no relaxation of a task bound helps, "
                         f"and safety is never relaxed.")
    detour = [s.predicate for s in safety if s.negated and any(_crosses(spec, start, t.predicate, s.predicate)
                                                               for t in task if not t.negated and t.kind != "linear")]
    if detour and not blocked:
        parts.append(f"{', '.join(sorted(set(detour)))} lies between the start and the target and forces a detour.")
    for nid, b in earliest.items():
        node = stl.temporal_at(spec.formula, nid)
        what = ("the hold can last only until" if isinstance(node, stl.Always) else
                "the earliest time the requirement can be met is")
        parts.append(f"With only the time bound of {_op_text(node)} relaxed, {what} "
                     f"{'' if proven else 'at most '}{_n(w.seconds(b))} s (bound {b} instead of {node.b} steps"
                     f"{'' if proven else '; not proven minimal within the time limit'}).")
    return " ".join(parts)


def _crosses(spec: Spec, start, target: str, obstacle: str) -> bool:
    d = spec.world.dims
    lo, hi = spec.region(target).shape.bounds()
    goal = (lo[:d] + hi[:d]) / 2
    s = np.asarray(start, float)
    ts = np.linspace(0, 1, 200)[:, None]
    seg = s + ts * (goal - s)
    p3 = np.zeros((len(seg), 3))
    p3[:, :d] = seg
    return bool(np.any(spec.region(obstacle).shape.depth(p3, d) > 0))


# --------------------------------------------------------------------------- entry point

def geometric_diagnosis(spec: Spec) -> Diagnosis | None:
    """A diagnosis without a solver when a task region cannot be reached at any time (inside
    or walled in by safety regions avoided throughout): sound, and instant where the MILP can
    take long to prove it. None when every task region is reachable in free space."""
    t0 = time.perf_counter()
    evs = events(spec)
    blocked = blocked_events(spec, list(evs.values()))
    if not blocked:
        return None
    names = {n for regs in blocked.values() for n in regs}
    conflicts = [evs[e] for e in blocked] + [e for e in evs.values() if e.role == "safety" and e.predicate in names]
    conflicts = sorted(conflicts, key=lambda c: _key(c.node_id)) + [start_conflict(spec)]
    groups = sorted({c.conjunct for c in conflicts if c.conjunct}, key=_key)
    dt = round(time.perf_counter() - t0, 4)
    return Diagnosis(spec.dataset, "geometry", tuple(conflicts), tuple(groups), explain(spec, conflicts, {}, blocked),
                     dt, {"geometry": dt}, {}, blocked)


def deadline_groups(spec: Spec, options, time_limit: float, proof):
    """A deadline proof's groups (the refuted top-level F, the keep-outs its path goes around,
    the vehicle limits) are an infeasible set found without a solve; the deletion filter over
    those groups alone (the rest left out) makes it irreducible in a few solves, in this
    process, where the race would filter or IIS the whole spec. Returns race's tuple, or None
    (the filter ran out of time: the race decides)."""
    t0 = time.perf_counter()
    groups, solves, complete = deletion_filter(spec, options, time_limit,
                                               within={proof.node_id, *proof.keep_outs, VEHICLE})
    if not complete:
        return None
    dt = time.perf_counter() - t0
    return ("deadline", _conflicts_from_groups(spec, groups), groups, dt,
            {"deadline": round(dt, 4), "deadline_note": f"proof of {proof.node_id}, {solves} filter solves"})


class _Ahead:
    """A call run in a forked process while this one works on (the two cores the race uses);
    ``result()`` waits for it, ``cancel()`` stops it. Where forking is unsafe (other threads)
    or the child fails, the call runs here when its result is asked for."""

    def __init__(self, fn, *args):
        self.fn, self.args, self.proc, self.conn = fn, args, None, None
        if threading.active_count() == 1:
            ctx = multiprocessing.get_context("fork")
            self.conn, send = ctx.Pipe(duplex=False)
            self.proc = ctx.Process(target=_ahead_child, args=(send, fn, args), daemon=True)
            self.proc.start()
            send.close()

    def result(self):
        msg = None
        if self.proc is not None:
            try:
                msg = self.conn.recv()
            except EOFError:
                msg = None
            self.proc.join()
            self.conn.close()
        return msg[1] if msg and msg[0] == "ok" else self.fn(*self.args)

    def cancel(self) -> None:
        if self.proc is not None:
            self.proc.terminate()
            self.proc.join()
            self.conn.close()


def _ahead_child(conn, fn, args):
    try:
        conn.send(("ok", fn(*args)))
    except Exception as e:  # the parent runs the call itself
        conn.send(("error", f"{type(e).__name__}: {e}"))
    finally:
        conn.close()


def _task_ops(conflicts, blocked: dict) -> list[str]:
    """The temporal nodes whose bounds the earliest-bound search relaxes: for each conflicting task
    event no safety region walls in, its nearest enclosing relaxable F or U."""
    ops: list[str] = []
    for c in conflicts:
        if c.role == "task" and c.node_id not in blocked:
            for nid, op in c.enclosing:
                if op in ("F", "U") and nid not in ops:
                    ops.append(nid)
                    break
    return ops


def diagnose(spec: Spec, options=None, method: str = "auto", time_limit: float = 20.0,
             explain_time_limit: float = 10.0) -> Diagnosis:
    """Diagnose an infeasible spec. ``method``: 'auto' (a geometric check, then a deadline
    proof's groups, else the race of IIS and filter), 'iis', 'filter'."""
    methods = {"auto": ("iis", "filter"), "iis": ("iis",), "filter": ("filter",)}.get(method)
    if methods is None:
        from skyspec.missions.errors import InputError
        raise InputError(f"unknown diagnosis method {method!r}", where="diagnosis", expected="auto, iis or filter")
    if method == "auto":
        geo = geometric_diagnosis(spec)
        if geo is not None:
            return geo
    proof, ahead, found = None, None, None
    if method == "auto" and PROOF_DIAGNOSIS:
        from .deadlines import prove_unreachable
        from .options import PlanOptions
        proof = prove_unreachable(spec, options or PlanOptions())
    guess: list[str] = []
    if proof is not None:   # the refuted F is the one event to relax: its earliest bound starts now
        guess = [proof.node_id]
        ahead = _Ahead(earliest_bounds, spec, guess, options, explain_time_limit)
        found = deadline_groups(spec, options, time_limit, proof)
    if found is not None:
        used, conflicts, groups, dt, timings = found
    else:
        used, conflicts, groups, dt, timings = race(spec, options, time_limit, methods)
    t0 = time.perf_counter()
    blocked = blocked_events(spec, conflicts)
    task_ops = _task_ops(conflicts, blocked)
    if ahead is not None and task_ops == guess:
        earliest, relaxed = ahead.result()
    else:
        if ahead is not None:
            ahead.cancel()
        earliest, relaxed = earliest_bounds(spec, task_ops, options, time_limit=explain_time_limit)
    text = explain(spec, conflicts, earliest, blocked, proven=relaxed is None or relaxed.status != "timeout")
    return Diagnosis(spec.dataset, used, tuple(conflicts), tuple(groups), text, round(dt, 4), timings, earliest,
                     blocked, relaxed, round(time.perf_counter() - t0, 4))
