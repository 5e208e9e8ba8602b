"""The planner's fast path: a deadline proven out of reach before any model is built.

Checked against independent answers: the shortest path around a box worked out by hand and
a grid search that only ever finds longer paths; the repair cases' known infeasible missions
and their brute-force minimal repairs (feasible: the proof must stay silent); and SCIP alone
(PlanOptions(fast_path=False)) on the missions the proof refuses."""
from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Infeasible, Plan
from skyspec.planner import PlanOptions, plan
from skyspec.planner.deadlines import _reach, _shortest, least_open_bound, prove_unreachable
from skyspec.planner.repair_cases import cases, world

# Brute-force minimal deadlines of the repair cases (docs/benchmarks.md, "Diagnosis and repair").
MINIMAL = {"task3": "G[0:40](~R_o)&F[0:23](R_g)", "deadline_20": "F[0:21](x >= 90)", "far_goal": "F[0:19](T)",
           "wall_top": "G[0:40](~W)&F[0:21](G)",
           "slalom": "G[0:50](~O1)&G[0:50](~O2)&F[0:37](G)", "corridor": "G[0:30](~O1)&G[0:30](~O2)&F[0:19](G)",
           "l_detour": "G[0:40](~W)&F[0:35](G)", "diagonal_nfz": "G[0:40](~N1)&G[0:40](~N2)&F[0:28](G)",
           "partial_nfz_east": "G[0:40](~N)&F[0:21](T)", "partial_nfz_north": "G[0:40](~N)&F[0:13](T)"}


def _box(x0, x1, y0, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def test_shortest_path_around_a_box_is_the_hand_computed_one():
    # task3: (5,50) round the corner (35,75), along the top to (65,75), down to the goal's corner (85,55)
    want = math.hypot(30, 25) + 30 + math.hypot(20, 20)
    assert _shortest(np.array([5.0, 50]), _box(85, 95, 45, 55), [_box(35, 65, 25, 75)]) == pytest.approx(want)
    # nothing in the way: the straight distance to the nearest point
    assert _shortest(np.array([5.0, 50]), _box(85, 95, 45, 55), []) == pytest.approx(80.0)
    # a goal inside a keep-out is unreachable
    assert _shortest(np.array([5.0, 50]), _box(40, 50, 40, 50), [_box(35, 65, 25, 75)]) == math.inf


def _grid_path(p0, goal, walls, h=2.0):
    """Length of a grid path (8-connected, step h) from p0 to the goal that enters no keep-out's
    interior: an upper bound of the shortest. The boxes lie on the grid, so a move is free exactly
    when its midpoint is outside every open box."""
    def free(m):
        return not any(w[0, 0] < m[0] < w[1, 0] and w[0, 1] < m[1] < w[2, 1] for w in walls)

    start = (int(p0[0] / h), int(p0[1] / h))
    dist, heap = {start: 0.0}, [(0.0, start)]
    n = int(100 / h)
    while heap:
        g, (i, j) = heapq.heappop(heap)
        if g > dist[(i, j)]:
            continue
        if goal[0, 0] <= i * h <= goal[1, 0] and goal[0, 1] <= j * h <= goal[2, 1]:
            return g
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                k = (i + di, j + dj)
                if k != (i, j) and 0 <= k[0] <= n and 0 <= k[1] <= n and free(((i + di / 2) * h, (j + dj / 2) * h)):
                    nd = g + h * math.hypot(di, dj)
                    if nd < dist.get(k, math.inf):
                        dist[k] = nd
                        heapq.heappush(heap, (nd, k))
    return math.inf


box = st.tuples(st.integers(5, 40), st.integers(5, 40), st.integers(2, 12), st.integers(2, 12))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.lists(box, min_size=1, max_size=3), st.tuples(st.integers(0, 47), st.integers(0, 47)))
def test_shortest_path_bound_never_exceeds_a_real_path(obstacles, goal_corner):
    walls = [2.0 * _box(x, x + w, y, y + h) for x, y, w, h in obstacles]   # on the grid of 2 m
    p0 = np.array([2.0, 2.0])
    goal = 2.0 * _box(goal_corner[0], goal_corner[0] + 3, goal_corner[1], goal_corner[1] + 3)
    bound = _shortest(p0, goal, walls)
    assert bound >= _shortest(p0, goal, []) - 1e-9          # never below the straight distance
    assert bound <= _grid_path(p0, goal, walls) + 1e-6     # never above a path that exists


def test_reach_is_the_accelerate_then_cruise_distance():
    # from rest, 1 m/s^2 to 5 m/s in 5 s (12.5 m), then 5 m/s
    assert _reach(20, 1.0, 0.0, 5.0, 1.0, "exact") == pytest.approx(12.5 + 5 * 15)
    assert _reach(3, 1.0, 0.0, 5.0, 1.0, "exact") == pytest.approx(4.5)
    # Euler steps: |v_k| dt with |v_k| <= k A dt
    assert _reach(3, 1.0, 0.0, 5.0, 1.0, "euler") == pytest.approx(0 + 1 + 2)


