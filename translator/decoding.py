"""Grammar-constrained decoding: the model only ever chooses among tokens that the STL
grammar allows at that point, so the answer is a well-formed formula by construction.

* Operators, brackets and connectives are grammar tokens; a token the grammar forces is fed
  without asking the model (several forced tokens go through the model in one call).
* Atoms are copied: the first token must start a word of the sentence, each further token must
  continue a span of the sentence, and the atom may only end at a word boundary. Unseen names
  are therefore copied as easily as seen ones.
* Numbers are digit sequences restricted to the bounds the sentence can justify: its numbers,
  their differences (deadline - hold) and 0; predicate constants are the sentence's numbers
  or their negatives. A number's unit types it: a height or a speed bounds no time, a step
  count bounds no height or speed, and a speed constant is never a number said as a height
  (nor a height constant one said as a speed).
* The reasoning trace is free text up to ``max_think`` tokens, then ``</think>`` is forced.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import torch

from skyspec.missions import stl
from skyspec.missions.errors import InputError

from .encoder import fusion_of
from .engine import numbers_in
from .incremental import open_lm
from .lifting import is_placeholder
from .units import NUMBER, measures
from .vocab import ANSWER, END_ANSWER, END_THINK, THINK, Vocab

MAX_DEPTH = 4       # nesting of temporal operators / groups the grammar allows
MAX_ANSWER = 400    # tokens; a longer answer is refused rather than cut
_SUM = re.compile(r"(\d+) ([-+]) (\d+) =$")


class TranslationError(InputError):
    """The model could not produce a translation within the grammar's limits."""


@dataclass
class Decoded:
    formula: stl.Formula
    think: str
    prompt_ids: list[int]
    completion_ids: list[int]
    spans: dict[str, tuple[int, int]] = field(default_factory=dict)   # atom -> (first, end) sentence token index
    forward_calls: int = 0
    choices: list[tuple[int, tuple[int, ...]]] = field(default_factory=list)   # see Stepper.choices
    text: str = ""                 # the instruction text the prompt was made of


class Stepper:
    """Feeds tokens through the model with a KV cache and picks among allowed ids."""

    def __init__(self, model, prompt: list[int], temperature: float = 0.0, generator: torch.Generator | None = None,
                 fast: bool = True, extra=None):
        self.lm = open_lm(model, fast) if model is not None else None
        self.pending = list(prompt)
        self.extra = extra             # the encoder's additions to the prompt's embeddings (fed once)
        self.out: list[int] = []
        self.temperature = temperature
        self.generator = generator
        self.calls = 0
        self.logits: torch.Tensor | None = None
        # (index in ``out``, the ids the model chose among): what a sample's probability is made of
        # (tokens the grammar forced are not the model's choice and are left out)
        self.choices: list[tuple[int, tuple[int, ...]]] = []

    def _advance(self) -> torch.Tensor:
        if self.pending:
            extra, self.extra = self.extra, None
            if extra is not None and len(extra) < len(self.pending):   # tokens fed after the prompt get none
                extra = np.concatenate([extra, np.zeros((len(self.pending) - len(extra), extra.shape[1]), extra.dtype)])
            self.logits = self.lm.feed(self.pending) if extra is None else self.lm.feed(self.pending, extra)
            self.pending = []
            self.calls += 1
        return self.logits

    def feed(self, i: int) -> None:
        self.pending.append(i)
        self.out.append(i)

    def snapshot(self) -> tuple:
        """Where decoding stands, with nothing pending (the model has read every token fed)."""
        self._advance()
        return self.lm.length, self.logits, list(self.out), len(self.choices)

    def restore(self, snap: tuple) -> None:
        self.lm.truncate(snap[0])
        self.logits, self.out, self.pending = snap[1], list(snap[2]), []
        del self.choices[snap[3]:]

    def choose(self, allowed) -> int:
        allowed = list(allowed)
        if len(allowed) == 1:
            self.feed(allowed[0])
            return allowed[0]
        logits = self._advance()[torch.tensor(allowed)]
        self.choices.append((len(self.out), tuple(allowed)))
        if self.temperature > 0:
            p = torch.softmax(logits / self.temperature, dim=-1)
            k = int(torch.multinomial(p, 1, generator=self.generator))
        else:
            k = int(torch.argmax(logits))
        self.feed(allowed[k])
        return allowed[k]

    def choose_masked(self, mask: torch.Tensor) -> int:
        logits = self._advance().masked_fill(~mask, float("-inf"))
        self.choices.append((len(self.out), tuple(torch.nonzero(mask)[:, 0].tolist())))
        if self.temperature > 0:
            p = torch.softmax(logits / self.temperature, dim=-1)
            i = int(torch.multinomial(p, 1, generator=self.generator))
        else:
            i = int(torch.argmax(logits))
        self.feed(i)
        return i


