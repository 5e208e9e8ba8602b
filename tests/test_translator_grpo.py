"""GRPO as the paper runs it, on the distribution the samples were drawn from: the log-probability
of a sample is that of its own choices (temperature, grammar mask, forced tokens left out),
checked against the decoder's own incremental forward; a step with no usable group passes; and
on a toy task the expected reward rises."""
import pytest
import torch

from skyspec.missions import stl
from skyspec.translator import grpo
from skyspec.translator.corpus import Example
from skyspec.translator.decoding import TranslationError, decode
from skyspec.translator.incremental import FastLM
from skyspec.translator.model import load, tiny_llama_config
from skyspec.translator.rewards import spans_of, total_reward

TEXT = "reach the blue gate within 30 timesteps and avoid the red mailbox"
FORMULA = stl.parse("F[0:30](blue gate)&G[0:30](~red mailbox)")
TEMP = 3.0


def _tiny(vocab, seed=0):
    from transformers import LlamaForCausalLM
    torch.manual_seed(seed)
    return LlamaForCausalLM(tiny_llama_config(len(vocab), hidden=32, layers=1, heads=2, ffn=64)).eval()


def test_a_sample_log_probability_is_that_of_its_own_choices():
    v = load().vocab
    model = _tiny(v)
    d = decode(model, v, TEXT, temperature=0.7, generator=torch.Generator().manual_seed(3))
    assert 0 < len(d.choices) < len(d.completion_ids)       # some tokens were forced, not chosen
    lp, mask = grpo._logprobs(model, v, [d], 0.7)
    # the same numbers from the incremental NumPy forward, token by token
    lm, want = FastLM(model), []
    logits = lm.feed(d.prompt_ids)
    at = {k: allowed for k, allowed in d.choices}
    for k, tok in enumerate(d.completion_ids):
        if k in at:
            row = torch.log_softmax(logits[list(at[k])] / 0.7, -1)
            want.append(float(row[at[k].index(tok)]))
        logits = lm.feed([tok])
    assert int(mask.sum()) == len(want)
    assert torch.allclose(lp[0, : len(want)], torch.tensor(want), atol=1e-4)


def _expected_reward(model, v, n=16) -> float:
    texts = []
    for i in range(n):
        try:
            d = decode(model, v, TEXT, temperature=TEMP, generator=torch.Generator().manual_seed(100 + i))
            texts.append(v.render(d.completion_ids))
        except TranslationError:
            continue      # a run-away sample is refused and, as in training, scores nothing
    r = total_reward(texts, reference=[stl.to_dataset(FORMULA)] * len(texts),
                     allowed_atoms=[spans_of(TEXT)] * len(texts))
    return sum(r) / len(r)


@pytest.mark.slow
def test_grpo_raises_the_expected_reward_on_a_toy_task():
    # the shipped model sampled hot enough that its readings of one sentence differ in reward
    loaded = load()
    before = _expected_reward(loaded.model, loaded.vocab)
    cfg = grpo.GRPOConfig(steps=8, prompts=1, group=8, lr=1e-3, beta=0.0, inner=4, temperature=TEMP, eval_every=1000)
    grpo.train(loaded.model, loaded.vocab, [Example(TEXT, FORMULA, "toy", "test")], cfg)
    after = _expected_reward(loaded.model, loaded.vocab)
    assert after > before + 0.15, (before, after)


def test_a_step_without_a_usable_group_does_not_crash():
    loaded = load()
    # the shipped model reads this alike every time at a low temperature: no advantage, no update
    w = loaded.model.get_input_embeddings().weight.detach().clone()
    rows = []
    cfg = grpo.GRPOConfig(steps=1, prompts=1, group=2, temperature=0.05, eval_every=1000)
    grpo.train(loaded.model, loaded.vocab, [Example(TEXT, FORMULA, "toy", "test")], cfg, log=rows.append)
    assert len(rows) == 1 and "kl" not in rows[0]
    assert torch.equal(loaded.model.get_input_embeddings().weight, w)
