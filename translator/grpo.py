"""GRPO (Sec. IV-C, Algorithm 1): sample a group per instruction with temperature, score it with
the composite reward, group-relative advantages, clipped ratio against the sampling policy,
KL to the frozen cold-start reference. A small faithful implementation rather than TRL's
GRPOTrainer: sampling must go through the grammar-constrained decoder, which
GRPOTrainer's generation loop does not support."""
from __future__ import annotations

import copy
import random
import time
from dataclasses import dataclass

import torch

from missions import stl

from .corpus import Example
from .decoding import TranslationError, decode
from .rewards import spans_of, total_reward
from .vocab import Vocab


@dataclass
class GRPOConfig:
    steps: int = 40
    prompts: int = 4          # instructions per step
    group: int = 4            # G samples per instruction
    temperature: float = 1.0  # tau
    clip: float = 0.2         # epsilon
    beta: float = 0.04        # KL weight
    inner: int = 2            # policy updates per sampled batch (the ratio departs from 1 after the first)
    lr: float = 3e-5
    eval_every: int = 10
    seed: int = 0


def _logprobs(model, seqs: list[tuple[list[int], list[int]]], pad: int) -> tuple[torch.Tensor, torch.Tensor]:
    n = max(len(p) + len(c) for p, c in seqs)
    ids = torch.full((len(seqs), n), pad, dtype=torch.long)
    mask = torch.zeros((len(seqs), n), dtype=torch.bool)
    att = torch.zeros((len(seqs), n), dtype=torch.long)
    for i, (p, c) in enumerate(seqs):
        ids[i, : len(p) + len(c)] = torch.tensor(p + c)
        mask[i, len(p): len(p) + len(c)] = True
        att[i, : len(p) + len(c)] = 1
    logits = model(input_ids=ids, attention_mask=att).logits[:, :-1].float()
    lp = torch.log_softmax(logits, -1).gather(-1, ids[:, 1:, None])[..., 0]
    return lp, mask[:, 1:]


def train(model, vocab: Vocab, examples: list[Example], cfg: GRPOConfig, evaluate=None, log=None):
    ref = copy.deepcopy(model).eval()
    for p in ref.parameters():
        p.requires_grad_(False)
    opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=cfg.lr)
    rng = random.Random(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    pad = vocab.tok.pad_token_id or 0
    t0 = time.time()
    for step in range(1, cfg.steps + 1):
        model.eval()
        seqs, adv, rewards = [], [], []
        for ex in rng.sample(examples, cfg.prompts):
            outs = []
            for _ in range(cfg.group):
                try:
                    outs.append(decode(model, vocab, ex.text, cot=True, temperature=cfg.temperature, generator=gen))
                except TranslationError:
                    continue  # a run-away sample is refused by the grammar's budget; it yields no completion
            if len(outs) < 2:
                continue
            texts = [vocab.render(o.completion_ids) for o in outs]
            allowed = [spans_of(ex.text)] * len(texts)
            r = torch.tensor(total_reward(texts, reference=[stl.to_dataset(ex.formula)] * len(texts),
                                          allowed_atoms=allowed))
            a = (r - r.mean()) / (r.std() + 1e-4)
            rewards += r.tolist()
            for o, ai in zip(outs, a.tolist()):
                seqs.append((o.prompt_ids, o.completion_ids))
                adv.append(ai)
        A = torch.tensor(adv)[:, None]
        model.train()
        with torch.no_grad():
            old, mask = _logprobs(model, seqs, pad)
            ref_lp, _ = _logprobs(ref, seqs, pad)
        for _ in range(cfg.inner):
            lp, _ = _logprobs(model, seqs, pad)
            ratio = torch.exp(lp - old)
            surr = torch.minimum(ratio * A, torch.clamp(ratio, 1 - cfg.clip, 1 + cfg.clip) * A)
            d = ref_lp - lp
            kl = torch.exp(d) - d - 1            # unbiased, non-negative KL estimator (k3)
            per_tok = (surr - cfg.beta * kl) * mask
            obj = (per_tok.sum(1) / mask.sum(1)).mean()
            opt.zero_grad(set_to_none=True)
            (-obj).backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
        row = {"step": step, "reward_mean": round(sum(rewards) / len(rewards), 4),
               "kl": round(float((kl * mask).sum() / mask.sum()), 5), "elapsed_s": round(time.time() - t0, 1)}
        if evaluate is not None and (step % cfg.eval_every == 0 or step == cfg.steps):
            model.eval()
            row["dev_exact_match"] = evaluate(model)
        if log is not None:
            log(row)
    model.eval()
    return model
