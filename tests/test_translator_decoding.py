"""Grammar-constrained decoding keeps every output valid, even from untrained models, and any
local Hugging Face causal LM (here a tiny random Qwen2 with a foreign tokenizer) plugs in."""
import re

import pytest
import torch

from skyspec.missions import stl
from skyspec.translator import data, decoding, engine
from skyspec.translator.model import generate, load
from skyspec.translator.vocab import END_THINK, STRUCTURAL, Vocab, build_tokenizer

SENTENCES = [
    "The UAV must avoid the zorblax pylon and reach the quide mast within 45 timesteps.",
    "Visit R_s1, R_s2 and R_s3 within 60 steps, then return to home by 90 steps, staying above 10 m.",
    "Loiter over the Kestrel-7 helipad for 10 steps within 80 steps and keep the speed under 4 m/s.",
    "first go to area 2, then to checkpoint B, and finally to the dock within 120 steps",
]


@pytest.fixture(scope="module")
def tok():
    texts = [p.sentence for p in data.load_dataset()[:300]] + SENTENCES
    return build_tokenizer(texts, vocab_size=500)


def _tiny_llama(vocab_size: int):
    from transformers import LlamaConfig, LlamaForCausalLM
    torch.manual_seed(0)
    cfg = LlamaConfig(vocab_size=vocab_size, hidden_size=32, intermediate_size=64, num_hidden_layers=2,
                      num_attention_heads=2, num_key_value_heads=2, max_position_embeddings=1024)
    return LlamaForCausalLM(cfg).eval()


def _check_valid(d: decoding.Decoded, sentence: str) -> None:
    text = stl.to_dataset(d.formula)
    assert stl.canonical(stl.parse(text)) == stl.canonical(d.formula)   # the parser accepts it, same tree
    words = " ".join(re.findall(r"[\w\-'./#]+", sentence))
    for a in stl.atoms(d.formula):
        assert a in words, a                                             # atoms are copied spans
    nums = set(engine.numbers_in(sentence))
    allowed = {0} | nums | {a - b for a in nums for b in nums}
    for _, node in stl.walk(d.formula):
        if isinstance(node, stl.Temporal):
            assert node.a in allowed and node.b in allowed and node.a <= node.b


@pytest.mark.parametrize("seed", range(4))
def test_random_model_samples_are_always_valid(tok, seed):
    v = Vocab(tok)
    model = _tiny_llama(len(tok))
    g = torch.Generator().manual_seed(seed)
    valid = 0
    for s in SENTENCES:
        try:
            d = decoding.decode(model, v, s, cot=seed % 2 == 0, temperature=1.5, generator=g, max_think=16)
        except decoding.TranslationError:
            continue   # an explicit refusal (grammar budget), never an invalid string
        _check_valid(d, s)
        valid += 1
    assert valid >= 1


def test_a_numbers_unit_types_what_it_may_bound(tok):
    """Sampled hot from an untrained model, a speed limit only takes the speed, a ceiling only the
    height, and no deadline is a height or a speed; the speed limit keeps its sign."""
    s = "Stay below 50 m and keep the speed under 4 m/s; visit R_s1 within 60 steps and R_s2 within 90 steps."
    v = Vocab(tok)
    model = _tiny_llama(len(tok))
    g = torch.Generator().manual_seed(7)
    seen = set()
    for _ in range(30):
        try:
            d = decoding.decode(model, v, s, cot=False, temperature=1.5, generator=g)
        except decoding.TranslationError:
            continue
        for _, node in stl.walk(d.formula):
            if isinstance(node, stl.Linear):
                (var, _), = node.terms
                seen.add(var)
                if var == "z":
                    assert node.rhs == 50, stl.to_dataset(node)
                elif var.startswith("v"):
                    assert node.rhs == (4 if node.op == "<=" else -4), stl.to_dataset(node)
            if isinstance(node, stl.Temporal):
                assert {node.a, node.b} <= {0, 60, 90, 30}, stl.to_dataset(node)
    assert "z" in seen and seen & {"vx", "vy", "vz"}


def _foreign_tokenizer(tmp_path):
    """A byte-level BPE that knows nothing of skyspec's grammar tokens (like any pretrained tokenizer)."""
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast
    t = Tokenizer(models.BPE())
    t.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    t.decoder = decoders.ByteLevel()
    t.train_from_iterator([p.sentence for p in data.load_dataset()[:200]],
                          trainers.BpeTrainer(vocab_size=400, special_tokens=["<|endoftext|>"],
                                              initial_alphabet=pre_tokenizers.ByteLevel.alphabet()))
    return PreTrainedTokenizerFast(tokenizer_object=t, eos_token="<|endoftext|>", pad_token="<|endoftext|>")


