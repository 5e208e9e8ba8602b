"""One model for the deletion filter's trials (planner.reuse): conjuncts switched off in place
answer as a fresh build of the spec without them does."""
from __future__ import annotations

import dataclasses
from itertools import combinations

from skyspec.missions.spec import bind
from skyspec.missions.world import load_mission
from skyspec.planner import PlanOptions, diagnosis as D
from skyspec.planner.repair_cases import world
from skyspec.planner.reuse import SwitchedModel

TASK3 = "missions/examples/task3.mission.yaml"


def _task3():
    m = load_mission(TASK3)
    return bind(m.stl, m.world)


def test_switched_conjuncts_answer_as_a_fresh_build_of_the_spec_without_them():
    # 42.5 m of reach in 11 s: enough for the 40 m straight to T, not for the 49 m round O
    w = world("detour", [("O", "obstacle", (25, 35, 35, 65)), ("T", "target", (45, 55, 45, 55))])
    spec = bind("G[0:12](~O) & F[0:11](T)", w)
    options = PlanOptions(fast_path=False)            # SCIP answers every trial, not the deadline proof
    shared = SwitchedModel(spec, D._feasibility_options(options, 60.0), frozenset({D.VEHICLE}))
    tops = D.conjuncts(spec.formula)
    drops = [set(c) for n in range(len(tops) + 1) for c in combinations(tops, n)]
    drops.append(set())                               # all back on after every switch was off
    got = [shared.feasible(D.spec_without(spec, d), d, 60.0) for d in drops]
    fresh = [D.is_feasible(D.spec_without(spec, d), options, 60.0) for d in drops]
    assert got == fresh
    assert got[0] is False and got[-1] is False       # the whole spec: infeasible, before and after
    assert got[1:-1] == [True, True, True]   # without the keep-out 11 s is enough; without the target, anything
    assert shared.builds == 1 and shared.solves == len(drops)


def test_the_filter_builds_one_model_for_its_conjunct_trials(monkeypatch):
    import skyspec.planner.reuse as R
    import skyspec.planner.solve as S
    spec = _task3()
    builds = []

    def counting(real):
        return lambda *a, **k: builds.append(1) or real(*a, **k)
    monkeypatch.setattr(R, "build", counting(R.build))
    monkeypatch.setattr(S, "build", counting(S.build))
    monkeypatch.setattr(D, "REUSE_MODEL", True)
    shared_groups, solves, complete = D.deletion_filter(spec)
    shared_builds = len(builds)
    builds.clear()
    monkeypatch.setattr(D, "REUSE_MODEL", False)
    fresh_groups, fresh_solves, _ = D.deletion_filter(spec)
    assert complete and sorted(shared_groups) == sorted(fresh_groups) == ["0.0", "0.1", D.VEHICLE]
    assert solves == fresh_solves == 3
    # the two conjunct trials share one model; the vehicle-limits trial (other reachable sets) builds its own
    assert (shared_builds, len(builds)) == (2, 3)


def test_a_relaxed_or_standard_encoding_trial_is_not_asked_of_the_switched_model():
    spec = _task3()
    o = D._feasibility_options(PlanOptions(), 10.0)
    assert SwitchedModel(spec, o, frozenset({D.VEHICLE})).fits({"0.0"})
    assert not SwitchedModel(spec, o, frozenset({D.VEHICLE})).fits({"0.0", D.VEHICLE})
    assert not SwitchedModel(spec, dataclasses.replace(o, encoding="standard")).fits({"0.0"})
