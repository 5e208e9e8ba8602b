"""Visit-order warm start for tours: F_[a,b] T_1 & ... & F_[a,b] T_n & G_[a,b] !Z_j.

The order of the targets is what makes such missions hard for branch and bound. A tour over
the target centres (nearest neighbour, then 2-opt) fixes it; each leg "reach the next target,
avoid the zones" is a small MILP solved from the end state of the previous leg. The stitched
trajectory satisfies the mission when every arrival meets its deadline; its choices then seed
the full model like the coarse warm start does.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from skyspec.missions import stl
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Plan, Trajectory
from skyspec.missions.world import State

MIN_TARGETS = 3
LEG_MARGIN = 1.0      # metres: legs pass through targets rather than stop at their centres
                      # (measured: legs at the mission's full margin seed far worse incumbents)
ARRIVAL_SPEED = 0.6   # of v_max, per axis
SPREAD_SLACK = 2      # steps before the latest deadline at which a timed tour ends


def tour_parts(f: stl.Formula) -> tuple[list[str], list[str]] | None:
    """(the atoms of the F-of-atom conjuncts, safety atoms avoided from step 0 over the whole
    horizon), or None when the formula is not such a tour."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    goals: list[str] = []
    avoid: list[tuple[int, str]] = []
    for c in kids:
        if isinstance(c, stl.Eventually) and c.a == 0 and isinstance(c.child, stl.Atom):
            goals.append(c.child.name)
        elif isinstance(c, stl.Always) and c.a == 0 and isinstance(c.child, stl.Not) \
                and isinstance(c.child.child, stl.Atom):
            avoid.append((c.b, c.child.child.name))
        else:
            return None
    return (goals, [n for _, n in avoid]) if goals and avoid else None


def order(start: np.ndarray, points: list[np.ndarray]) -> list[int]:
    """Open tour from start: nearest neighbour improved by 2-opt."""
    left, seq, here = list(range(len(points))), [], start
    while left:
        i = min(left, key=lambda j: np.linalg.norm(points[j] - here))
        seq.append(i)
        left.remove(i)
        here = points[i]

    def length(s):
        pts = [start] + [points[i] for i in s]
        return sum(np.linalg.norm(pts[k + 1] - pts[k]) for k in range(len(pts) - 1))

    better = True
    while better:
        better = False
        for i in range(len(seq) - 1):
            for j in range(i + 1, len(seq)):
                cand = seq[:i] + seq[i:j + 1][::-1] + seq[j + 1:]
                if length(cand) < length(seq) - 1e-9:
                    seq, better = cand, True
    return seq


def stitched(spec: Spec, steps: int, plan_fn, options) -> Trajectory | None:
    """A trajectory visiting the targets in tour order (deadlines are not checked: choose()
    seeds only the choices the trajectory satisfies), or None when a leg fails."""
    parts = tour_parts(spec.formula)
    if parts is None or len(parts[0]) < MIN_TARGETS:
        return None
    goals, zones = parts
    world, dims = spec.world, spec.world.dims
    centres = [np.mean(np.asarray(world.region(g).shape.vertices), axis=0) for g in goals]
    p, v = np.asarray(world.start.p, float), np.asarray(world.start.v, float)
    pieces_p, pieces_v, pieces_u = [p[None]], [v[None]], []
    t = 0
    last: tuple[Trajectory, int] | None = None
    for i in order(p[:2], centres):
        g = goals[i]
        est = np.linalg.norm(centres[i] - p[:2]) / world.vehicle.v_max + world.vehicle.v_max / world.vehicle.a_max
        res = None
        # the earliest arrival first (from the straight-line bound up), then a generous leg
        low = int(math.ceil(np.linalg.norm(centres[i] - p[:2]) / world.vehicle.v_max / world.dt))
        for horizon in (low + 1, low + 3, low + 6, low + 10, int(math.ceil(1.5 * est / world.dt)) + 6):
            res = _leg(plan_fn, world, options, p, v, g, zones, horizon)
            if isinstance(res, Plan):
                break
        if not isinstance(res, Plan):
            return None
        tr = res.trajectory
        assert tr.u is not None                  # a planned trajectory carries its inputs
        depth = world.region(g).shape.depth(tr.p, dims)
        k = int(np.argmax(depth >= res.gamma - 1e-6))
        pieces_p.append(tr.p[1:k + 1])
        pieces_v.append(tr.v[1:k + 1])
        pieces_u.append(tr.u[:k])
        p, v, t, last = tr.p[k], tr.v[k], t + k, (tr, k)
    assert last is not None                       # goals is never empty (MIN_TARGETS)
    tr, k = last          # after the last arrival, the last leg's own (safe) continuation
    assert tr.u is not None
    pieces_p.append(tr.p[k + 1:])
    pieces_v.append(tr.v[k + 1:])
    pieces_u.append(tr.u[k:])
    P, V, U = np.concatenate(pieces_p), np.concatenate(pieces_v), np.concatenate(pieces_u)
    if len(P) < steps + 1:
        n = steps + 1 - len(P)
        P = np.vstack([P, np.repeat(P[-1:], n, axis=0)])
        V = np.vstack([V, np.zeros((n, 3))])
        U = np.vstack([U, np.zeros((n, 3))])
    return Trajectory(np.arange(steps + 1) * world.dt, P[:steps + 1], V[:steps + 1], U[:steps])


