"""Ablation table, Fig. 4-style plot, metrics CSV and the model card of the shipped model."""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

from .station import SAMPLE_TEMPERATURE, SAMPLES

ROWS = (("nocot", "SFT w/o CoT"), ("cot", "cold start SFT w/ CoT"), ("grpo", "cold start + GRPO (CoT)"))


def ablation_markdown(results: dict) -> str:
    lines = ["| method | params | exact match | syntax valid | p50 ms | p95 ms |", "| --- | --- | --- | --- | --- | --- |"]
    for key, label in ROWS:
        r = results.get(key)
        if r:
            lines.append(f"| {label} | {r['params'] / 1e6:.2f}M | {100 * r['exact_match']:.1f}% | "
                         f"{100 * r['syntax_valid']:.1f}% | {r['latency_ms_p50']:.0f} | {r['latency_ms_p95']:.0f} |")
    return "\n".join(lines)


def plot(metrics: Path, png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    series: dict[str, list[tuple[int, float]]] = {}
    with open(metrics) as fh:
        for row in csv.DictReader(fh):
            if row["dev_exact_match"]:
                series.setdefault(row["stage"], []).append((int(row["step"]), 100 * float(row["dev_exact_match"])))
    offset = max((s for s, _ in series.get("cold start (CoT)", [])), default=0)
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for stage, pts in series.items():
        shift = offset if stage == "GRPO" else 0
        ax.plot([s + shift for s, _ in pts], [v for _, v in pts], marker="o", ms=3, label=stage)
    ax.set_xlabel("training step (GRPO continues from the cold-start model)")
    ax.set_ylabel("dev exact match (%)")
    ax.set_title("NL-to-STL accuracy over training (cf. paper Fig. 4)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def _families(r: dict) -> str:
    return "\n".join(f"| {k} | {v['n']} | {100 * v['exact_match']:.1f}% |" for k, v in r["per_family"].items())


def _station(title: str, r: dict) -> str:
    return f"""## {title}
Through the station path (`skyspec translate eval`: guard, units with the world's dt, lifting, model, grounding,
enforced safety): exact match {100 * r['exact_match']:.1f}%, syntax valid {100 * r['syntax_valid']:.1f}%,
{r['errors']} explicit errors, latency p50 {r['latency_ms_p50']:.0f} ms / p95 {r['latency_ms_p95']:.0f} ms.

| family | n | exact match |
| --- | --- | --- |
{_families(r)}
"""


def _shortfalls(r: dict, freeform: dict) -> str:
    out = []
    if r["exact_match"] < 0.995:
        out.append(f"{100 * r['exact_match']:.1f}% exact on the held-out families, below the 99.5% target")
    if freeform["exact_match"] < 0.95:
        out.append(f"{100 * freeform['exact_match']:.1f}% exact on the free-form test, below the 95% target")
    if r["latency_ms_p50"] > 250 or r["latency_ms_p95"] > 1000:
        out.append("latency above the p50 250 ms / p95 1 s target")
    return ("Short of target: " + "; ".join(out) + ".") if out else "Every target met on the sets above."


def free_form_sections(freeform: dict, freeform_dev: dict, freeform_dev2: dict) -> str:
    return "\n".join([
        _station(f"Free-form test set, missions beyond the dataset (`translator/data/freeform_test.jsonl`, {freeform['n']} rows, with worlds)", freeform),
        _station(f"Free-form dev set (`translator/data/freeform_dev.jsonl`, {freeform_dev['n']} rows, with worlds)", freeform_dev),
        _station(f"Free-form dev set by a second author (`translator/data/freeform_dev2.jsonl`, {freeform_dev2['n']} rows, "
                 "with worlds; written without seeing the generator or the other sets)", freeform_dev2)])


def write_report(out: Path, dest: Path, results: dict, best: str, data: dict, args, freeform: dict,
                 freeform_dev: dict, freeform_dev2: dict) -> None:
    shutil.copy(out / "metrics.csv", dest / "metrics.csv")
    plot(out / "metrics.csv", dest / "accuracy.png")
    (dest / "eval.json").write_text(json.dumps({"held_out": results, "shipped": best, "freeform": freeform,
                                                "freeform_dev": freeform_dev, "freeform_dev2": freeform_dev2}, indent=1))
    r = results[best]
    card = f"""---
license: cc-by-4.0
library_name: transformers
tags: [signal-temporal-logic, nl2stl, uav]
---
# skyspec translator: natural language -> STL

A {r['params'] / 1e6:.2f}M-parameter Llama-architecture causal LM trained **from scratch** on CPU by
`make train-translator` (`python -m skyspec.translator.train`), Hugging Face format (config, model.safetensors,
byte-level BPE tokenizer built with `tokenizers`). It writes `<think>reasoning</think><answer>STL</answer>`;
skyspec decodes it under the STL grammar (atoms copied from the instruction), so every answer parses.

## Data
- UAV-NL2STL validation split (SANIS-HITSZ, release v1.0.0, **CC BY 4.0**): split by a hash of the canonical
  formula into train {sum(1 for e in data['train'] if e.source == 'dataset')} / dev {len(data['dev'])} / held-out test {len(data['test'])} rows
  (no canonical formula in two splits). The dataset's own test split was never used.
- Its training sentences re-filled with new names and numbers ({args.n_template} pairs, bounds recomputed, e.g.
  deadline - hold), and {args.n_extended} generated missions of the families the dataset lacks (ordered visits,
  coverage, loiter/hold, return home, altitude and speed bounds, corridors, authorization-before-entry,
  group phrases, durations in seconds/minutes). Generated pairs whose formula falls in dev/test are dropped.
- Reasoning traces by skyspec's own data engine (`translator/engine.py`): regions, operators, bound arithmetic.

## Training
`python -m skyspec.translator.train` (stages: SFT without CoT for the ablation, cold-start SFT with CoT, then GRPO with the
paper's composite reward: format k1/k2/k3, length k4*min(L, Lmax), syntax +-k5, BLEU k6; group-relative advantages,
clipped ratio, KL to the cold-start reference). Steps: SFT {args.sft_steps}, no-CoT {args.nocot_steps}, GRPO {args.grpo_steps}.
Curves: `metrics.csv`, `accuracy.png`.

## Metrics (held-out split of the five dataset families, {r['n']} rows, exact match after canonical normalisation)
{ablation_markdown(results)}

| family | n | exact match |
| --- | --- | --- |
{_families(r)}

{free_form_sections(freeform, freeform_dev, freeform_dev2)}
Latency is one instruction at a time on one CPU thread of the shared 2-core development machine, reasoning included.

## Conventions the model was trained on
Ordered visits A, B, C within T: `(~B)U[0:T](A) & (~C)U[0:T](B) & F[0:T](C)`; coverage: `F[0:T](A) & F[0:T](B)`;
loiter h within T: `F[0:T-h](G[0:h](A))`; return home by T2 after tasks due by T1: `F[T1:T2](home)`;
altitude/speed: `G[0:H](z >= a)`, `G[0:H](vx <= v) & G[0:H](vx >= -v) & ...`; corridor: `G[0:H](C)`;
authorization before entry: `(~A)U[0:T](B) & F[0:T](A)`; a group phrase ("all no-fly zones") is one atom that
grounding expands to every region of the kind. H is the mission's latest deadline. Durations are converted to
steps with the world's dt before the model sees them, and heights and speeds in feet, knots, km/h or mph, or with
decimals, to whole metres and m/s (rounded down; a height floor is rounded up again once read). A number's unit
types it in decoding: a height or a speed bounds no time, a step count no height or speed.

With a world the model reads a *lifted* instruction: each region mention becomes a placeholder naming the region's
kind ("give NFZ1 a wide berth" -> "give nofly_1 a wide berth", `translator/lifting.py`), and the placeholders of
its answer are mapped back to the regions. Mentions the world lacks stay as written and are refused by grounding.
A group phrase of regions to visit becomes the list of its regions ("all three rescue areas" -> "search_1, search_2
and search_3"; "search areas 2 and 3" names only those two). Part of the training pairs are lifted the same way,
the kind taken from the atom's role (sometimes at random).

The station checks every reading (`translator/station.py`): grounded in the world, free of contradictions, no
region, duration, height or speed the operator named left out, how long a hold lasts read as a hold's length, a
height read the way its words bound it ("below 20 m" is a ceiling), a corridor or geofence the operator says to
keep to never read as an avoidance, a region the operator says to keep out of never read as a visit, and regions
joined with 'and' never read as a choice. A greedy reading that fails a check, or that points at words
naming no region and then contradicts itself, is read again by sampling
({SAMPLES} samples at temperature {SAMPLE_TEMPERATURE}); a reading that at least half of them agree on, and that
keeps every avoidance of the first reading, is taken. Otherwise the instruction is refused with the reason.

## Limitations
{_shortfalls(r, freeform)} Without a world the model must find region names in the text itself; atom choice among
similar names is then its main error. The grammar keeps every output valid.

## Credit
Trained on data derived from UAV-NL2STL (SANIS-HITSZ), licensed CC BY 4.0. This model is released under CC BY 4.0.
"""
    (dest / "README.md").write_text(card)
