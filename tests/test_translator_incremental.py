"""The decoder's own forward (``incremental.FastLM``) agrees with the Hugging Face forward it
replaces: same logits for tokens fed in chunks, after the cache is cut back, for Llama and for
Qwen2 with biases and grouped KV heads; and the same translations from the shipped model."""
import pytest
import torch

from skyspec.translator import decoding
from skyspec.translator.incremental import HFLM, FastLM, open_lm
from skyspec.translator.model import load


def _llama():
    from transformers import LlamaConfig, LlamaForCausalLM
    torch.manual_seed(0)
    return LlamaForCausalLM(LlamaConfig(vocab_size=300, hidden_size=64, intermediate_size=96, num_hidden_layers=2,
                                        num_attention_heads=4, num_key_value_heads=4, max_position_embeddings=512,
                                        rope_theta=500.0)).eval()


def _qwen2():
    from transformers import Qwen2Config, Qwen2ForCausalLM
    torch.manual_seed(1)
    m = Qwen2ForCausalLM(Qwen2Config(vocab_size=300, hidden_size=64, intermediate_size=96, num_hidden_layers=2,
                                     num_attention_heads=4, num_key_value_heads=2, max_position_embeddings=512,
                                     tie_word_embeddings=False)).eval()
    with torch.no_grad():   # random biases and norm weights, so folding them is really checked
        for name, p in m.named_parameters():
            if name.endswith("bias") or "norm" in name:
                p.add_(torch.randn_like(p) * 0.3)
    return m


def _reference(model, ids: list[int]) -> torch.Tensor:
    with torch.inference_mode():
        return model(input_ids=torch.tensor([ids])).logits[0, -1].float()


@pytest.mark.parametrize("make", [_llama, _qwen2, lambda: load().model], ids=["llama", "qwen2", "shipped"])
def test_fast_forward_matches_the_model(make):
    model = make()
    assert FastLM.supports(model)
    lm = open_lm(model)
    assert isinstance(lm, FastLM)
    g = torch.Generator().manual_seed(2)
    ids = torch.randint(3, 300, (150,), generator=g).tolist()
    fed = []
    for chunk in (ids[:9], ids[9:10], ids[10:13], ids[13:14], ids[14:150]):   # the last one grows the cache
        got = lm.feed(chunk)
        fed += chunk
        assert torch.allclose(got, _reference(model, fed), atol=1e-4), len(fed)
    lm.truncate(11)
    got = lm.feed([5, 6, 7])
    assert torch.allclose(got, _reference(model, ids[:11] + [5, 6, 7]), atol=1e-4)
    assert lm.length == 14


def test_lora_wrapped_models_use_their_own_forward():
    from peft import LoraConfig, get_peft_model
    model = get_peft_model(_llama(), LoraConfig(r=2, target_modules=["q_proj", "v_proj"], task_type="CAUSAL_LM"))
    assert not FastLM.supports(model)
    assert isinstance(open_lm(model), HFLM)
    lm = open_lm(model)
    lm.feed([5, 6, 7, 8])
    lm.truncate(2)
    assert torch.allclose(lm.feed([9]), _reference(model, [5, 6, 9]), atol=1e-5)


def test_shipped_model_translates_the_same_through_either_forward():
    loaded = load()
    for s in ("Visit R_s1, R_s2 and R_s3 within 60 steps, then return to home by 90 steps, staying above 10 m.",
              "Loiter over the tower for 10 timesteps within 80 timesteps and avoid the pond.",
              "First go to the dock, then to the pier, within 120 steps."):
        fast = decoding.decode(loaded.model, loaded.vocab, s, fast=True)
        slow = decoding.decode(loaded.model, loaded.vocab, s, fast=False)
        assert fast.completion_ids == slow.completion_ids, s
        assert fast.forward_calls == slow.forward_calls