class _Answer:
    def __init__(self, st: Stepper, v: Vocab, sent: list[int], text: str, think_numbers: tuple[int, ...] = (),
                 forbid: dict[int, set[str]] | None = None, names: set[str] | None = None):
        self.st, self.v, self.sent = st, v, sent
        self.names = names             # when set (a world's groundable mentions), atoms must be one of them
        self.forbid = forbid or {}
        self.order: list[str] = []     # atoms in the order they were decoded
        I = v.id
        self.I = I
        self.pending: int | None = None
        said = measures(text)
        # a number said only as a speed or a height bounds no time; a step count bounds no speed or height
        nums = {n for n, kind, _ in said if kind not in ("speed", "length")} | set(think_numbers)
        self.bounds = {0} | nums | {a - b for a in nums for b in nums if a > b}
        by_kind = {k: {n for n, kind, _ in said if kind in (k, None)} or {n for n, _, _ in said} for k in ("speed", "length")}
        self.consts = {v: by_kind["speed" if v.startswith("v") else "length"] for v in stl.STATE_VARS}
        self.consts = {v: c | {-n for n in c} for v, c in self.consts.items()}
        n = len(sent)
        self.starts = [p for p in range(n) if v.copyable(sent[p]) and (v.word_start(sent[p]) or p == 0 or (
            v.piece(sent[p]) == " " and p + 1 < n and v.piece(sent[p + 1])[:1].isalnum()))]  # ' ' 'qu' 'ide
        self.start_ids = sorted({sent[p] for p in self.starts})
        if names is not None:
            keep = [t for t in self.start_ids if self._prefix([t])]
            self.start_ids = keep or self.start_ids
        self.spans: dict[str, tuple[int, int]] = {}
        self.vars = [I["@" + x] for x in stl.STATE_VARS]

    def _prefix(self, toks: list[int]) -> bool:
        name = " ".join(self.v.tok.decode(toks).split())
        return any(n.startswith(name) for n in self.names)

    def boundary(self, q: int) -> bool:
        n = len(self.sent)
        if q >= n or not self.v.copyable(self.sent[q]):
            return True
        c = self.v.piece(self.sent[q])[0]
        return not (c.isalnum() or c in "_-'")   # ' x', '.', '/' start a new word; '-off', 's1' do not

    def check_budget(self) -> None:
        if len(self.st.out) > MAX_ANSWER:
            raise TranslationError("the instruction is too long or too complex to translate in one formula",
                                   expected="a shorter instruction, or several missions")

    # -- grammar: expr := conj ('|' conj)* ; conj := until ('&' until)* ;
    #    until := unary ['U[a:b]' '(' expr ')'] ; unary := '~' neg | F/G[a:b] '(' expr ')' | '(' expr ')' | atom | pred
    def expr(self, follow: set[int], depth: int) -> stl.Formula:
        cont = follow | {self.I["@|"]}
        kids = [self.conj(cont, depth)]
        while self.pending == self.I["@|"]:
            kids.append(self.conj(cont, depth))
        return kids[0] if len(kids) == 1 else stl.Or(tuple(kids))

    def conj(self, cont: set[int], depth: int) -> stl.Formula:
        c = cont | {self.I["@&"]}
        kids = [self.until(c, depth)]
        while self.pending == self.I["@&"]:
            kids.append(self.until(c, depth))
        return kids[0] if len(kids) == 1 else stl.And(tuple(kids))

    def until(self, cont: set[int], depth: int) -> stl.Formula:
        left = self.unary(cont, depth)
        if self.pending != self.I["@U["]:
            return left
        a, b = self.interval()
        self.st.feed(self.I["@("])
        right = self.expr({self.I["@)"]}, depth + 1)
        self.pending = self.st.choose(cont)
        return stl.Until(a, b, left, right)

    def unary(self, cont: set[int], depth: int) -> stl.Formula:
        self.check_budget()
        I = self.I
        deep = depth >= MAX_DEPTH
        if depth == 0:   # every top-level requirement has a time window: no bare 'at t = 0' atoms
            opts = [I["@F["], I["@G["], I["@("]]
        else:
            opts = [I["@~"]] + ([] if deep else [I["@F["], I["@G["], I["@("]]) + self.start_ids + self.vars
        t = self.st.choose(opts)
        if t == I["@~"]:
            opts = ([] if deep else [I["@("]]) + self.start_ids + self.vars
            t = self.st.choose(opts)
            return stl.Not(self.operand(t, cont, depth))
        if t in (I["@F["], I["@G["]):
            a, b = self.interval()
            self.st.feed(I["@("])
            child = self.expr({I["@)"]}, depth + 1)
            self.pending = self.st.choose(cont)
            return stl.Eventually(a, b, child) if t == I["@F["] else stl.Always(a, b, child)
        return self.operand(t, cont, depth, group_until=True)

    def operand(self, t: int, cont: set[int], depth: int, group_until: bool = False) -> stl.Formula:
        I = self.I
        if t == I["@("]:
            inner = self.expr({I["@)"]}, depth + 1)
            self.pending = self.st.choose(cont | ({I["@U["]} if group_until else set()))
            return inner
        if t in self.vars:
            var = stl.STATE_VARS[self.vars.index(t)]
            op = self.st.choose([I["@>="], I["@<="]])
            rhs = self.number(self._signed(var, op == I["@<="]), cont)
            return stl.Linear(((var, 1.0),), ">=" if op == I["@>="] else "<=", float(rhs))
        return self.atom(t, cont)

    def _signed(self, var: str, upper: bool) -> set[int]:
        """A height is never negative; a speed limit is symmetric (vx <= v and vx >= -v), so its
        upper bound is never negative and its lower bound never positive."""
        c = self.consts[var]
        if var == "z":
            keep = {n for n in c if n >= 0}
        elif var.startswith("v"):
            keep = {n for n in c if (n >= 0 if upper else n <= 0)}
        else:
            keep = c
        return keep or c

    def atom(self, first: int, cont: set[int]) -> stl.Formula:
        cands = [p for p in self.starts if self.sent[p] == first]
        toks = [first]
        barred = self.forbid.get(len(self.order), set())
        while True:
            k = len(toks)
            ends = [p for p in cands if self.v.piece(toks[-1]) != " " and self.boundary(p + k)]
            # a full stop ends a name ("reach nofly_1." copies nofly_1) unless a word goes on ("St.John")
            nexts = {self.sent[p + k] for p in cands if p + k < len(self.sent) and self.v.copyable(self.sent[p + k])
                     and not (self.v.piece(self.sent[p + k]).endswith(".") and self.boundary(p + k + 1))}
            name = " ".join(self.v.tok.decode(toks).split())
            if ends and is_placeholder(name):
                nexts = set()        # a lifted region is one whole atom: 'target_2 and' is not a name
            nexts0, ends0 = nexts, ends
            if barred:   # never complete a barred name; never run past one either (an end or another word remains)
                keep = {t for t in nexts if " ".join(self.v.tok.decode(toks + [t]).split()) not in barred}
                if ends and name in barred and keep:
                    ends = []
                if keep and (ends or keep):
                    nexts = keep
            if self.names is not None:   # the world's mentions are a hard limit, a barred name only a soft one
                for nx, en in ((nexts, ends), (nexts0, ends0)):
                    keep = {t for t in nx if self._prefix(toks + [t])}
                    ok_end = bool(en) and name in self.names
                    if keep or ok_end:
                        nexts, ends = keep, (en if ok_end else [])
                        break
            t = self.st.choose(sorted(nexts | (cont if ends else set())))
            if t in cont and ends:
                self.pending = t
                self.order.append(name)
                self.spans.setdefault(name, (ends[0], ends[0] + k))
                return stl.Atom(name)
            cands = [p for p in cands if p + k < len(self.sent) and self.sent[p + k] == t]
            toks.append(t)
            self.check_budget()

    def interval(self) -> tuple[int, int]:
        a = self.number(self.bounds, {self.I["@:"]})
        b = self.number({x for x in self.bounds if x >= a}, {self.I["@]"]})
        return a, b

    def number(self, values: set[int], cont: set[int]) -> int:
        cands = {str(v) for v in values}
        d = self.v.digit
        prefix = ""
        while True:
            nxt = {c[len(prefix)] for c in cands if c.startswith(prefix) and len(c) > len(prefix)}
            allowed = [self.I["@-"] if ch == "-" else d[ch] for ch in sorted(nxt)]
            if prefix in cands:
                allowed += sorted(cont)
            t = self.st.choose(allowed)
            if t in cont:
                self.pending = t
                return int(prefix)
            prefix += "-" if t == self.I["@-"] else next(ch for ch in d if d[ch] == t)