@pytest.mark.parametrize("case", [c for c in cases() if c.name in MINIMAL], ids=lambda c: c.name)
def test_repair_cases_proof_is_silent_on_the_minimal_repair(case):
    """Each case is infeasible; its brute-force minimal deadline is feasible: the proof may fire
    on the first and never on the second."""
    proof = prove_unreachable(case.spec, PlanOptions())
    assert proof is not None and case.expect == {proof.node_id: "temporal"}   # the deadline the repair moves
    assert prove_unreachable(bind(MINIMAL[case.name], case.world), PlanOptions()) is None


def test_task3_is_refused_before_any_solve_and_names_the_obstacle():
    case = next(c for c in cases() if c.name == "task3")
    r = plan(case.world, case.spec, PlanOptions())
    assert isinstance(r, Infeasible) and r.status == "infeasible"
    assert r.proof.keep_out_regions == ("R_o",) and r.proof.node_id == "0.1"
    assert "R_o" in r.reason and "F[0:20](R_g)" in r.reason
    assert r.to_dict()["proof"]["path_m"] == pytest.approx(math.hypot(30, 25) + 30 + math.hypot(20, 20), abs=1e-3)


@pytest.mark.parametrize("text,opts", [
    ("F[0:11](T)", {}),                         # 55 m away, 42.5 m of reach in 11 s
    ("G[0:20](~N) & F[0:14](T)", {}),           # 57.5 m of reach: enough straight, not round the no-fly zone
    ("F[0:9](T)", {"dynamics": "euler"}),       # Euler steps: 30 m in 9 s
    ("F[0:8](x >= 50)", {}),                    # a half-plane 45 m away, 27.5 m of reach
])
def test_what_the_proof_refuses_scip_proves_infeasible(text, opts):
    w = world("proof", [("T", "target", (60, 70, 45, 55)), ("N", "no_fly", (30, 40, 30, 70))])
    spec = bind(text, w)
    o = PlanOptions(objective="gamma", time_limit=60.0, **opts)
    fast = plan(w, spec, o)
    assert isinstance(fast, Infeasible) and fast.proof is not None
    assert fast.proof.keep_out_regions == (("N",) if "N" in text else ())
    slow = plan(w, spec, PlanOptions(objective="gamma", time_limit=60.0, fast_path=False, **opts))
    assert isinstance(slow, Infeasible) and slow.status == "infeasible" and slow.proof is None


def test_specs_without_a_deadline_go_to_scip():
    w = world("none", [("N", "no_fly", (30, 40, 30, 70))])
    for text in ("true", "G[0:10](~N)", "x >= 3", "F[0:5](x >= 3) | F[0:5](y >= 3)"):
        assert prove_unreachable(bind(text, w), PlanOptions()) is None, text


def test_samples_only_missions_and_relaxations_are_left_to_scip():
    case = next(c for c in cases() if c.name == "task3")
    # without continuous-time safety the flight may cut the obstacle's corners between samples
    assert prove_unreachable(case.spec, PlanOptions(continuous=False)) is None
    assert prove_unreachable(case.spec, PlanOptions(relax={"0.1": "temporal"})) is None
    r = plan(case.world, bind("G[0:40](~R_o) & F[0:30](R_g)", case.world), PlanOptions(objective="gamma"))
    assert isinstance(r, Plan)


def test_silent_on_every_feasible_benchmark_instance():
    """make bench plans all of these (docs/benchmarks.md); only deadline_20 and task3 are infeasible."""
    from skyspec.planner import instances as I
    from skyspec.planner.inputs import as_spec
    for inst in I.part_a() + I.part_b() + I.example_missions() + I.scaling():
        o = PlanOptions(**inst.options)
        proof = prove_unreachable(as_spec(inst.world, inst.stl, o), o)
        assert (proof is not None) == (inst.name in ("deadline_20", "task3")), inst.name


@pytest.mark.parametrize("name", sorted(MINIMAL))
def test_least_open_bound_never_passes_the_brute_force_minimum(name):
    """Every bound below it is refuted, so it never exceeds the least feasible deadline."""
    spec = next(c for c in cases() if c.name == name).spec
    tops = spec.formula.children if hasattr(spec.formula, "children") else (spec.formula,)
    nid = "0" if len(tops) == 1 else f"0.{len(tops) - 1}"     # the deadline is the last conjunct
    k = least_open_bound(spec, PlanOptions(), nid, 200)
    least = bind(MINIMAL[name], spec.world).formula
    least_b = (least.children[-1] if len(tops) > 1 else least).b
    assert k is not None and k <= least_b
    one_less = bind(MINIMAL[name].replace(f"F[0:{least_b}]", f"F[0:{k - 1}]"), spec.world)
    assert prove_unreachable(one_less, PlanOptions()) is not None
