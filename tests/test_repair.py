"""The repair loop with real SCIP solves: what changes, by how much, that it is minimal, and
that safety is never relaxed."""
from __future__ import annotations

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.robustness import evaluate
from skyspec.missions.spec import bind
from skyspec.missions.world import load_mission
from skyspec.planner import PlanOptions, plan
from skyspec.planner.advisor import OverrideAdvisor
from skyspec.planner.diagnosis import is_feasible
from skyspec.planner.repair import _Amounts, reconstruct, repair
from skyspec.planner.repair_cases import _match, brute_force, cases, unrepairable_cases

TASK3 = "missions/examples/task3.mission.yaml"
CASES = {c.name: c for c in cases() + unrepairable_cases()}


@pytest.fixture(scope="module")
def task3_result():
    m = load_mission(TASK3)
    return repair(bind(m.stl, m.world), m.instruction)


def test_task3_is_repaired_by_the_deadline_only(task3_result):
    r = task3_result
    orig = r.original.formula
    assert r.status == "repaired" and r.exit_code == 0
    assert [(c.node_id, c.what) for c in r.changes] == [("0.1", "deadline")]
    new = r.repaired.formula
    assert new.children[0] == orig.children[0], "the obstacle constraint is unchanged"
    assert new.children[1].child == orig.children[1].child, "the goal region is unchanged"
    assert new.children[1].b > 20 and r.changes[0].amount == new.children[1].b - 20
    assert r.choices[0].mode == "temporal"


def test_task3_repair_is_minimal_and_checked_independently(task3_result):
    r = task3_result
    b = r.repaired.formula.children[1].b
    one_less = stl.replace_at(r.repaired.formula, "0.1", stl.Eventually(0, b - 1, stl.Atom("R_g")))
    tighter = bind(one_less, r.original.world)
    assert is_feasible(tighter) is False, "one step less must be infeasible"
    assert r.minimality[0].probe_feasible is False
    # the diagnosis' deadline proof and its own solves answered the probe: the solve above agrees
    assert r.minimality[0].answered_by == "deadline proof and probes"
    rep = evaluate(r.repaired, r.plan.trajectory)
    assert rep.satisfied and rep.robustness == pytest.approx(r.check.robustness)
    # the original safety constraints hold on the new plan
    assert r.safety_check and all(v >= 0 for v in r.safety_check.values())


def test_predicate_repair_grows_the_region_minimally():
    case = CASES["deadline_20_firm"]
    r = repair(case.spec, case.instruction)
    assert r.status == "repaired"
    (ch,) = r.changes
    assert ch.what == "threshold" and ch.unit == "m" and ch.amount > 0
    s = ch.amount
    assert r.repaired.formula.b == 20, "the firm deadline is kept"
    assert r.repaired.formula.child == stl.Linear((("x", 1.0),), ">=", round(90 - s, 6))
    smaller = reconstruct(case.spec, _Amounts({}, {"0.0": max(0.0, s - 0.01)}))[0]
    assert is_feasible(smaller) is False
    assert r.minimality[0].probe_feasible is False
    assert evaluate(r.repaired, r.plan.trajectory).satisfied


def test_region_growth_is_written_as_facet_inequalities():
    case = CASES["task3_firm"]
    spec = case.spec
    repaired, (ch,) = reconstruct(spec, _Amounts({}, {"0.1.0": 1.5}))
    assert ch.what == "region" and "grown by 1.5 m" in ch.text
    assert stl.canonical(repaired.formula.children[1].child) == stl.canonical(
        stl.parse("x >= 83.5 & x <= 96.5 & y >= 43.5 & y <= 56.5"))
    assert repaired.formula.children[0] == spec.formula.children[0]


@pytest.mark.parametrize("name", ["deadline_20", "far_goal", "deadline_20_firm", "partial_nfz_north"])
def test_repair_matches_the_brute_force_minimum(name):
    case = CASES[name]
    r = repair(case.spec, case.instruction)
    got = {}
    for ch in r.changes:
        got[ch.node_id] = ch.steps if ch.what in ("deadline", "window") else ch.amount
    chosen = {t: ch.mode for ch in r.choices for t in ch.targets}
    assert chosen == case.expect
    bf = brute_force(case)
    assert _match(case, {n: got.get(n, 0) for n in case.expect}, bf), (got, bf)
    if name == "deadline_20":        # the reach argument refutes every bound below the one it leaves open
        assert [m.answered_by for m in r.minimality] == ["deadline proof"]
    if name == "deadline_20_firm":   # a region grown: its probe is solved
        assert all(m.answered_by == "solve" for m in r.minimality)


def test_safety_nodes_are_never_relaxed():
    m = load_mission(TASK3)
    spec = bind(m.stl, m.world)
    with pytest.raises(InputError, match="safety"):
        plan(spec.world, spec, PlanOptions(relax={"0.0": "temporal"}))
    with pytest.raises(InputError, match="safety"):
        plan(spec.world, spec, PlanOptions(relax={"0.0.0.0": "predicate"}))
    from skyspec.planner.diagnosis import events
    safety = tuple(e for e in events(spec).values() if e.role == "safety")
    with pytest.raises(InputError, match="safety"):
        repair(spec, m.instruction, advisor=OverrideAdvisor({"R_o": "predicate"}, safety=safety))


def test_operator_override_gives_a_predicate_repair_of_task3():
    m = load_mission(TASK3)
    spec = bind(m.stl, m.world)
    r = repair(spec, m.instruction, advisor=OverrideAdvisor({"R_g": "predicate"}))
    assert r.status == "repaired" and r.choices[0].source == "operator"
    (ch,) = r.changes
    assert ch.what == "region" and ch.node_id == "0.1.0" and ch.amount > 0
    assert r.repaired.formula.children[0] == spec.formula.children[0]
    assert r.repaired.formula.children[1].b == 20
    assert r.minimality[0].probe_feasible is False


@pytest.mark.parametrize("name,names", [("goal_in_nfz", ["N"]), ("boxed_in", ["Ow", "Oe", "Os", "On"]),
                                        ("no_stopping", ["O", "vehicle limits", "initial state"])])
def test_no_repair_when_only_safety_conflicts(name, names):
    case = CASES[name]
    r = repair(case.spec, case.instruction)
    assert r.status == "unrepairable" and r.exit_code == 3
    assert r.repaired is None and r.plan is None and not r.choices
    for n in names:
        assert n in r.message
    assert "never relaxed" in r.message


def test_feasible_mission_is_left_alone():
    spec = bind("F[0:25](T)", CASES["far_goal"].world)
    r = repair(spec)
    assert r.status == "feasible" and r.repaired == spec and r.changes == () and r.check.satisfied
