"""planner.plan: bind, validate, build (P1), solve with SCIP, check independently."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from pyscipopt import SCIP_EVENTTYPE, Eventhdlr

from skyspec.missions import stl
from skyspec.missions.errors import SkyspecError
from skyspec.missions.trajectory import Infeasible, Plan, PlanStatus, Trajectory
from skyspec.missions.world import World

from . import check, lazy
from .deadlines import prove_unreachable
from .encoding import Built, build
from .inputs import as_spec, validate_input
from .options import PlanOptions, clock, cpu_clock
from .warmstart import warm_start

CHECK_TOL = 1e-4          # metres: solver feasibility error allowed in the independent check
FEASTOL = 1e-7
IPOPT_OPTIONS = Path(__file__).with_name("ipopt.opt")
SEED_MIN_BINARIES = 50    # smaller models solve (P1) directly faster than with a robustness-first solve
# SCIP status -> the plan's; any other status with a solution is "feasible"
_PLAN_STATUS: dict[str, PlanStatus] = {"optimal": "optimal", "gaplimit": "optimal", "timelimit": "timeout"}


class PlanCheckError(SkyspecError):
    """The solver's plan failed the independent robustness check: a planner bug, never a plan."""

    exit_code = 1


def plan(world: World, spec, options: PlanOptions | None = None) -> Plan | Infeasible:
    """Solve (P1) for ``spec`` (a Spec, STL text or Formula) in ``world``."""
    o = (options or PlanOptions()).validate()
    t0 = clock(o)
    spec = as_spec(world, spec, o)
    validate_input(world, spec, o)
    if o.fast_path:
        proof = prove_unreachable(spec, o)
        if proof is not None:   # no model needed: the deadline is out of reach
            return Infeasible(stl.to_dataset(spec.formula), "infeasible", clock(o) - t0,
                              proof.reason(spec), proof=proof)
    zones = lazy.zones_of(spec) if o.lazy_zones and not o.relax and o.encoding == "compact" else None
    tour = lazy.reference(spec, max(spec.horizon, o.horizon or 0), plan, o) if zones else None
    radius = lazy.RADIUS_STEPS * world.vehicle.v_max * world.dt
    near = None if tour is None or zones is None else lazy.near(spec, zones, tour, radius)
    rounds = 0
    while True:
        rounds += 1
        if rounds > lazy.MAX_ROUNDS:
            near = None                   # the full model
        result = _plan_model(world, spec, o, t0, near, tour)
        if not isinstance(result, lazy.Violation):
            if near is not None and isinstance(result, Plan):
                result.extra["lazy_zones"] = {"rounds": rounds, "pairs": len(near)}
            return result
        assert near is not None and zones is not None   # only a restricted model defers rows
        near = near | result.pairs | lazy.near(spec, zones, result.trajectory, radius)


def _plan_model(world: World, spec, o: PlanOptions, t0: float, near: set | None = None,
                tour: Trajectory | None = None) -> Plan | Infeasible | lazy.Violation:
    """Build and solve (P1), with its warm start; ``near`` and ``tour`` as in planner.lazy."""
    built = build(world, spec, o, near)
    build_s = clock(o) - t0
    o = built.options
    if o.time_limit is not None and build_s >= o.time_limit:   # the limit bounds build and solve
        return Infeasible(stl.to_dataset(built.spec.formula), "timeout", build_s,
                          f"building the model took {build_s:.1f} s, the whole time limit of {o.time_limit} s")
    if not o.warm_start or (o.time_limit is not None and 3 * build_s > o.time_limit):
        return solve(built, build_s)   # no time for a second model
    if o.objective == "gamma" or o.warm_start == "coarse" or built.binaries < SEED_MIN_BINARIES:
        return solve(built, build_s, warm_start(built, plan, tour))
    # Robustness first: the MILP with -gamma alone is far easier for SCIP than (P1) with its
    # effort term (and proves infeasibility faster); its choices then seed (P1).
    first = build(world, built.spec, dataclasses.replace(o, objective="gamma"), near)
    pre = solve(first, clock(o) - t0, warm_start(first, plan, tour))
    if isinstance(pre, (Infeasible, lazy.Violation)):
        return pre
    sol = built.model.createPartialSol()
    incumbent = first.incumbent
    assert incumbent is not None              # solve() keeps the binaries of the plan it returned
    for z in built.bins:
        built.model.setSolVal(sol, z, incumbent[z.name])
    built.model.addSol(sol)
    warm = {"warm_start": "gamma first (" + pre.extra.get("warm_start", "") + ")",
            "warm_start_s": pre.solve_time_s + pre.extra.get("build_s", 0.0), "warm_start_gamma": pre.gamma,
            "first_feasible_s": pre.first_feasible_s}
    result = solve(built, build_s, warm)
    if isinstance(result, Infeasible):
        # (P1) found nothing better in the time left: the robustness phase's plan stands.
        extra = {**pre.extra, "warm_start": "gamma only: the time limit ended the robustness phase"}
        return dataclasses.replace(pre, status="timeout", solve_time_s=result.solve_time_s, objective=None, extra=extra)
    return result


class _FirstSolution(Eventhdlr):
    """Records the solving time of the first incumbent."""

    def __init__(self) -> None:
        self.time: float | None = None

    def eventinit(self):
        self.model.catchEvent(SCIP_EVENTTYPE.BESTSOLFOUND, self)

    def eventexit(self):
        self.model.dropEvent(SCIP_EVENTTYPE.BESTSOLFOUND, self)

    def eventexec(self, event):
        if self.time is None:
            self.time = self.model.getSolvingTime()


