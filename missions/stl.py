"""The project's one STL abstract syntax tree, its parser and printers.

Notations read and written:
  * paper:   ``F_[0,20] goal ∧ G_[0,30] ¬obstacle`` (Unicode) or ``F_[0,20] goal & G_[0,30] !obstacle``
  * dataset: ``F[0:80](red mailbox)&G[0:80](~blue sofa)`` (UAV-NL2STL)
Both share one grammar; ``U`` binds tighter than ``&`` which binds tighter than ``|``.

Atoms are region names (free text with spaces and hyphens, as in the dataset) or linear
predicates over the state (``x >= 90``, ``z <= 30``, ``0.5*x - y <= 3``). Bounds are
integer time steps. Every node has a stable id: its path from the root ("0", "0.1", ...).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterator, Union

from .errors import STLSyntaxError

STATE_VARS = ("x", "y", "z", "vx", "vy", "vz")
MAX_TEXT = 1_000_000  # characters; longer specifications are refused outright
MAX_DEPTH = 100       # nesting; deeper input is refused instead of overflowing the stack
MAX_BOUND_DIGITS = 9  # time bounds of more digits are refused before they are converted
MAX_COEF = 1e6        # |coefficient| and |constant| of a linear predicate (SCIP's numerics stay sane)


@dataclass(frozen=True)
class TrueF:
    pass


@dataclass(frozen=True)
class Atom:
    """Membership in a named world region."""
    name: str


@dataclass(frozen=True)
class Linear:
    """Affine predicate ``sum(coef * var) op rhs`` with op in {'>=', '<='}."""
    terms: tuple[tuple[str, float], ...]
    op: str
    rhs: float


@dataclass(frozen=True)
class Not:
    child: "Formula"


@dataclass(frozen=True)
class And:
    children: tuple["Formula", ...]


@dataclass(frozen=True)
class Or:
    children: tuple["Formula", ...]


@dataclass(frozen=True)
class Always:
    a: int
    b: int
    child: "Formula"


@dataclass(frozen=True)
class Eventually:
    a: int
    b: int
    child: "Formula"


@dataclass(frozen=True)
class Until:
    a: int
    b: int
    left: "Formula"
    right: "Formula"


Formula = Union[TrueF, Atom, Linear, Not, And, Or, Always, Eventually, Until]
Temporal = (Always, Eventually, Until)


def children(f: Formula) -> tuple[Formula, ...]:
    """The direct subformulas of ``f``, in order (node ids number them)."""
    if isinstance(f, (And, Or)):
        return f.children
    if isinstance(f, (Not, Always, Eventually)):
        return (f.child,)
    if isinstance(f, Until):
        return (f.left, f.right)
    return ()


def walk(f: Formula, node_id: str = "0") -> Iterator[tuple[str, Formula]]:
    """Pre-order (node_id, node); ids are paths of child indices from the root."""
    stack = [(node_id, f)]
    while stack:
        nid, node = stack.pop()
        yield nid, node
        kids = children(node)
        for i in range(len(kids) - 1, -1, -1):
            stack.append((f"{nid}.{i}", kids[i]))


def node_at(f: Formula, node_id: str) -> Formula:
    """The subformula at ``node_id`` ('0' is the root, '0.1' its second child)."""
    parts = node_id.split(".")
    if parts[0] != "0":
        raise KeyError(node_id)
    for p in parts[1:]:
        f = children(f)[int(p)]
    return f


def under_negation(f: Formula, node_id: str) -> bool:
    """Whether the node at ``node_id`` lies under an odd number of negations (its polarity in
    negation normal form: what relaxing it means)."""
    node, neg = f, False
    for p in node_id.split(".")[1:]:
        neg ^= isinstance(node, Not)
        node = children(node)[int(p)]
    return neg


TemporalOp = Union[Always, Eventually, Until]   # the type of what Temporal (the tuple) matches


def temporal_at(f: Formula, node_id: str) -> TemporalOp:
    """The temporal operator at ``node_id`` (its bound is what a repair moves); TypeError for any other node."""
    node = node_at(f, node_id)
    if not isinstance(node, (Always, Eventually, Until)):
        raise TypeError(f"node {node_id} is {type(node).__name__}, not a temporal operator")
    return node


def replace_at(f: Formula, node_id: str, new: Formula) -> Formula:
    """A copy of ``f`` with the node at ``node_id`` replaced by ``new``."""
    parts = [int(p) for p in node_id.split(".")[1:]]

    def rec(node: Formula, path: list[int]) -> Formula:
        if not path:
            return new
        i, rest = path[0], path[1:]
        kids = list(children(node))
        kids[i] = rec(kids[i], rest)
        return rebuild(node, kids)

    return rec(f, parts)


def rebuild(node: Formula, kids: list[Formula]) -> Formula:
    """``node`` with its children replaced by ``kids`` (same operator and bounds)."""
    if isinstance(node, And):
        return And(tuple(kids))
    if isinstance(node, Or):
        return Or(tuple(kids))
    if isinstance(node, Not):
        return Not(kids[0])
    if isinstance(node, Always):
        return Always(node.a, node.b, kids[0])
    if isinstance(node, Eventually):
        return Eventually(node.a, node.b, kids[0])
    if isinstance(node, Until):
        return Until(node.a, node.b, kids[0], kids[1])
    return node


def rename_atoms(f: Formula, mapping: dict[str, str]) -> Formula:
    """A copy of ``f`` with atom names replaced through ``mapping`` (names not in it stay)."""
    if isinstance(f, Atom):
        return Atom(mapping.get(f.name, f.name))
    return rebuild(f, [rename_atoms(c, mapping) for c in children(f)])


def horizon(f: Formula) -> int:
    """Steps of trajectory after t = 0 that the truth of ``f`` at 0 depends on."""
    if isinstance(f, (Always, Eventually)):
        return f.b + horizon(f.child)
    if isinstance(f, Until):
        return f.b + max(horizon(f.left), horizon(f.right))
    kids = children(f)
    return max((horizon(k) for k in kids), default=0)


def atoms(f: Formula) -> list[str]:
    """Region names in order of first appearance."""
    seen: dict[str, None] = {}
    for _, node in walk(f):
        if isinstance(node, Atom):
            seen.setdefault(node.name, None)
    return list(seen)


# --------------------------------------------------------------------------- transforms

def nnf(f: Formula) -> Formula:
    """Negation normal form: negations only directly above atoms.

    ¬(a U b) has no dual in this operator set, so a negated until is kept as Not(Until)
    and encoded by the planner through its own expansion.
    """
    return _nnf(f, False)


def _nnf(f: Formula, neg: bool) -> Formula:
    if isinstance(f, Not):
        return _nnf(f.child, not neg)
    if isinstance(f, And):
        kids = tuple(_nnf(c, neg) for c in f.children)
        return Or(kids) if neg else And(kids)
    if isinstance(f, Or):
        kids = tuple(_nnf(c, neg) for c in f.children)
        return And(kids) if neg else Or(kids)
    if isinstance(f, Always):
        c = _nnf(f.child, neg)
        return Eventually(f.a, f.b, c) if neg else Always(f.a, f.b, c)
    if isinstance(f, Eventually):
        c = _nnf(f.child, neg)
        return Always(f.a, f.b, c) if neg else Eventually(f.a, f.b, c)
    if isinstance(f, Until):
        u = Until(f.a, f.b, _nnf(f.left, False), _nnf(f.right, False))
        return Not(u) if neg else u
    if isinstance(f, Linear) and neg:
        return Linear(tuple((v, -c) for v, c in f.terms), "<=" if f.op == ">=" else ">=", f.rhs)
    if isinstance(f, Linear):
        return f
    return Not(f) if neg else f


def flatten(f: Formula) -> Formula:
    """Merge nested And/Or of the same kind (associativity)."""
    kids = [flatten(c) for c in children(f)]
    if isinstance(f, (And, Or)):
        merged: list[Formula] = []
        for k in kids:
            if type(k) is type(f):
                merged.extend(k.children)
            else:
                merged.append(k)
        return type(f)(tuple(merged))
    return rebuild(f, kids)


def canonical(f: Formula) -> Formula:
    """Flatten nested &/|, sort their children: the basis of exact-match comparison."""
    return _sorted(flatten(f))


def _sorted(f: Formula) -> Formula:
    kids = [_sorted(c) for c in children(f)]
    if isinstance(f, (And, Or)):
        return type(f)(tuple(sorted(kids, key=to_dataset)))
    return rebuild(f, kids)


def equivalent_text(a: str, b: str) -> bool:
    """Exact match after canonical normalisation (the dataset's accuracy measure)."""
    return canonical(parse(a)) == canonical(parse(b))


# --------------------------------------------------------------------------- printers

def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def linear_text(p: Linear) -> str:
    """A linear predicate as text, e.g. 'x + 2 y >= 3'."""
    parts = []
    for i, (v, c) in enumerate(p.terms):
        if c == 1:
            t = v
        elif c == -1:
            t = f"-{v}"
        else:
            t = f"{_num(c)}*{v}"
        if i and not t.startswith("-"):
            t = "+ " + t
        elif i:
            t = "- " + t[1:]
        parts.append(t)
    return f"{' '.join(parts)} {p.op} {_num(p.rhs)}"


def to_dataset(f: Formula) -> str:
    """UAV-NL2STL notation: ``F[0:80](red mailbox)&G[0:80](~blue sofa)``."""
    return _ds(f, top=True)


def _ds(f: Formula, top: bool = False) -> str:
    if isinstance(f, TrueF):
        return "true"
    if isinstance(f, Atom):
        return f.name
    if isinstance(f, Linear):
        return linear_text(f)
    if isinstance(f, Not):
        return "~" + _ds_arg(f.child)
    if isinstance(f, Always):
        return f"G[{f.a}:{f.b}]({_ds(f.child, top=True)})"
    if isinstance(f, Eventually):
        return f"F[{f.a}:{f.b}]({_ds(f.child, top=True)})"
    if isinstance(f, Until):
        return f"({_ds(f.left, top=True)})U[{f.a}:{f.b}]({_ds(f.right, top=True)})"
    sep = "&" if isinstance(f, And) else "|"
    inner = sep.join(_ds_operand(c, f) for c in f.children)
    return inner if top else f"({inner})"


def _ds_operand(c: Formula, parent: Formula) -> str:
    # An Or inside an And (or vice versa) needs parentheses; same-kind children were
    # flattened by the caller or are printed in parentheses to keep the tree shape.
    if isinstance(c, (And, Or)):
        return "(" + _ds(c, top=True) + ")"
    return _ds(c)


def _ds_arg(c: Formula) -> str:
    if isinstance(c, (Atom, TrueF)):
        return c.name if isinstance(c, Atom) else "true"
    return "(" + _ds(c, top=True) + ")"


def to_paper(f: Formula, unicode: bool = True) -> str:
    """Paper notation: ``F_[0,20] goal ∧ G_[0,30] ¬obstacle`` (or ASCII ``&``, ``!``)."""
    sym = {"and": " ∧ ", "or": " ∨ ", "not": "¬"} if unicode else {"and": " & ", "or": " | ", "not": "!"}
    return _pp(f, sym, 0)


# precedence: or 1, and 2, until 3, unary 4, atom 5
def _prec(f: Formula) -> int:
    if isinstance(f, Or):
        return 1
    if isinstance(f, And):
        return 2
    if isinstance(f, Until):
        return 3
    if isinstance(f, (Not, Always, Eventually)):
        return 4
    return 5


def _pp(f: Formula, sym: dict, ctx: int) -> str:
    if isinstance(f, TrueF):
        s = "true"
    elif isinstance(f, Atom):
        s = f.name
    elif isinstance(f, Linear):
        s = "(" + linear_text(f) + ")"
    elif isinstance(f, Not):
        s = sym["not"] + _pp(f.child, sym, 4)
    elif isinstance(f, Always):
        s = f"G_[{f.a},{f.b}] " + _pp(f.child, sym, 4)
    elif isinstance(f, Eventually):
        s = f"F_[{f.a},{f.b}] " + _pp(f.child, sym, 4)
    elif isinstance(f, Until):
        s = _pp(f.left, sym, 4) + f" U_[{f.a},{f.b}] " + _pp(f.right, sym, 4)
    else:
        op = sym["and"] if isinstance(f, And) else sym["or"]
        s = op.join(_pp(c, sym, _prec(f) + 1) for c in f.children)
    if _prec(f) < ctx:
        s = "(" + s + ")"
    return s


# --------------------------------------------------------------------------- parser

_OP_RE = re.compile(r"([FGU])_?\{?\[")
_NUM_RE = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
_DELIMS = set("()[]&|~!¬∧∨")
_CMP_RE = re.compile(r"(>=|<=|≥|≤|>|<)")


class _Parser:
    def __init__(self, text: str, source: str):
        self.text = text
        self.source = source
        self.i = 0
        self.depth = 0

    # -- helpers
    def err(self, msg: str, expected: str | None = None, at: int | None = None) -> STLSyntaxError:
        col = (self.i if at is None else at) + 1
        snippet = self.text[max(0, col - 1 - 20): col - 1 + 20].replace("\n", " ")
        return STLSyntaxError(f"{msg} near {snippet!r}", where=f"{self.source}:1:{col}", expected=expected)

    def ws(self) -> None:
        while self.i < len(self.text) and self.text[self.i].isspace():
            self.i += 1

    def eat(self, *options: str) -> str | None:
        self.ws()
        for s in options:
            if self.text.startswith(s, self.i):
                self.i += len(s)
                return s
        return None

    def at_op(self) -> re.Match | None:
        self.ws()
        m = _OP_RE.match(self.text, self.i)
        return m

    # -- grammar
    def parse(self) -> Formula:
        f = self.or_()
        self.ws()
        if self.i != len(self.text):
            ch = self.text[self.i]
            if ch == ")":
                raise self.err("unbalanced ')'", expected="end of formula")
            raise self.err(f"unexpected {ch!r}", expected="'&', '|', 'U[a:b]' or end of formula")
        return f

    def enter(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.err(f"formula nested deeper than {MAX_DEPTH} levels")

    def or_(self) -> Formula:
        kids = [self.and_()]
        while self.eat("||", "|", "∨"):
            kids.append(self.and_())
        return kids[0] if len(kids) == 1 else Or(tuple(kids))

    def and_(self) -> Formula:
        kids = [self.until()]
        while self.eat("&&", "&", "∧"):
            kids.append(self.until())
        return kids[0] if len(kids) == 1 else And(tuple(kids))

    def until(self) -> Formula:
        left = self.unary()
        m = self.at_op()
        if m and m.group(1) == "U":
            self.i = m.end() - 1
            a, b = self.interval("U")
            right = self.unary()
            nxt = self.at_op()
            if nxt and nxt.group(1) == "U":
                raise self.err("chained 'U' is ambiguous; add parentheses", expected="'&', '|' or ')'")
            return Until(a, b, left, right)
        return left

    def unary(self) -> Formula:
        self.enter()
        try:
            self.ws()
            if self.i >= len(self.text):
                raise self.err("formula ends too early", expected="an atom, '(', '~', 'F[a:b]' or 'G[a:b]'")
            if self.eat("~", "!", "¬"):
                return Not(self.unary())
            m = self.at_op()
            if m and m.group(1) in "FG":
                op = m.group(1)
                self.i = m.end() - 1
                a, b = self.interval(op)
                child = self.unary()
                return Eventually(a, b, child) if op == "F" else Always(a, b, child)
            if m and m.group(1) == "U":
                raise self.err("'U' needs a left operand", expected="an atom or '(' before 'U'")
            if self.eat("("):
                start = self.i - 1
                f = self.or_()
                if not self.eat(")"):
                    raise self.err("unbalanced '(' opened at column %d" % (start + 1), expected="')'")
                return f
            return self.atom()
        finally:
            self.depth -= 1

    def interval(self, op: str) -> tuple[int, int]:
        start = self.i
        self.eat("[")
        a = self.integer(f"lower bound of {op}")
        if not self.eat(",", ":"):
            raise self.err(f"bad interval of {op}", expected="',' or ':' between the bounds")
        b = self.integer(f"upper bound of {op}")
        if not self.eat("]"):
            raise self.err(f"unclosed interval of {op}", expected="']'")
        self.eat("}")
        if a > b:
            raise self.err(f"empty interval [{a},{b}] of {op}", expected="lower bound <= upper bound", at=start)
        return a, b

    def integer(self, what: str) -> int:
        self.ws()
        m = _NUM_RE.match(self.text, self.i)
        if not m:
            raise self.err(f"missing {what}", expected="a non-negative integer time step")
        s = m.group(0)
        if s.startswith("-"):
            raise self.err(f"negative {what} {s}", expected="a non-negative integer time step")
        if not re.fullmatch(r"\+?\d+", s):
            raise self.err(f"non-integer {what} {s}",
                           expected="an integer number of steps (convert seconds with the world's dt)")
        if len(s.lstrip("+")) > MAX_BOUND_DIGITS:
            raise self.err(f"{what} of {len(s.lstrip('+'))} digits", expected=f"at most {MAX_BOUND_DIGITS} digits")
        self.i = m.end()
        return int(s)

    def atom(self) -> Formula:
        self.ws()
        start = self.i
        j = self.i
        n = len(self.text)
        while j < n and self.text[j] not in _DELIMS:
            if self.text[j] in "FGU" and (j == start or self.text[j - 1].isspace()) and _OP_RE.match(self.text, j):
                break
            j += 1
        raw = self.text[start:j]
        name = " ".join(raw.split())
        if not name:
            ch = self.text[start] if start < n else "end of formula"
            raise self.err(f"empty atom before {ch!r}", expected="a region name, a predicate like 'x >= 90', or '('")
        self.i = start + len(raw.rstrip())
        if name in ("true", "True", "⊤"):
            return TrueF()
        if _CMP_RE.search(name):
            return self.linear(name, start)
        if not re.fullmatch(r"[\w][\w \-'./#]*", name):
            bad = next(c for c in name if not (c.isalnum() or c in "_ -'./#"))
            raise self.err(f"unknown operator or character {bad!r} in atom {name!r}",
                           expected="region names of letters, digits, spaces, '_', '-', or an operator ~ & | F G U",
                           at=start + raw.index(bad))
        return Atom(name)

    def linear(self, text: str, at: int) -> Linear:
        parts = _CMP_RE.split(text)
        if len(parts) != 3:
            raise self.err(f"bad predicate {text!r}", expected="one comparison, e.g. 'x >= 90'", at=at)
        lhs, op, rhs = parts[0].strip(), parts[1], parts[2].strip()
        op = {"≥": ">=", "≤": "<=", ">": ">=", "<": "<="}.get(op, op)
        try:
            terms = _parse_affine(lhs)
            const_r = _parse_affine(rhs)
        except ValueError as e:
            raise self.err(f"bad predicate {text!r}: {e}", expected="an affine expression of x, y, z, vx, vy, vz",
                           at=at)
        # move everything to the left: sum(c v) op rhs
        coeffs: dict[str, float] = {}
        const = 0.0
        for v, c in terms:
            if v == "":
                const += c
            else:
                coeffs[v] = coeffs.get(v, 0.0) + c
        for v, c in const_r:
            if v == "":
                const -= c
            else:
                coeffs[v] = coeffs.get(v, 0.0) - c
        bad = [c for c in (*coeffs.values(), const) if not abs(c) <= MAX_COEF]   # also NaN
        if bad:
            raise self.err(f"number {bad[0]!r} in predicate {text!r}",
                           expected=f"finite coefficients and constants of magnitude at most {MAX_COEF:g}", at=at)
        coeffs = {v: c for v, c in coeffs.items() if c != 0.0}
        if not coeffs:
            raise self.err(f"predicate {text!r} has no state variable", expected="one of x, y, z, vx, vy, vz", at=at)
        ordered = tuple((v, coeffs[v]) for v in STATE_VARS if v in coeffs)
        return Linear(ordered, op, -const)


def _parse_affine(s: str) -> list[tuple[str, float]]:
    """'0.5*x - y + 3' -> [('x', .5), ('y', -1), ('', 3)]."""
    s = s.replace(" ", "")
    if not s:
        raise ValueError("empty side")
    out = []
    for m in re.finditer(r"([+-]?)([^+-]+)", s):
        sign = -1.0 if m.group(1) == "-" else 1.0
        term = m.group(2)
        if "*" in term:
            c, v = term.split("*", 1)
            c_val = float(c)
        else:
            mm = re.fullmatch(r"(\d+(?:\.\d*)?|\.\d+)?([a-z]+)?", term)
            if not mm or term == "":
                raise ValueError(f"bad term {term!r}")
            c_val = float(mm.group(1)) if mm.group(1) else 1.0
            v = mm.group(2) or ""
        if v and v not in STATE_VARS:
            raise ValueError(f"unknown variable {v!r}")
        out.append((v, sign * c_val))
    if "".join(m.group(0) for m in re.finditer(r"([+-]?)([^+-]+)", s)) != s:
        raise ValueError("dangling sign")
    return out


def parse(text: str, source: str = "stl") -> Formula:
    """Parse either notation. Errors name the column and what was expected."""
    if not isinstance(text, str):
        raise STLSyntaxError(f"specification must be text, got {type(text).__name__}", where=source)
    if len(text) > MAX_TEXT:
        raise STLSyntaxError(f"specification of {len(text)} characters is longer than {MAX_TEXT}", where=source)
    if not text.strip():
        raise STLSyntaxError("empty specification", where=f"{source}:1:1", expected="an STL formula")
    return _Parser(text, source).parse()
