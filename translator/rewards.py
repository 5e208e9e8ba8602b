"""The paper's composite GRPO reward (Sec. IV-C), one plain function per term, in TRL's
reward-function shape ``(completions, **batch) -> list[float]``."""
from __future__ import annotations

import re

from skyspec.missions import stl
from skyspec.missions.errors import STLSyntaxError

K1, K2, K3 = 1.0, 0.0, -1.0      # format: both tags / exactly one / neither
K4, L_MAX = 0.01, 48             # length: k4 * min(L, Lmax), L in whitespace tokens of the <think> span
K5 = 1.0                         # syntax: +k5 valid, -k5 otherwise
K6 = 2.0                         # BLEU in [0, 1] times k6

_THINK = re.compile(r"<think>(.*?)</think>", re.S)
_ANSWER = re.compile(r"<answer>(.*?)</answer>", re.S)


def answer_of(completion: str) -> str | None:
    m = _ANSWER.search(completion)
    return m.group(1).strip() if m else None


def format_reward(completions: list[str], **_) -> list[float]:
    out = []
    for c in completions:
        n = bool(_THINK.search(c)) + bool(_ANSWER.search(c))
        out.append(K1 if n == 2 else K2 if n == 1 else K3)
    return out


def length_reward(completions: list[str], **_) -> list[float]:
    out = []
    for c in completions:
        m = _THINK.search(c)
        out.append(K4 * min(len(m.group(1).split()) if m else 0, L_MAX))
    return out


def syntax_reward(completions: list[str], allowed_atoms: list[set[str]] | None = None, **_) -> list[float]:
    """+k5 when the answer parses, every temporal operator is complete and every atom belongs
    to the allowed set (spans of the instruction or names of the world); else -k5."""
    out = []
    for i, c in enumerate(completions):
        a = answer_of(c)
        try:
            f = stl.parse(a) if a else None
        except STLSyntaxError:
            f = None
        ok = f is not None
        if ok and allowed_atoms is not None:
            ok = all(x in allowed_atoms[i] for x in stl.atoms(f))
        out.append(K5 if ok else -K5)
    return out


def bleu_reward(completions: list[str], reference: list[str], **_) -> list[float]:
    import sacrebleu
    out = []
    for c, ref in zip(completions, reference):
        a = answer_of(c) or ""
        out.append(K6 * sacrebleu.sentence_bleu(a, [ref]).score / 100.0)
    return out


REWARDS = (format_reward, length_reward, syntax_reward, bleu_reward)


def total_reward(completions: list[str], **batch) -> list[float]:
    parts = [fn(completions, **batch) for fn in REWARDS]
    return [sum(p[i] for p in parts) for i in range(len(completions))]


def spans_of(text: str, max_words: int = 6) -> set[str]:
    """Every run of up to ``max_words`` words of the instruction: the atoms it can justify."""
    words = re.findall(r"[\w][\w\-'./#]*", text)
    return {" ".join(words[i:j]) for i in range(len(words)) for j in range(i + 1, min(len(words), i + max_words) + 1)}
