"""Affine predicates g(x) >= 0 over the planning state x = (p, v), with per-step bounds.

Region atoms are conjunctions of facet predicates (``b_i - A_i p`` inside, ``A_i p - b_i``
outside, unit rows so that g is a distance in metres); linear atoms are their own predicate.
The bounds of g at each step (over the workspace, or the reachable set) give tight big-M values.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyspec.missions import stl
from skyspec.missions.world import World

from .envelope import Envelope, Reach

_VAR_INDEX = {"x": ("p", 0), "y": ("p", 1), "z": ("p", 2), "vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2)}


@dataclass(frozen=True, eq=False)
class Pred:
    """g(p, v) = cp . p + cv . v + c0 in the planning dimensions."""

    cp: np.ndarray
    cv: np.ndarray
    c0: float
    facet: int | None = None      # facet index for region atoms

    def negated(self) -> "Pred":
        """The predicate with its sign flipped (g >= 0 becomes -g >= 0)."""
        return Pred(-self.cp, -self.cv, -self.c0, self.facet)


def region_preds(world: World, name: str, negated: bool) -> list[Pred]:
    """The region's facet predicates (inside: every one holds; negated: one per face, any keeps out)."""
    A, b = world.region(name).shape.halfspaces(world.dims)
    d = world.dims
    preds = [Pred(-A[i], np.zeros(d), float(b[i]), i) for i in range(len(b))]
    return [p.negated() for p in preds] if negated else preds


def linear_pred(world: World, node: stl.Linear, negated: bool) -> Pred:
    """An affine STL predicate as g(p, v) = cp . p + cv . v + c0 >= 0 (planar worlds fix z)."""
    d = world.dims
    cp, cv, c0 = np.zeros(d), np.zeros(d), 0.0
    for var, c in node.terms:
        kind, i = _VAR_INDEX[var]
        if i >= d:  # planar mode: z is the fixed altitude, vz is zero
            assert world.planar_altitude is not None   # a planar world has one
            c0 += c * world.planar_altitude if kind == "p" else 0.0
        elif kind == "p":
            cp[i] += c
        else:
            cv[i] += c
    pred = Pred(cp, cv, c0 - node.rhs) if node.op == ">=" else Pred(-cp, -cv, node.rhs - c0)
    return pred.negated() if negated else pred


class Bounds:
    """Lower/upper bounds of a predicate at every step k = 0..steps."""

    def __init__(self, world: World, env: Envelope, reach: Reach):
        self.world, self.env, self.reach = world, env, reach
        d = world.dims
        self.v0 = np.asarray(world.start.v[:d], float)

    def of(self, pred: Pred) -> tuple[np.ndarray, np.ndarray]:
        """The predicate's (lower, upper) bound at every step over all reachable states."""
        if np.any(pred.cp):
            lo, hi = self.reach.interval(pred.cp)
        else:
            lo = hi = np.zeros(self.reach.steps + 1)
        lo, hi = lo + pred.c0, hi + pred.c0
        if np.any(pred.cv):
            vhi = self.env.velocity.support(pred.cv)
            vlo = -self.env.velocity.support(-pred.cv)
            v_at0 = float(pred.cv @ self.v0)
            lo = lo + np.r_[v_at0, np.full(len(lo) - 1, vlo)]
            hi = hi + np.r_[v_at0, np.full(len(hi) - 1, vhi)]
        return lo, hi
