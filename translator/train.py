"""`python -m skyspec.translator.train`: the whole pipeline from scratch, as `make train-translator` runs it.

Stages (each resumable from its checkpoint under --out):
  nocot  SFT without reasoning (the ablation's first row, Fig. 4 "SFT")
  cot    cold-start SFT on NL-CoT-STL triplets (Fig. 4 "cold start")
  grpo   GRPO from the cold-start model with the composite reward (Fig. 4 "GRPO")
  ship   evaluate the three on the held-out split, write the ablation table, the CSV, the
         figure, the shipped model and its card (translator/model/)
With --model PATH a pretrained local causal LM is fine-tuned with LoRA instead (GPU advised).
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import torch

from . import authored, corpus, engine
from .encoder import Fusion, attach, fusion_of, shared_encoder
from .evaluate import score
from .grpo import GRPOConfig, train as grpo_train
from .model import SHIPPED, set_threads, tiny_llama_config
from .sft import SFTConfig, train as sft_train
from .vocab import Vocab, build_tokenizer

STAGES = ("nocot", "cot", "grpo", "ship")


def _tokenizer(out: Path, data: dict, base: str | None):
    from transformers import AutoTokenizer
    folder = out / "tokenizer"
    if base:
        return AutoTokenizer.from_pretrained(base)
    if not (folder / "tokenizer.json").exists():
        texts = [e.text for e in data["train"]] + [engine.think_text(e.text, e.formula) for e in data["train"]]
        build_tokenizer(texts).save_pretrained(str(folder))
    return AutoTokenizer.from_pretrained(str(folder))


def _new_model(tok, base: str | None, lora: bool, fusion: bool = True, init: str | None = None):
    model = _decoder(tok, base, lora, init)
    if fusion:
        torch.manual_seed(0)
        attach(model, (Fusion.load(Path(init)) if init else None)
               or Fusion(shared_encoder().dim, model.config.hidden_size))
    return model


def _decoder(tok, base: str | None, lora: bool, init: str | None):
    from transformers import AutoModelForCausalLM, LlamaForCausalLM
    if init is not None:    # warm start: an earlier decoder of ours, fully fine-tuned
        return AutoModelForCausalLM.from_pretrained(init, dtype=torch.float32, use_safetensors=True)
    if base is None:
        torch.manual_seed(0)
        return LlamaForCausalLM(tiny_llama_config(len(tok)))
    model = AutoModelForCausalLM.from_pretrained(base, dtype=torch.float32, use_safetensors=True)
    if len(tok) > model.get_input_embeddings().weight.shape[0]:
        model.resize_token_embeddings(len(tok))
    if lora:
        from peft import LoraConfig, get_peft_model
        cfg = LoraConfig(r=16, lora_alpha=32, lora_dropout=0.05, task_type="CAUSAL_LM",
                         target_modules=["q_proj", "k_proj", "v_proj", "o_proj"], modules_to_save=["embed_tokens", "lm_head"])
        model = get_peft_model(model, cfg)
    return model


class Log:
    """Appends rows to metrics.csv (stage, step, ...) and shows progress: a progress bar on a
    terminal, a line every 10 steps in a background log."""

    FIELDS = ["stage", "step", "loss", "lr", "reward_mean", "kl", "dev_exact_match", "elapsed_s"]

    def __init__(self, path: Path, stage: str, total: int):
        self.path, self.stage, self.total = path, stage, total
        if not path.exists():
            with open(path, "w", newline="") as fh:
                csv.writer(fh).writerow(self.FIELDS)
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc=stage, unit="step", dynamic_ncols=True)

    def __call__(self, row: dict) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh).writerow([self.stage] + [row.get(k, "") for k in self.FIELDS[1:]])
        extra = {k: v for k, v in row.items() if k not in ("step", "lr", "elapsed_s")}
        if self.bar is not None:
            self.bar.n = row["step"]
            self.bar.set_postfix(extra, refresh=True)
            if "dev_exact_match" in row:
                self.bar.write(f"[{self.stage}] {row['step']}/{self.total} {extra}")
        elif row["step"] % 10 == 0 or "dev_exact_match" in row:
            print(f"[{self.stage}] {row['step']}/{self.total} {extra} {row.get('elapsed_s', '')} s", flush=True)


def _save(model, tok, folder: Path, cot: bool) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(str(folder), safe_serialization=True)
    if fusion_of(model) is not None:
        fusion_of(model).save(folder)
    tok.save_pretrained(str(folder))
    marker = folder / "NO_COT"
    if not cot:
        marker.write_text("trained without reasoning traces\n")
    elif marker.exists():
        marker.unlink()


def _load(folder: Path):
    from transformers import AutoModelForCausalLM, AutoTokenizer
    tok = AutoTokenizer.from_pretrained(str(folder))
    model = AutoModelForCausalLM.from_pretrained(str(folder), dtype=torch.float32, use_safetensors=True).eval()
    attach(model, Fusion.load(folder))
    return model, tok


def run_sft(out: Path, data: dict, stage: str, args) -> None:
    final = out / stage / "final"
    if (final / "config.json").exists():
        return
    tok = _tokenizer(out, data, args.model or args.init)
    vocab = Vocab(tok)
    model = _new_model(tok, args.model, lora=args.model is not None, fusion=args.fusion, init=args.init)
    cot = stage == "cot"
    cfg = SFTConfig(steps=args.sft_steps if cot else args.nocot_steps, cot=cot, eval_every=args.eval_every,
                    ckpt_every=args.eval_every, lr=args.lr if args.model is None else 2e-4, batch=args.batch)
    dev = data["dev"][: args.dev_n]
    sft_train(model, vocab, data["train"], cfg, out / stage / "ckpt",
              evaluate=(lambda m: round(score(m, vocab, dev, cot=cot)["exact_match"], 4)) if dev else None,
              log=Log(out / "metrics.csv", "SFT w/o CoT" if stage == "nocot" else "cold start (CoT)", cfg.steps))
    if args.model is not None:
        model = model.merge_and_unload()
    _save(model, tok, final, cot)


def run_grpo(out: Path, data: dict, args) -> None:
    final = out / "grpo" / "final"
    if (final / "config.json").exists():
        return
    model, tok = _load(out / "cot" / "final")
    vocab = Vocab(tok)
    dev = data["dev"][: args.dev_n]
    cfg = GRPOConfig(steps=args.grpo_steps, eval_every=args.grpo_eval_every)
    grpo_train(model, vocab, data["train"], cfg, evaluate=lambda m: round(score(m, vocab, dev)["exact_match"], 4),
               log=Log(out / "metrics.csv", "GRPO", cfg.steps))
    _save(model, tok, final, True)


def run_ship(out: Path, data: dict, args) -> None:
    from .data import load_dataset, splits, write_jsonl
    from .report import write_report
    write_jsonl(splits(load_dataset())["test"], Path(__file__).parent / "data" / "heldout_test.jsonl")
    results = {}
    for stage, cot in (("nocot", False), ("cot", True), ("grpo", True)):
        folder = out / stage / "final"
        if not (folder / "config.json").exists():
            continue
        model, tok = _load(folder)
        results[stage] = score(model, Vocab(tok), data["test"], cot=cot)
        results[stage]["params"] = sum(p.numel() for p in model.parameters())
        print(stage, json.dumps({k: v for k, v in results[stage].items() if k != "per_family"}), flush=True)
    best = "grpo" if "grpo" in results and results["grpo"]["exact_match"] >= results.get("cot", {}).get("exact_match", 0) else "cot"
    dest = Path(args.ship_to)
    if dest.exists():
        for p in dest.iterdir():
            if p.is_file():
                p.unlink()
    shutil.copytree(out / best / "final", dest, dirs_exist_ok=True)
    from .evaluate import station_eval
    here = Path(__file__).parent / "data"
    freeform = station_eval(here / "freeform_test.jsonl", model=str(dest))
    dev = station_eval(here / "freeform_dev.jsonl", model=str(dest))
    dev2 = station_eval(here / "freeform_dev2.jsonl", model=str(dest))
    for name, r in (("freeform test", freeform), ("freeform dev", dev), ("freeform dev2", dev2)):
        print(name, json.dumps({k: v for k, v in r.items() if k != "per_family"}), flush=True)
    write_report(out, dest, results, best, data, args, freeform, dev, dev2)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m skyspec.translator.train", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stage", choices=STAGES + ("all",), default="all")
    ap.add_argument("--out", default="build/translator", help="checkpoints, metrics.csv (resumable)")
    ap.add_argument("--ship-to", default=str(SHIPPED))
    ap.add_argument("--model", help="a local pretrained causal LM to fine-tune with LoRA (default: train a tiny Llama from scratch)")
    ap.add_argument("--init", help="warm-start the decoder from this model folder of ours (e.g. a from-scratch run's)")
    ap.add_argument("--fusion", action=argparse.BooleanOptionalAction, default=True,
                    help="read the instruction through the pretrained encoder too (default; --no-fusion: the decoder alone)")
    ap.add_argument("--sft-steps", type=int, default=3000)
    ap.add_argument("--nocot-steps", type=int, default=1500)
    ap.add_argument("--grpo-steps", type=int, default=40)
    ap.add_argument("--grpo-eval-every", type=int, default=10)
    ap.add_argument("--eval-every", type=int, default=200)
    ap.add_argument("--dev-n", type=int, default=100)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                    help="with 'all', train the no-CoT ablation in a second process (one thread each)")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--n-template", type=int, default=4000)
    ap.add_argument("--n-extended", type=int, default=8000)
    ap.add_argument("--authored", nargs="*", default=[], metavar="SET.jsonl",
                    help="labelled sets by operators' authors to train on too (translator.authored); never a set you measure on")
    ap.add_argument("--authored-repeat", type=int, default=4, help="each authored pair this many times in the mix")
    args = ap.parse_args(argv)
    os.environ.setdefault("TRANSLATOR_THREADS", "1")
    set_threads()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    data = corpus.build(args.n_template, args.n_extended)
    for path in args.authored:
        kept, answerable = authored.pairs(Path(path))
        print(f"{path}: {len(kept)} of {answerable} answerable rows kept as training pairs", flush=True)
        data["train"] += kept * args.authored_repeat
    stages = STAGES if args.stage == "all" else (args.stage,)
    side = None
    if args.stage == "all" and args.jobs > 1 and not (out / "nocot" / "final" / "config.json").exists():
        # The ablation's no-CoT model is independent of the others: train it on the second core.
        _tokenizer(out, data, args.model or args.init)     # one tokenizer for both, written before they start
        given = sys.argv[1:] if argv is None else argv
        side = subprocess.Popen([sys.executable, "-m", "skyspec.translator.train", *given, "--stage", "nocot"])
        stages = tuple(s for s in stages if s != "nocot")
    for s in stages:
        if s == "grpo" and side is not None and side.wait() != 0:
            raise SystemExit("the no-CoT stage failed")
        if s in ("nocot", "cot"):
            run_sft(out, data, s, args)
        elif s == "grpo":
            run_grpo(out, data, args)
        else:
            run_ship(out, data, args)
        print(f"stage {s} done at {time.time() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
