"""Coarse-to-fine warm start.

The same problem on a grid of 2*dt (half the steps, about half the binaries, STL bounds
halved) solves in a fraction of the time. A coarse input held for two fine steps is a fine
input, so the coarse trajectory is exactly a fine one; reading every disjunction's choice off
it (the alternative with the largest robustness) gives SCIP a partial solution of binaries,
which its completesol heuristic turns into a first incumbent by solving for the rest.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from skyspec.missions import stl
from skyspec.missions.robustness import signal, trajectory_leaves
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Plan, Trajectory

from .encoding import Alternative
from .options import clock
from .tour import stitched, timed

FACTOR = 2
MIN_BINARIES = 60         # below this SCIP finds an incumbent faster than the coarse solve
TIMED_STOP = 0.5          # the timed seed stops at half the gap the full model is solved to
TIMED_MIN_TARGETS = 5     # measured (docs/benchmarks.md, issue 21, scale): with 3 targets (sar3) the
                          # stitched tour's seed is as fast or faster, with 5 and more the timed one
TIMED_LAZY = True         # the timed seed is planned with lazy zones (measured: faster)


def coarse_formula(f: stl.Formula, factor: int) -> stl.Formula | None:
    """Bounds [a, b] -> [ceil(a/f), floor(b/f)]; None when a window vanishes."""
    coarse = [coarse_formula(c, factor) for c in stl.children(f)]
    kids = [k for k in coarse if k is not None]
    if len(kids) < len(coarse):
        return None
    if isinstance(f, stl.Temporal):
        a, b = -(-f.a // factor), f.b // factor
        if a > b:
            return None
        if isinstance(f, stl.Until):
            return stl.Until(a, b, kids[0], kids[1])
        return type(f)(a, b, kids[0])
    return stl.rebuild(f, kids)


def warm_start(built, plan_fn, tour: Trajectory | None = None) -> dict:
    """Add a partial solution to ``built.model`` from a tour (for tour missions; ``tour``: one
    stitched already) or a coarse solve; returns what happened."""
    o, spec = built.options, built.spec
    if built.binaries < MIN_BINARIES or o.relax or o.encoding != "compact":
        return {"warm_start": "skipped"}
    t0 = clock(o)
    if o.timed_tour:
        seeded = _timed_seed(built, plan_fn, t0)
        if seeded is not None:
            return seeded
    traj = tour if tour is not None else stitched(spec, built.steps, plan_fn, o)
    if traj is not None:
        _seed(built, traj)
        t1 = clock(o)
        return {"warm_start": "tour", "warm_start_s": t1 - t0}
    f = coarse_formula(spec.formula, FACTOR)
    if f is None:
        return {"warm_start": "skipped (a window shorter than the coarse step)"}
    world = dataclasses.replace(spec.world, dt=spec.world.dt * FACTOR)
    horizon = max(stl.horizon(f), built.steps // FACTOR)
    coarse = Spec(f, world, stl.to_dataset(f), horizon)
    budget = None if o.time_limit is None else max(0.2, o.time_limit / 4)
    res = plan_fn(world, coarse, dataclasses.replace(o, objective="gamma", time_limit=budget, horizon=None))
    t1 = clock(o)
    if not isinstance(res, Plan):
        return {"warm_start": f"coarse {res.status}", "warm_start_s": t1 - t0}
    _seed(built, refine(res.trajectory, FACTOR, built.steps, spec.world.dt, o.dynamics))
    return {"warm_start": "coarse", "warm_start_s": t1 - t0, "warm_start_gamma": res.gamma}


def _timed_seed(built, plan_fn, t0: float) -> dict | None:
    """Seed from the mission with each visit fixed at a step of an even-paced tour
    (planner.tour.timed), planned with lazy zones: its plan satisfies the mission, so it is a
    first solution of the full model. It stops once its objective leaves at most the gap to
    the full model's weakest dual bound (-gamma_max: the effort terms are >= 0), where the full
    model's root certifies it. None when the mission is no tour or the timed one finds nothing."""
    o, spec = built.options, built.spec
    fixed = timed(spec, built.steps)
    if fixed is None or len(fixed[1]) < TIMED_MIN_TARGETS:
        return None
    f, _ = fixed
    world = spec.world
    stop = -built.stats["gamma_max"] / (1 + TIMED_STOP * o.mip_gap)
    budget = None if o.time_limit is None else max(0.2, o.time_limit / 4)
    sub = dataclasses.replace(o, warm_start="coarse", lazy_zones=TIMED_LAZY, timed_tour=False, horizon=built.steps,
                              time_limit=budget, scip_params={**o.scip_params, "limits/primal": stop})
    res = plan_fn(world, Spec(f, world, stl.to_dataset(f), built.steps), sub)
    t1 = clock(o)
    if not isinstance(res, Plan):
        return None
    _seed(built, res.trajectory)
    first = None if res.first_feasible_s is None else res.extra.get("build_s", 0.0) + res.first_feasible_s
    return {"warm_start": "timed tour", "warm_start_s": t1 - t0, "warm_start_gamma": res.gamma,
            "first_feasible_s": first}


