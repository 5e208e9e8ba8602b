"""GRPO (Sec. IV-C, Algorithm 1): sample a group per instruction with temperature, score it with
the composite reward, group-relative advantages, clipped ratio against the sampling policy,
KL to the frozen cold-start reference. A small faithful implementation rather than TRL's
GRPOTrainer: sampling must go through the grammar-constrained decoder, which
GRPOTrainer's generation loop does not support, and the ratio must be taken on the
distribution the samples were drawn from (temperature and grammar mask applied, forced tokens
left out), which a plain forward's log-softmax is not."""
from __future__ import annotations

import copy
import random
import time
from dataclasses import dataclass

import torch

from skyspec.missions import stl

from .corpus import Example
from .decoding import Decoded, TranslationError, decode
from .encoder import fused_forward, fusion_of, prompt_states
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


def _logprobs(model, vocab: Vocab, samples: list[Decoded], temperature: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Log-probabilities of each sample's own choices under the distribution it was drawn from:
    the logits at temperature ``temperature``, restricted to the ids the grammar allowed at that
    point; tokens the grammar forced are no choice and carry no probability. Returns
    (samples x choices, mask of real entries)."""
    pad = vocab.tok.pad_token_id or 0
    n = max(len(d.prompt_ids) + len(d.completion_ids) for d in samples)
    ids = torch.full((len(samples), n), pad, dtype=torch.long)
    att = torch.zeros((len(samples), n), dtype=torch.long)
    for i, d in enumerate(samples):
        seq = d.prompt_ids + d.completion_ids
        ids[i, : len(seq)] = torch.tensor(seq)
        att[i, : len(seq)] = 1
    states = None
    if fusion_of(model) is not None:
        states = torch.zeros((len(samples), n, fusion_of(model).enc_dim))
        for i, (d, st) in enumerate(zip(samples, prompt_states(vocab, [d.text for d in samples]))):
            states[i, : len(d.prompt_ids)] = torch.from_numpy(st)
    logits = fused_forward(model, ids, att, states).logits.float() / temperature
    width = max(len(d.choices) for d in samples)
    lp = torch.zeros((len(samples), max(width, 1)))
    mask = torch.zeros((len(samples), max(width, 1)), dtype=torch.bool)
    for i, d in enumerate(samples):
        for j, (k, allowed) in enumerate(d.choices):
            row = torch.log_softmax(logits[i, len(d.prompt_ids) + k - 1, list(allowed)], -1)
            lp[i, j] = row[allowed.index(d.completion_ids[k])]
            mask[i, j] = True
    return lp, mask


def train(model, vocab: Vocab, examples: list[Example], cfg: GRPOConfig, evaluate=None, log=None):
    ref = copy.deepcopy(model).eval()
    for p in ref.parameters():
        p.requires_grad_(False)
    params = [p for p in model.parameters() if p.requires_grad]
    if fusion_of(model) is not None:
        params += list(fusion_of(model).parameters())
    opt = torch.optim.AdamW(params, lr=cfg.lr)
    rng = random.Random(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    t0 = time.time()
    for step in range(1, cfg.steps + 1):
        model.eval()
        samples, adv, rewards = [], [], []
        for ex in rng.sample(examples, cfg.prompts):
            outs = []
            for _ in range(cfg.group):
                try:
                    outs.append(decode(model, vocab, ex.text, cot=True, temperature=cfg.temperature, generator=gen))
                except TranslationError:
                    continue  # a run-away sample is refused by the grammar's budget; it yields no completion
            outs = [o for o in outs if o.choices]
            if len(outs) < 2:
                continue
            texts = [vocab.render(o.completion_ids) for o in outs]
            allowed = [spans_of(ex.text)] * len(texts)
            r = torch.tensor(total_reward(texts, reference=[stl.to_dataset(ex.formula)] * len(texts),
                                          allowed_atoms=allowed))
            rewards += r.tolist()
            if float(r.std()) < 1e-6:
                continue  # every sample scored alike: no advantage to learn from
            a = (r - r.mean()) / (r.std() + 1e-4)
            for o, ai in zip(outs, a.tolist()):
                samples.append(o)
                adv.append(ai)
        row = {"step": step, "reward_mean": round(sum(rewards) / len(rewards), 4) if rewards else "",
               "elapsed_s": round(time.time() - t0, 1)}
        if samples:
            _update(model, ref, vocab, samples, torch.tensor(adv)[:, None], cfg, opt, params, row)
        if evaluate is not None and (step % cfg.eval_every == 0 or step == cfg.steps):
            model.eval()
            row["dev_exact_match"] = evaluate(model)
        if log is not None:
            log(row)
    model.eval()
    return model


def _update(model, ref, vocab, samples, A, cfg: GRPOConfig, opt, params, row: dict) -> None:
    """``cfg.inner`` clipped policy-gradient steps on one sampled batch, with the k3 KL to ``ref``."""
    fusion = fusion_of(model)
    model.train()
    with torch.no_grad():
        old, mask = _logprobs(model, vocab, samples, cfg.temperature)
        ref_lp, _ = _logprobs(ref, vocab, samples, cfg.temperature)
    for _ in range(cfg.inner):
        if fusion is not None:
            fusion.train()
        lp, _ = _logprobs(model, vocab, samples, cfg.temperature)
        ratio = torch.exp(lp - old)
        surr = torch.minimum(ratio * A, torch.clamp(ratio, 1 - cfg.clip, 1 + cfg.clip) * A)
        d = ref_lp - lp
        kl = torch.exp(d) - d - 1            # unbiased, non-negative KL estimator (k3)
        per_tok = (surr - cfg.beta * kl) * mask
        obj = (per_tok.sum(1) / mask.sum(1).clamp(min=1)).mean()
        opt.zero_grad(set_to_none=True)
        (-obj).backward()
        torch.nn.utils.clip_grad_norm_(params, 1.0)
        opt.step()
    if fusion is not None:
        fusion.eval()
    row["kl"] = round(float((kl.detach() * mask).sum() / mask.sum().clamp(min=1)), 5)
