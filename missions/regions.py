"""Convex regions of the workspace: axis-aligned boxes and polygonal prisms.

Each region is the intersection of half-spaces ``A p <= b`` with unit-norm rows, so the
planner's big-M rows and the robustness semantics share one description: the robustness of
"inside R" is ``min_i (b_i - A_i p)`` (a conjunction of affine predicates, as in the paper),
which equals the true signed depth inside a convex region.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import WorldError

# Region kinds and the role they give to an atom. Safety atoms are never relaxed.
SAFETY_KINDS = frozenset({"obstacle", "no_fly", "geofence"})
TASK_KINDS = frozenset({"target", "goal", "authorization", "corridor", "home", "search", "waypoint", "restricted",
                        "landing"})
KINDS = SAFETY_KINDS | TASK_KINDS


def role_of_kind(kind: str) -> str:
    """'safety' for obstacle, no_fly and geofence kinds (never relaxed), else 'task'."""
    return "safety" if kind in SAFETY_KINDS else "task"


@dataclass(frozen=True)
class Prism:
    """Convex polygon (counter-clockwise, local metres) extruded over [zmin, zmax]."""

    vertices: tuple[tuple[float, float], ...]
    zmin: float
    zmax: float

    @staticmethod
    def box(xmin: float, xmax: float, ymin: float, ymax: float, zmin: float, zmax: float) -> "Prism":
        """The axis-aligned box [xmin, xmax] x [ymin, ymax] x [zmin, zmax]."""
        return Prism(((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)), zmin, zmax)

    @property
    def is_box(self) -> bool:
        """Whether the footprint is an axis-aligned rectangle."""
        v = np.asarray(self.vertices)
        return len(v) == 4 and len(set(v[:, 0])) == 2 and len(set(v[:, 1])) == 2

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners of the prism's bounding box."""
        v = np.asarray(self.vertices)
        return (np.array([v[:, 0].min(), v[:, 1].min(), self.zmin]),
                np.array([v[:, 0].max(), v[:, 1].max(), self.zmax]))

    def halfspaces(self, dims: int = 3) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) with unit-norm rows; ``dims=2`` leaves out the altitude band."""
        v = np.asarray(self.vertices, dtype=float)
        rows, rhs = [], []
        for i in range(len(v)):
            p, q = v[i], v[(i + 1) % len(v)]
            e = q - p
            n = np.array([e[1], -e[0]]) / np.hypot(*e)  # outward normal of a CCW polygon
            rows.append(n)
            rhs.append(float(n @ p))
        A2 = np.array(rows)
        if dims == 2:
            return A2, np.array(rhs)
        A = np.hstack([A2, np.zeros((len(A2), 1))])
        A = np.vstack([A, [0, 0, 1.0], [0, 0, -1.0]])
        return A, np.array(rhs + [self.zmax, -self.zmin])

    def footprint_meets(self, other: "Prism") -> bool:
        """Whether the two footprints share a point: no edge of either separates them (convex polygons)."""
        for a, b in ((self, other), (other, self)):
            A, rhs = a.halfspaces(2)
            if np.any(np.min(np.asarray(b.vertices, dtype=float) @ A.T - rhs, axis=0) > 1e-9):
                return False
        return True

    def depth(self, p: np.ndarray, dims: int = 3) -> np.ndarray:
        """``min_i (b_i - A_i p)`` for points p (..., 3): >= 0 inside, the robustness of the atom."""
        A, b = self.halfspaces(dims)
        p = np.asarray(p, dtype=float)[..., :A.shape[1]]
        return np.min(b - p @ A.T, axis=-1)

    def contains(self, p: np.ndarray, dims: int = 3) -> np.ndarray:
        """Whether each point of ``p`` lies inside (boundary included), in the first ``dims`` coordinates."""
        return self.depth(p, dims) >= 0

    def signed_distance(self, p: np.ndarray, dims: int = 3) -> np.ndarray:
        """Euclidean signed distance to the boundary: negative inside, positive outside."""
        p = np.atleast_2d(np.asarray(p, dtype=float))[:, :dims]
        d_in = self.depth(p, dims)
        out = np.array([_dist_outside(self, q, dims) for q in p])
        return np.where(d_in >= 0, -d_in, out)


def _dist_outside(prism: Prism, q: np.ndarray, dims: int) -> float:
    v = np.asarray(prism.vertices, dtype=float)
    xy = q[:2]
    inside_xy = bool(np.all(prism.halfspaces(2)[1] - prism.halfspaces(2)[0] @ xy >= 0))
    if inside_xy:
        dxy = 0.0
    else:
        dxy = min(_seg_dist(xy, v[i], v[(i + 1) % len(v)]) for i in range(len(v)))
    if dims == 2:
        return dxy
    dz = max(prism.zmin - q[2], 0.0, q[2] - prism.zmax)
    return float(np.hypot(dxy, dz))


def _seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def convex_polygon(points, where: str) -> tuple[tuple[float, float], ...]:
    """Validate a polygon and return it counter-clockwise. Refuses non-convex,
    self-intersecting and degenerate polygons with a located error."""
    v = np.asarray(points, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise WorldError("a polygon needs at least 3 vertices [x, y]", where=where)
    if np.allclose(v[0], v[-1]) and len(v) > 3:
        v = v[:-1]  # closed ring written with the first vertex repeated
    n = len(v)
    crosses = np.array([_turn(v, i)[0] for i in range(n)])
    turning = sum(np.arctan2(*_turn(v, i)) for i in range(n))
    same_sign = np.all(crosses >= -1e-9) or np.all(crosses <= 1e-9)
    if not same_sign or abs(abs(turning) - 2 * np.pi) > 1e-6:
        raise WorldError("polygon is not convex or intersects itself; split it into convex parts "
                         "(one region each, with the same kind)", where=where,
                         expected="vertices of a convex polygon in order")
    area2 = sum(v[i, 0] * v[(i + 1) % n, 1] - v[(i + 1) % n, 0] * v[i, 1] for i in range(n))
    if abs(area2) < 1e-9:
        raise WorldError("degenerate polygon (zero area)", where=where)
    if area2 < 0:
        v = v[::-1]
    return tuple((float(x), float(y)) for x, y in v)


def _turn(v: np.ndarray, i: int) -> tuple[float, float]:
    n = len(v)
    e1 = v[(i + 1) % n] - v[i]
    e2 = v[(i + 2) % n] - v[(i + 1) % n]
    return (e1[0] * e2[1] - e1[1] * e2[0], e1 @ e2)


@dataclass(frozen=True)
class Region:
    name: str
    kind: str
    shape: Prism
    aliases: tuple[str, ...] = field(default=())

    @property
    def role(self) -> str:
        """'safety' or 'task', from the region's kind."""
        return role_of_kind(self.kind)
