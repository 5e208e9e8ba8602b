"""planner.plan: dynamics, limits, encodings, until semantics, deadlines, bad input, determinism."""
import dataclasses

import numpy as np
import pytest

from skyspec.missions import stl
from skyspec.missions.errors import HorizonError, InputError, UnknownRegionError
from skyspec.missions.robustness import robustness
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Infeasible, Plan
from skyspec.missions.world import State, VehicleProfile
from skyspec.planner import PlanOptions, instances as I, plan

GAMMA = dict(objective="gamma", mip_gap=1e-4)


def small_world(regions=(), start=(5.0, 5.0), **kw):
    w = I.uav_world("small", list(regions), start=start)
    return dataclasses.replace(w, **kw) if kw else w


def detour_world():
    """A wall between start and goal: the direct route is blocked."""
    return small_world([I.box("wall", "obstacle", (30, 40, 0, 70)), I.box("goal", "goal", (60, 70, 20, 30))],
                       start=(10.0, 25.0))


DETOUR = "F[0:40](goal)&G[0:40](~wall)"


@pytest.mark.parametrize("dt,dynamics", [(1.0, "exact"), (0.5, "exact"), (1.0, "euler")])
def test_dynamics_are_exact(dt, dynamics):
    w = small_world(start=(0.0, 50.0), dt=dt)
    steps = int(round(25 / dt))
    r = plan(w, f"F[0:{steps}](x >= 90)", PlanOptions(dynamics=dynamics))
    assert isinstance(r, Plan)
    tr = r.trajectory
    half = 0.5 * dt * dt if dynamics == "exact" else 0.0
    np.testing.assert_allclose(tr.p[1:], tr.p[:-1] + dt * tr.v[:-1] + half * tr.u, atol=1e-6)
    np.testing.assert_allclose(tr.v[1:], tr.v[:-1] + dt * tr.u, atol=1e-6)
    np.testing.assert_allclose(tr.t, np.arange(len(tr.t)) * dt)
    assert np.allclose(tr.p[:, 2], w.planar_altitude) and np.allclose(tr.p[0], w.start.p)


@pytest.mark.parametrize("limits,facets", [("polygon", 16), ("polygon", 6), ("box", 16)])
def test_speed_and_acceleration_limits_hold(limits, facets):
    w = detour_world()
    r = plan(w, DETOUR, PlanOptions(limits=limits, facets=facets, **GAMMA))
    assert isinstance(r, Plan)
    v, u = r.trajectory.v[:, :2], r.trajectory.u[:, :2]
    vm, am = w.vehicle.v_max, w.vehicle.a_max
    if limits == "polygon":   # the Euclidean norm, not only the axes
        assert np.linalg.norm(v, axis=1).max() <= vm + 1e-6
        assert np.linalg.norm(u, axis=1).max() <= am + 1e-6
    else:
        assert np.abs(v).max() <= vm + 1e-6 and np.abs(u).max() <= am + 1e-6
    # the plan uses the envelope: it is not trivially slow
    assert np.linalg.norm(v, axis=1).max() > 0.5 * vm


def test_encodings_agree_on_feasibility_and_margin():
    cases = [(detour_world(), DETOUR, True),
             (detour_world(), "F[0:12](goal)&G[0:12](~wall)", False),
             (small_world([I.box("a", "goal", (20, 30, 60, 70)), I.box("b", "goal", (60, 70, 10, 20))]),
              "F[0:25](a|b)&G[0:25](x <= 80)", True)]
    for world, text, feasible in cases:
        results = {enc: plan(world, text, PlanOptions(encoding=enc, **GAMMA)) for enc in ("standard", "compact")}
        for enc, r in results.items():
            assert isinstance(r, Plan) == feasible, (text, enc, r)
            if feasible:
                assert r.robustness >= r.gamma - 1e-4 and r.robustness > 0
                assert robustness(bind(text, world), r.trajectory) == pytest.approx(r.robustness)
            else:
                assert r.status == "infeasible"
        if feasible:
            assert results["standard"].gamma == pytest.approx(results["compact"].gamma, abs=1e-2)
            assert results["compact"].binaries < results["standard"].binaries


def test_until_waits_for_authorisation():
    """(~R) U Auth & F Goal with Goal inside R: R may be entered only after Auth is visited."""
    regs = [I.box("R", "restricted", (50, 100, 0, 100)), I.box("Auth", "authorization", (10, 20, 70, 80)),
            I.box("Goal", "goal", (70, 80, 20, 30))]
    w = small_world(regs, start=(10.0, 20.0))
    text = "((~R)U[0:45](Auth))&F[0:45](Goal)"
    for enc in ("compact", "standard"):
        r = plan(w, text, PlanOptions(encoding=enc, **GAMMA))
        assert isinstance(r, Plan), enc
        p = r.trajectory.p
        in_auth = w.region("Auth").shape.contains(p, 2)
        in_r = w.region("R").shape.depth(p, 2) > 0
        first_auth = int(np.argmax(in_auth))
        assert in_auth.any() and in_r.any()
        assert not in_r[: first_auth + 1].any(), f"{enc}: entered R before the authorisation"
    # the negated until: never be in Auth before... i.e. not((~Goal) U Auth): reach Goal no later than Auth
    neg = plan(w, "(~((~Goal)U[0:45](Auth)))&F[0:45](Auth)&F[0:45](Goal)", PlanOptions(**GAMMA))
    assert isinstance(neg, Plan)
    p = neg.trajectory.p
    first_in = {name: int(np.argmax(w.region(name).shape.contains(p, 2))) for name in ("Goal", "Auth")}
    assert first_in["Goal"] <= first_in["Auth"]


