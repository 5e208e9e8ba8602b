"""Lazy keep-out disjunctions for tour missions (PlanOptions.lazy_zones).

A keep-out zone under a top-level G costs one disjunction (a binary per face) at every step,
although a trajectory is near only a few zones at any step. The model is first built with the
zone rows only at the steps where a reference trajectory (the visit-order tour) comes within
``radius`` of the zone; the other (zone, step) rows are deferred. A solution is checked against
every deferred row, exactly as the full model would have it (one face clear of the zone with
margin gamma at the step, and at the floor at the next step and at the Bezier control point);
where one fails, the zones near that solution are added and the model is solved again.

Why the answer is the full model's: the restricted model has the full model's variables and
objective and a subset of its rows, so its dual bound is a bound of the full model as well. A
solution that satisfies every deferred row is feasible for the full model, and the gap SCIP
certifies against the restricted bound holds against the full model's optimum.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyspec.missions import stl
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Trajectory

from .tour import stitched, timed_path, tour_parts

TOL = 1e-6          # metres: a deferred row counts as satisfied within SCIP's own tolerance
MAX_ROUNDS = 8      # after this many restricted solves, the full model
RADIUS_STEPS = 2    # zone rows within this many steps of flight of the reference (measured on the
                    # timed 20 x 10 tour: 1 step 3 rounds and a time-out, 2 steps 15.6 s, 3 steps 33 s)


@dataclass(frozen=True)
class Violation:
    """A restricted solve's solution that breaks deferred zone rows: not a plan."""

    pairs: frozenset          # (zone name, step) pairs violated
    trajectory: Trajectory
    spent_s: float


def zones_of(spec: Spec) -> list[str] | None:
    """The keep-out zones of a tour mission (or a timed tour) whose rows may be deferred, or None."""
    parts = tour_parts(spec.formula) or _timed_parts(spec.formula)
    return None if parts is None else parts[1]


def reference(spec: Spec, steps: int, plan_fn, options) -> Trajectory | None:
    """The path the zone rows are first built along: a timed tour's straight lines
    (planner.tour.timed_path), or the stitched visit-order tour; None when neither applies."""
    timed = _timed_parts(spec.formula)
    if timed is not None:
        return timed_path(spec, timed[0], steps)
    return stitched(spec, steps, plan_fn, options)


def _timed_parts(f: stl.Formula) -> tuple[dict[str, int], list[str]] | None:
    """({target: step}, keep-out atoms) of a conjunction of F[k:k](target) and G[0:b](~zone)."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    at: dict[str, int] = {}
    zones: list[str] = []
    for c in kids:
        if isinstance(c, stl.Eventually) and c.a == c.b and isinstance(c.child, stl.Atom):
            at[c.child.name] = c.a
        elif isinstance(c, stl.Always) and c.a == 0 and isinstance(c.child, stl.Not) \
                and isinstance(c.child.child, stl.Atom):
            zones.append(c.child.child.name)
        else:
            return None
    return (at, zones) if at and zones else None


def near(spec: Spec, zones: list[str], traj: Trajectory, radius: float) -> set[tuple[str, int]]:
    """(zone, step) pairs whose segment from step k to k+1 of ``traj`` comes within ``radius``
    of the zone (the largest face distance, a lower bound of the Euclidean one: never fewer pairs)."""
    d = spec.world.dims
    out: set[tuple[str, int]] = set()
    n = len(traj.p)
    for z in zones:
        A, b = spec.world.region(z).shape.halfspaces(d)
        gap = np.max(traj.p[:, :d] @ A.T - b, axis=1)          # <= distance outside
        close = gap <= radius
        seg = close | np.append(close[1:], False)                # either end of the segment
        out.update((z, int(k)) for k in np.flatnonzero(seg) if k < n)
    return out


def violated(built, traj: Trajectory, gamma: float) -> frozenset:
    """The deferred (zone, step) rows that ``traj`` (with margin ``gamma``) breaks."""
    d = built.spec.world.dims
    glo = built.stats["gamma_floor"]
    P, V = traj.p[:, :d], traj.v[:, :d]

    def g(pred, k: int) -> float:
        return float(pred.cp @ P[k] + pred.cv @ V[k] + pred.c0)

    def holds(alt) -> bool:
        if alt.kind == "pred":
            return g(alt.obj, alt.k) >= gamma - TOL
        first, *rest = alt.obj
        return g(*first) >= gamma - TOL and all(g(p, j) >= glo - TOL for p, j in rest)

    return frozenset((zone, k) for zone, k, alts in built.deferred if not any(holds(a) for a in alts))


def is_deferrable(node, neg: bool, act) -> bool:
    """A keep-out atom required outright (activation the constant 1, as under a top-level G)."""
    return isinstance(node, stl.Atom) and neg and isinstance(act, (int, float)) and act == 1
