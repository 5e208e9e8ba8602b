"""The free-form test set (`python -m skyspec.translator.freeform`): missions of the families beyond the
dataset, written in operator phrasings that the training generator does not use, with worlds.

Labels follow the project's conventions (see the model card): ordered visits as a chain of
untils, coverage as a conjunction of eventualities, loiter h within T as F[0,T-h] G[0,h],
return home after tasks due by T1 as F[T1,T2] home, altitude/speed bounds as G over linear
predicates, a corridor as G inside, authorization-before-entry as (~A) U B & F A; group
phrases cover every region of the kind; the world's unmentioned obstacles and no-fly zones
are added as G[0,H] ~R. Durations are converted with the world's dt (campus: 0.5 s)."""
from __future__ import annotations

import json
import random
from pathlib import Path

from skyspec.missions import stl
from skyspec.missions.world import load_world

A, E, G, N, U = stl.Atom, stl.Eventually, stl.Always, stl.Not, stl.Until
HERE = Path(__file__).resolve().parent / "data"
WORLDS = {"campus": "worlds/campus.world.yaml", "sar": "../../missions/examples/sar.world.yaml",
          "sar3": "../../missions/examples/sar3.world.yaml"}
# mention as the operator says it -> region name
MENTIONS = {
    "campus": {"targets": [("the north tower", "north tower"), ("tower N", "north tower"), ("the water tank", "water tank"),
                           ("the library roof", "library roof"), ("the library", "library roof"),
                           ("parking lot B", "parking lot B"), ("lot B", "parking lot B"), ("the sports field", "sports field"),
                           ("landing pad 2", "landing pad 2")],
               "home": [("the helipad", "helipad"), ("home", "helipad"), ("base", "helipad"), ("the launch pad", "helipad")],
               "gate": [("checkpoint alpha", "checkpoint alpha"), ("gate alpha", "checkpoint alpha")],
               "restricted": [("the lab zone", "lab zone"), ("the laboratory zone", "lab zone")],
               "corridor": [("the east corridor", "east corridor")],
               "avoid": [("NFZ1", "NFZ1"), ("no-fly zone 2", "NFZ2"), ("the crane", "crane"), ("the construction crane", "crane")],
               "group": [("all no-fly zones", ["NFZ1", "NFZ2"]), ("every no-fly zone", ["NFZ1", "NFZ2"]),
                         ("the obstacles", ["crane"])]},
    "sar": {"targets": [("R_s1", "R_s1"), ("R_s2", "R_s2"), ("R_s3", "R_s3"), ("rescue area 1", "R_s1"),
                        ("rescue area 2", "R_s2"), ("search area 3", "R_s3"), ("area 2", "R_s2")],
            "home": [("home", "H"), ("the launch point", "H"), ("H", "H")],
            "avoid": [("R_nf1", "R_nf1"), ("no-fly zone 4", "R_nf4"), ("R_nf5", "R_nf5")],
            "group": [("all no-fly zones", ["R_nf1", "R_nf2", "R_nf3", "R_nf4", "R_nf5"]),
                      ("every no-fly zone", ["R_nf1", "R_nf2", "R_nf3", "R_nf4", "R_nf5"])]},
    "sar3": {"targets": [("T1", "T1"), ("T2", "T2"), ("T3", "T3"), ("target T2", "T2")],
             "avoid": [("NFZ3", "NFZ3"), ("NFZ1", "NFZ1")],
             "group": [("all no-fly zones", ["NFZ1", "NFZ2", "NFZ3", "NFZ4", "NFZ5"])]},
}


def _dur(rng, seconds: int) -> str:
    if seconds % 60 == 0 and rng.random() < 0.4:
        m = seconds // 60
        return rng.choice([f"{m} minutes" if m > 1 else "one minute", f"{m} mins" if m > 1 else "1 min"])
    return rng.choice([f"{seconds} seconds", f"{seconds} s", f"{seconds} secs"])


def _join(xs: list[str]) -> str:
    return ", ".join(xs[:-1]) + " and " + xs[-1] if len(xs) > 1 else xs[0]


