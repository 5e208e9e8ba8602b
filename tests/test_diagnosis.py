"""Diagnosis of infeasible missions: conflict tuples from SCIP's IIS and the STL deletion filter."""
from __future__ import annotations

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.spec import Spec, bind
from skyspec.missions.world import load_mission
from skyspec.planner.diagnosis import diagnose, events, geometric_diagnosis, is_feasible, with_bound
from skyspec.planner.repair_cases import cases, unrepairable_cases, world

TASK3 = "missions/examples/task3.mission.yaml"


@pytest.fixture(scope="module")
def task3() -> Spec:
    m = load_mission(TASK3)
    return bind(m.stl, m.world)


@pytest.fixture(scope="module")
def task3_filter(task3):
    return diagnose(task3, method="filter")


def _with_bound(spec: Spec, nid: str, b: int) -> Spec:
    f = stl.replace_at(spec.formula, nid, with_bound(stl.node_at(spec.formula, nid), b))
    return bind(f, spec.world, horizon=max(spec.horizon, stl.horizon(f)))


def test_events_carry_support_operator_and_role():
    w = world("ev", [("A", "target", (10, 20, 10, 20)), ("B", "no_fly", (40, 50, 40, 50)),
                     ("C", "goal", (80, 90, 80, 90))])
    spec = bind("F[0:10](G[2:5](A)) & (~B U[0:7] C)", w)
    ev = events(spec)
    a, b, c = ev["0.0.0.0"], ev["0.1.0.0"], ev["0.1.1"]
    assert (a.predicate, a.support, a.operator, a.role, a.kind) == ("A", (2, 15), "G[2:5]", "task", "target")
    assert [op for _, op in a.enclosing] == ["G", "F"]
    assert (b.negated, b.support, b.role, b.kind) == (True, (0, 7), "safety", "no_fly")
    assert (c.support, c.operator) == ((0, 7), "U[0:7]")
    # the until has a safety atom below it: it is never offered for a temporal relaxation
    assert c.enclosing == ()
    assert a.inequality == "10 <= x <= 20, 10 <= y <= 20"


def test_filter_finds_goal_obstacle_and_vehicle_limits(task3, task3_filter):
    d = task3_filter
    assert d.method == "filter"
    by_id = {c.node_id: c for c in d.conflicts}
    goal, obstacle = by_id["0.1.0"], by_id["0.0.0.0"]
    assert goal.tuple == ("R_g", (0, 20), "F[0:20]", "task (goal)")
    assert obstacle.tuple == ("not R_o", (0, 40), "G[0:40]", "safety (obstacle)")
    assert "vehicle" in by_id and "5 m/s" in by_id["vehicle"].inequality
    assert set(d.groups) == {"0.0", "0.1", "vehicle"}
    # dropping any one group makes the rest feasible: the filter's set is irreducible
    assert is_feasible(Spec(task3.formula.children[0], task3.world, task3.text, task3.horizon)) is True
    assert is_feasible(Spec(task3.formula.children[1], task3.world, task3.text, task3.horizon)) is True


def test_explanation_reports_the_earliest_arrival(task3, task3_filter):
    d = task3_filter
    b = d.earliest["0.1"]
    assert b > 20
    assert f"{b} s" in d.explanation and "R_o" in d.explanation and "detour" in d.explanation
    # the reported earliest bound is feasible and one step less is not (checked by re-planning)
    assert is_feasible(_with_bound(task3, "0.1", b)) is True
    assert is_feasible(_with_bound(task3, "0.1", b - 1)) is False


def test_iis_rows_map_to_nodes_steps_and_vehicle_limits():
    w = world("small", [("O", "obstacle", (15, 25, 40, 60)), ("T", "target", (30, 40, 45, 55))])
    spec = bind("G[0:8](~O) & F[0:8](T)", w)
    d = diagnose(spec, method="iis", time_limit=60)
    assert d.method == "iis" and "irreducible" in d.timings["iis_note"]
    by_id = {c.node_id: c for c in d.conflicts}
    target, obstacle = by_id["0.1.0"], by_id["0.0.0.0"]
    assert target.steps and set(target.steps) <= set(range(0, 9))
    assert obstacle.steps and set(obstacle.steps) <= set(range(0, 9)) and obstacle.role == "safety"
    assert by_id["vehicle"].steps, "speed/acceleration rows must be visible in the IIS"
    # the IIS's rows are a conflict: without the obstacle rows' conjunct the rest is feasible
    assert is_feasible(Spec(spec.formula.children[1], w, spec.text, spec.horizon)) is True


def test_iis_of_an_unreachable_threshold_names_the_vehicle_limits():
    spec = bind("F[0:3](x >= 90)", world("tiny", [], start=(0.0, 50.0)))
    d = diagnose(spec, method="iis", time_limit=20)
    assert {c.node_id for c in d.conflicts} == {"0.0", "vehicle", "start"}


def test_race_reports_which_method_answered():
    case = next(c for c in cases() if c.name == "until_tight")    # an until: no deadline proof applies
    d = diagnose(case.spec, method="auto")
    assert d.method in ("iis", "filter")
    other = "filter" if d.method == "iis" else "iis"
    assert isinstance(d.timings[d.method], float)
    assert other in d.timings
    assert {c.conjunct for c in d.task} == {"0.0"}