def _seed(built, traj: Trajectory) -> None:
    sol = built.model.createPartialSol()
    for var, val in choose(built, traj):
        built.model.setSolVal(sol, var, val)
    built.model.addSol(sol)


def refine(tr: Trajectory, factor: int, steps: int, dt: float, dynamics: str) -> Trajectory:
    """The fine samples of a coarse trajectory whose inputs are held over ``factor`` steps."""
    p, v = np.zeros((steps + 1, 3)), np.zeros((steps + 1, 3))
    u = np.zeros((steps, 3))
    last = len(tr.t) - 1
    assert tr.u is not None                      # a planned trajectory carries its inputs
    for k in range(steps + 1):
        j, r = divmod(k, factor)
        if j >= last:
            p[k], v[k] = tr.p[last], 0.0
            continue
        a = tr.u[j]
        s = r * dt
        p[k] = tr.p[j] + tr.v[j] * s + (0.5 * a * s * s if dynamics == "exact" else 0.0)
        v[k] = tr.v[j] + a * s
        if k < steps:
            u[k] = a
    return Trajectory(np.arange(steps + 1) * dt, p, v, u)


def choose(built, traj: Trajectory):
    """(binary, value) pairs, top down: a disjunction whose activation is 0 in the assignment
    so far gets all zeros (choosing an alternative there would force its rows and cap gamma);
    an active one takes the alternative with the largest robustness on the refined trajectory,
    or is left to SCIP's completion when none holds (a corner cut between coarse samples)."""
    spec: Spec = built.spec
    leaf = trajectory_leaves(spec, traj)
    n, d = len(traj), spec.world.dims
    cache: dict[str, np.ndarray] = {}
    values: dict[str, float] = {}

    def rho(node, nid: str, neg: bool, k: int) -> float:
        if nid not in cache:
            cache[nid] = signal(node, leaf, n)
        s = cache[nid]
        if k >= len(s):
            return -math.inf
        return -float(s[k]) if neg else float(s[k])

    def score(alt: Alternative) -> float:
        kind, obj, nid, neg, k = alt.kind, alt.obj, alt.nid, alt.neg, alt.k
        if kind == "pred":
            return float(obj.cp @ traj.p[k, :d] + obj.cv @ traj.v[k, :d] + obj.c0)
        if kind == "segment":
            return min(float(p.cp @ traj.p[j, :d] + p.cv @ traj.v[j, :d] + p.c0) for p, j in obj)
        if kind == "until":
            j = alt.j
            hold = min(rho(obj.left, nid + ".0", False, k + i) for i in range(j + 1))
            return min(rho(obj.right, nid + ".1", False, k + j), hold)
        return rho(obj, nid, neg, k)

    for choice in built.choices:
        zs, alts = choice.binaries, choice.alternatives
        a = activation(choice.activation, values)
        if a is not None and a < 0.5:
            chosen = None
        else:
            scores = [score(x) for x in alts]
            best = int(np.argmax(scores))
            if scores[best] < 0:
                continue
            chosen = best
        for i, z in enumerate(zs):
            values[z.name] = 1.0 if i == chosen else 0.0
            yield z, values[z.name]


def activation(act, values: dict) -> float | None:
    """Value of an activation (1, a binary, or a linear expression of binaries); None when a
    binary in it has no value yet."""
    if isinstance(act, (int, float)):
        return float(act)
    if hasattr(act, "terms"):
        total = 0.0
        for term, coef in act.terms.items():
            prod = 1.0
            for var in term.vartuple:
                if var.name not in values:
                    return None
                prod *= values[var.name]
            total += coef * prod
        return total
    return values.get(act.name)