def redundancy(f: stl.Formula, order: list[str]) -> tuple[int, str] | None:
    """(ordinal, name) of the first atom that makes the answer redundant: a repeated sibling of
    an and/or, or 'not a until a'. (Reaching and avoiding one region is left for the
    contradiction check: the operator may really have said so.)"""
    ordinal = iter(range(len(order)))
    numbered = _number(f, ordinal)
    for nid, node in stl.walk(f):
        twin = stl.node_at(numbered, nid)
        if isinstance(node, (stl.And, stl.Or)):
            seen = []
            for c, tc in zip(node.children, twin.children):
                key = stl.canonical(c)
                if key in seen and _leaves(tc):
                    return _last_atom(tc, order)
                seen.append(key)
        if isinstance(node, stl.Until) and isinstance(node.left, stl.Not) and node.left.child in _leaves(node.right) \
                and _leaves(twin.right):
            return _last_atom(twin.right, order)
    return None


def _number(f: stl.Formula, ordinal) -> stl.Formula:
    """The same tree with atoms renamed to their decode ordinals (pre-order = decode order)."""
    if isinstance(f, stl.Atom):
        return stl.Atom(str(next(ordinal)))
    return stl.rebuild(f, [_number(c, ordinal) for c in stl.children(f)])


def _leaves(f: stl.Formula) -> set:
    return {n for _, n in stl.walk(f) if isinstance(n, stl.Atom)}


