"""Quantitative and Boolean STL semantics over sampled trajectories (the paper's Sec. II-B).

Every node is evaluated as a vector over time: the signal of a node with horizon h over a
trace of N samples is defined at k = 0 .. N-1-h, the times whose whole window lies in the
trace. A formula whose horizon does not fit the trace is an error, never a silent clip.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from . import stl
from .errors import HorizonError
from .spec import Spec
from .trajectory import Trajectory

Leaf = Callable[[stl.Formula], np.ndarray]

_VARS = {"x": ("p", 0), "y": ("p", 1), "z": ("p", 2), "vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2)}


def linear_value(pred: stl.Linear, p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """g(x) of ``sum(c var) op rhs`` written as g >= 0."""
    s = np.zeros(len(p))
    for var, c in pred.terms:
        arr, i = _VARS[var]
        s = s + c * (p[:, i] if arr == "p" else v[:, i])
    return s - pred.rhs if pred.op == ">=" else pred.rhs - s


def trajectory_leaves(spec: Spec, traj: Trajectory) -> Leaf:
    """The leaf function of ``spec`` on ``traj``: each atom or predicate's signed distance at every sample."""
    dims = spec.world.dims

    def leaf(node: stl.Formula) -> np.ndarray:
        if isinstance(node, stl.Atom):
            return spec.region(node.name).shape.depth(traj.p, dims)
        if isinstance(node, stl.Linear):
            return linear_value(node, traj.p, traj.v)
        raise TypeError(node)

    return leaf


def signal(f: stl.Formula, leaf: Leaf, n: int, cache: dict | None = None, node_id: str = "0") -> np.ndarray:
    """Robustness of ``f`` at k = 0 .. n-1-horizon(f)."""
    out = _rho(f, leaf, n, cache, node_id)
    if cache is not None:
        cache[node_id] = out
    return out


def _rho(f, leaf, n, cache, nid) -> np.ndarray:
    def sub(c, i: int) -> np.ndarray:
        return signal(c, leaf, n, cache, f"{nid}.{i}")

    if isinstance(f, stl.TrueF):
        return np.full(n, np.inf)
    if isinstance(f, (stl.Atom, stl.Linear)):
        r = np.asarray(leaf(f), dtype=float)
        if len(r) != n:
            raise ValueError("leaf signal length mismatch")
        return r
    if isinstance(f, stl.Not):
        return -sub(f.child, 0)
    if isinstance(f, (stl.And, stl.Or)):
        kids = [sub(c, i) for i, c in enumerate(f.children)]
        m = min(len(k) for k in kids)
        stack = np.stack([k[:m] for k in kids])
        return stack.min(axis=0) if isinstance(f, stl.And) else stack.max(axis=0)
    if isinstance(f, (stl.Always, stl.Eventually)):
        r = sub(f.child, 0)
        m = len(r) - f.b
        if m <= 0:
            return np.empty(0)
        win = sliding_window_view(r, f.b - f.a + 1)[f.a:f.a + m]
        return win.min(axis=1) if isinstance(f, stl.Always) else win.max(axis=1)
    if isinstance(f, stl.Until):
        r1, r2 = sub(f.left, 0), sub(f.right, 1)
        m = min(len(r1), len(r2)) - f.b
        if m <= 0:
            return np.empty(0)
        best = np.full(m, -np.inf)
        run = np.full(m, np.inf)
        for j in range(f.b + 1):           # running min of r1 over [k, k+j], for all k at once
            run = np.minimum(run, r1[j:j + m])
            if j >= f.a:
                best = np.maximum(best, np.minimum(r2[j:j + m], run))
        return best
    raise TypeError(f)


def boolean(f: stl.Formula, sat: Callable[[stl.Formula], np.ndarray], n: int) -> np.ndarray:
    """Boolean semantics, evaluated on its own (not as robustness >= 0)."""
    def b(c: stl.Formula) -> np.ndarray:
        return boolean(c, sat, n)

    if isinstance(f, stl.TrueF):
        return np.ones(n, bool)
    if isinstance(f, (stl.Atom, stl.Linear)):
        return np.asarray(sat(f), dtype=bool)
    if isinstance(f, stl.Not):
        return ~b(f.child)
    if isinstance(f, (stl.And, stl.Or)):
        kids = [b(c) for c in f.children]
        m = min(len(k) for k in kids)
        stack = np.stack([k[:m] for k in kids])
        return np.asarray(stack.all(axis=0) if isinstance(f, stl.And) else stack.any(axis=0))
    if isinstance(f, (stl.Always, stl.Eventually)):
        r = b(f.child)
        m = len(r) - f.b
        if m <= 0:
            return np.empty(0, bool)
        win = sliding_window_view(r, f.b - f.a + 1)[f.a:f.a + m]
        return np.asarray(win.all(axis=1) if isinstance(f, stl.Always) else win.any(axis=1))
    if isinstance(f, stl.Until):
        r1, r2 = b(f.left), b(f.right)
        m = min(len(r1), len(r2)) - f.b
        if m <= 0:
            return np.empty(0, bool)
        out = np.zeros(m, bool)
        run = np.ones(m, bool)
        for j in range(f.b + 1):
            run &= r1[j:j + m]
            if j >= f.a:
                out |= r2[j:j + m] & run
        return out
    raise TypeError(f)


@dataclass(frozen=True)
class NodeMargin:
    node_id: str
    text: str                 # dataset notation
    kind: str                 # operator name or "atom"
    role: str                 # "safety" | "task"
    robustness: float         # at the node's first evaluation time in context (t = 0 for top-level)
    critical_step: int | None  # where the window's min (G) / max (F, U) is attained


@dataclass(frozen=True)
class Report:
    robustness: float
    satisfied: bool
    nodes: tuple[NodeMargin, ...]

    def to_dict(self) -> dict:
        """The report as plain JSON values."""
        return {"robustness": self.robustness, "satisfied": self.satisfied,
                "per_subformula": [vars(n) for n in self.nodes]}


def evaluate(spec: Spec, traj: Trajectory) -> Report:
    """Robustness at t = 0 and the margin of every subformula down to the atoms of the
    top-level conjuncts (where and when each is smallest)."""
    n = len(traj)
    need = stl.horizon(spec.formula)
    if n < need + 1:
        raise HorizonError(f"trajectory has {n} samples but the formula needs {need + 1}")
    cache: dict[str, np.ndarray] = {}
    top = signal(spec.formula, trajectory_leaves(spec, traj), n, cache)
    nodes = []
    for nid, node in stl.walk(spec.formula):
        r = cache[nid]
        crit = None
        if isinstance(node, (stl.Always, stl.Eventually)):
            child = cache[nid + ".0"][node.a:node.b + 1]
            crit = node.a + int(np.argmin(child) if isinstance(node, stl.Always) else np.argmax(child))
        role = "safety" if spec.all_safety(node) else "task"
        nodes.append(NodeMargin(nid, stl.to_dataset(node), type(node).__name__.lower(), role,
                                float(r[0]) if len(r) else float("nan"), crit))
    rho = float(top[0])
    return Report(rho, rho >= 0, tuple(nodes))


def robustness(spec: Spec, traj: Trajectory) -> float:
    """The spatial robustness of ``spec`` at time 0 on ``traj`` (>= 0: satisfied)."""
    n = len(traj)
    if n < stl.horizon(spec.formula) + 1:
        raise HorizonError(f"trajectory has {n} samples but the formula needs {stl.horizon(spec.formula) + 1}")
    return float(signal(spec.formula, trajectory_leaves(spec, traj), n)[0])
