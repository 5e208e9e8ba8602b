"""Token-by-token forward passes with a key/value cache, for grammar-constrained decoding.

Decoding calls the model once per chosen token with one or a few new tokens. For the
embedded 1M-parameter model the arithmetic of such a call is a few microseconds; the
Hugging Face module stack around it costs milliseconds (hooks, output classes, cache
objects, rotary tables recomputed per call). ``open_lm`` therefore runs Llama-style decoders
(Llama, Qwen2: pre-norm, rotary, SwiGLU, optional q/k/v biases, grouped KV heads) in NumPy
on their own weights, and any other model (or a LoRA-wrapped one) through its Hugging Face
forward. Both keep the same interface: feed tokens, get the last position's logits, and cut
the cache back to an earlier length (to decode an answer again after the trace).
"""
from __future__ import annotations

import inspect

import numpy as np
import torch

FAST_TYPES = ("llama", "qwen2")


def _cache_kw(model) -> str:
    """transformers 5 renamed the forward argument ``past_key_values`` to ``cache``."""
    base = getattr(model, "get_base_model", lambda: model)()
    return "cache" if "cache" in inspect.signature(base.forward).parameters else "past_key_values"


class HFLM:
    """Any causal LM through its own forward and cache object (the reference implementation)."""

    def __init__(self, model):
        self.model = model
        self.kw = _cache_kw(model)
        self.cache = None
        self.length = 0

    def feed(self, ids: list[int], extra: np.ndarray | None = None) -> torch.Tensor:
        with torch.inference_mode():
            if extra is None:
                inputs = {"input_ids": torch.tensor([ids])}
            else:
                emb = self.model.get_input_embeddings()(torch.tensor([ids]))
                inputs = {"inputs_embeds": emb + torch.from_numpy(extra)[None].to(emb.dtype)}
            res = self.model(**inputs, use_cache=True, **{self.kw: self.cache})
        self.cache = res.past_key_values
        self.length += len(ids)
        return res.logits[0, -1].float()

    def truncate(self, length: int) -> None:
        if length < self.length:
            self.cache.crop(length - self.length)   # a negative count removes that many tokens
            self.length = length


def _np(t: torch.Tensor | None) -> np.ndarray | None:
    return None if t is None else t.detach().float().numpy()