@pytest.mark.parametrize("encoding", ["compact", "standard"])
def test_deadline_20_is_proven_infeasible_and_21_feasible(encoding):
    r20 = plan(I.deadline(20).world, I.deadline(20).stl, PlanOptions(encoding=encoding))
    assert isinstance(r20, Infeasible) and r20.status == "infeasible"
    r21 = plan(I.deadline(21).world, I.deadline(21).stl, PlanOptions(encoding=encoding))
    assert isinstance(r21, Plan) and r21.status == "optimal"
    assert r21.trajectory.p[:22, 0].max() >= 90 and r21.gamma == pytest.approx(2.5, abs=1e-3)


def test_objectives_and_gamma_bounds():
    w = detour_world()
    q = plan(w, DETOUR, PlanOptions(objective="quadratic"))
    l1 = plan(w, DETOUR, PlanOptions(objective="l1"))
    capped = plan(w, DETOUR, PlanOptions(objective="gamma", gamma_max=1.0))
    for r in (q, l1, capped):
        assert isinstance(r, Plan) and r.robustness >= r.gamma - 1e-4
    assert capped.gamma == pytest.approx(1.0, abs=1e-6)
    effort = lambda p: float(np.sum(p.trajectory.u ** 2))  # noqa: E731
    assert effort(q) <= effort(capped) + 1e-6
    too_much = plan(w, DETOUR, PlanOptions(objective="gamma", gamma_min=6.0))
    assert isinstance(too_much, Infeasible) and too_much.status == "infeasible"


def test_time_limit_returns_incumbent_or_timeout():
    inst = I.sar3()
    r = plan(inst.world, inst.stl, PlanOptions(encoding="standard", prune=False, warm_start=False, time_limit=1.0))
    assert r.status == "timeout"
    if isinstance(r, Plan):
        assert r.gap is None or r.gap > 0
        assert r.robustness >= r.gamma - 1e-4


def test_same_input_same_plan():
    w = detour_world()
    a = plan(w, DETOUR, PlanOptions(seed=3, objective="l1"))
    b = plan(w, DETOUR, PlanOptions(seed=3, objective="l1"))
    np.testing.assert_array_equal(a.trajectory.p, b.trajectory.p)
    assert a.gamma == b.gamma and a.nodes == b.nodes


def test_3d_mode_respects_vertical_limits():
    w = small_world([I.box("high", "goal", (40, 50, 40, 50), (20, 30))], start=(5.0, 5.0))
    w = dataclasses.replace(w, planar_altitude=None, start=State((5.0, 5.0, 10.0)))
    r = plan(w, "F[0:30](high)", PlanOptions(**GAMMA))
    assert isinstance(r, Plan)
    vz = r.trajectory.v[:, 2]
    assert vz.max() <= w.vehicle.v_up_max + 1e-6 and -vz.min() <= w.vehicle.v_down_max + 1e-6
    assert w.region("high").shape.contains(r.trajectory.p, 3).any()


@pytest.mark.parametrize("case", ["unknown_region", "beyond_horizon", "unbounded", "start_in_obstacle",
                                  "start_outside", "vehicle_limit", "bad_option"])
def test_bad_input_is_refused_before_solving(case):
    w = detour_world()
    text, opts = DETOUR, PlanOptions()
    err = InputError
    if case == "unknown_region":
        text, err = "F[0:10](nowhere)", UnknownRegionError
    elif case == "beyond_horizon":
        opts, err = PlanOptions(horizon=10), HorizonError
    elif case == "unbounded":
        text, err = stl.Eventually(0, 10 ** 9, stl.Atom("goal")), HorizonError
    elif case == "start_in_obstacle":
        w = dataclasses.replace(w, start=State((35.0, 30.0, 10.0)))
    elif case == "start_outside":
        w = dataclasses.replace(w, start=State((-5.0, 30.0, 10.0)))
    elif case == "vehicle_limit":
        w = dataclasses.replace(w, vehicle=VehicleProfile("broken", 0.0, 1.0, 1.0, 1.0, 1.0))
    else:
        opts = PlanOptions(facets=2)
    with pytest.raises(err) as e:
        plan(w, text, opts)
    assert e.value.exit_code == 2 and e.value.where
