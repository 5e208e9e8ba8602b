"""Continuous-time safety: the flight between two plan samples never enters a keep-out region.

The plans are resampled here at 100x their rate by the test's own integration of the double
integrator (input held over each step) and by straight chords, independent of the planner's
check and of Trajectory.between."""
import keepout_check
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from skyspec.missions.trajectory import Plan
from skyspec.planner import PlanOptions, instances as I, plan

FACTOR = 100


def flown(traj, exact=True):
    """Positions at FACTOR points per step: the exact parabola, or the chord."""
    pts = []
    for k in range(len(traj.t) - 1):
        dt = traj.t[k + 1] - traj.t[k]
        for j in range(FACTOR):
            s = dt * j / FACTOR
            if exact:
                pts.append(traj.p[k] + traj.v[k] * s + 0.5 * traj.u[k] * s * s)
            else:
                pts.append(traj.p[k] + (traj.p[k + 1] - traj.p[k]) * j / FACTOR)
    pts.append(traj.p[-1])
    return np.array(pts)


def intrusion(world, traj, exact=True) -> float:
    """Deepest point of the resampled flight inside any obstacle / no-fly zone (< 0: clear)."""
    pts = flown(traj, exact)
    return max(float(r.shape.depth(pts, world.dims).max()) for r in world.regions if r.kind in ("obstacle", "no_fly"))


def wall_world(x: float, thick: float, gap_y: float):
    """A thin no-fly wall across the field with one gap above gap_y; the goal behind it."""
    return I.uav_world("wall", [I.box("W", "no_fly", (x, x + thick, 0, gap_y)), I.box("G", "goal", (85, 95, 40, 60))],
                       start=(10.0, 50.0))


WALL_STL = "F[0:40](G)&G[0:40](~W)"


def test_sampled_plan_cuts_a_thin_wall_the_continuous_plan_goes_round():
    w = wall_world(48.0, 1.0, 90.0)
    # a small margin cap and the effort objective make the straight line the samples-only optimum
    sampled = plan(w, WALL_STL, PlanOptions(continuous=False, gamma_max=0.5))
    assert isinstance(sampled, Plan)
    assert intrusion(w, sampled.trajectory) > 0.1      # the straight flight crosses the wall between samples
    assert keepout_check.intrusions(w, sampled, exact=True)   # the check conftest runs on every plan sees it
    assert getattr(plan, "checks_keep_outs", False)           # ... and runs on this module's plan()
    for enc, objective in (("compact", "quadratic"), ("standard", "gamma")):
        r = plan(w, WALL_STL, PlanOptions(encoding=enc, gamma_max=0.5, objective=objective))
        assert isinstance(r, Plan), (enc, r)
        assert intrusion(w, r.trajectory) < 0 and intrusion(w, r.trajectory, exact=False) < 0, enc
        assert r.trajectory.p[:, 1].max() > 90.0          # it flew through the gap


def test_trajectory_between_follows_the_dynamics():
    w = wall_world(48.0, 1.0, 90.0)
    r = plan(w, WALL_STL, PlanOptions(objective="gamma"))
    dense = r.trajectory.between(FACTOR)
    assert np.allclose(dense.p, flown(r.trajectory), atol=1e-9)
    assert np.allclose(dense.p[::FACTOR], r.trajectory.p, atol=1e-6)   # the parabolas meet the samples


@settings(max_examples=10, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(30.0, 60.0), thick=st.floats(0.3, 2.0), gap=st.floats(60.0, 90.0),
       zx=st.floats(20.0, 60.0), zy=st.floats(10.0, 30.0))
def test_property_no_resampled_point_enters_a_keep_out(x, thick, gap, zx, zy):
    regions = [I.box("W", "no_fly", (x, x + thick, 0, gap)), I.box("Z", "obstacle", (zx, zx + 4, zy, zy + 4)),
               I.box("G", "goal", (85, 95, 40, 60))]
    w = I.uav_world("prop", regions, start=(10.0, 50.0))
    if any(r.shape.depth(np.array([[10.0, 50.0, 10.0]]), 2)[0] >= 0 for r in regions[:2]):
        return
    r = plan(w, "F[0:45](G)&G[0:45](~W)&G[0:45](~Z)", PlanOptions(objective="gamma", time_limit=30))
    if isinstance(r, Plan):
        assert intrusion(w, r.trajectory) < 0 and intrusion(w, r.trajectory, exact=False) < 0


@pytest.mark.parametrize("inst", [I.sar3(), *[i for i in I.example_missions() if i.name != "task3"]],
                         ids=lambda i: i.name)
def test_benchmark_plans_are_clear_between_samples(inst):
    r = plan(inst.world, inst.stl, PlanOptions(**inst.options))
    assert isinstance(r, Plan)
    assert intrusion(inst.world, r.trajectory) < 0 and intrusion(inst.world, r.trajectory, exact=False) < 0
