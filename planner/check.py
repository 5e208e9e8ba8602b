"""The independent check: robustness of a planned trajectory by missions.robustness, never by
the solver. For a relaxed (repair) solve the check runs on the relaxed specification: time
bounds moved by tau, and atoms whose predicate moved by their slack. With continuous-time
safety, the flight between the samples is resampled and checked against each keep-out region."""
from __future__ import annotations

import numpy as np

from skyspec.missions import stl
from skyspec.missions.robustness import signal, trajectory_leaves
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Trajectory


def relaxed_formula(formula: stl.Formula, relaxation: dict) -> tuple[stl.Formula, dict]:
    """(formula with the temporal relaxations applied, {placeholder atom: (original leaf, shift)})."""
    f = formula
    shifted: dict[str, tuple] = {}
    for nid, r in relaxation.items():
        node = stl.node_at(f, nid)
        if "bound" in r:
            f = stl.replace_at(f, nid, with_bound(stl.temporal_at(f, nid), r["bound"]))
        elif "slack" in r:
            name = f"\x00relaxed:{nid}"
            shifted[name] = (node, r["shift"])
            f = stl.replace_at(f, nid, stl.Atom(name))
    return f, shifted


def robustness(spec: Spec, traj: Trajectory, relaxation: dict | None = None) -> float:
    """The robustness of ``spec`` on ``traj`` with a solver's relaxation applied (moved bounds, shifted atoms)."""
    f, shifted = relaxed_formula(spec.formula, relaxation or {})
    base = trajectory_leaves(spec, traj)

    def leaf(node):
        if isinstance(node, stl.Atom) and node.name in shifted:
            original, shift = shifted[node.name]
            return base(original) + shift
        return base(node)

    need = stl.horizon(f) + 1
    if len(traj) < need:
        raise ValueError(f"trajectory of {len(traj)} samples is shorter than the formula's {need}")
    return float(signal(f, leaf, len(traj))[0])


def with_bound(node: stl.TemporalOp, b: int) -> stl.TemporalOp:
    """The temporal operator with its upper bound set to ``b``."""
    if isinstance(node, stl.Always):
        return stl.Always(node.a, b, node.child)
    if isinstance(node, stl.Eventually):
        return stl.Eventually(node.a, b, node.child)
    return stl.Until(node.a, b, node.left, node.right)


def keep_outs(spec: Spec) -> list[tuple[str, int, int]]:
    """(region, a, b) for each safety region the formula keeps out of over a window: the
    conjuncts G[a:b](~R) (and G[a:b](~R1 & ~R2 ...)) at the top of the formula."""
    out = []
    for c in (spec.formula.children if isinstance(spec.formula, stl.And) else (spec.formula,)):
        if not isinstance(c, stl.Always):
            continue
        for leaf in (c.child.children if isinstance(c.child, stl.And) else (c.child,)):
            if isinstance(leaf, stl.Not) and isinstance(leaf.child, stl.Atom) \
                    and spec.role(leaf.child) == "safety":
                out.append((leaf.child.name, c.a, c.b))
    return out


def segment_intrusion(spec: Spec, traj: Trajectory, exact: bool, factor: int = 100) -> tuple[float, str, float]:
    """(deepest intrusion in metres, region, time) of the flight between the samples into a
    keep-out region during its window; an intrusion <= 0 means none."""
    dt, d = spec.world.dt, spec.world.dims
    dense = traj.between(factor, exact)
    worst = (-np.inf, "", 0.0)
    for name, a, b in keep_outs(spec):
        on = (dense.t >= a * dt - 1e-9) & (dense.t <= b * dt + 1e-9)
        if not on.any():
            continue
        depth = spec.region(name).shape.depth(dense.p[on], d)
        i = int(np.argmax(depth))
        if depth[i] > worst[0]:
            worst = (float(depth[i]), name, float(dense.t[on][i]))
    return worst
