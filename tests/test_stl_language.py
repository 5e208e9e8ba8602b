import json
import time

import pytest
from hypothesis import given, settings

from skyspec.missions import stl
from skyspec.missions.errors import STLSyntaxError
from skyspec.translator.data import dataset_path

from strategies import formulas


def test_validation_split_round_trips_in_dataset_notation():
    rows = [json.loads(line) for line in dataset_path().read_text().splitlines()]
    assert len(rows) == 2171
    for r in rows:
        f = stl.parse(r["stl"])
        printed = stl.to_dataset(f)
        assert stl.canonical(stl.parse(printed)) == stl.canonical(f), r["id"]
        for text in (stl.to_paper(f), stl.to_paper(f, unicode=False)):
            assert stl.canonical(stl.parse(text)) == stl.canonical(f), (r["id"], text)


def test_dataset_precedence_until_binds_tighter_than_and():
    f = stl.parse("(~a)U[0:90](b)&F[0:90](c)")
    assert isinstance(f, stl.And)
    assert isinstance(f.children[0], stl.Until) and f.children[0].b == 90
    assert stl.parse("a | b & c") == stl.Or((stl.Atom("a"), stl.And((stl.Atom("b"), stl.Atom("c")))))


def test_paper_notation_unicode_and_ascii():
    u = stl.parse("G_[0,40] ¬R_o ∧ F_[0,20] R_g")
    a = stl.parse("G_[0,40] !R_o & F_[0,20] R_g")
    d = stl.parse("G[0:40](~R_o)&F[0:20](R_g)")
    assert u == a == d
    assert stl.to_paper(u) == "G_[0,40] ¬R_o ∧ F_[0,20] R_g"


def test_atoms_keep_spaces_hyphens_and_case():
    f = stl.parse("F[0:80](Black chair)&G[0:80](~yellow drop-off box)")
    assert stl.atoms(f) == ["Black chair", "yellow drop-off box"]


def test_region_names_starting_with_operator_letters():
    f = stl.parse("F[0:5](Fountain)&G[0:5](~Gate U2)")
    assert stl.atoms(f) == ["Fountain", "Gate U2"]


def test_linear_predicates():
    f = stl.parse("F[0:20](x >= 90) & G[0:20](z <= 30 & 0.5*x - y >= -3)")
    lin = [n for _, n in stl.walk(f) if isinstance(n, stl.Linear)]
    assert lin[0] == stl.Linear((("x", 1.0),), ">=", 90.0)
    assert lin[2] == stl.Linear((("x", 0.5), ("y", -1.0)), ">=", -3.0)
    assert stl.parse(stl.to_dataset(f)) == f


def test_canonical_flattens_and_sorts():
    a = stl.parse("(F[0:5](b)&(G[0:5](~c)&F[0:5](a)))")
    b = stl.parse("F[0:5](a)&F[0:5](b)&G[0:5](~c)")
    assert a != b and stl.canonical(a) == stl.canonical(b)
    assert stl.equivalent_text("a|(b|c)", "c|b|a")
    assert not stl.equivalent_text("a&b", "a|b")


def test_nnf_pushes_negation_to_atoms():
    f = stl.nnf(stl.parse("~(F[0:5](a) & G[1:3](~b | c))"))
    assert f == stl.parse("G[0:5](~a) | F[1:3](b & ~c)")
    assert stl.nnf(stl.parse("~(x >= 3)")) == stl.Linear((("x", -1.0),), "<=", -3.0) or \
        stl.nnf(stl.parse("~(x >= 3)")).op == "<="


def test_node_ids_are_paths_and_stable():
    f = stl.parse("F[0:5](a) & (b U[0:3] c)")
    ids = dict(stl.walk(f))
    assert list(ids) == ["0", "0.0", "0.0.0", "0.1", "0.1.0", "0.1.1"]
    assert stl.node_at(f, "0.1.1") == stl.Atom("c")
    g = stl.replace_at(f, "0.0", stl.Eventually(0, 9, stl.Atom("a")))
    assert stl.node_at(g, "0.0").b == 9 and stl.node_at(g, "0.1") == stl.node_at(f, "0.1")


def test_horizon():
    assert stl.horizon(stl.parse("F[0:5](G[2:3](a)) & b U[1:4] c")) == 8


@pytest.mark.parametrize("text,col,fragment", [
    ("F[0:80](red mailbox", 20, "unbalanced '('"),
    ("(a))", 4, "unbalanced ')'"),
    ("F[5:2](a)", 2, "empty interval"),
    ("F[-1:2](a)", 3, "negative lower bound"),
    ("G[0:2.5](a)", 5, "non-integer upper bound"),
    ("F[0;4](a)", 4, "bad interval"),
    ("a % b", 3, "unknown operator or character '%'"),
    ("F[0:3]()", 8, "empty atom"),
    ("a & ", 5, "ends too early"),
    ("a U[0:2] b U[0:3] c", 12, "chained 'U'"),
    ("", 1, "empty specification"),
])
def test_malformed_stl_names_the_column(text, col, fragment):
    with pytest.raises(STLSyntaxError) as e:
        stl.parse(text)
    assert fragment in e.value.message
    assert e.value.where == f"stl:1:{col}"
    assert e.value.expected or "empty" in fragment


def test_huge_inputs_end_in_bounded_time():
    flat = "&".join(f"F[0:5](r{i})" for i in range(60_000))  # ~0.8 MB
    t0 = time.perf_counter()
    f = stl.parse(flat)
    assert len(f.children) == 60_000
    deep = "(" * 400_000 + "a" + ")" * 400_000
    with pytest.raises(STLSyntaxError, match="nested deeper"):
        stl.parse(deep)
    with pytest.raises(STLSyntaxError, match="longer than"):
        stl.parse("a" * 1_000_001)
    assert time.perf_counter() - t0 < 60  # a hang guard, not a speed claim


@settings(max_examples=300, deadline=None)
@given(formulas(("a", "b", "red box", "R_s1"), max_leaves=8))
def test_printers_and_parser_round_trip(f):
    for text in (stl.to_dataset(f), stl.to_paper(f), stl.to_paper(f, unicode=False)):
        assert stl.canonical(stl.parse(text)) == stl.canonical(f), text


def test_under_negation_counts_the_negations_above_a_node():
    f = stl.parse("~(F[0:5](a) & G[0:3](~b))")
    nots_above = {}
    for nid, _ in stl.walk(f):      # independent count: the Not nodes among the proper ancestors
        ancestors = [nid[:i] for i in range(1, len(nid)) if nid[i] == "."]
        nots_above[nid] = sum(isinstance(stl.node_at(f, a), stl.Not) for a in ancestors)
    assert {nid: stl.under_negation(f, nid) for nid in nots_above} == {n: k % 2 == 1 for n, k in nots_above.items()}
    assert stl.under_negation(f, "0.0.0.0") and not stl.under_negation(f, "0.0.1.0.0")
