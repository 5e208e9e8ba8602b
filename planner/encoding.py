"""Problem (P1) as a SCIP model, without solving it.

``build(world, spec, options) -> Built``: the vehicle model (exact double integrator, named
rows for the initial state, workspace, speed and acceleration limits) plus the STL rows of one
of two encodings (see PlanOptions.encoding). Every row carries a TraceRecord so that an IIS can
be read back as STL nodes and steps.

The formula is encoded in negation normal form on the fly: the encoder walks the original tree
with a polarity flag, so every row names the node id of missions.stl.walk on spec.formula.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pyscipopt import Model, quicksum

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.spec import Spec

from . import lazy
from .check import with_bound
from .envelope import Envelope, Reach
from .inputs import as_spec, validate_input
from .options import PlanOptions
from .predicates import Bounds, Pred, linear_pred, region_preds

MIN_MARGIN = 2e-4   # metres


@dataclass(frozen=True)
class TraceRecord:
    """Where a solver row comes from.

    node_id  id of missions.stl.walk on spec.formula (None for the vehicle model's rows)
    step     time step k the row constrains (None for rows spanning no single step)
    role     'safety' | 'task' for STL rows ('safety' when a safety atom is under the node),
             'vehicle' for the vehicle model (dynamics, limits, workspace, initial state)
    kind     'bigm_upper' (predicate holds when chosen: g + M(1-z) >= gamma), 'bigm_lower'
             (standard encoding's converse: g - M z <= gamma), 'segment' (continuous-time
             safety: the flight from step k to k+1 keeps the chosen side of a keep-out face, or
             stays inside a safety region; see PlanOptions.continuous), 'and', 'or', 'until', 'until_hold',
             'root', 'unreachable', 'tau_order', 'tau_gate', 'dynamics', 'speed_limit',
             'accel_limit', 'workspace', 'init', 'effort'
    """

    node_id: str | None
    step: int | None
    role: str
    kind: str


@dataclass(frozen=True)
class Alternative:
    """One way a disjunction can hold, chosen by one binary.

    kind   'pred': ``obj`` is a Pred that must hold at step k; 'segment': ``obj`` is ((Pred, step), ...),
           one keep-out face held over the flight from k to k+1; 'node': ``obj`` is an STL node required
           at step k; 'until': ``obj`` is the Until node, its right operand holding at step k + j
    gates  tau binaries that must be on for this alternative (the extra steps of a relaxed bound)
    """

    kind: Literal["pred", "segment", "node", "until"]
    obj: Any
    nid: str
    neg: bool
    k: int
    gates: tuple = ()
    j: int = 0


@dataclass(frozen=True)
class Disjunction:
    """One choice in the model: a binary per alternative, their sum switched on by ``activation``
    (the constant 1 or the parent's binary)."""

    binaries: list
    alternatives: list[Alternative]
    activation: Any


@dataclass(eq=False)
class Built:
    """A built (P1) model and what solving, diagnosis and warm starts read back from it."""

    model: Model
    records: dict[str, TraceRecord]
    spec: Spec
    options: PlanOptions
    steps: int
    p: list                                         # per step: the position variables
    v: list                                         # per step: the velocity variables
    u: list                                         # per step: the acceleration (input) variables
    gamma: Any                                      # the robustness variable (SCIP Variable)
    binaries: int
    taus: dict[str, list] = field(default_factory=dict)    # node_id -> [d_1..d_T] monotone binaries, tau = sum
    tau_sign: dict[str, int] = field(default_factory=dict)  # node_id -> +1 (bound extended) | -1 (window shortened)
    slacks: dict[str, Any] = field(default_factory=dict)    # atom node_id -> slack variable (metres)
    polarity: dict[str, int] = field(default_factory=dict)  # atom node_id -> +1 | -1 (under an odd number of negations)
    stats: dict = field(default_factory=dict)
    choices: list[Disjunction] = field(default_factory=list)   # parents first
    bins: list = field(default_factory=list)        # every binary, in creation order
    incumbent: dict | None = None                   # binary name -> value of the solution found by solve()
    deferred: list = field(default_factory=list)    # (zone, step, alternatives) left out (planner.lazy)


def build(world, spec, options=None, near: set | None = None) -> Built:
    """The SCIP model of (P1) for ``spec`` (Spec, STL text or Formula), not solved. Raises
    InputError (exit 2) on bad input before building anything. With ``near`` (a set of (zone,
    step) pairs), a keep-out required outright at a step not in it is left out of the model and
    listed in ``Built.deferred`` (planner.lazy)."""
    o = (options or PlanOptions()).validate()
    spec = as_spec(world, spec, o)
    validate_input(world, spec, o)
    return _Encoder(world, spec, o, near).run()


def _is_disjunctive(node, neg: bool) -> bool:
    return isinstance(node, (stl.Or, stl.Eventually)) and not neg or isinstance(node, (stl.And, stl.Always)) and neg


class _Encoder:
    def __init__(self, world, spec: Spec, opts, near: set | None = None):
        self.world, self.spec, self.o, self.near = world, spec, opts, near
        self.deferred: list = []
        self.m = Model(f"skyspec-{world.name}")
        self.m.hideOutput(not opts.verbose)
        self.records: dict[str, TraceRecord] = {}
        self._n = 0
        self.nbin = 0
        self.d = world.dims
        self.env = Envelope.of(world, opts.limits, opts.facets)
        self.taus: dict[str, list] = {}
        self.tau_sign: dict[str, int] = {}
        self.slacks: dict[str, Any] = {}
        self.polarity: dict[str, int] = {}
        self.choices: list[Disjunction] = []
        self.bins: list = []
        self._safety = {nid: spec.has_safety(node)
                        for nid, node in stl.walk(spec.formula)}
        self._relax_atoms = self._relaxed_atoms()
        self.steps = max(spec.horizon, opts.horizon or 0, self._extended_horizon())
        self.reach = Reach(world, self.env, self.steps, opts.dynamics, use_dynamics=opts.prune)
        self.bounds = Bounds(world, self.env, self.reach)
        self._bcache: dict[int, tuple] = {}
        self._pcache: dict[tuple, list[Pred]] = {}

    # ------------------------------------------------------------------ bookkeeping
    def name(self, kind: str, nid, k) -> str:
        self._n += 1
        return f"{kind}[{nid if nid is not None else '-'}@{k if k is not None else '-'}]#{self._n}"

    def cons(self, expr, kind: str, nid=None, k=None, role=None):
        nm = self.name(kind, nid, k)
        if role is None:
            role = "vehicle" if nid is None else ("safety" if self._safety.get(nid) else "task")
        self.records[nm] = TraceRecord(nid, k, role, kind)
        return self.m.addCons(expr, name=nm)

    def binary(self, label: str, obj: float = 0.0):
        self.nbin += 1
        z = self.m.addVar(f"{label}#{self.nbin}", vtype="B", obj=obj)
        self.bins.append(z)
        return z

    # ------------------------------------------------------------------ relaxations
    def _relaxed_atoms(self) -> dict[str, None]:
        """Validate PlanOptions.relax; return the atom node ids that get a predicate slack."""
        out: dict[str, None] = {}
        for nid, mode in self.o.relax.items():
            try:
                node = stl.node_at(self.spec.formula, nid)
            except (KeyError, IndexError, ValueError):
                raise InputError(f"relaxation names no node {nid!r} of the formula", where="options.relax",
                                 expected="a node id of missions.stl.walk(spec.formula)") from None
            if self._safety[nid]:
                raise InputError(f"node {nid} ({stl.to_dataset(node)}) constrains a safety region and is never relaxed",
                                 where="options.relax", expected="a task node")
            if mode == "temporal" and not isinstance(node, stl.Temporal):
                raise InputError(f"temporal relaxation of node {nid} ({stl.to_dataset(node)}), which has no time bound",
                                 where="options.relax", expected="an F, G or U node")
            if mode == "temporal" and isinstance(node, stl.Until) and self._negated(nid):
                raise InputError(f"temporal relaxation of the negated until {nid}", where="options.relax",
                                 expected="an F, G or U node that is not under a negation")
            if mode == "predicate":
                leaves = [(i, n) for i, n in stl.walk(node, nid) if isinstance(n, (stl.Atom, stl.Linear))]
                if not leaves:
                    raise InputError(f"predicate relaxation of node {nid}, which has no atom", where="options.relax")
                out.update({i: None for i, _ in leaves})
        return out

    def _negated(self, nid: str) -> bool:
        return stl.under_negation(self.spec.formula, nid)

    def _tau_steps(self, nid: str, node) -> int:
        extend = _is_disjunctive(node, self._negated(nid)) or isinstance(node, stl.Until)
        return self.o.tau_max if extend else min(self.o.tau_max, node.b - node.a)

    def _extended_horizon(self) -> int:
        f = self.spec.formula
        for nid, mode in self.o.relax.items():
            node = stl.node_at(self.spec.formula, nid)
            if mode == "temporal" and (_is_disjunctive(node, self._negated(nid)) or isinstance(node, stl.Until)):
                t = self._tau_steps(nid, node)
                f = stl.replace_at(f, nid, with_bound(stl.temporal_at(f, nid), stl.temporal_at(f, nid).b + t))
        return stl.horizon(f)

    def tau_vars(self, nid: str, node) -> list:
        if nid not in self.taus:
            T = self._tau_steps(nid, node)
            ds = [self.binary(f"tau[{nid}]_{j + 1}", obj=self.o.lambda_t) for j in range(T)]
            for j in range(1, T):
                self.cons(ds[j] <= ds[j - 1], "tau_order", nid)
            for d in ds[:self.o.tau_min.get(nid, 0)]:     # a proven lower bound: those steps are taken
                self.m.chgVarLb(d, 1.0)
            self.taus[nid] = ds
            self.tau_sign[nid] = 1 if (_is_disjunctive(node, self._negated(nid)) or isinstance(node, stl.Until)) else -1
        return self.taus[nid]

    def slack(self, nid: str):
        if nid not in self._relax_atoms:
            return None
        if nid not in self.slacks:
            diag = float(np.linalg.norm(np.subtract(self.world.hi, self.world.lo)[: self.d]))
            self.slacks[nid] = self.m.addVar(f"slack[{nid}]", lb=0.0, ub=diag, obj=self.o.lambda_p)
        return self.slacks[nid]

    # ------------------------------------------------------------------ vehicle model
    def vehicle(self) -> None:
        m, d, N, w, o = self.m, self.d, self.steps, self.world, self.o
        dt = w.dt
        self.p = [[m.addVar(f"p{k}_{i}", lb=None, ub=None) for i in range(d)] for k in range(N + 1)]
        self.v = [[m.addVar(f"v{k}_{i}", lb=None, ub=None) for i in range(d)] for k in range(N + 1)]
        self.u = [[m.addVar(f"u{k}_{i}", lb=None, ub=None) for i in range(d)] for k in range(N)]
        for i in range(d):
            self.cons(self.p[0][i] == w.start.p[i], "init", k=0)
            self.cons(self.v[0][i] == w.start.v[i], "init", k=0)
        half = 0.5 * dt * dt if o.dynamics == "exact" else 0.0
        for k in range(N):
            for i in range(d):
                self.cons(self.p[k + 1][i] == self.p[k][i] + dt * self.v[k][i] + half * self.u[k][i], "dynamics", k=k)
                self.cons(self.v[k + 1][i] == self.v[k][i] + dt * self.u[k][i], "dynamics", k=k)
        for k in range(1, N + 1):
            for i in range(d):
                self.cons(self.p[k][i] >= w.lo[i], "workspace", k=k)
                self.cons(self.p[k][i] <= w.hi[i], "workspace", k=k)
            for H, h in zip(self.env.velocity.H, self.env.velocity.h):
                self.cons(quicksum(H[i] * self.v[k][i] for i in range(d) if H[i]) <= h, "speed_limit", k=k)
        for k in range(N):
            for H, h in zip(self.env.accel.H, self.env.accel.h):
                self.cons(quicksum(H[i] * self.u[k][i] for i in range(d) if H[i]) <= h, "accel_limit", k=k)
        if o.prune:
            # Reachable-set bounds as variable bounds: they let SCIP's propagation fix binaries.
            lo, hi = self.reach.box()
            for k in range(1, N + 1):
                for i in range(d):
                    m.chgVarLb(self.p[k][i], float(lo[k, i]))
                    m.chgVarUb(self.p[k][i], float(hi[k, i]))

    def objective(self) -> None:
        o, m, d = self.o, self.m, self.d
        if o.objective == "gamma":
            return
        if o.objective == "quadratic":
            # SCIP's mpec heuristic (binaries relaxed to x(1-x) <= theta, a series of Ipopt solves)
            # spent 0.9 s of the 3.4 s re-plan of repaired Task 3 and found nothing; off, the
            # feasible examples are as fast as before (docs/benchmarks.md, issue 21). scip_params,
            # applied after this, can turn it back on.
            m.setParam("heuristics/mpec/freq", -1)
        for k in range(self.steps):
            t = m.addVar(f"effort{k}", lb=0.0, obj=1.0)
            if o.objective == "quadratic":
                e = o.r * quicksum(self.u[k][i] * self.u[k][i] for i in range(d))
                if o.q_p:
                    e += o.q_p * quicksum(self.p[k][i] * self.p[k][i] for i in range(d))
                if o.q_v:
                    e += o.q_v * quicksum(self.v[k][i] * self.v[k][i] for i in range(d))
                self.cons(t >= e, "effort", k=k)
            else:
                terms = [(o.r, self.u[k]), (o.q_p, self.p[k]), (o.q_v, self.v[k])]
                parts: list = []
                for wgt, xs in terms:
                    if not wgt:
                        continue
                    for i in range(d):
                        a = m.addVar(f"abs{k}_{i}_{len(parts)}", lb=0.0)
                        self.cons(a >= xs[i], "effort", k=k)
                        self.cons(a >= -xs[i], "effort", k=k)
                        parts.append(wgt * a)
                if parts:
                    self.cons(t >= quicksum(parts), "effort", k=k)

    # ------------------------------------------------------------------ predicates
    def preds(self, node, nid: str, neg: bool) -> list[Pred]:
        key = (nid, neg)
        if key not in self._pcache:
            if isinstance(node, stl.Atom):
                self._pcache[key] = region_preds(self.world, node.name, neg)
            else:
                self._pcache[key] = [linear_pred(self.world, node, neg)]
            self.polarity[nid] = -1 if neg else 1
        return self._pcache[key]

    def gbounds(self, pred: Pred) -> tuple[np.ndarray, np.ndarray]:
        if id(pred) not in self._bcache:
            self._bcache[id(pred)] = self.bounds.of(pred)
        return self._bcache[id(pred)]

    def gexpr(self, pred: Pred, k: int):
        e = quicksum(float(pred.cp[i]) * self.p[k][i] for i in range(self.d) if pred.cp[i])
        if np.any(pred.cv):
            e = e + quicksum(float(pred.cv[i]) * self.v[k][i] for i in range(self.d) if pred.cv[i])
        return e + pred.c0

    def smax(self, nid: str) -> float:
        s = self.slack(nid)
        return float(s.getUbOriginal()) if s is not None else 0.0

    def bigm_upper(self, pred: Pred, nid: str, k: int, act, kind: str = "bigm_upper") -> None:
        """act = 1 implies g(x_k) (+ slack) >= gamma. A 'segment' row asks only the floor glo:
        gamma is the sampled robustness; between the samples the region must only stay clear
        (measured: gamma on those rows made sar3 20x to 40x slower to solve)."""
        lo, _ = self.gbounds(pred)
        s = self.slack(nid)
        rhs = self.glo if kind == "segment" else self.gamma
        M = (self.glo if kind == "segment" else self.ghi) - lo[k]
        if M <= 0:
            return  # holds with margin gamma_max everywhere the vehicle can be
        e = self.gexpr(pred, k) + (s if s is not None else 0.0)
        if not _is_one(act):
            e = e + M * (1 - act)
        self.cons(e >= rhs, kind, nid, k)

    # ------------------------------------------------------------------ structural bounds
    def robust_ub(self, node, nid: str, neg: bool) -> float:
        """An upper bound of the node's robustness over the workspace (caps gamma)."""
        if isinstance(node, stl.TrueF):
            return -math.inf if neg else math.inf
        if isinstance(node, stl.Not):
            return self.robust_ub(node.child, nid + ".0", not neg)
        if isinstance(node, (stl.Atom, stl.Linear)):
            preds = self.preds(node, nid, neg)
            his = [float(np.max(self.gbounds(p)[1])) + self.smax(nid) for p in preds]
            if isinstance(node, stl.Atom) and not neg:
                return min(his + [_chebyshev(self.world, node.name) + self.smax(nid)])
            return max(his) if isinstance(node, stl.Atom) else his[0]
        kids = stl.children(node)
        ubs = [self.robust_ub(c, f"{nid}.{i}", neg) for i, c in enumerate(kids)]
        if isinstance(node, stl.Until):
            return max(ubs) if neg else min(ubs)
        if isinstance(node, (stl.Always, stl.Eventually)):
            return ubs[0]
        return max(ubs) if _is_disjunctive(node, neg) else min(ubs)

    def possible(self, node, nid: str, neg: bool, k: int) -> bool:
        """False only when the node certainly fails at step k for every reachable state."""
        if not self.o.prune:
            return True
        if isinstance(node, stl.TrueF):
            return not neg
        if isinstance(node, stl.Not):
            return self.possible(node.child, nid + ".0", not neg, k)
        if isinstance(node, (stl.Atom, stl.Linear)):
            ok = [self.gbounds(p)[1][k] + self.smax(nid) >= self.glo for p in self.preds(node, nid, neg)]
            return any(ok) if (isinstance(node, stl.Atom) and neg) else all(ok)
        if isinstance(node, stl.Until) or nid in self.o.relax:
            return True
        kids = stl.children(node)
        if isinstance(node, (stl.And, stl.Or)):
            res = [self.possible(c, f"{nid}.{i}", neg, k) for i, c in enumerate(kids)]
            return any(res) if _is_disjunctive(node, neg) else all(res)
        res = [self.possible(node.child, nid + ".0", neg, k + j) for j in range(node.a, node.b + 1)]
        return any(res) if _is_disjunctive(node, neg) else all(res)

    # ------------------------------------------------------------------ compact encoding
    def require(self, node, nid: str, neg: bool, k: int, act, seg: bool = False) -> None:
        """Rows such that act = 1 implies the node holds at step k with margin gamma; with
        ``seg`` (k and k+1 both in a G window) a safety atom holds on the whole segment."""
        if isinstance(node, stl.TrueF):
            if neg:
                self.force_zero(act, nid, k)
            return
        if isinstance(node, stl.Not):
            return self.require(node.child, nid + ".0", not neg, k, act, seg)
        seg = seg and self._safety[nid] and k + 1 <= self.steps
        if isinstance(node, (stl.Atom, stl.Linear)) and not (isinstance(node, stl.Atom) and neg):
            for pred in self.preds(node, nid, neg):
                self.bigm_upper(pred, nid, k, act)
                if seg and self.o.dynamics == "exact" and np.any(pred.cp) and not np.any(pred.cv):
                    # a convex set holding p_k and p_k+1 (both in the window) and the control point
                    # holds the parabola between them; g linear in v is linear in t already
                    self.bigm_upper(self._midpoint(pred), nid, k, act, kind="segment")
            return
        if isinstance(node, stl.Until):
            return self.until_neg(node, nid, k, act) if neg else self.until(node, nid, k, act)
        defer = node.name if self.near is not None and lazy.is_deferrable(node, neg, act) \
            and (node.name, k) not in self.near else None
        if seg and isinstance(node, stl.Atom):
            return self.disjunction(self.segment_alternatives(node, nid, k), nid, k, act, defer)
        if _is_disjunctive(node, neg) or isinstance(node, stl.Atom):
            return self.disjunction(self.alternatives(node, nid, neg, k, ()), nid, k, act, defer)
        if isinstance(node, (stl.And, stl.Or)):
            for i, c in enumerate(node.children):
                self.require(c, f"{nid}.{i}", neg, k, act, seg)
            return
        # G (or F under negation): a conjunction over the window
        ds = self.tau_vars(nid, node) if self.o.relax.get(nid) == "temporal" else []
        for j in range(node.a, node.b + 1):
            drop = node.b - j + 1          # step j is dropped when tau >= drop
            a_j = act if drop > len(ds) else act - ds[drop - 1]
            self.require(node.child, nid + ".0", neg, k + j, a_j, self.o.continuous and j < node.b)

    # ------------------------------------------------------------------ continuous-time safety
    def _midpoint(self, pred: Pred) -> Pred:
        """g (on p only) at the middle control point p_k + v_k dt/2 of the step's quadratic
        Bezier curve: with exact dynamics the flown parabola lies in the hull of p_k, that point
        and p_k+1 (and so does the straight chord between the samples)."""
        key = (id(pred), "mid")
        if key not in self._pcache:
            self._pcache[key] = [Pred(pred.cp, 0.5 * self.world.dt * pred.cp, pred.c0, pred.facet)]
        return self._pcache[key][0]

    def segment_alternatives(self, node, nid: str, k: int) -> list[Alternative]:
        """A keep-out atom on the segment k..k+1: one alternative per face, each holding at
        both ends (and at the control point with exact dynamics): the same side of one face for
        the whole flight, so no point between the samples enters the convex region."""
        mid = self.o.dynamics == "exact"
        return [Alternative("segment", ((p, k), (p, k + 1)) + (((self._midpoint(p), k),) if mid else ()), nid, True, k)
                for p in self.preds(node, nid, True)]

    def alternatives(self, node, nid: str, neg: bool, k: int, gates: tuple) -> list[Alternative]:
        """Flatten nested disjunctions into one list of alternatives."""
        if isinstance(node, stl.Not):
            return self.alternatives(node.child, nid + ".0", not neg, k, gates)
        if isinstance(node, stl.Atom) and neg:
            return [Alternative("pred", p, nid, neg, k, gates) for p in self.preds(node, nid, neg)]
        if not _is_disjunctive(node, neg):
            return [Alternative("node", node, nid, neg, k, gates)]
        out: list[Alternative] = []
        if isinstance(node, (stl.And, stl.Or)):
            for i, c in enumerate(node.children):
                out += self.alternatives(c, f"{nid}.{i}", neg, k, gates)
            return out
        ds = self.tau_vars(nid, node) if self.o.relax.get(nid) == "temporal" else []
        for j in range(node.a, node.b + len(ds) + 1):
            g = gates + ((ds[j - node.b - 1],) if j > node.b else ())
            out += self.alternatives(node.child, nid + ".0", neg, k + j, g)
        return out

    def _alt_possible(self, alt: Alternative) -> bool:
        kind, obj, nid, neg, k = alt.kind, alt.obj, alt.nid, alt.neg, alt.k
        if kind == "pred":
            return not self.o.prune or self.gbounds(obj)[1][k] + self.smax(nid) >= self.glo
        if kind == "segment":
            return not self.o.prune or all(self.gbounds(p)[1][j] >= self.glo for p, j in obj)
        return self.possible(obj, nid, neg, k)

    def _alt_trivial(self, alt: Alternative) -> bool:
        kind, obj, k = alt.kind, alt.obj, alt.k
        if kind == "segment":
            return self.gbounds(obj[0][0])[0][k] >= self.ghi and all(self.gbounds(p)[0][j] >= self.glo for p, j in obj)
        return kind == "pred" and not alt.gates and self.gbounds(obj)[0][k] >= self.ghi

    def disjunction(self, alts: list[Alternative], nid: str, k: int, act, defer: str | None = None) -> None:
        """``defer``: the zone of a keep-out left out of the model at step k (planner.lazy), unless
        no face can hold there."""
        if any(self._alt_trivial(a) for a in alts):
            return
        alts = [a for a in alts if self._alt_possible(a)]
        if not alts:
            return self.force_zero(act, nid, k)
        if defer:
            self.deferred.append((defer, k, alts))
            return
        if len(alts) == 1 and not alts[0].gates:
            return self.encode_alt(alts[0], act)
        zs = [self.binary(f"z[{a.nid}@{a.k}]") for a in alts]
        self.choices.append(Disjunction(zs, alts, act))
        self.cons(quicksum(zs) >= act, "or", nid, k)
        for z, a in zip(zs, alts):
            for g in a.gates:
                self.cons(z <= g, "tau_gate", nid, k)
            self.encode_alt(a, z)

    def encode_alt(self, alt: Alternative, act) -> None:
        kind, obj, nid, neg, k = alt.kind, alt.obj, alt.nid, alt.neg, alt.k
        if kind == "pred":
            self.bigm_upper(obj, nid, k, act)
        elif kind == "segment":
            for i, (p, j) in enumerate(obj):
                self.bigm_upper(p, nid, j, act, kind="bigm_upper" if i == 0 else "segment")
        else:
            self.require(obj, nid, neg, k, act)

    def force_zero(self, act, nid, k) -> None:
        """The node cannot hold: act must be 0 (an infeasible row when act is the constant 1)."""
        self.cons((self.one if _is_one(act) else act) <= 0, "unreachable", nid, k)

    def until(self, node: stl.Until, nid: str, k: int, act) -> None:
        """phi U_[a,b] psi: choose the step j of psi (sum w_j = act); phi must hold at k+i
        with activation y_i = sum_{j >= i} w_j (one binary per j, linear rows)."""
        ds = self.tau_vars(nid, node) if self.o.relax.get(nid) == "temporal" else []
        left, right, lid, rid = node.left, node.right, nid + ".0", nid + ".1"
        ok_left = [self.possible(left, lid, False, k + i) for i in range(node.b + len(ds) + 1)]
        js = []
        for j in range(node.a, node.b + len(ds) + 1):
            if all(ok_left[: j + 1]) and self.possible(right, rid, False, k + j):
                js.append(j)
        if not js:
            return self.force_zero(act, nid, k)
        if len(js) == 1 and js[0] <= node.b:
            w = {js[0]: act}
        else:
            w = {j: self.binary(f"w[{nid}@{k}+{j}]") for j in js}
            self.choices.append(Disjunction(list(w.values()), [Alternative("until", node, nid, False, k, j=j)
                                                                for j in js], act))
            self.cons(quicksum(w.values()) == act, "until", nid, k)
            for j in js:
                if j > node.b:
                    self.cons(w[j] <= ds[j - node.b - 1], "tau_gate", nid, k)
        for j in js:
            self.require(right, rid, False, k + j, w[j])
        for i in range(max(js) + 1):
            y = [w[j] for j in js if j >= i]
            self.require(left, lid, False, k + i, y[0] if len(y) == 1 else quicksum(y))

    def until_neg(self, node: stl.Until, nid: str, k: int, act) -> None:
        """not(phi U_[a,b] psi) = AND_j (not psi@k+j  OR  OR_{i<=j} not phi@k+i): one binary
        per step for each side, and a prefix-sum row per j."""
        lid, rid = nid + ".0", nid + ".1"
        e = {i: self.binary(f"e[{nid}@{k}+{i}]") for i in range(node.b + 1)
             if self.possible(node.left, lid, True, k + i)}
        q = {j: self.binary(f"q[{nid}@{k}+{j}]") for j in range(node.a, node.b + 1)
             if self.possible(node.right, rid, True, k + j)}
        for j in range(node.a, node.b + 1):
            terms = ([q[j]] if j in q else []) + [e[i] for i in e if i <= j]
            if not terms:
                self.force_zero(act, nid, k)
                continue
            self.cons(quicksum(terms) >= act, "until", nid, k)
        for j, z in q.items():
            self.require(node.right, rid, True, k + j, z)
        for i, z in e.items():
            self.require(node.left, lid, True, k + i, z)

    # ------------------------------------------------------------------ standard encoding
    def z(self, node, nid: str, neg: bool, k: int, seg: bool = False):
        """Standard encoding: a variable equal (predicates) or bounded above (compositions) by
        the truth of the node at k; binaries only for predicates. ``seg`` as in require."""
        if isinstance(node, stl.Not):
            return self.z(node.child, nid + ".0", not neg, k, seg)
        seg = seg and self._safety[nid] and k + 1 <= self.steps \
            and isinstance(node, (stl.Atom, stl.Linear, stl.And, stl.Or))
        key = (nid, neg, k, seg)
        if key in self._zcache:
            return self._zcache[key]
        if isinstance(node, stl.TrueF):
            out = self.zero if neg else self.one
        elif isinstance(node, (stl.Atom, stl.Linear)):
            zs = [self.pred_binary(p, nid, k) for p in self.preds(node, nid, neg)]
            if seg:
                zs = [self.segment_binary(z, p, nid, k, neg) for z, p in zip(zs, self.preds(node, nid, neg))]
            out = zs[0] if len(zs) == 1 else self.compose(zs, isinstance(node, stl.Atom) and neg, nid, k)
        elif isinstance(node, stl.Until):
            out = self.until_std(node, nid, neg, k)
        elif isinstance(node, (stl.And, stl.Or)):
            disj = _is_disjunctive(node, neg)
            zs = [self.z(c, f"{nid}.{i}", neg, k, seg and not disj) for i, c in enumerate(node.children)]
            out = self.compose(zs, disj, nid, k)
        else:
            disj = _is_disjunctive(node, neg)
            zs = [self.z(node.child, nid + ".0", neg, k + j, self.o.continuous and not disj and j < node.b)
                  for j in range(node.a, node.b + 1)]
            out = self.compose(zs, disj, nid, k)
        self._zcache[key] = out
        return out

    def segment_binary(self, z, pred: Pred, nid: str, k: int, keep_out: bool):
        """Standard encoding of a face on the segment k..k+1: a binary bounded above by the
        face's truth at k (z) that implies the face at k+1 and at the control point (a binary:
        a fractional one would spread the implication over two faces)."""
        ends = [(pred, k + 1)] if keep_out else []
        if self.o.dynamics == "exact" and not np.any(pred.cv):
            ends.append((self._midpoint(pred), k))
        if not ends:
            return z
        c = self.binary(f"zs[{nid}@{k}]")
        self.cons(c <= z, "and", nid, k)
        for p, j in ends:
            self.bigm_upper(p, nid, j, c, kind="segment")
        return c

    def pred_binary(self, pred: Pred, nid: str, k: int):
        z = self.binary(f"zp[{nid}@{k}]")
        lo, hi = self.gbounds(pred)
        e = self.gexpr(pred, k)
        self.cons(e + (self.ghi - lo[k]) * (1 - z) >= self.gamma, "bigm_upper", nid, k)
        self.cons(e - (hi[k] - self.glo) * z <= self.gamma, "bigm_lower", nid, k)
        return z

    def compose(self, zs: list, disjunctive: bool, nid: str, k: int):
        z = self.m.addVar(f"zc[{nid}@{k}]", lb=0.0, ub=1.0)
        if disjunctive:
            self.cons(z <= quicksum(zs), "or", nid, k)
        else:
            for zi in zs:
                self.cons(z <= zi, "and", nid, k)
        return z

    def until_std(self, node: stl.Until, nid: str, neg: bool, k: int):
        lid, rid = nid + ".0", nid + ".1"
        left = [self.z(node.left, lid, neg, k + i) for i in range(node.b + 1)]
        right = [self.z(node.right, rid, neg, k + j) for j in range(node.b + 1)]
        terms = []
        for j in range(node.a, node.b + 1):
            c = self.m.addVar(f"zu[{nid}@{k}+{j}]", lb=0.0, ub=1.0)
            if neg:   # not psi@j or some not phi@i, i <= j
                self.cons(c <= right[j] + quicksum(left[: j + 1]), "until", nid, k)
            else:     # psi@j and phi@i for all i <= j
                self.cons(c <= right[j], "until", nid, k)
                for i in range(j + 1):
                    self.cons(c <= left[i], "until_hold", nid, k)
            terms.append(c)
        return self.compose(terms, not neg, nid, k)

    # ------------------------------------------------------------------ driver
    def run(self) -> Built:
        o, f = self.o, self.spec.formula
        m = self.m
        m.setParam("randomization/randomseedshift", int(o.seed))
        self.one = m.addVar("one", lb=1.0, ub=1.0)
        self.zero = m.addVar("zero", lb=0.0, ub=0.0)
        self.vehicle()
        # A floor of 0.2 mm keeps round-off from pushing the independent check below zero.
        self.glo = max(float(o.gamma_min), MIN_MARGIN)
        ub = self.robust_ub(f, "0", False)
        diag = float(np.linalg.norm(np.subtract(self.world.hi, self.world.lo)[: self.d]))
        self.ghi = max(self.glo, min(ub if math.isfinite(ub) else diag,
                                     o.gamma_max if o.gamma_max is not None else diag))
        self.gamma = m.addVar("gamma", lb=self.glo, ub=self.ghi, obj=-1.0)
        self.objective()
        if o.encoding == "standard":
            self._zcache: dict[tuple, Any] = {}
            root = self.z(f, "0", False, 0)
            self.cons(root >= 1, "root", "0", 0)
        else:
            self.require(f, "0", False, 0, 1)
        for key, val in o.scip_params.items():
            m.setParam(key, val)
        return Built(model=m, records=self.records, spec=self.spec, options=o, steps=self.steps,
                     p=self.p, v=self.v, u=self.u, gamma=self.gamma, binaries=self.nbin,
                     taus=self.taus, tau_sign=self.tau_sign, slacks=self.slacks, polarity=self.polarity,
                     stats={"gamma_max": self.ghi, "gamma_floor": self.glo, "rows": len(self.records)},
                     choices=self.choices, bins=self.bins, deferred=self.deferred)


def _is_one(act) -> bool:
    return isinstance(act, (int, float)) and act == 1


def _chebyshev(world, name: str) -> float:
    """Largest depth of a region (radius of its inscribed ball), an upper bound of its atom."""
    A, b = world.region(name).shape.halfspaces(world.dims)
    m = Model()
    m.hideOutput()
    x = [m.addVar(lb=None, ub=None) for _ in range(A.shape[1])]
    r = m.addVar(lb=None, ub=None, obj=-1.0)
    for i in range(len(b)):
        m.addCons(quicksum(float(A[i, j]) * x[j] for j in range(A.shape[1]) if A[i, j]) + r <= float(b[i]))
    m.optimize()
    return float(m.getVal(r))
