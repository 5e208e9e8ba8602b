"""Exact match after canonical normalisation (the dataset's measure), syntax validity, latency."""
from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from missions import stl
from missions.errors import STLSyntaxError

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
