"""Loading and saving translator models (Hugging Face format, safetensors only)."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import torch

from skyspec.missions.errors import InputError

from .encoder import Fusion, attach
from .vocab import Vocab

SHIPPED = Path(__file__).resolve().parent / "model"


def set_threads() -> None:
    """The CPU is shared: torch uses TRANSLATOR_THREADS threads (default 1)."""
    n = int(os.environ.get("TRANSLATOR_THREADS", "1"))
    if torch.get_num_threads() != n:
        torch.set_num_threads(n)


def tiny_llama_config(vocab_size: int, hidden: int = 128, layers: int = 4, heads: int = 4, ffn: int = 384,
                      max_len: int = 640):
    from transformers import LlamaConfig
    return LlamaConfig(vocab_size=vocab_size, hidden_size=hidden, intermediate_size=ffn, num_hidden_layers=layers,
                       num_attention_heads=heads, num_key_value_heads=heads, max_position_embeddings=max_len,
                       rms_norm_eps=1e-5, tie_word_embeddings=True, bos_token_id=1, eos_token_id=2,
                       pad_token_id=0, rope_theta=10000.0)


@dataclass
class Loaded:
    model: object
    vocab: Vocab
    path: str
    cot: bool           # trained to reason before answering


def load(path: str | Path | None = None, adapter: str | Path | None = None) -> Loaded:
    """Load a local causal LM directory (default: the shipped model), optionally with a LoRA adapter."""
    from transformers import AutoModelForCausalLM, AutoTokenizer

    set_threads()
    p = Path(path) if path else SHIPPED
    if not (p / "config.json").exists():
        raise InputError(f"no Hugging Face model at {p}", where=str(p),
                         expected="a directory with config.json, model.safetensors and tokenizer files")
    tok = AutoTokenizer.from_pretrained(str(p))
    model = AutoModelForCausalLM.from_pretrained(str(p), dtype=torch.float32, use_safetensors=True)
    vocab = Vocab(tok)
    if len(tok) > model.get_input_embeddings().weight.shape[0]:
        model.resize_token_embeddings(len(tok))
    if adapter:
        from peft import PeftModel
        if not Path(adapter).exists():
            raise InputError(f"no adapter at {adapter}", where=str(adapter), expected="a peft LoRA adapter directory")
        model = PeftModel.from_pretrained(model, str(adapter))
    model.eval()
    attach(model, Fusion.load(p))
    cot = (p / "NO_COT").exists() is False
    return Loaded(model, vocab, str(p), cot)


def generate(loaded: Loaded, prompt: str, max_new_tokens: int = 64, temperature: float = 0.0) -> str:
    """Plain continuation of ``prompt`` (the chat interface other rooms use, e.g. the repair advisor)."""
    tok = loaded.vocab.tok
    ids = tok(prompt, return_tensors="pt")["input_ids"]
    if tok.bos_token_id is not None and (ids.shape[1] == 0 or ids[0, 0] != tok.bos_token_id):
        ids = torch.cat([torch.tensor([[tok.bos_token_id]]), ids], dim=1)
    with torch.inference_mode():
        out = loaded.model.generate(ids, max_new_tokens=max_new_tokens, do_sample=temperature > 0,
                                    temperature=temperature if temperature > 0 else None,
                                    pad_token_id=tok.pad_token_id if tok.pad_token_id is not None else tok.eos_token_id)
    return loaded.vocab.render(out[0, ids.shape[1]:].tolist())