def _mission(rng: random.Random, wname: str, dt: float):
    M = MENTIONS[wname]
    steps = lambda s: int(round(s / dt))
    T = rng.choice([60, 90, 120, 150, 180, 240, 300])
    k = rng.choice(["coverage", "ordered", "hold", "return", "authorization", "corridor", "reach"])
    if k in ("authorization",) and "gate" not in M or k == "corridor" and "corridor" not in M or \
            k == "return" and "home" not in M:
        k = "coverage"
    tg = rng.sample(M["targets"], k=min(len(M["targets"]), 4))
    tg = [t for i, t in enumerate(tg) if all(t[1] != u[1] for u in tg[:i])]
    parts: list[stl.Formula] = []
    H = steps(T)
    if k == "coverage":
        xs = tg[: rng.randint(2, min(3, len(tg)))]
        text = rng.choice(["Sweep {l}; you have {T}.", "I want eyes on {l} inside {T}.", "Recon {l}, {T} max.",
                           "Check out {l} before {T} run out.", "Give me a pass over {l} in less than {T}."])
        text = text.format(l=_join([m for m, _ in xs]), T=_dur(rng, T))
        parts += [E(0, H, A(r)) for _, r in xs]
    elif k == "ordered":
        xs = tg[: rng.randint(2, min(3, len(tg)))]
        if len(xs) == 3:
            text = rng.choice(["Hit {a} first, {b} second and {c} last, all inside {T}.",
                               "Start with {a}, continue to {b}, end at {c}; {T} total.",
                               "Go {a}, {b}, {c} in that exact sequence, finished in {T}."])
        else:
            text = rng.choice(["Hit {a} first and {b} after it, all inside {T}.",
                               "Start with {a}, end at {b}; {T} total.",
                               "{a} comes before {b}; finish both in {T}."])
        text = text.format(a=xs[0][0], b=xs[1][0], c=xs[-1][0], T=_dur(rng, T))
        text = text[0].upper() + text[1:]
        rs = [r for _, r in xs]
        parts += [U(0, H, N(A(rs[i + 1])), A(rs[i])) for i in range(len(rs) - 1)] + [E(0, H, A(rs[-1]))]
    elif k == "hold":
        h = rng.choice([5, 10, 20, 30])
        m, r = tg[0]
        text = rng.choice(["Park over {a} for {h}, must be done by {T}.", "Circle {a} for {h}; wrap up within {T}.",
                           "Keep station above {a} for {h}, time limit {T}."]).format(a=m, h=_dur(rng, h), T=_dur(rng, T))
        parts.append(E(0, steps(T) - steps(h), G(0, steps(h), A(r))))
    elif k == "return":
        T2 = T + rng.choice([30, 60])
        m, r = tg[0]
        hm, hr = rng.choice(M["home"])
        text = rng.choice(["Tag {a} inside {T}, then be back at {h} by {T2}.",
                           "Check {a} within {T} and RTB to {h} no later than {T2}.",
                           "Look at {a} within {T}; home run to {h} by {T2}."]).format(a=m, h=hm, T=_dur(rng, T), T2=_dur(rng, T2))
        parts += [E(0, H, A(r)), E(H, steps(T2), A(hr))]
        H = steps(T2)
    elif k == "authorization":
        am, ar = rng.choice(M["restricted"])
        gm, gr = rng.choice(M["gate"])
        text = rng.choice(["{a} is off-limits until you've been cleared at {g}; get into {a} in {T}.",
                           "Clearance at {g} comes first, only then enter {a}, within {T}.",
                           "No entry to {a} before checking in at {g}; be inside {a} within {T}."]).format(a=am, g=gm, T=_dur(rng, T))
        text = text[0].upper() + text[1:]
        parts += [U(0, H, N(A(ar)), A(gr)), E(0, H, A(ar))]
    elif k == "corridor":
        m, r = tg[0]
        cm, cr = M["corridor"][0]
        text = rng.choice(["Get over to {a} in {T} and keep inside {c} the whole time.",
                           "Transit to {a} within {T}, never straying out of {c}."]).format(a=m, c=cm, T=_dur(rng, T))
        parts += [E(0, H, A(r)), G(0, H, A(cr))]
    else:
        m, r = tg[0]
        text = rng.choice(["Make your way to {a} in {T}.", "Bring the drone over {a}, {T} max.",
                           "Need you at {a} in under {T}."]).format(a=m, T=_dur(rng, T))
        parts.append(E(0, H, A(r)))
    extras = []
    mentioned_avoid: set[str] = set()
    if rng.random() < 0.45:
        gm, grs = rng.choice(M["group"])
        extras.append(rng.choice(["Stay out of {g}.", "Dodge {g}.", "Steer around {g}."]).format(g=gm))
        parts += [G(0, H, N(A(r))) for r in grs]
        mentioned_avoid |= set(grs)
    elif rng.random() < 0.5:
        am, ar = rng.choice(M["avoid"])
        extras.append(rng.choice(["Don't fly through {a}.", "Give {a} a wide berth.", "Stay clear of {a}."]).format(a=am))
        parts.append(G(0, H, N(A(ar))))
        mentioned_avoid.add(ar)
    if wname == "campus" and rng.random() < 0.3:
        lo, hi = rng.choice([10, 15, 20]), rng.choice([60, 90, 100])
        c = rng.choice(["lo", "hi", "both"])
        if c == "lo":
            extras.append(rng.choice(["Don't go under {a} m.", "Hold altitude over {a} m."]).format(a=lo))
            parts.append(G(0, H, stl.Linear((("z", 1.0),), ">=", float(lo))))
        elif c == "hi":
            extras.append(rng.choice(["Ceiling is {b} m.", "Never climb past {b} m."]).format(b=hi))
            parts.append(G(0, H, stl.Linear((("z", 1.0),), "<=", float(hi))))
        else:
            extras.append("Altitude band {a} to {b} m.".format(a=lo, b=hi))
            parts += [G(0, H, stl.Linear((("z", 1.0),), ">=", float(lo))), G(0, H, stl.Linear((("z", 1.0),), "<=", float(hi)))]
    if wname == "campus" and rng.random() < 0.15:
        v = rng.choice([3, 4, 6])
        extras.append(rng.choice(["Cap speed at {v} m/s.", "Max {v} m/s."]).format(v=v))
        parts += [G(0, H, stl.Linear(((var, 1.0),), op, float(c))) for var, op, c in
                  (("vx", "<=", v), ("vx", ">=", -v), ("vy", "<=", v), ("vy", ">=", -v))]
    sentence = " ".join(([text] + extras) if rng.random() < 0.7 else (extras + [text]))
    return sentence, parts, mentioned_avoid, k


