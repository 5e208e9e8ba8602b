"""A deadline no trajectory can meet, proven without a solver (the fast path of planner.plan).

A top-level ``F[a:b](R)`` needs a sample inside R by step b. Every trajectory the model allows
flies at most ``L(T) = int_0^T min(V, |v0| + A t) dt`` metres by time T (V, A: the largest norm
in the velocity and acceleration polytopes; with exact dynamics the velocity between samples
is a convex combination of the sampled ones). A planar mission whose continuous-time safety
keeps the flight out of convex keep-out regions over ``[0, b]`` (top-level ``G[0:b'](~O)``,
``b' >= b``) must fly at least the shortest path around them to R (visibility graph of the
polygons' vertices). When ``L(b dt)`` is shorter than that path the mission is infeasible: a
sound necessary condition, never a guess, and it names the keep-outs it needed. When it
cannot prove anything the MILP decides, as before.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from missions import stl
from missions.spec import Spec

from .envelope import Envelope
from .predicates import linear_pred

EPS = 1e-6          # metres: a segment that only grazes a keep-out (within this) counts as free
TOL = 1e-3          # metres: the proof needs the path longer than the reach by more than this


@dataclass(frozen=True)
class DeadlineProof:
    """Why ``F[a:b](region)`` (node ``node_id``, a top-level conjunct) cannot be met."""

    node_id: str
    region: str
    deadline_s: float
    path_m: float                   # lower bound of the flight from the start to the region
    reach_m: float                  # the longest flight the vehicle limits allow by the deadline
    keep_outs: tuple[str, ...]      # conjunct ids of the keep-outs the path must go around (none unneeded)
    keep_out_regions: tuple[str, ...]
    limits: str

    def to_dict(self) -> dict:
        return {"kind": "deadline", "node_id": self.node_id, "region": self.region, "deadline_s": self.deadline_s,
                "path_m": round(self.path_m, 3), "reach_m": round(self.reach_m, 3),
                "keep_outs": list(self.keep_outs), "keep_out_regions": list(self.keep_out_regions)}

    def reason(self, spec: Spec) -> str:
        node = stl.to_dataset(stl.node_at(spec.formula, self.node_id))
        around = f" around {', '.join(self.keep_out_regions)}" if self.keep_out_regions else ""
        start = tuple(round(float(x), 3) for x in spec.world.start.p[:spec.world.dims])
        return (f"{node} cannot be met: the shortest flight from the start {start} to {self.region}{around} "
                f"is at least {self.path_m:.1f} m, and the vehicle limits ({self.limits}) allow at most "
                f"{self.reach_m:.1f} m in {self.deadline_s:g} s (proven before any solve)")


def prove_unreachable(spec: Spec, options) -> DeadlineProof | None:
    """A proof that some top-level F deadline cannot be met, or None (the MILP decides)."""
    if options.relax:
        return None   # relaxed bounds and slacks move the deadlines and regions
    w = spec.world
    d = w.dims
    env = Envelope.of(w, options.limits, options.facets)
    vmax = float(np.max(np.linalg.norm(env.velocity.vertices, axis=1)))
    amax = float(np.max(np.linalg.norm(env.accel.vertices, axis=1)))
    p0 = np.asarray(w.start.p[:d], float)
    s0 = float(np.linalg.norm(np.asarray(w.start.v[:d], float)))
    tops = _conjuncts(spec.formula)
    walls = _keep_outs(spec, tops, options) if d == 2 else []
    if any(_depth(poly, p0) > -EPS for _, _, _, poly in walls):
        return None   # starting on or in a keep-out: the MILP says what is wrong
    limits = f"|v| <= {vmax:.4g} m/s, |a| <= {amax:.4g} m/s^2"
    for nid, node in tops:
        if not isinstance(node, stl.Eventually):
            continue
        reach = _reach(node.b, w.dt, s0, vmax, amax, options.dynamics)
        beyond = reach + TOL + 1e-6 * reach
        if isinstance(node.child, stl.Linear):   # a half-space of positions: the straight distance
            gap = _halfspace_distance(w, node.child, p0)
            if gap is not None and gap > beyond:
                return DeadlineProof(nid, stl.linear_text(node.child), w.seconds(node.b), gap, reach, (), (), limits)
            continue
        if not isinstance(node.child, stl.Atom):
            continue
        target = spec.region(node.child.name).shape
        goal = np.asarray(target.vertices, float)
        active = [x for x in walls if x[2] >= node.b]

        def path(used):
            if d == 3:   # over and around a prism: the straight distance only
                return max(0.0, float(target.signed_distance(p0, 3)[0]))
            return _shortest(p0, goal, [x[3] for x in used])

        if path(active) <= beyond:
            continue
        for x in list(active):   # keep only the keep-outs the proof needs
            trial = [y for y in active if y is not x]
            if path(trial) > beyond:
                active = trial
        return DeadlineProof(nid, node.child.name, w.seconds(node.b), path(active), reach,
                             tuple(x[0] for x in active), tuple(x[1] for x in active), limits)
    return None


def _halfspace_distance(world, node: stl.Linear, p0: np.ndarray) -> float | None:
    """Distance from p0 to {p : node holds}, for a predicate on the position alone."""
    pred = linear_pred(world, node, False)   # holds when cp . p + c0 >= 0
    if np.any(pred.cv) or not np.any(pred.cp):
        return None
    return max(0.0, -float(pred.cp @ p0 + pred.c0)) / float(np.linalg.norm(pred.cp))


def _conjuncts(f: stl.Formula, nid: str = "0") -> list[tuple[str, stl.Formula]]:
    if isinstance(f, stl.And):
        return [c for i, g in enumerate(f.children) for c in _conjuncts(g, f"{nid}.{i}")]
    return [(nid, f)]


def _keep_outs(spec: Spec, tops, options) -> list[tuple[str, str, int, np.ndarray]]:
    """(conjunct id, region, last step, polygon) of the safety keep-outs the continuous-time
    rows enforce on every segment from step 0: G[0:b] over ~O (or a conjunction of such)."""
    if not options.continuous:
        return []   # samples only: the flight may cut a corner between two samples
    out = []
    for nid, node in tops:
        if not (isinstance(node, stl.Always) and node.a == 0):
            continue
        kids = node.child.children if isinstance(node.child, stl.And) else (node.child,)
        for k in kids:
            if isinstance(k, stl.Not) and isinstance(k.child, stl.Atom) and spec.role(k.child) == "safety":
                out.append((nid, k.child.name, node.b, np.asarray(spec.region(k.child.name).shape.vertices, float)))
    return out


def _reach(steps: int, dt: float, s0: float, vmax: float, amax: float, dynamics: str) -> float:
    """Longest arc length in ``steps`` steps: speed <= min(max(V, |v0|), |v0| + A t)."""
    cap = max(vmax, s0)
    if dynamics == "euler":   # p+ = p + v dt: the k-th chord is |v_k| dt
        return sum(dt * min(s0 if k == 0 else vmax, s0 + amax * k * dt) for k in range(steps))
    T = steps * dt
    t1 = (cap - s0) / amax
    if T <= t1:
        return s0 * T + 0.5 * amax * T * T
    return s0 * t1 + 0.5 * amax * t1 * t1 + cap * (T - t1)


def _halfspaces(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e = np.roll(poly, -1, axis=0) - poly
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]   # outward (CCW)
    return n, np.einsum("ij,ij->i", n, poly)


def _depth(poly: np.ndarray, p: np.ndarray) -> float:
    A, b = _halfspaces(poly)
    return float(np.min(b - A @ p))


def _blocked(p: np.ndarray, q: np.ndarray, poly: np.ndarray) -> bool:
    """Whether the segment p-q passes through the keep-out deeper than EPS."""
    A, b = _halfspaces(poly)
    lo, hi = 0.0, 1.0
    c, g = b - EPS - A @ p, A @ (q - p)      # need g t <= c for every face
    for ci, gi in zip(c, g):
        if abs(gi) < 1e-15:
            if ci < 0:
                return False
        elif gi > 0:
            hi = min(hi, ci / gi)
        else:
            lo = max(lo, ci / gi)
        if lo > hi:
            return False
    return True


def _dist(p: np.ndarray, poly: np.ndarray) -> float:
    if _depth(poly, p) >= 0:
        return 0.0
    out = math.inf
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        ab = b - a
        t = float(np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0))
        out = min(out, float(np.linalg.norm(p - (a + t * ab))))
    return out


def _shortest(p0: np.ndarray, goal: np.ndarray, walls: list[np.ndarray]) -> float:
    """Lower bound of the length of a path from p0 to the convex polygon ``goal`` that enters
    no keep-out: Dijkstra over the visibility graph (exact to each vertex), then from each
    node that sees some of the goal, the straight distance to it. The last bend of the true
    shortest path sees the goal, so the bound holds; a node whose whole view of the goal one
    keep-out hides is left out."""
    nodes = [p0] + [v for poly in walls for v in poly]
    n = len(nodes)
    free = [[None] * n for _ in range(n)]

    def sees(i, j):
        if free[i][j] is None:
            free[i][j] = free[j][i] = not any(_blocked(nodes[i], nodes[j], w) for w in walls)
        return free[i][j]

    dist = [math.inf] * n
    dist[0] = 0.0
    heap = [(0.0, 0)]
    done = [False] * n
    best = math.inf
    while heap:
        g, i = heapq.heappop(heap)
        if done[i] or g >= best:
            continue
        done[i] = True
        if not any(all(_blocked(nodes[i], v, w) for v in goal) for w in walls):
            best = min(best, g + _dist(nodes[i], goal))
        for j in range(n):
            if not done[j] and sees(i, j):
                nd = g + float(np.linalg.norm(nodes[j] - nodes[i]))
                if nd < dist[j]:
                    dist[j] = nd
                    heapq.heappush(heap, (nd, j))
    return best
