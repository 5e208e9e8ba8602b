"""Exact match after canonical normalisation (the dataset's measure), syntax validity, latency."""
from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from skyspec.missions import stl
from skyspec.missions.errors import STLSyntaxError

from .decoding import TranslationError, decode


def score(model, vocab, examples, cot: bool = True) -> dict:
    hits, valid, refused, lat = 0, 0, 0, []
    fam: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    for ex in examples:
        t = time.perf_counter()
        try:
            d = decode(model, vocab, ex.text, cot=cot)
        except TranslationError:
            d = None
        lat.append((time.perf_counter() - t) * 1000)
        fam[ex.family][1] += 1
        if d is None:
            refused += 1
            continue
        text = stl.to_dataset(d.formula)
        try:
            ok_syntax = stl.parse(text) is not None
        except STLSyntaxError:
            ok_syntax = False
        ok = ok_syntax and stl.canonical(stl.parse(text)) == stl.canonical(ex.formula)
        valid += ok_syntax
        hits += ok
        fam[ex.family][0] += ok
    n = len(examples)
    return {"n": n, "exact_match": hits / n, "syntax_valid": valid / n, "refused": refused,
            "per_family": {k: {"n": v[1], "exact_match": v[0] / v[1]} for k, v in sorted(fam.items())},
            "latency_ms_p50": float(np.percentile(lat, 50)), "latency_ms_p95": float(np.percentile(lat, 95))}


def read_jsonl(path) -> list[dict]:
    """{"sentence", "stl"[, "world", "family"]} lines, with located errors.

    ``"stl": null`` marks a sentence the station must refuse or ask back about (``"refuse_because"`` says why)."""
    import json
    from pathlib import Path

    from skyspec.missions.errors import InputError
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}", where=str(path)) from None
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text (byte {e.start})", where=str(path), expected="a UTF-8 JSONL file") from None
    rows = []
    for i, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as e:
            raise InputError(f"not JSON: {e.msg}", where=f"{path}:{i}:{e.colno}",
                             expected='{"sentence": ..., "stl": ...}') from None
        except RecursionError:
            raise InputError("JSON nested too deeply", where=f"{path}:{i}", expected='{"sentence": ..., "stl": ...}') from None
        if not isinstance(row, dict) or not isinstance(row.get("sentence"), str) \
                or not (isinstance(row.get("stl"), str) or row.get("stl", "") is None):
            raise InputError("a line needs a text field 'sentence' and a field 'stl' (text, or null for a "
                             "sentence that must be refused)", where=f"{path}:{i}",
                             expected='{"sentence": ..., "stl": ...}')
        row["_ref"] = None if row["stl"] is None else stl.canonical(stl.parse(row["stl"], source=f"{path}:{i}"))
        row["_line"] = i
        rows.append(row)
    if not rows:
        raise InputError("no lines to score", where=str(path))
    return rows


def station_eval(path, model=None, adapter=None, limit: int | None = None) -> dict:
    """Score a JSONL file through ``translate`` (guard, units, model, grounding, safety)."""
    from pathlib import Path

    from skyspec.missions.errors import SkyspecError
    from skyspec.missions.world import load_world

    from .data import family_of
    from .station import translate
    path = Path(path)
    rows = read_jsonl(path)[:limit] if limit else read_jsonl(path)
    worlds: dict[str, object] = {}
    fam: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    hits = valid = errors = refused_answerable = must_refused = 0
    lat, misread, refusals = [], [], []
    for row in rows:
        world = None
        if row.get("world"):
            wp = str((path.parent / row["world"]).resolve())
            if wp not in worlds:
                worlds[wp] = load_world(wp)
            world = worlds[wp]
        family = row.get("family") or ("refuse" if row["_ref"] is None else family_of(row["_ref"]))
        t0 = time.perf_counter()
        try:
            t = translate(row["sentence"], world=world, model=model, adapter=adapter)
            got = stl.canonical(stl.parse(t.stl))
            valid += 1
            ok = got == row["_ref"]
            if not ok:
                misread.append({"line": row["_line"], "sentence": row["sentence"], "expected": row["stl"],
                                "got": t.stl})
        except SkyspecError as e:
            errors += 1
            refused_answerable += row["_ref"] is not None
            must_refused += row["_ref"] is None
            if row["_ref"] is not None:
                refusals.append({"line": row["_line"], "sentence": row["sentence"], "reason": str(e)})
            ok = row["_ref"] is None
        lat.append((time.perf_counter() - t0) * 1000)
        hits += ok
        fam[family][0] += ok
        fam[family][1] += 1
    n = len(rows)
    must_refuse = sum(r["_ref"] is None for r in rows)
    # a valid mission that is not the operator's: the worst outcome, counted on its own
    return {"n": n, "exact_match": hits / n, "syntax_valid": valid / n, "errors": errors,
            "must_refuse": must_refuse, "refused_answerable": refused_answerable, "must_refuse_refused": must_refused,
            "answerable": n - must_refuse, "right_answerable": hits - must_refused,
            "silent_wrong_answerable": len(misread) - (must_refuse - must_refused),
            "silent_wrong": len(misread), "silent_wrong_rate": len(misread) / n, "misreadings": misread,
            "refusals": refusals,
            "per_family": {k: {"n": v[1], "exact_match": v[0] / v[1]} for k, v in sorted(fam.items())},
            "latency_ms_p50": float(np.percentile(lat, 50)), "latency_ms_p95": float(np.percentile(lat, 95))}
