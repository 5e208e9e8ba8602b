"""Natural language -> STL with a small reasoning-trained model and grammar-constrained decoding.

    translate(text, world=None, model=None, adapter=None) -> Translation
    generate(prompt, max_new_tokens=64, model=None) -> str   (plain continuation: the chat interface)
    get_model(path=None, adapter=None) -> Loaded              (cached per process)
"""
from __future__ import annotations


def translate(text, world=None, model=None, adapter=None):
    from .station import translate as _t
    return _t(text, world, model, adapter)


def generate(prompt: str, max_new_tokens: int = 64, model=None, adapter=None, temperature: float = 0.0) -> str:
    from .model import generate as _g
    from .station import get_model
    return _g(get_model(model, adapter), prompt, max_new_tokens, temperature)


def get_model(path=None, adapter=None):
    from .station import get_model as _m
    return _m(path, adapter)
