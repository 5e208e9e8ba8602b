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

from dataclasses import dataclass

import numpy as np

from skyspec.missions import stl
from skyspec.missions.spec import Spec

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
        """The proof as plain JSON values."""
        return {"kind": "deadline", "node_id": self.node_id, "region": self.region, "deadline_s": self.deadline_s,
                "path_m": round(self.path_m, 3), "reach_m": round(self.reach_m, 3),
                "keep_outs": list(self.keep_outs), "keep_out_regions": list(self.keep_out_regions)}

    def reason(self, spec: Spec) -> str:
        """Why the deadline cannot be met, in words, with the distances that prove it."""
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
    bound = _Bound(spec, options)
    for nid, node in bound.tops:
        proof = bound.prove(nid, node, node.b) if isinstance(node, stl.Eventually) else None
        if proof is not None:
            return proof
    return None


def least_open_bound(spec: Spec, options, nid: str, cap: int) -> int | None:
    """The smallest upper bound, at most ``cap``, that the reach argument no longer refutes for
    the top-level F ``nid``: every smaller bound is proven unmeetable, so no deadline below it
    is feasible. None when the given bound itself is not refuted (or nothing opens by ``cap``)."""
    if options.relax:
        return None
    bound = _Bound(spec, options)
    node = dict(bound.tops).get(nid)
    if not isinstance(node, stl.Eventually) or bound.prove(nid, node, node.b) is None:
        return None
    for b in range(node.b + 1, cap + 1):
        if bound.prove(nid, node, b) is None:
            return b
    return None


class _Bound:
    """The vehicle's reach and the keep-outs of one spec, for proofs about its F conjuncts."""

    def __init__(self, spec: Spec, options):
        w = self.world = spec.world
        self.spec, self.options, d = spec, options, w.dims
        env = Envelope.of(w, options.limits, options.facets)
        self.vmax = float(np.max(np.linalg.norm(env.velocity.vertices, axis=1)))
        self.amax = float(np.max(np.linalg.norm(env.accel.vertices, axis=1)))
        self.p0 = np.asarray(w.start.p[:d], float)
        self.s0 = float(np.linalg.norm(np.asarray(w.start.v[:d], float)))
        self.tops = _conjuncts(spec.formula)
        self.walls = _keep_outs(spec, self.tops, options) if d == 2 else []
        # starting on or in a keep-out: nothing is claimed, the MILP says what is wrong
        self.usable = not any(_depth(poly, self.p0) > -EPS for _, _, _, poly in self.walls)
        self.limits = f"|v| <= {self.vmax:.4g} m/s, |a| <= {self.amax:.4g} m/s^2"
        self._graphs: dict[tuple, _Visibility] = {}

    def prove(self, nid: str, node, b: int) -> DeadlineProof | None:
        """A proof that ``node`` (a top-level F) with upper bound ``b`` cannot be met, or None."""
        if not (self.usable and isinstance(node, stl.Eventually)):
            return None
        w = self.world
        reach = _reach(b, w.dt, self.s0, self.vmax, self.amax, self.options.dynamics)
        beyond = reach + TOL + 1e-6 * reach
        if isinstance(node.child, stl.Linear):   # a half-space of positions: the straight distance
            gap = _halfspace_distance(w, node.child, self.p0)
            if gap is not None and gap > beyond:
                return DeadlineProof(nid, stl.linear_text(node.child), w.seconds(b), gap, reach, (), (), self.limits)
            return None
        if not isinstance(node.child, stl.Atom):
            return None
        name = node.child.name
        active = [x for x in self.walls if x[2] >= b]
        if self._path(name, active) <= beyond:
            return None
        for x in list(active):   # keep only the keep-outs the proof needs
            trial = [y for y in active if y is not x]
            if self._path(name, trial) > beyond:
                active = trial
        return DeadlineProof(nid, name, w.seconds(b), self._path(name, active), reach,
                             tuple(dict.fromkeys(x[0] for x in active)), tuple(x[1] for x in active), self.limits)

    def _path(self, region: str, walls) -> float:
        target = self.spec.region(region).shape
        if self.world.dims == 3:   # over and around a prism: the straight distance only
            return max(0.0, float(target.signed_distance(self.p0, 3)[0]))
        key = tuple(x[0] + "/" + x[1] for x in walls)
        if key not in self._graphs:   # one graph per set of keep-outs, shared by the targets
            self._graphs[key] = _Visibility(self.p0, [x[3] for x in walls])
        return self._graphs[key].to(np.asarray(target.vertices, float))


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