def _last_atom(numbered: stl.Formula, order: list[str]) -> tuple[int, str]:
    k = max(int(n.name) for n in _leaves(numbered))
    return k, order[k]


class _TraceNumbers:
    """The trace's numbers are the sentence's numbers, their differences and the calculator's
    results, as the answer's bounds are: the model picks among them digit by digit ("hold 45"
    cannot come out as "hold 4"). Digits inside names ('R_s1', 'nofly_2') are not numbers."""

    def __init__(self, vocab: Vocab, ids: list[int], text: str):
        nums = set(numbers_in(text))
        self.values: set[str] = set()
        self.prefixes: set[str] = set()
        for v in {0} | nums | {a - b for a in nums for b in nums if a > b}:
            self.add(v)
        self.pieces = {i: vocab.piece(i) for i in ids if any(c.isdigit() for c in vocab.piece(i))}

    def add(self, value: int) -> None:
        v = str(value)
        self.values.add(v)
        self.prefixes |= {v[:k] for k in range(1, len(v) + 1)}

    def _fits(self, text: str, since: int) -> bool:
        for m in NUMBER.finditer(text):
            if m.end() > since and m.group() not in (self.prefixes if m.end() == len(text) else self.values):
                return False
        return True

    def mask(self, base: torch.Tensor, trace: str) -> torch.Tensor:
        if not self.pieces:
            return base
        tail = re.search(r"(?<![A-Za-z_])\d+$", trace)
        since = tail.start() if tail else len(trace)
        m = base.clone()
        if tail and tail.group() not in self.values:
            m[:] = False                   # inside a number that is not finished: only its digits may follow
        for i, piece in self.pieces.items():
            if i < len(m) and base[i]:
                m[i] = self._fits(trace + piece, since)
        return m if m.any() else base