def _leg(plan_fn, world, options, p, v, target: str, zones: list[str], horizon: int):
    leg_world = dataclasses.replace(world, start=State(tuple(p), tuple(v)))
    # arrive at a moderate speed, so that the next leg can still turn away from a border or zone
    s = ARRIVAL_SPEED * world.vehicle.v_max
    slow = f"(vx <= {s:g})&(vx >= {-s:g})&(vy <= {s:g})&(vy >= {-s:g})"
    text = f"F[0:{horizon}](({target})&{slow})&" + "&".join(f"G[0:{horizon}](~{z})" for z in zones)
    cap = LEG_MARGIN if options.gamma_max is None else min(LEG_MARGIN, options.gamma_max)
    return plan_fn(leg_world, text, dataclasses.replace(options, objective="gamma", warm_start=False, relax={},
                                                        horizon=None, time_limit=5.0,
                                                        gamma_max=max(cap, options.gamma_min)))


def timed(spec: Spec, steps: int) -> tuple[stl.Formula, dict[str, int]] | None:
    """The tour mission with each visit fixed at one step: the targets in tour order, the
    steps spread over the horizon in proportion to the straight-line tour length (an even pace
    is the least effort; the latest deadline less SPREAD_SLACK steps ends it). Every trajectory
    of the timed formula satisfies the mission. None when the mission is not such a tour or a
    deadline comes before its spread step."""
    parts = tour_parts(spec.formula)
    if parts is None or len(parts[0]) < MIN_TARGETS:
        return None
    goals, _ = parts
    world, f = spec.world, spec.formula
    kids = f.children if isinstance(f, stl.And) else (f,)
    deadline = {c.child.name: c.b for c in kids if isinstance(c, stl.Eventually) and isinstance(c.child, stl.Atom)}
    centres = [np.mean(np.asarray(world.region(g).shape.vertices), axis=0) for g in goals]
    start = np.asarray(world.start.p, float)[:2]
    seq = order(start, centres)
    pts = [start] + [centres[i] for i in seq]
    cum = np.cumsum([np.linalg.norm(pts[k + 1] - pts[k]) for k in range(len(seq))])
    end = min(max(deadline.values()), steps) - SPREAD_SLACK
    at = {goals[i]: int(round(cum[j] / cum[-1] * end)) for j, i in enumerate(seq)}
    if any(at[g] > deadline[g] or at[g] < 1 for g in goals):
        return None

    def fix(c: stl.Formula) -> stl.Formula:
        if isinstance(c, stl.Eventually) and isinstance(c.child, stl.Atom):
            return stl.Eventually(at[c.child.name], at[c.child.name], c.child)
        return c
    return stl.And(tuple(fix(c) for c in kids)), at


def timed_path(spec: Spec, at: dict[str, int], steps: int) -> Trajectory:
    """Straight lines at an even pace from the start through the targets at their steps (the
    reference of planner.lazy for a timed tour; not a flyable trajectory)."""
    world = spec.world
    ts = [0] + sorted(at.values())
    names = sorted(at, key=lambda g: at[g])
    xy = [np.asarray(world.start.p, float)] + \
        [np.append(np.mean(np.asarray(world.region(g).shape.vertices), axis=0), world.start.p[2]) for g in names]
    k = np.arange(steps + 1)
    p = np.stack([np.interp(k, ts, [q[i] for q in xy]) for i in range(3)], axis=1)
    return Trajectory(k * world.dt, p, np.zeros_like(p), np.zeros((steps, 3)))
