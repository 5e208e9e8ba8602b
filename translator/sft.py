"""Supervised fine-tuning: full fine-tuning of a small model trained from scratch, or LoRA
(peft) on a pretrained local model. Loss on the completion only; checkpoints and resume."""
from __future__ import annotations

import json
import math
import random
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from .corpus import Example
from .encoder import FUSION_WEIGHTS, fused_forward, fusion_of, prompt_states
from .engine import NotCopyable, target_ids
from .vocab import Vocab


@dataclass
class SFTConfig:
    steps: int = 1500
    batch: int = 32
    lr: float = 2e-3
    warmup: int = 80
    weight_decay: float = 0.01
    cot: bool = True
    eval_every: int = 150
    ckpt_every: int = 150
    seed: int = 0
    word_drop: float = 0.15   # with a fusion: share of non-copied sentence tokens read only through the encoder


def encode_all(vocab: Vocab, examples: list[Example], cot: bool, with_states: bool = False) -> list[tuple]:
    """(prompt ids, completion ids[, encoder states aligned to the prompt, float16]) per example."""
    out, texts = [], []
    for e in examples:
        try:
            out.append(target_ids(vocab, e.text, e.formula, cot))
            texts.append(e.text)
        except NotCopyable:
            continue
    if not with_states:
        return out
    states: list[np.ndarray] = []
    for i in range(0, len(texts), 64):       # the frozen encoder reads each sentence once
        states += [s.astype(np.float16) for s in prompt_states(vocab, texts[i:i + 64])]
    return [(p, c, s) for (p, c), s in zip(out, states)]


def collate(batch: list[tuple], pad: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """ids, labels (completion only), attention mask, and the encoder states (None without)."""
    n = max(len(b[0]) + len(b[1]) for b in batch)
    ids = torch.full((len(batch), n), pad, dtype=torch.long)
    labels = torch.full((len(batch), n), -100, dtype=torch.long)
    att = torch.zeros((len(batch), n), dtype=torch.long)
    states = torch.zeros((len(batch), n, batch[0][2].shape[1])) if len(batch[0]) > 2 else None
    for i, (p, c, *s) in enumerate(batch):
        seq = p + c
        ids[i, : len(seq)] = torch.tensor(seq)
        labels[i, len(p): len(seq)] = torch.tensor(c)
        att[i, : len(seq)] = 1
        if s:
            states[i, : len(p)] = torch.from_numpy(s[0].astype(np.float32))
    return ids, labels, att, states


def dropped(batch: list[tuple], n: int, share: float, rng: random.Random) -> torch.Tensor:
    """Prompt tokens whose own embedding is blanked: sentence tokens the completion does not copy."""
    drop = torch.zeros((len(batch), n), dtype=torch.bool)
    for i, (p, c, *_) in enumerate(batch):
        copied = set(c)
        for j in range(1, len(p) - 1):
            if p[j] not in copied and rng.random() < share:
                drop[i, j] = True
    return drop


def lr_at(step: int, cfg: SFTConfig) -> float:
    if step < cfg.warmup:
        return cfg.lr * (step + 1) / cfg.warmup
    t = (step - cfg.warmup) / max(1, cfg.steps - cfg.warmup)
    return cfg.lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * min(1.0, t))))


def train(model, vocab: Vocab, examples: list[Example], cfg: SFTConfig, ckpt: Path, evaluate=None, log=None):
    """Train in place; ``evaluate(model) -> float`` is called every ``eval_every`` steps."""
    fusion = fusion_of(model)
    data = encode_all(vocab, examples, cfg.cot, with_states=fusion is not None)
    rng = random.Random(cfg.seed)
    params = [p for p in model.parameters() if p.requires_grad]
    if fusion is not None:
        fusion.train()
        params += [p for p in fusion.parameters() if p.requires_grad]
    opt = torch.optim.AdamW(params, lr=cfg.lr, weight_decay=cfg.weight_decay, betas=(0.9, 0.98))
    step = _resume(model, opt, ckpt)
    pad = vocab.tok.pad_token_id if vocab.tok.pad_token_id is not None else 0
    t0 = time.time()
    # Batches of similar length waste less compute on padding.
    order: list[int] = []
    model.train()
    while step < cfg.steps:
        if not order:
            idx = list(range(len(data)))
            rng.shuffle(idx)
            chunks = [sorted(idx[i:i + cfg.batch * 20], key=lambda j: len(data[j][0]) + len(data[j][1]))
                      for i in range(0, len(idx), cfg.batch * 20)]
            batches = [c[i:i + cfg.batch] for c in chunks for i in range(0, len(c), cfg.batch)]
            rng.shuffle(batches)
            order = [j for b in batches for j in b]
        batch = [data[j] for j in order[: cfg.batch]]
        order = order[cfg.batch:]
        ids, labels, att, states = collate(batch, pad)
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg)
        drop = dropped(batch, ids.shape[1], cfg.word_drop, rng) if states is not None else None
        loss = fused_forward(model, ids, att, states, labels, drop).loss
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, 1.0)
        opt.step()
        step += 1
        row = {"step": step, "loss": round(float(loss.detach()), 4), "lr": lr_at(step - 1, cfg), "elapsed_s": round(time.time() - t0, 1)}
        if evaluate is not None and (step % cfg.eval_every == 0 or step == cfg.steps):
            model.eval()
            if fusion is not None:
                fusion.eval()
            row["dev_exact_match"] = evaluate(model)
            model.train()
            if fusion is not None:
                fusion.train()
        if log is not None:
            log(row)
        if step % cfg.ckpt_every == 0 or step == cfg.steps:
            _save_ckpt(model, opt, step, ckpt)
    model.eval()
    if fusion is not None:
        fusion.eval()
    return model


def _save_ckpt(model, opt, step: int, ckpt: Path) -> None:
    ckpt.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(str(ckpt / "model"), safe_serialization=True)
    if fusion_of(model) is not None:
        fusion_of(model).save(ckpt / "model")
    torch.save(opt.state_dict(), ckpt / "optimizer.pt")
    (ckpt / "state.json").write_text(json.dumps({"step": step}))


def _resume(model, opt, ckpt: Path) -> int:
    state = ckpt / "state.json"
    if not state.exists():
        return 0
    from safetensors.torch import load_file
    weights = load_file(str(ckpt / "model" / "model.safetensors"))
    model.load_state_dict(weights, strict=False)
    if fusion_of(model) is not None:
        fusion_of(model).load_state_dict(load_file(str(ckpt / "model" / FUSION_WEIGHTS)))
    opt.load_state_dict(torch.load(ckpt / "optimizer.pt", weights_only=True))  # tensors only, no code
    return int(json.loads(state.read_text())["step"])
