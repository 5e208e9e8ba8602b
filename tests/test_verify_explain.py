"""Why a flown trajectory failed where the plan passed (gcs.verify.explain / remedy), on
trajectories constructed to be late or off the path."""
import numpy as np

from skyspec.gcs.verify import Disturbance, Run, explain, remedy
from skyspec.missions.compile import compile_plan
from skyspec.missions.robustness import evaluate
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import load_mission

from locations import EXAMPLES
from sample_plans import as_plan, polyline


def task3_plan(stl):
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind(stl, m.world)
    z = m.world.planar_altitude
    traj = polyline([(5, 50, z), (34, 78, z), (66, 78, z), (90, 50, z)], 4.0, 40)
    return spec, as_plan(spec, traj)


def flown_run(spec, traj):
    return Run(Disturbance(), None, traj, evaluate(spec, traj))


def test_late_vehicle_on_the_path_is_timing():
    spec, plan = task3_plan("G[0,40](~R_o) & F[0,27](R_g)")
    tr = plan.trajectory
    late = tr.sample(np.clip(tr.t - 3.0, 0, tr.t[-1]))              # the same path, 3 s behind
    late = Trajectory(tr.t, late.p, late.v)
    run = flown_run(spec, late)
    assert not run.passed
    d = explain(spec, tr, run)
    assert d.cause == "timing" and 2.5 <= d.lag_s <= 3.5 and d.off_path_m < 1.0
    assert "F[0:27](R_g)" in d.text and "late" in d.text
    refined, suggestion = remedy(spec, plan, compile_plan(plan, spec), d)
    assert refined is None and "offboard" in suggestion


def test_vehicle_off_the_path_at_a_corner_is_corner_cutting():
    spec, plan = task3_plan("G[0,40](~R_o) & F[0,40](R_g)")
    tr = plan.trajectory
    p = tr.p.copy()
    corner = int(np.argmin(np.linalg.norm(tr.p[:, :2] - [34, 78], axis=1)))
    p[corner - 1:corner + 2] += [6.0, -6.0, 0.0]                      # into the obstacle's corner
    cut = Trajectory(tr.t, p, tr.v)
    run = flown_run(spec, cut)
    assert not run.passed
    d = explain(spec, tr, run)
    assert d.cause == "corner cutting" and d.off_path_m > 3.0
    compiled = compile_plan(plan, spec)
    refined, suggestion = remedy(spec, plan, compiled, d)
    assert refined is not None and len(refined.keyframes) > len(compiled.keyframes)
    assert refined.deviation <= 0.25 and "refined mission" in suggestion


def test_no_recording_is_a_link_problem():
    spec, plan = task3_plan("G[0,40](~R_o) & F[0,40](R_g)")
    d = explain(spec, plan.trajectory, Run(Disturbance(), None, None, None, "link lost during the mission"))
    assert d.cause == "link" and "link lost" in d.text


def test_tightened_deadlines_imply_the_original_and_leave_safety_alone():
    from skyspec.gcs.verify import tighten_deadlines
    from skyspec.missions import stl
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind("G[0,40](~R_o) & F[0,30](R_g) & ~F[0,10](R_g) & ~G[5,20](R_o) & G[0,30](F[0,6](R_g) | ~R_g)",
                m.world)
    strict = tighten_deadlines(spec, 4)
    assert stl.canonical(strict.formula) == stl.canonical(stl.parse(
        "G[0,40](~R_o) & F[0,26](R_g) & ~F[0,10](R_g) & ~G[5,16](R_o) & G[0,30](F[0,2](R_g) | ~R_g)"))
    assert strict.horizon == spec.horizon
    assert tighten_deadlines(bind("G[0,40](~R_o)", m.world), 3) is None
    # Implication, checked on trajectories: whatever satisfies the strict STL satisfies the original.
    z = m.world.planar_altitude
    strict_ok = 0
    for speed in (2.0, 3.0, 4.0, 6.0):
        traj = polyline([(5, 50, z), (34, 78, z), (66, 78, z), (90, 50, z)], speed, 40)
        if evaluate(strict, traj).satisfied:
            strict_ok += 1
            assert evaluate(spec, traj).satisfied
    assert strict_ok >= 1