def build(n: int = 320, seed: int = 2026) -> list[dict]:
    rng = random.Random(seed)
    worlds = {k: load_world(HERE / p) for k, p in WORLDS.items()}
    rows = []
    while len(rows) < n:
        wname = rng.choice(["campus", "campus", "sar", "sar3"])
        w = worlds[wname]
        sentence, parts, _, family = _mission(rng, wname, w.dt)
        f = stl.And(tuple(parts)) if len(parts) > 1 else parts[0]
        h = max(stl.horizon(f), 1)
        have = {(k.child.child.name) for k in parts if isinstance(k, stl.Always) and k.a == 0 and k.b >= h
                and isinstance(k.child, stl.Not) and isinstance(k.child.child, stl.Atom)}
        extra = [G(0, h, N(A(r.name))) for r in w.of_kind("obstacle", "no_fly") if r.name not in have]
        f = stl.And(tuple(parts + extra)) if len(parts) + len(extra) > 1 else f
        rows.append({"sentence": sentence, "stl": stl.to_dataset(f), "world": WORLDS[wname], "family": family})
    return rows


def main() -> int:
    rows = build()
    out = HERE / "freeform_test.jsonl"
    out.write_text("".join(json.dumps(r) + "\n" for r in rows))
    print(f"wrote {len(rows)} rows to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
