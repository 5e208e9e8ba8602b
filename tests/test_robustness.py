import numpy as np
import pytest
import rtamt
from hypothesis import given, settings, strategies as st

from skyspec.missions import stl
from skyspec.missions.errors import HorizonError
from skyspec.missions.robustness import boolean, evaluate, robustness, signal
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import load_world

from locations import EXAMPLES
from strategies import formulas


def to_rtamt(f) -> str:
    if isinstance(f, stl.Atom):
        return f.name
    if isinstance(f, stl.Not):
        return f"(not {to_rtamt(f.child)})"
    if isinstance(f, (stl.And, stl.Or)):
        op = " and " if isinstance(f, stl.And) else " or "
        return "(" + op.join(to_rtamt(c) for c in f.children) + ")"
    if isinstance(f, stl.Always):
        return f"(always[{f.a},{f.b}] {to_rtamt(f.child)})"
    if isinstance(f, stl.Eventually):
        return f"(eventually[{f.a},{f.b}] {to_rtamt(f.child)})"
    # rtamt's until requires the left operand on [k, k'); the paper's on [k, k'].
    left = to_rtamt(f.left)
    return f"({left} until[{f.a},{f.b}] ({to_rtamt(f.right)} and {left}))"


@settings(max_examples=80, deadline=None)
@given(formulas(), st.integers(0, 2**32 - 1), st.integers(0, 6))
def test_robustness_agrees_with_rtamt(f, seed, extra):
    n = stl.horizon(f) + 2 + extra   # rtamt cannot evaluate a one-sample trace
    rng = np.random.default_rng(seed)
    sig = {k: rng.normal(size=n).round(3) for k in "abc"}
    ours = signal(f, lambda atom: sig[atom.name], n)
    spec = rtamt.StlDiscreteTimeSpecification()
    for k in "abc":
        spec.declare_var(k, "float")
    spec.declare_var("out", "float")
    spec.spec = "out = " + to_rtamt(f)
    spec.parse()
    res = spec.evaluate({"time": list(range(n)), **{k: list(v) for k, v in sig.items()}})
    theirs = np.array([v for _, v in res][:len(ours)], dtype=float)
    assert len(ours) == n - stl.horizon(f)
    np.testing.assert_allclose(ours, theirs, atol=1e-9, rtol=0)


@settings(max_examples=150, deadline=None)
@given(formulas(), st.integers(0, 2**32 - 1))
def test_boolean_semantics_matches_sign_of_robustness(f, seed):
    n = stl.horizon(f) + 4
    rng = np.random.default_rng(seed)
    sig = {k: rng.normal(size=n) for k in "abc"}   # continuous values: no exact zeros
    rho = signal(f, lambda atom: sig[atom.name], n)
    sat = boolean(f, lambda atom: sig[atom.name] >= 0, n)
    np.testing.assert_array_equal(rho >= 0, sat)


def _line(world, xs, ys):
    t = np.arange(len(xs), dtype=float)
    p = np.stack([xs, ys, np.full(len(xs), world.planar_altitude)], axis=1)
    return Trajectory(t, p, np.zeros_like(p))


def test_region_robustness_is_depth_inside_and_facet_violation_outside():
    w = load_world(EXAMPLES / "task3.mission.yaml")
    spec = bind("F[0:2](R_g)", w)
    # R_g = x 85..95, y 45..55; a trace that enters at its centre at step 2
    tr = _line(w, np.array([70.0, 80.0, 90.0]), np.array([50.0, 50.0, 50.0]))
    assert robustness(spec, tr) == pytest.approx(5.0)
    tr = _line(w, np.array([70.0, 80.0, 80.0]), np.array([50.0, 50.0, 50.0]))
    assert robustness(spec, tr) == pytest.approx(-5.0)


def test_evaluate_reports_per_subformula_with_critical_step_and_role():
    w = load_world(EXAMPLES / "task3.mission.yaml")
    spec = bind("G[0:3](~R_o) & F[0:3](R_g)", w)
    tr = _line(w, np.array([20.0, 30.0, 34.0, 30.0]), np.array([50.0, 50.0, 50.0, 50.0]))
    rep = evaluate(spec, tr)
    nodes = {n.node_id: n for n in rep.nodes}
    assert nodes["0.0"].robustness == pytest.approx(1.0) and nodes["0.0"].critical_step == 2
    assert nodes["0.0"].role == "safety" and nodes["0.1"].role == "task"
    assert rep.robustness == pytest.approx(-51.0) and not rep.satisfied


def test_short_trajectory_is_an_error_not_a_clip():
    w = load_world(EXAMPLES / "task3.mission.yaml")
    spec = bind("F[0:20](R_g)", w)
    with pytest.raises(HorizonError):
        robustness(spec, _line(w, np.zeros(5), np.zeros(5)))


def test_linear_predicate_robustness():
    w = load_world(EXAMPLES / "task3.mission.yaml")
    spec = bind("F[0:2](x >= 90)", w)
    assert robustness(spec, _line(w, np.array([0.0, 50.0, 93.0]), np.zeros(3))) == pytest.approx(3.0)
