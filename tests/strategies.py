"""Hypothesis strategies shared by the STL suites."""
from hypothesis import strategies as st

from skyspec.missions import stl

bounds = st.tuples(st.integers(0, 4), st.integers(0, 4)).map(lambda t: (min(t), max(t)))


def formulas(names=("a", "b", "c"), max_leaves=6):
    """Random formulas of every operator over the given atom names, bounds within [0, 4]."""
    leaf = st.sampled_from(list(names)).map(stl.Atom)
    return st.recursive(leaf, lambda kids: st.one_of(
        kids.map(stl.Not),
        st.lists(kids, min_size=2, max_size=3).map(lambda c: stl.And(tuple(c))),
        st.lists(kids, min_size=2, max_size=3).map(lambda c: stl.Or(tuple(c))),
        st.tuples(bounds, kids).map(lambda t: stl.Always(t[0][0], t[0][1], t[1])),
        st.tuples(bounds, kids).map(lambda t: stl.Eventually(t[0][0], t[0][1], t[1])),
        st.tuples(bounds, kids, kids).map(lambda t: stl.Until(t[0][0], t[0][1], t[1], t[2])),
    ), max_leaves=max_leaves)