def solve(built: Built, build_s: float = 0.0, warm: dict | None = None) -> Plan | Infeasible | lazy.Violation:
    """Solve a built model: the Plan (robustness checked independently of the solver) or Infeasible;
    a lazy.Violation when a solution of a model with deferred zone rows breaks one of them."""
    m, o, spec = built.model, built.options, built.spec
    m.setParam("numerics/feastol", FEASTOL)
    if o.objective == "quadratic":
        m.setParam("nlpi/ipopt/optfile", str(IPOPT_OPTIONS))
    m.setParam("limits/gap", o.mip_gap)
    m.setParam("timing/clocktype", 1 if cpu_clock(o) else 2)
    if o.time_limit is not None:   # what the build and the warm start used comes off the budget
        spent = build_s + float((warm or {}).get("warm_start_s", 0.0))
        m.setParam("limits/time", max(0.1, float(o.time_limit) - spent))
    first = _FirstSolution()
    m.includeEventhdlr(first, "skyspec_first", "time of the first incumbent")
    m.optimize()
    status = m.getStatus()
    # Honest clocks: the warm start's coarse solves count as solving time.
    pre = float((warm or {}).get("warm_start_s", 0.0))
    secs = pre + float(m.getSolvingTime())
    text = stl.to_dataset(spec.formula)
    if m.getNSols() == 0:
        if status == "infeasible":
            return Infeasible(text, "infeasible", secs, "SCIP proved that no trajectory satisfies the specification "
                              "within the vehicle limits")
        if status == "timelimit":
            return Infeasible(text, "timeout", secs, f"no trajectory found within the time limit of {o.time_limit} s")
        raise SkyspecError(f"SCIP stopped with status {status!r} and no solution")
    sol = m.getBestSol()
    traj = _trajectory(built, sol)
    gamma = float(m.getSolVal(sol, built.gamma))
    gap = float(m.getGap())
    if built.deferred:
        bad = lazy.violated(built, traj, gamma)
        if bad and status not in ("timelimit", "memlimit", "userinterrupt"):
            return lazy.Violation(bad, traj, secs)
        if bad:   # stopped early: the best solution found that keeps out of every zone, if any
            for cand in m.getSols()[1:]:
                traj, gamma = _trajectory(built, cand), float(m.getSolVal(cand, built.gamma))
                if not lazy.violated(built, traj, gamma):
                    sol, gap = cand, _gap(m.getSolObjVal(cand), m.getDualbound())
                    break
            else:
                return Infeasible(text, "timeout", secs, f"no trajectory clear of every zone found within the time "
                                  f"limit of {o.time_limit} s")
    built.incumbent = {z.name: round(m.getSolVal(sol, z)) for z in built.bins}
    relaxation = _relaxation(built, sol)
    rho = check.robustness(spec, traj, relaxation)
    if rho < 0 or rho < gamma - CHECK_TOL:
        raise PlanCheckError(f"planner bug: the solver's trajectory has robustness {rho:.6g} "
                             f"but the solver claims a margin gamma = {gamma:.6g}")
    if o.continuous:
        depth, region, at = check.segment_intrusion(spec, traj, o.dynamics == "exact")
        if depth > CHECK_TOL:
            raise PlanCheckError(f"planner bug: the flight between the samples enters {region} by {depth:.3g} m "
                                 f"at t = {at:.2f} s")
    kind = _PLAN_STATUS.get(status, "feasible")
    extra = {"build_s": build_s, "steps": built.steps, "scip_status": status,
             **{k: v for k, v in (warm or {}).items() if k != "first_feasible_s"}}
    if relaxation:
        extra["relaxation"] = {nid: ({"tau": r["tau"], "bound": r["bound"]} if "tau" in r else {"slack": r["slack"]})
                               for nid, r in relaxation.items()}
    first_s = None if first.time is None else pre + first.time
    if warm and warm.get("first_feasible_s") is not None:   # the seeding solve's trajectory is feasible for (P1)
        first_s = warm["first_feasible_s"]
    return Plan(traj, text, gamma, rho, kind, secs, first_s, int(m.getNNodes()), gap if math.isfinite(gap) else None,
                built.binaries, len(built.records), o.encoding, float(m.getSolObjVal(sol)), extra)


def _gap(primal: float, dual: float) -> float:
    """SCIP's relative gap of a solution's objective against the dual bound."""
    if primal == dual:
        return 0.0
    if primal * dual <= 0:
        return math.inf
    return abs(primal - dual) / min(abs(primal), abs(dual))


def _trajectory(built: Built, sol) -> Trajectory:
    m, w, N = built.model, built.spec.world, built.steps
    d = w.dims

    def arr(vs, rows):
        out = np.zeros((rows, 3))
        for k in range(rows):
            for i in range(d):
                out[k, i] = m.getSolVal(sol, vs[k][i])
        return out

    p, v, u = arr(built.p, N + 1), arr(built.v, N + 1), arr(built.u, N)
    if w.planar:
        p[:, 2] = w.planar_altitude
    return Trajectory(np.arange(N + 1) * w.dt, p, v, u)


def _relaxation(built: Built, sol) -> dict:
    m = built.model
    out: dict[str, dict[str, float]] = {}
    for nid, ds in built.taus.items():
        tau = int(round(sum(m.getSolVal(sol, d) for d in ds)))
        node = stl.temporal_at(built.spec.formula, nid)
        out[nid] = {"tau": tau, "bound": node.b + built.tau_sign[nid] * tau}
    for nid, s in built.slacks.items():
        val = max(0.0, float(m.getSolVal(sol, s)))
        out[nid] = {"slack": val, "shift": built.polarity.get(nid, 1) * val}
    return out