def _rotated(w: np.ndarray, heads: int, hd: int) -> np.ndarray:
    """Rows (output features) rearranged per head as ``rotate_half`` does: (x1, x2) -> (-x2, x1)."""
    w = w.reshape(heads, 2, hd // 2, *w.shape[1:])
    return np.concatenate([-w[:, 1:], w[:, :1]], axis=1).reshape(heads * hd, *w.shape[3:])


class _Layer:
    """One decoder layer's weights, transposed for ``x @ W`` with the norms folded in and the
    rotary half-rotation precomputed as extra output columns."""

    def __init__(self, layer, nh: int, nkv: int, hd: int):
        att, mlp = layer.self_attn, layer.mlp
        n1, n2 = _np(layer.input_layernorm.weight), _np(layer.post_attention_layernorm.weight)
        wq, wk, wv = _np(att.q_proj.weight), _np(att.k_proj.weight), _np(att.v_proj.weight)
        rows = [wq, wk, wv, _rotated(wq, nh, hd), _rotated(wk, nkv, hd)]
        self.wqkv = np.ascontiguousarray((np.concatenate(rows) * n1).T)
        self.bqkv = None
        if att.q_proj.bias is not None:
            bq, bk, bv = _np(att.q_proj.bias), _np(att.k_proj.bias), _np(att.v_proj.bias)
            self.bqkv = np.concatenate([bq, bk, bv, _rotated(bq, nh, hd), _rotated(bk, nkv, hd)])
        self.wo, self.bo = np.ascontiguousarray(_np(att.o_proj.weight).T), _np(att.o_proj.bias)
        self.wgu = np.ascontiguousarray((np.concatenate([_np(mlp.gate_proj.weight), _np(mlp.up_proj.weight)]) * n2).T)
        self.wd = np.ascontiguousarray(_np(mlp.down_proj.weight).T)
        self.qk = (nh + nkv) * hd          # columns: q k | v | rot(q) rot(k)
        self.v_end = self.qk + nkv * hd
        self.ffn = self.wd.shape[0]
        self.k = self.v = np.empty((nkv, 0, hd), np.float32)

    def grow(self, cap: int, n: int) -> None:
        for name in ("k", "v"):
            old = getattr(self, name)
            new = np.empty((old.shape[0], cap, old.shape[2]), np.float32)
            new[:, :n] = old[:, :n]
            setattr(self, name, new)


class FastLM:
    """A Llama-style decoder run in NumPy on the model's current weights. Matches the Hugging
    Face forward to float32 rounding (tested); at this size a NumPy call costs a fraction of a
    torch call's dispatch, and the decoder makes about 70 calls per instruction."""

    def __init__(self, model):
        cfg = model.config
        base = model.model
        self.nh, self.nkv = cfg.num_attention_heads, cfg.num_key_value_heads
        self.group = self.nh // self.nkv
        self.hd = getattr(cfg, "head_dim", None) or cfg.hidden_size // self.nh
        self.eps = cfg.rms_norm_eps
        rope = getattr(cfg, "rope_parameters", None) or {"rope_theta": getattr(cfg, "rope_theta", 10000.0)}
        self.inv_freq = 1.0 / (rope["rope_theta"] ** (np.arange(0, self.hd, 2, dtype=np.float32) / self.hd))
        self.emb = _np(base.embed_tokens.weight)
        self.head = np.ascontiguousarray((_np(model.get_output_embeddings().weight) * _np(base.norm.weight)).T)
        self.layers = [_Layer(layer, self.nh, self.nkv, self.hd) for layer in base.layers]
        self.scale = float(self.hd) ** -0.5   # a Python float keeps the arithmetic in float32
        self.length = self.cap = 0

    @staticmethod
    def supports(model) -> bool:
        cfg = getattr(model, "config", None)
        layers = getattr(getattr(model, "model", None), "layers", None)
        if cfg is None or getattr(cfg, "model_type", None) not in FAST_TYPES or layers is None:
            return False
        rope = getattr(cfg, "rope_parameters", None) or getattr(cfg, "rope_scaling", None) or {}
        # plain Linear layers only: a LoRA-wrapped projection must go through its own forward
        linear = all(type(m) is torch.nn.Linear for layer in layers
                     for m in (*layer.self_attn.children(), *layer.mlp.children()) if hasattr(m, "weight"))
        layer = layers[0]
        return (linear and rope.get("rope_type", rope.get("type", "default")) == "default"
                and cfg.hidden_act == "silu" and not getattr(cfg, "use_sliding_window", False)
                and not getattr(cfg, "mlp_bias", False) and not hasattr(layer.self_attn, "q_norm"))

    def _grow(self, n: int) -> None:
        cap = max(2 * self.cap, n, 128)
        freqs = np.outer(np.arange(cap, dtype=np.float32), self.inv_freq)
        emb = np.concatenate([freqs, freqs], axis=-1)
        heads = self.nh + self.nkv
        self.cos, self.sin = np.tile(np.cos(emb), heads), np.tile(np.sin(emb), heads)   # per q/k column
        for L in self.layers:
            L.grow(cap, self.length)
        self.cap = cap

    def _rms(self, x: np.ndarray) -> np.ndarray:
        return x / np.sqrt((x * x).mean(-1, keepdims=True) + self.eps)

    def feed(self, ids: list[int], extra: np.ndarray | None = None) -> torch.Tensor:
        """``extra``: (len(ids) x hidden) added to the token embeddings (the encoder's fusion)."""
        p, t = self.length, len(ids)
        if p + t > self.cap:
            self._grow(p + t)
        n, nkv, hd, g = p + t, self.nkv, self.hd, self.group
        cos, sin = self.cos[p:n], self.sin[p:n]
        x = self.emb[ids] if extra is None else self.emb[ids] + extra
        for L in self.layers:
            y = self._rms(x) @ L.wqkv
            if L.bqkv is not None:
                y += L.bqkv
            qk = y[:, :L.qk] * cos + y[:, L.v_end:] * sin
            q = qk[:, :self.nh * hd].reshape(t, nkv, g, hd).transpose(1, 2, 0, 3).reshape(nkv, g * t, hd)
            L.k[:, p:n] = qk[:, self.nh * hd:].reshape(t, nkv, hd).transpose(1, 0, 2)
            L.v[:, p:n] = y[:, L.qk:L.v_end].reshape(t, nkv, hd).transpose(1, 0, 2)
            s = (q @ L.k[:, :n].transpose(0, 2, 1)) * self.scale          # (kv head, group*t, n)
            if t > 1:   # query i sits at position p+i and sees keys 0..p+i
                future = np.arange(n)[None, :] > (p + np.arange(t))[:, None]
                s = np.where(np.tile(future, (g, 1)), -np.inf, s)
            s = np.exp(s - s.max(-1, keepdims=True))
            a = (s / s.sum(-1, keepdims=True)) @ L.v[:, :n]                   # (kv head, group*t, hd)
            a = a.reshape(nkv, g, t, hd).transpose(2, 0, 1, 3).reshape(t, self.nh * hd)
            o = a @ L.wo
            x = x + (o if L.bo is None else o + L.bo)
            gu = self._rms(x) @ L.wgu
            gate, up = gu[:, :L.ffn], gu[:, L.ffn:]
            x = x + (gate / (1.0 + np.exp(-gate)) * up) @ L.wd
        self.length = n
        return torch.from_numpy(self._rms(x[-1:]) @ self.head)[0]

    def truncate(self, length: int) -> None:
        self.length = min(length, self.length)   # later feeds overwrite from here


def open_lm(model, fast: bool = True):
    """A fresh cached forward over ``model``'s current weights."""
    return FastLM(model) if fast and FastLM.supports(model) else HFLM(model)