@pytest.fixture(scope="module")
def qwen_dir(tmp_path_factory):
    from transformers import Qwen2Config, Qwen2ForCausalLM
    d = tmp_path_factory.mktemp("tiny-qwen2")
    tk = _foreign_tokenizer(d)
    torch.manual_seed(1)
    cfg = Qwen2Config(vocab_size=len(tk), hidden_size=32, intermediate_size=64, num_hidden_layers=2,
                      num_attention_heads=2, num_key_value_heads=1, max_position_embeddings=1024)
    Qwen2ForCausalLM(cfg).save_pretrained(str(d))
    tk.save_pretrained(str(d))
    return d


def test_any_local_causal_lm_loads_and_decodes_valid_stl(qwen_dir):
    loaded = load(qwen_dir)
    assert type(loaded.model).__name__ == "Qwen2ForCausalLM"
    v = loaded.vocab
    assert all(v.tok.convert_tokens_to_ids(s) is not None for s in STRUCTURAL)       # grammar tokens added
    assert loaded.model.get_input_embeddings().weight.shape[0] >= len(v.tok)          # and embeddings resized
    g = torch.Generator().manual_seed(0)
    ok = 0
    for s in SENTENCES:
        try:
            _check_valid(decoding.decode(loaded.model, v, s, temperature=1.0, generator=g, max_think=12), s)
            ok += 1
        except decoding.TranslationError:
            pass
    assert ok >= 1
    assert isinstance(generate(loaded, "Reach the tower within 10 steps", max_new_tokens=5), str)


def test_lora_adapter_path(qwen_dir, tmp_path):
    from peft import LoraConfig, get_peft_model
    base = load(qwen_dir)
    peft_model = get_peft_model(base.model, LoraConfig(r=2, target_modules=["q_proj", "v_proj"], task_type="CAUSAL_LM"))
    peft_model.save_pretrained(str(tmp_path / "adapter"))
    loaded = load(qwen_dir, adapter=tmp_path / "adapter")
    assert type(loaded.model).__name__ == "PeftModelForCausalLM"
    g = torch.Generator().manual_seed(0)
    ok = 0
    for s in SENTENCES:
        try:
            _check_valid(decoding.decode(loaded.model, loaded.vocab, s, cot=False, temperature=1.0, generator=g), s)
            ok += 1
        except decoding.TranslationError:
            pass
    assert ok >= 1


def test_lora_sft_on_a_local_pretrained_model(qwen_dir, tmp_path):
    from skyspec.translator.train import main
    out = tmp_path / "run"
    assert main(["--model", str(qwen_dir), "--stage", "cot", "--sft-steps", "2", "--eval-every", "2", "--dev-n", "0",
                 "--batch", "2", "--n-template", "10", "--n-extended", "10", "--out", str(out)]) == 0
    final = out / "cot" / "final"
    assert (final / "model.safetensors").exists()
    loaded = load(final)
    assert type(loaded.model).__name__ == "Qwen2ForCausalLM"
    rows = (out / "metrics.csv").read_text().splitlines()
    assert rows[0].startswith("stage,step,loss") and len(rows) == 3


def test_trace_numbers_come_from_the_sentence():
    loaded = load()
    v = loaded.vocab
    text = "Loiter over target_1 for 45 steps within 300 steps."
    ids = sorted(set(v.prompt(text)[1]) | v.trace_ids)
    nums = decoding._TraceNumbers(v, ids, text)
    base = torch.zeros(loaded.model.get_output_embeddings().weight.shape[0], dtype=torch.bool)
    base[ids + [v.id[END_THINK]]] = True

    def allowed(trace):
        m = nums.mask(base, trace)
        return {ch for ch, i in v.digit.items() if m[i]}, bool(m[v.id[END_THINK]])

    assert allowed("hold target_1 for 4") == ({"5"}, False)        # 45 must be finished, nothing else
    assert "7" not in allowed("hold target_1 for ")[0]               # 7 is no number of this sentence
    assert allowed("hold target_1 for 45")[1]                        # complete: the trace may go on or end
    assert allowed("start 300 - 45 = 255 ; reach target_")[0] == set(v.digit)   # digits of a name are free
    nums.add(1234)
    assert "2" in allowed("then 1")[0]
