"""skyspec stl parse TEXT | skyspec stl robustness TEXT --trace FILE.csv"""
from __future__ import annotations

import csv

import numpy as np

from skyspec.missions import stl
from skyspec.missions.errors import HorizonError, InputError
from skyspec.missions.robustness import evaluate, linear_value, signal
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import load_world

from . import emit


def register(sub) -> None:
    """Add `skyspec stl parse` and `skyspec stl robustness`."""
    p = sub.add_parser("stl", help="STL formulas")
    s = p.add_subparsers(dest="stl_verb", required=True)
    c = s.add_parser("parse", help="parse a formula, print it in both notations and as a tree")
    c.add_argument("text")
    c.add_argument("--world", help="bind atoms to this world's regions")
    c.add_argument("--json", action="store_true")
    c.set_defaults(handler=parse_cmd)
    r = s.add_parser("robustness", help="robustness of a recorded trace: CSV t,x,y,z[,vx,vy,vz] with a world, "
                                         "or columns named after the atoms (their signals) without one")
    r.add_argument("text")
    r.add_argument("--trace", required=True)
    r.add_argument("--world", help="bind atoms to regions; without it each atom is a column of the trace")
    r.add_argument("--json", action="store_true")
    r.set_defaults(handler=robustness_cmd)


def _tree(f: stl.Formula) -> list[str]:
    out = []
    for nid, node in stl.walk(f):
        depth = nid.count(".")
        label = type(node).__name__
        if isinstance(node, (stl.Always, stl.Eventually, stl.Until)):
            label += f"[{node.a},{node.b}]"
        if isinstance(node, stl.Atom):
            label = node.name
        if isinstance(node, stl.Linear):
            label = stl.linear_text(node)
        out.append(f"{'  ' * depth}{nid}  {label}")
    return out


def parse_cmd(args) -> int:
    """Print the formula in both notations and as a tree, its atoms bound to the world's regions when given."""
    f = stl.parse(args.text)
    atom_info = [{"name": a} for a in stl.atoms(f)]
    if args.world:
        w = load_world(args.world)
        spec = bind(f, w, source="stl")
        atom_info = [{"name": a, "region": spec.region(a).name, "kind": spec.region(a).kind,
                      "role": spec.region(a).role} for a in stl.atoms(f)]
        f = spec.formula
    c = stl.canonical(f)
    payload = {"canonical": stl.to_dataset(c), "dataset": stl.to_dataset(f), "paper": stl.to_paper(f),
               "paper_ascii": stl.to_paper(f, unicode=False), "horizon": stl.horizon(f), "atoms": atom_info}
    text = "\n".join([f"dataset:   {payload['dataset']}", f"paper:     {payload['paper']}",
                      f"canonical: {payload['canonical']}", f"horizon:   {payload['horizon']} steps", "tree:"]
                     + ["  " + ln for ln in _tree(f)])
    emit(args, payload, text)
    return 0


def read_csv(path: str, need: list[str]) -> dict[str, np.ndarray]:
    """The named columns of a CSV trace as float arrays; a bad file, header or cell is a located error."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        raise InputError(f"cannot read trace: {e.strerror or e}", where=path) from None
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text (byte {e.start})", where=path, expected="a UTF-8 CSV trace") from None
    except csv.Error as e:
        raise InputError(f"not a CSV trace: {e}", where=path) from None
    if not rows:
        raise InputError("empty trace", where=path)
    header = [h.strip() for h in rows[0]]
    missing = [h for h in need if h not in header]
    if missing:
        raise InputError(f"missing columns {missing}", where=f"{path}:1",
                         expected=f"a header with {', '.join(need)} (has {', '.join(header)})")
    data = []
    for i, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise InputError(f"{len(row)} values for {len(header)} columns", where=f"{path}:{i}")
        try:
            data.append([float(x) for x in row])
        except ValueError:
            raise InputError("non-numeric value", where=f"{path}:{i}", expected="numbers") from None
        if not np.all(np.isfinite(data[-1])):
            raise InputError("non-finite value", where=f"{path}:{i}", expected="finite numbers") from None
    a = np.array(data).reshape(-1, len(header))
    return {h: a[:, j] for j, h in enumerate(header)}


def read_trace(path: str) -> Trajectory:
    """A trajectory from a CSV trace (t, x, y, z; vx, vy, vz when present, else zero)."""
    col = read_csv(path, ["t", "x", "y", "z"])
    n = len(col["t"])
    p = np.stack([col["x"], col["y"], col["z"]], axis=1)
    v = np.stack([col.get(k, np.zeros(n)) for k in ("vx", "vy", "vz")], axis=1)
    return Trajectory(col["t"], p, v)


def robustness_cmd(args) -> int:
    """The formula's robustness at t=0 on a CSV trace: of positions against a world's regions (per
    subformula), or of the atoms' own signal columns."""
    if args.world:
        spec = bind(args.text, load_world(args.world))
        rep = evaluate(spec, read_trace(args.trace))
        payload = rep.to_dict()
        lines = [f"robustness at t=0: {rep.robustness:.4f} ({'satisfied' if rep.satisfied else 'VIOLATED'})"]
        for n in rep.nodes:
            at = f" (critical step {n.critical_step})" if n.critical_step is not None else ""
            lines.append(f"  {n.node_id:10s} {n.robustness:10.4f} {n.role:6s} {n.text}{at}")
    else:
        f = stl.parse(args.text)
        col = read_csv(args.trace, ["t"] + stl.atoms(f))
        n = len(col["t"])
        if n < stl.horizon(f) + 1:
            raise HorizonError(f"trace has {n} samples but the formula needs {stl.horizon(f) + 1}", where=args.trace)
        zero = np.zeros(n)
        p = np.stack([col.get(k, zero) for k in "xyz"], axis=1)
        v = np.stack([col.get(k, zero) for k in ("vx", "vy", "vz")], axis=1)
        leaf = lambda node: col[node.name] if isinstance(node, stl.Atom) else linear_value(node, p, v)
        cache: dict = {}
        top = signal(f, leaf, n, cache)
        per = [{"node_id": nid, "text": stl.to_dataset(node), "robustness": float(cache[nid][0])}
               for nid, node in stl.walk(f)]
        payload = {"robustness": float(top[0]), "satisfied": bool(top[0] >= 0), "per_subformula": per}
        lines = [f"robustness at t=0: {top[0]:.4f}"] + [f"  {d['node_id']:10s} {d['robustness']:10.4f} {d['text']}" for d in per]
    emit(args, payload, "\n".join(lines))
    return 0
