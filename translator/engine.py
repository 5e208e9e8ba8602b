"""The data engine: (sentence, STL) -> <think>reasoning</think><answer>STL</answer>.

The reasoning is built from the formula and the sentence by code: which spans are regions
(predicate identification), which operator each clause needs, and the bound arithmetic
("within 120, hold 10 -> start the hold by 120 - 10 = 110"); clauses are listed in the order
the answer composes them. The answer is serialised into the grammar tokens of ``vocab`` with
every atom copied token by token from the sentence, exactly as the constrained decoder emits it.
"""
from __future__ import annotations

import re

from skyspec.missions import stl

from .units import NUMBER
from .vocab import ANSWER, END_ANSWER, END_THINK, THINK, Vocab


def numbers_in(text: str) -> list[int]:
    return [int(m.group()) for m in NUMBER.finditer(text)]


def think_text(sentence: str, f: stl.Formula) -> str:
    """Compact reasoning trace: one clause per top-level conjunct."""
    nums = set(numbers_in(sentence))
    kids = f.children if isinstance(f, stl.And) else (f,)
    return " ; ".join(_clause(k, nums) for k in kids)


def _name(f: stl.Formula) -> str:
    if isinstance(f, stl.Atom):
        return f.name
    if isinstance(f, stl.Linear):
        return stl.linear_text(f)
    if isinstance(f, stl.Not):
        return "not " + _name(f.child)
    if isinstance(f, stl.Or):
        return " or ".join(_name(c) for c in f.children)
    if isinstance(f, stl.And):
        return " and ".join(_name(c) for c in f.children)
    return "(" + stl.to_dataset(f) + ")"


def _by(a: int, b: int) -> str:
    return f"by {b}" if a == 0 else f"from {a} to {b}"


def _clause(f: stl.Formula, nums: set[int]) -> str:
    if isinstance(f, stl.Eventually):
        c = f.child
        holds = c.children if isinstance(c, stl.Or) else (c,)
        if all(isinstance(h, stl.Always) and h.a == 0 for h in holds) and len({h.b for h in holds}) == 1:
            h = holds[0].b
            names = " or ".join(_name(x.child) for x in holds)
            deadline = f.b + h
            math = f"{deadline} - {h} = {f.b}" if deadline in nums and f.a == 0 else _by(f.a, f.b)
            return f"hold {names} for {h} : start {math}"
        return f"reach {_name(c)} {_by(f.a, f.b)}"
    if isinstance(f, stl.Always):
        c = f.child
        if isinstance(c, stl.Not):
            return f"avoid {_name(c.child)} {_by(f.a, f.b)}"
        if isinstance(c, stl.Linear):
            return f"keep {_name(c)} {_by(f.a, f.b)}"
        return f"stay in {_name(c)} {_by(f.a, f.b)}"
    if isinstance(f, stl.Until):
        left = _name(f.left.child) if isinstance(f.left, stl.Not) else _name(f.left)
        return f"{_name(f.right)} before {left} {_by(f.a, f.b)}"
    if isinstance(f, stl.Or):
        same = {(type(k), getattr(k, "a", None), getattr(k, "b", None)) for k in f.children}
        if len(same) == 1 and isinstance(f.children[0], stl.Eventually):
            k = f.children[0]
            return f"either {' or '.join(_name(c.child) for c in f.children)} {_by(k.a, k.b)}"
        return "either " + " or ".join(_clause(k, nums) for k in f.children)
    return _name(f)


# --------------------------------------------------------------------------- answer tokens

class NotCopyable(ValueError):
    """An atom that is not a token-aligned span of the sentence (the example is skipped)."""


def atom_span(vocab: Vocab, sent_ids: list[int], offs: list[tuple[int, int]], sentence: str, name: str) -> list[int]:
    """Token ids of the first occurrence of ``name`` in the sentence, aligned to whole tokens."""
    for m in re.finditer(re.escape(name), sentence):
        s, e = m.start(), m.end()
        idx = [i for i, (a, b) in enumerate(offs) if b > s and a < e]
        if not idx:
            continue
        if offs[idx[0]][0] < s - 1 or offs[idx[-1]][1] != e:
            continue
        if idx[0] > 0 and not vocab.word_start(sent_ids[idx[0]]) and vocab.piece(sent_ids[idx[0] - 1]) == " ":
            idx.insert(0, idx[0] - 1)   # a word tokenised as ' ' + 'qu' + 'ide' starts at the lone space
        ids = [sent_ids[i] for i in idx]
        if vocab.tok.decode(ids).strip() == name and all(vocab.copyable(i) for i in ids):
            return ids
    raise NotCopyable(name)


def answer_ids(vocab: Vocab, f: stl.Formula, copy) -> list[int]:
    """Serialise ``f`` in the decoder's grammar; ``copy(name)`` gives an atom's token ids."""
    I = vocab.id
    out: list[int] = []

    def num(v: float) -> None:
        v = int(v) if float(v).is_integer() else None
        if v is None:
            raise NotCopyable("non-integer constant")
        if v < 0:
            out.append(I["@-"])
        out.extend(vocab.digit[d] for d in str(abs(v)))

    def bounds(op: str, a: int, b: int) -> None:
        out.append(I[op])
        num(a)
        out.append(I["@:"])
        num(b)
        out.append(I["@]"])

    def group(g: stl.Formula) -> None:
        out.append(I["@("])
        rec(g)
        out.append(I["@)"])

    def rec(g: stl.Formula) -> None:
        if isinstance(g, stl.Atom):
            out.extend(copy(g.name))
        elif isinstance(g, stl.Linear):
            if len(g.terms) != 1 or g.terms[0][1] != 1.0:
                raise NotCopyable("multi-term predicate")
            out.append(I["@" + g.terms[0][0]])
            out.append(I["@" + g.op])
            num(g.rhs)
        elif isinstance(g, stl.Not):
            out.append(I["@~"])
            if isinstance(g.child, (stl.Atom, stl.Linear)):
                rec(g.child)
            else:
                group(g.child)
        elif isinstance(g, (stl.Always, stl.Eventually)):
            bounds("@G[" if isinstance(g, stl.Always) else "@F[", g.a, g.b)
            group(g.child)
        elif isinstance(g, stl.Until):
            group(g.left)
            bounds("@U[", g.a, g.b)
            group(g.right)
        elif isinstance(g, (stl.And, stl.Or)):
            sep = I["@&"] if isinstance(g, stl.And) else I["@|"]
            for k, c in enumerate(g.children):
                if k:
                    out.append(sep)
                if isinstance(c, (stl.And, stl.Or)):
                    group(c)
                else:
                    rec(c)
        else:
            raise NotCopyable(type(g).__name__)

    rec(f)
    return out


def target_ids(vocab: Vocab, sentence: str, f: stl.Formula, cot: bool = True) -> tuple[list[int], list[int]]:
    """(prompt ids, completion ids) for one training example."""
    prompt, sent_ids, offs = vocab.prompt(sentence)
    ans = answer_ids(vocab, f, lambda n: atom_span(vocab, sent_ids, offs, sentence, n))
    comp: list[int] = []
    if cot:
        comp += [vocab.id[THINK]] + vocab.tok.encode(" " + think_text(sentence, f), add_special_tokens=False)
        comp += [vocab.id[END_THINK]]
    comp += [vocab.id[ANSWER]] + ans + [vocab.id[END_ANSWER]]
    if vocab.tok.eos_token_id is not None:
        comp.append(vocab.tok.eos_token_id)
    return prompt, comp
