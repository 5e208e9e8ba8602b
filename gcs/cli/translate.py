"""skyspec translate TEXT [--world FILE] [--model PATH [--adapter PATH]] [--json]
skyspec translate eval FILE.jsonl [--model PATH] [--json]"""
from __future__ import annotations

import json
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from missions import stl
from missions.errors import InputError, SkyspecError
from missions.world import load_world

from . import emit


def register(sub) -> None:
    p = sub.add_parser("translate", help="natural-language mission -> STL (or: translate eval FILE.jsonl)",
                       description="Translate an instruction, or score a JSONL file of {sentence, stl[, world]} lines "
                                   "with 'translate eval FILE.jsonl'.")
    p.add_argument("text", help="the instruction, or 'eval'")
    p.add_argument("file", nargs="?", help="with 'eval': the JSONL file to score")
    p.add_argument("--world", help="world or mission file: ground mentions to its regions, enforce its safety zones")
    p.add_argument("--model", help="a local Hugging Face causal LM directory (default: the shipped model)")
    p.add_argument("--adapter", help="a LoRA adapter directory for --model")
    p.add_argument("--limit", type=int, help="with 'eval': score only the first N lines")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=handle)


def handle(args) -> int:
    from translator import translate
    if args.text == "eval" and args.file:
        return _eval(args)
    if args.file:
        raise InputError(f"unexpected argument {args.file!r}", where="command line",
                         expected="one quoted instruction, or 'eval FILE.jsonl'")
    world = load_world(args.world) if args.world else None
    t = translate(args.text, world=world, model=args.model, adapter=args.adapter)
    lines = [f"stl:       {t.stl}", f"paper:     {t.paper}", f"canonical: {t.canonical}", f"think:     {t.think}"]
    for a in t.atoms:
        where = f" [{a.start}:{a.end}]" if a.start is not None else ""
        to = f" -> {', '.join(a.regions)} ({a.kind})" if a.regions else ""
        lines.append(f"atom:      {a.name!r}{where}{to}")
    lines += [f"added:     {s}  (world safety zone the instruction did not mention)" for s in t.added_safety]
    lines.append(f"latency:   {t.timings_ms['total']:.0f} ms")
    emit(args, t.to_dict(), "\n".join(lines))
    return 0


def _read(path: Path) -> list[dict]:
    try:
        text = path.read_text()
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}", where=str(path)) from None
    rows = []
    for i, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as e:
            raise InputError(f"not JSON: {e.msg}", where=f"{path}:{i}:{e.colno}", expected='{"sentence": ..., "stl": ...}') from None
        if not isinstance(row, dict) or not isinstance(row.get("sentence"), str) or not isinstance(row.get("stl"), str):
            raise InputError("a line needs text fields 'sentence' and 'stl'", where=f"{path}:{i}",
                             expected='{"sentence": ..., "stl": ...}')
        try:
            row["_ref"] = stl.canonical(stl.parse(row["stl"], source=f"{path}:{i}"))
        except SkyspecError:
            raise
        rows.append(row)
    if not rows:
        raise InputError("no lines to score", where=str(path))
    return rows


def _eval(args) -> int:
    from translator import translate
    from translator.data import family_of
    path = Path(args.file)
    rows = _read(path)[: args.limit] if args.limit else _read(path)
    worlds: dict[str, object] = {}
    fam: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    hits = valid = errors = 0
    lat = []
    for row in rows:
        world = None
        if row.get("world"):
            wp = str((path.parent / row["world"]).resolve())
            if wp not in worlds:
                worlds[wp] = load_world(wp)
            world = worlds[wp]
        family = row.get("family") or family_of(row["_ref"])
        t0 = time.perf_counter()
        try:
            t = translate(row["sentence"], world=world, model=args.model, adapter=args.adapter)
            got = stl.canonical(stl.parse(t.stl))
            valid += 1
            ok = got == row["_ref"]
        except SkyspecError:
            errors += 1
            ok = False
        lat.append((time.perf_counter() - t0) * 1000)
        hits += ok
        fam[family][0] += ok
        fam[family][1] += 1
    n = len(rows)
    payload = {"n": n, "exact_match": hits / n, "syntax_valid": valid / n, "errors": errors,
               "per_family": {k: {"n": v[1], "exact_match": v[0] / v[1]} for k, v in sorted(fam.items())},
               "latency_ms_p50": float(np.percentile(lat, 50)), "latency_ms_p95": float(np.percentile(lat, 95))}
    text = [f"n={n} exact_match={100 * payload['exact_match']:.1f}% syntax_valid={100 * payload['syntax_valid']:.1f}% "
            f"errors={errors} latency p50={payload['latency_ms_p50']:.0f} ms p95={payload['latency_ms_p95']:.0f} ms"]
    text += [f"  {k:16s} n={v['n']:4d} exact_match={100 * v['exact_match']:.1f}%" for k, v in payload["per_family"].items()]
    emit(args, payload, "\n".join(text))
    return 0