def decode(model, vocab: Vocab, text: str, cot: bool = True, max_think: int = 96,
           temperature: float = 0.0, generator: torch.Generator | None = None, retries: int = 2,
           names: set[str] | None = None, fast: bool = True) -> Decoded:
    """Translate normalised instruction text into a formula with the model (``fast``: through
    ``incremental.FastLM`` where the architecture allows, else the model's own forward)."""
    prompt, sent, _ = vocab.prompt(text)
    fusion = fusion_of(model)
    extra = fusion.extra(vocab, text, len(prompt)) if fusion is not None else None
    st = Stepper(model, prompt, temperature, generator, fast, extra)
    think = ""
    if cot:
        st.feed(vocab.id[THINK])
        # the trace is written in the trace's own words and the sentence's tokens, nothing else
        mask = torch.zeros(model.get_output_embeddings().weight.shape[0], dtype=torch.bool)
        allowed = set(sent) | vocab.trace_ids
        allowed -= vocab.structural_ids
        mask[sorted(i for i in allowed if i < len(mask))] = True
        mask[vocab.id[END_THINK]] = True
        start = len(st.out)
        trace = ""
        numbers = _TraceNumbers(vocab, sorted(allowed), text)
        while len(st.out) - start < max_think:
            i = st.choose_masked(numbers.mask(mask, trace))
            if i == vocab.id[END_THINK]:
                break
            trace += vocab.piece(i)
            m = _SUM.search(trace)
            if m:   # the trace's arithmetic is done by a calculator, not by the model
                a, op, b = int(m.group(1)), m.group(2), int(m.group(3))
                value = a - b if op == '-' else a + b
                numbers.add(value)
                for j in vocab.tok.encode(f" {value}", add_special_tokens=False):
                    st.feed(j)
                trace += f" {value}"
        else:
            st.feed(vocab.id[END_THINK])
        think = vocab.tok.decode(st.out[start:-1]).strip()
    st.feed(vocab.id[ANSWER])
    # numbers the (calculator-checked) trace derived, e.g. a hold's start deadline, are bounds too
    derived = tuple(int(m.group(1)) for m in re.finditer(r"= (\d+)", think))
    snapshot = st.snapshot()
    forbid: dict[int, set[str]] = {}
    for attempt in range(retries + 1):
        ans = _Answer(st, vocab, sent, text, derived, forbid, names)
        f = ans.expr({vocab.id[END_ANSWER]}, 0)
        bad = redundancy(f, ans.order)
        if bad is None or attempt == retries:
            break
        # A repeated or self-contradicting atom is a pointing slip: decode the answer again
        # with that atom barred at that place (the reasoning trace is kept).
        forbid.setdefault(bad[0], set()).add(bad[1])
        st.restore(snapshot)
    if vocab.tok.eos_token_id is not None:
        st.feed(vocab.tok.eos_token_id)
    return Decoded(f, think, prompt, list(st.out), ans.spans, st.calls, list(st.choices), text)
