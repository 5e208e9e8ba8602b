"""`python -m skyspec.translator.bench`: latency and validity of the station's translation against two
baselines with the same model on the same instructions, one run: the same grammar-constrained
decoding through the Hugging Face forward (instead of ``incremental.FastLM``), and plain greedy
`generate` without the grammar."""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch

from skyspec.missions import stl
from skyspec.missions.errors import SkyspecError, STLSyntaxError

from . import guard, units
from .data import load_dataset, splits
from .decoding import decode
from .rewards import answer_of
from .station import get_model, translate


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m skyspec.translator.bench")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--model")
    args = ap.parse_args(argv)
    loaded = get_model(args.model)
    v = loaded.vocab
    rows = splits(load_dataset())["test"][: args.n]
    translate(rows[0].sentence, model=args.model)   # warm-up
    ours, base, ok_ours, ok_base, em_ours, em_base, errors = [], [], 0, 0, 0, 0, 0
    fast, slow, same = [], [], 0
    for p in rows:
        text = units.to_steps(guard.check(p.sentence))[0]
        t0 = time.perf_counter()
        a = decode(loaded.model, v, text, cot=loaded.cot, fast=True)
        fast.append((time.perf_counter() - t0) * 1000)
        t0 = time.perf_counter()
        b = decode(loaded.model, v, text, cot=loaded.cot, fast=False)
        slow.append((time.perf_counter() - t0) * 1000)
        same += a.completion_ids == b.completion_ids
        t0 = time.perf_counter()
        try:
            t = translate(p.sentence, model=args.model)
            ok_ours += 1
            em_ours += stl.canonical(t.formula) == stl.canonical(p.formula)
        except SkyspecError:
            errors += 1   # an explicit refusal (e.g. a contradiction), never an invalid formula
        ours.append((time.perf_counter() - t0) * 1000)
        prompt, _, _ = v.prompt(p.sentence)
        t0 = time.perf_counter()
        with torch.inference_mode():
            out = loaded.model.generate(torch.tensor([prompt]), max_new_tokens=200, do_sample=False,
                                        eos_token_id=v.eos, pad_token_id=v.tok.pad_token_id)
        base.append((time.perf_counter() - t0) * 1000)
        text = answer_of(v.render(out[0, len(prompt):].tolist())) or ""
        try:
            f = stl.parse(text)
            ok_base += 1
            em_base += stl.canonical(f) == stl.canonical(p.formula)
        except STLSyntaxError:
            pass
    n = len(rows)
    res = {"n": n, "threads": torch.get_num_threads(),
           "constrained": {"p50_ms": float(np.percentile(ours, 50)), "p95_ms": float(np.percentile(ours, 95)),
                           "syntax_valid": ok_ours / n, "exact_match": em_ours / n, "errors": errors},
           "greedy_generate": {"p50_ms": float(np.percentile(base, 50)), "p95_ms": float(np.percentile(base, 95)),
                               "syntax_valid": ok_base / n, "exact_match": em_base / n}}
    res["ratio_p50"] = res["constrained"]["p50_ms"] / res["greedy_generate"]["p50_ms"]
    res["decode"] = {"fast_forward_p50_ms": float(np.percentile(fast, 50)), "hf_forward_p50_ms": float(np.percentile(slow, 50)),
                     "hf_over_fast_p50": float(np.percentile(slow, 50) / np.percentile(fast, 50)),
                     "same_output": same / n}
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
