"""The independent check: robustness of a planned trajectory by missions.robustness, never by
the solver. For a relaxed (repair) solve the check runs on the relaxed specification: time
bounds moved by tau, and atoms whose predicate moved by their slack."""
from __future__ import annotations

from missions import stl
from missions.robustness import signal, trajectory_leaves
from missions.spec import Spec
from missions.trajectory import Trajectory


def relaxed_formula(formula: stl.Formula, relaxation: dict) -> tuple[stl.Formula, dict]:
    """(formula with the temporal relaxations applied, {placeholder atom: (original leaf, shift)})."""
    f = formula
    shifted: dict[str, tuple] = {}
    for nid, r in relaxation.items():
        node = stl.node_at(f, nid)
        if "bound" in r:
            f = stl.replace_at(f, nid, with_bound(node, r["bound"]))
        elif "slack" in r:
            name = f"\x00relaxed:{nid}"
            shifted[name] = (node, r["shift"])
            f = stl.replace_at(f, nid, stl.Atom(name))
    return f, shifted


def robustness(spec: Spec, traj: Trajectory, relaxation: dict | None = None) -> float:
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


def with_bound(node, b: int):
    if isinstance(node, stl.Always):
        return stl.Always(node.a, b, node.child)
    if isinstance(node, stl.Eventually):
        return stl.Eventually(node.a, b, node.child)
    return stl.Until(node.a, b, node.left, node.right)