class _Walls:
    """Keep-out polygons as padded face arrays A (W, F, 2), b (W, F) for vectorised tests."""

    def __init__(self, polys: list[np.ndarray]):
        faces = max((len(p) for p in polys), default=1)
        self.A = np.zeros((len(polys), faces, 2))
        self.b = np.full((len(polys), faces), np.inf)    # a padding face constrains nothing
        for i, poly in enumerate(polys):
            A, b = _halfspaces(poly)
            self.A[i, :len(b)], self.b[i, :len(b)] = A, b
        self.vertices = np.concatenate(polys) if polys else np.zeros((0, 2))

    def blocked(self, P: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """(S, W): whether segment s (P[s] to Q[s]) passes through keep-out w deeper than EPS:
        some t in [0, 1] with A (P + t (Q - P)) <= b - EPS on every face."""
        c = self.b[None] - EPS - np.einsum("wfk,sk->swf", self.A, P)
        g = np.einsum("wfk,sk->swf", self.A, Q - P)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = c / g
        flat = np.abs(g) < 1e-15
        lo = np.max(np.where(~flat & (g < 0), r, 0.0), axis=2, initial=0.0)
        hi = np.min(np.where(~flat & (g > 0), r, 1.0), axis=2, initial=1.0)
        never = np.any(flat & (c < 0), axis=2)
        return (lo <= hi) & ~never


def _dist(P: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point of P (N, 2) to the convex polygon (0 inside)."""
    A, b = _halfspaces(poly)
    inside = np.all(P @ A.T <= b + 1e-12, axis=1)
    a, e = poly, np.roll(poly, -1, axis=0) - poly
    t = np.clip(np.einsum("nvk,vk->nv", P[:, None] - a[None], e) / np.einsum("vk,vk->v", e, e), 0.0, 1.0)
    near = a[None] + t[..., None] * e[None]
    d = np.min(np.linalg.norm(P[:, None] - near, axis=2), axis=1)
    return np.where(inside, 0.0, d)


class _Visibility:
    """Shortest paths from p0 that enter no keep-out, to every keep-out vertex: Dijkstra over
    the visibility graph (exact for convex polygons, touching allowed)."""

    def __init__(self, p0: np.ndarray, polys: list[np.ndarray]):
        self.walls = _Walls(polys)
        self.nodes = np.vstack([p0[None], self.walls.vertices])
        n = len(self.nodes)
        i, j = np.triu_indices(n, 1)
        free = np.ones((n, n), bool)
        if polys:
            free[i, j] = free[j, i] = ~np.any(self.walls.blocked(self.nodes[i], self.nodes[j]), axis=1)
        length = np.linalg.norm(self.nodes[:, None] - self.nodes[None], axis=2)
        weight = np.where(free, length, np.inf)
        g = np.full(n, np.inf)
        g[0] = 0.0
        done = np.zeros(n, bool)
        for _ in range(n):
            k = int(np.argmin(np.where(done, np.inf, g)))
            if done[k] or not np.isfinite(g[k]):
                break
            done[k] = True
            g = np.minimum(g, g[k] + weight[k])
        self.g = g

    def to(self, goal: np.ndarray) -> float:
        """Lower bound of the path length to the convex polygon ``goal``: from each node, its
        distance plus the straight distance to the goal. The last bend of the true shortest
        path sees the goal, so the bound holds; a node whose whole view of the goal one
        keep-out hides (the goal's vertices all in its shadow, a convex set) is left out."""
        reach = np.isfinite(self.g)
        P = self.nodes[reach]
        if len(self.walls.b):
            m = len(goal)
            blocked = self.walls.blocked(np.repeat(P, m, axis=0), np.tile(goal, (len(P), 1)))
            hidden = np.any(np.all(blocked.reshape(len(P), m, -1), axis=1), axis=1)
        else:
            hidden = np.zeros(len(P), bool)
        total = self.g[reach] + _dist(P, goal)
        return float(np.min(np.where(hidden, np.inf, total), initial=np.inf))


def _shortest(p0: np.ndarray, goal: np.ndarray, walls: list[np.ndarray]) -> float:
    """Lower bound of the length of a flight from p0 into ``goal`` that enters no keep-out."""
    return _Visibility(p0, walls).to(goal)
