"""The vehicle's admissible velocity and acceleration sets as polytopes, and the reachable
set bounds they imply (the reachability presolve)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyspec.missions.world import World


@dataclass(frozen=True)
class Polytope:
    """{x : H x <= h} with its vertices (for support functions)."""

    H: np.ndarray
    h: np.ndarray
    vertices: np.ndarray

    def support(self, n: np.ndarray) -> float:
        """The support function: the largest n . x over the polytope."""
        return float(np.max(self.vertices @ n))


def _horizontal(limit: float, mode: str, facets: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if mode == "box":
        H = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
        verts = np.array([[limit, limit], [-limit, limit], [-limit, -limit], [limit, -limit]])
        return H, np.full(4, limit), verts
    # Vertices on the circle at angles 2*pi*j/F (so motion along the axes keeps the full limit);
    # every point of the polygon has Euclidean norm <= limit.
    ang = 2 * np.pi * np.arange(facets) / facets
    verts = limit * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    mid = ang + np.pi / facets
    H = np.stack([np.cos(mid), np.sin(mid)], axis=1)
    return H, np.full(facets, limit * np.cos(np.pi / facets)), verts


def _polytope(horizontal: float, up: float, down: float, dims: int, mode: str, facets: int) -> Polytope:
    H2, h2, v2 = _horizontal(horizontal, mode, facets)
    if dims == 2:
        return Polytope(H2, h2, v2)
    H = np.vstack([np.hstack([H2, np.zeros((len(H2), 1))]), [[0, 0, 1.0]], [[0, 0, -1.0]]])
    h = np.concatenate([h2, [up, down]])
    verts = np.vstack([np.hstack([v2, np.full((len(v2), 1), z)]) for z in (up, -down)])
    return Polytope(H, h, verts)


@dataclass(frozen=True)
class Envelope:
    """Velocity and acceleration sets of the vehicle in the planning dimensions."""

    velocity: Polytope
    accel: Polytope
    dims: int

    @staticmethod
    def of(world: World, limits: str, facets: int) -> "Envelope":
        """The world vehicle's velocity and acceleration sets ('box', or 'polygon' with ``facets`` faces)."""
        veh, dims = world.vehicle, world.dims
        vel = _polytope(veh.v_max, veh.v_up_max, veh.v_down_max, dims, limits, facets)
        acc = _polytope(veh.a_max, veh.a_z_max, veh.a_z_max, dims, limits, facets)
        return Envelope(vel, acc, dims)


class Reach:
    """Outer bounds of n . p_k over every trajectory the envelope allows from the start state.

    Along a direction n the projected system is a 1-D double integrator with |w| <= V_n,
    |u| <= A_n (support functions of the sets); accelerating greedily maximises every w_k
    pointwise, hence p_k, so the bound is exact for the projection and valid for the 2-D/3-D
    system. Intersected with the workspace box."""

    def __init__(self, world: World, env: Envelope, steps: int, dynamics: str, use_dynamics: bool = True):
        self.world, self.env, self.steps, self.dynamics = world, env, steps, dynamics
        self.use_dynamics = use_dynamics  # False: the workspace box only (no reachability presolve)
        d = env.dims
        self.p0 = np.asarray(world.start.p[:d], float)
        self.v0 = np.asarray(world.start.v[:d], float)
        self.lo = np.asarray(world.lo[:d], float)
        self.hi = np.asarray(world.hi[:d], float)
        self._cache: dict[tuple, np.ndarray] = {}

    def upper(self, n: np.ndarray) -> np.ndarray:
        """max of n . p_k for k = 0..steps (array of steps+1)."""
        key = tuple(np.round(n, 12))
        if key not in self._cache:
            self._cache[key] = self._upper(np.asarray(n, float))
        return self._cache[key]

    def _upper(self, n: np.ndarray) -> np.ndarray:
        V, A, dt = self.env.velocity.support(n), self.env.accel.support(n), self.world.dt
        s, w = float(n @ self.p0), float(n @ self.v0)
        ws_hi = float(np.sum(np.maximum(n * self.lo, n * self.hi)))
        out = np.empty(self.steps + 1)
        out[0] = s
        for k in range(1, self.steps + 1):
            w_next = min(V, w + A * dt)
            u = (w_next - w) / dt
            s += w * dt + (0.5 * u * dt * dt if self.dynamics == "exact" else 0.0)
            w = w_next
            out[k] = min(s, ws_hi) if self.use_dynamics else ws_hi
        return out

    def interval(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per step, the (lowest, highest) value of n . p reachable from the start."""
        n = np.asarray(n, float)
        return -self.upper(-n), self.upper(n)

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-axis bounds of p_k: arrays (steps+1, dims)."""
        eye = np.eye(self.env.dims)
        lo = np.stack([self.interval(e)[0] for e in eye], axis=1)
        hi = np.stack([self.interval(e)[1] for e in eye], axis=1)
        return lo, hi