def test_a_deadline_proof_gives_the_filters_conflict_and_earliest_bound(task3, task3_filter):
    d = diagnose(task3, method="auto")
    assert d.method == "deadline" and "3 filter solves" in d.timings["deadline_note"]
    assert set(d.groups) == set(task3_filter.groups) and d.earliest == task3_filter.earliest
    assert {c.node_id for c in d.conflicts} == {c.node_id for c in task3_filter.conflicts}
    # the reach argument refutes 21 s; 22 s was refuted by a solve; 23 s is the relaxed plan's bound
    assert d.earliest_plan.extra["minimal_by"] == "deadline proof and probes"
    assert d.earliest_plan.extra["relaxation"] == {"0.1": {"tau": 3, "bound": 23}}


def test_geometric_diagnosis_names_the_safety_regions():
    goal_in_nfz, boxed_in, _ = unrepairable_cases()
    d = geometric_diagnosis(goal_in_nfz.spec)
    assert d is not None and d.method == "geometry" and d.blocked == {"0.1.0": ["N"]}
    d = geometric_diagnosis(boxed_in.spec)
    assert d is not None and set(d.blocked["0.4.0"]) == {"Ow", "Oe", "Os", "On"}
    m = load_mission(TASK3)
    assert geometric_diagnosis(bind(m.stl, m.world)) is None


def test_diagnosis_from_a_worker_thread_does_not_fork(monkeypatch):
    import threading

    import skyspec.planner.diagnosis as D

    def no_fork(*a, **k):
        raise AssertionError("forked from a process that runs other threads")
    monkeypatch.setattr(D.multiprocessing, "get_context", no_fork)
    w = world("tiny", [], start=(0.0, 50.0))
    proven = bind("F[0:6](x >= 30)", w)              # the reach argument refutes it: the deadline path
    raced = bind("F[0:6](G[0:1](x >= 30))", w)       # no proof: the race, one method after the other
    out = {}
    t = threading.Thread(target=lambda: out.update(p=diagnose(proven, method="auto"), r=diagnose(raced, method="auto")))
    t.start()
    t.join(240)
    p, r = out["p"], out["r"]
    assert p.method == "deadline" and p.earliest["0"] > 6
    assert r.timings["race"].startswith("not raced") and r.method == "filter"
    assert {c.node_id for c in p.conflicts} >= {"0.0", "vehicle"} and {"0", "vehicle"} <= set(r.groups)


def test_an_earliest_bound_at_the_end_of_the_first_tau_range_takes_one_relaxed_solve(monkeypatch):
    """partial_nfz_east: the least feasible deadline is 12 + 10 steps, the end of the first tau
    range; its certified optimum needs no second range, and the bound is the least feasible one."""
    import skyspec.planner as planner
    from skyspec.planner.diagnosis import earliest_bounds
    from skyspec.planner.repair_cases import cases
    spec = next(c for c in cases() if c.name == "partial_nfz_east").spec
    relaxed_solves = []
    real = planner.plan

    def counting(world, s, options=None):
        if options is not None and options.relax:
            relaxed_solves.append(options.tau_max)
        return real(world, s, options)
    monkeypatch.setattr(planner, "plan", counting)
    earliest, relaxed = earliest_bounds(spec, ["0.1"])
    monkeypatch.undo()
    assert earliest == {"0.1": 22} and relaxed.status == "optimal" and relaxed_solves == [10]
    assert is_feasible(_with_bound(spec, "0.1", 22)) is True
    assert is_feasible(_with_bound(spec, "0.1", 21)) is False


def test_relaxed_milp_from_a_proven_least_tau_finds_the_same_earliest_bound(task3):
    from skyspec.planner.diagnosis import min_relaxation
    from skyspec.planner.options import PlanOptions
    from_proof = min_relaxation(task3, {"0.1": "temporal"}, tau_min={"0.1": 2})    # 22 s refuted below 23
    assert from_proof.extra["relaxation"]["0.1"] == {"tau": 3, "bound": 23}
    with pytest.raises(InputError, match="tau_min"):      # only on a node relaxed in time
        PlanOptions(tau_min={"0.1": 2}).validate()


def test_the_filters_trials_without_presolve_find_the_same_groups(task3, monkeypatch):
    import skyspec.planner.diagnosis as D
    from skyspec.planner import PlanOptions
    without = D.deletion_filter(task3, None, 30.0)
    monkeypatch.setattr(D, "FILTER_PRESOLVE", True)
    assert D.deletion_filter(task3, None, 30.0) == without
    assert sorted(without[0]) == ["0.0", "0.1", "vehicle"] and without[2]
    monkeypatch.setattr(D, "FILTER_PRESOLVE", False)
    assert D._filter_options(None).scip_params["presolving/maxrounds"] == 0
    own = PlanOptions(scip_params={"presolving/maxrounds": 3})
    assert D._filter_options(own).scip_params["presolving/maxrounds"] == 3   # the operator's setting is kept
