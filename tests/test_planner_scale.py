"""Issue 21, scale: lazy keep-out rows (planner.lazy) and the timed-tour warm start (planner.tour.timed)."""
import dataclasses

import numpy as np
import pytest

from skyspec.missions import stl
from skyspec.missions.robustness import robustness
from skyspec.missions.trajectory import Plan, Trajectory
from skyspec.planner import PlanOptions, build, instances as I, lazy, plan, warmstart
from skyspec.planner.inputs import as_spec
from skyspec.planner.solve import solve
from skyspec.planner.tour import timed

# Three targets on either side of a wall that reaches almost to the top of the workspace: the
# straight tour from T1 to T2 crosses it.
WALL = I.uav_world("wall_tour", [I.box("W", "no_fly", (45, 55, 0, 80)), I.box("T1", "target", (20, 26, 40, 46)),
                                 I.box("T2", "target", (70, 76, 40, 46)), I.box("T3", "target", (70, 76, 70, 76))])
WALL_TOUR = "F[0:80](T1)&F[0:80](T2)&F[0:80](T3)&G[0:80](~W)"


def _clear(tr, world, zone: str) -> bool:
    return bool(np.all(world.region(zone).shape.depth(tr.p, world.dims) < 0))


def test_deferred_rows_are_checked_against_the_full_models_rows():
    # every row of W deferred: SCIP flies the straight line through the wall, and solve() hands
    # back the violated (zone, step) pairs instead of a plan
    built = build(WALL, "F[0:40](T2)&G[0:40](~W)", PlanOptions(), near=set())
    assert built.deferred and {z for z, _, _ in built.deferred} == {"W"}
    res = solve(built)
    assert isinstance(res, lazy.Violation)
    assert res.pairs and {z for z, _ in res.pairs} == {"W"}
    crossing = {k for k in range(len(res.trajectory.p))
                if WALL.region("W").shape.depth(res.trajectory.p[k], WALL.dims) >= 0}
    assert crossing and crossing <= {k for _, k in res.pairs} | {k + 1 for _, k in res.pairs}


def test_lazy_zones_give_the_full_models_plan(monkeypatch):
    # objective -gamma: (P1)'s effort term makes the wall-free restricted model slow to certify
    # (measured: 30 s), which is why lazy_zones is off by default
    opts = PlanOptions(objective="gamma")
    full = plan(WALL, WALL_TOUR, opts)
    # a reference far from the wall: every wall row starts deferred and is added back where a
    # restricted solution breaks it
    far = Trajectory(np.arange(81.0), np.tile([5.0, 95.0, 10.0], (81, 1)), np.zeros((81, 3)), np.zeros((80, 3)))
    monkeypatch.setattr(lazy, "reference", lambda *a: far)
    res = plan(WALL, WALL_TOUR, dataclasses.replace(opts, lazy_zones=True))
    assert isinstance(full, Plan) and isinstance(res, Plan)
    assert res.status == full.status == "optimal"
    assert res.extra["lazy_zones"]["rounds"] >= 2
    assert _clear(res.trajectory, WALL, "W")
    assert robustness(as_spec(WALL, WALL_TOUR, PlanOptions()), res.trajectory) >= res.gamma - 1e-4
    # both certified within the 1 % gap: the margins agree to the larger of the two gaps
    assert abs(res.gamma - full.gamma) <= max(res.gap, full.gap) * full.gamma + 1e-6


def test_timed_tour_fixes_every_visit_inside_its_deadline():
    spec = as_spec(WALL, WALL_TOUR, PlanOptions())
    f, at = timed(spec, spec.horizon)
    assert sorted(at) == ["T1", "T2", "T3"]
    assert 1 <= at["T1"] < at["T2"] < at["T3"] <= 80
    # each F[0:80](T) became F[k:k](T): a trajectory of the timed formula satisfies the mission
    windows = {c.child.name: (c.a, c.b) for c in f.children if isinstance(c, stl.Eventually)}
    assert windows == {g: (k, k) for g, k in at.items()}
    assert sum(isinstance(c, stl.Always) for c in f.children) == 1


def test_timed_tour_seed_plans_the_same_mission(monkeypatch):
    inst = I.random_family(4, 3, seed=1)
    monkeypatch.setattr(warmstart, "TIMED_MIN_TARGETS", 0)   # four targets: below the default
    seeded = plan(inst.world, inst.stl, PlanOptions(timed_tour=True))
    stitched = plan(inst.world, inst.stl, PlanOptions(timed_tour=False))
    assert isinstance(seeded, Plan) and isinstance(stitched, Plan)
    assert seeded.extra["warm_start"] == "timed tour" and stitched.extra["warm_start"] == "tour"
    assert seeded.status == stitched.status == "optimal"
    assert seeded.gamma == pytest.approx(stitched.gamma, abs=1e-3)
    assert abs(seeded.objective - stitched.objective) <= max(seeded.gap, stitched.gap) * abs(stitched.objective) + 1e-6
    spec = as_spec(inst.world, inst.stl, PlanOptions())
    assert robustness(spec, seeded.trajectory) >= seeded.gamma - 1e-4
    assert seeded.first_feasible_s is not None and seeded.first_feasible_s <= seeded.solve_time_s
