"""Thin walls: no plan may cross a keep-out region between two samples, and the enclosed-walls
mission of the campaign (a start boxed in by two 2 m walls) must never be flown as feasible.

The planner keeps every segment between samples clear (its continuous-time constraint), and
verification checks the SITL's own track against the walls: both halves must hold."""
import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from skyspec.missions.world import load_mission

from locations import ROOT

ENCLOSED = """name: enclosed
stl: "G[0:40](~W1 & ~W2) & F[0:40](goal)"
world:
  name: enclosed
  origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
  workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
  planar_altitude: 10.0
  start: {position: [5, 5]}
  regions:
    - {name: W1, kind: obstacle, box: {x: [0, 12], y: [12, 14]}}
    - {name: W2, kind: obstacle, box: {x: [12, 14], y: [0, 14]}}
    - {name: goal, kind: goal, box: {x: [85, 95], y: [45, 55]}}
"""


def segments_clear(world, plan, per_step: int = 20) -> bool:
    """The plan between its samples (the double integrator: p + v t + u t^2 / 2) against every
    obstacle and no-fly zone: an answer independent of the planner's encoding."""
    tr = plan.trajectory
    tau = np.linspace(0.0, world.dt, per_step, endpoint=False)[1:, None]
    pts = [tr.p]
    for k in range(len(tr) - 1):
        u = tr.u[k] if tr.u is not None else (tr.v[k + 1] - tr.v[k]) / world.dt
        pts.append(tr.p[k] + tr.v[k] * tau + 0.5 * u * tau ** 2)
    p = np.vstack(pts)
    return all(float(np.max(r.shape.depth(p, world.dims))) <= 1e-6 for r in world.of_kind("obstacle", "no_fly"))


@pytest.fixture
def enclosed(tmp_path):
    f = tmp_path / "enclosed.mission.yaml"
    f.write_text(ENCLOSED)
    return f


def test_the_enclosed_start_is_proven_infeasible(enclosed):
    from skyspec.planner import PlanOptions, plan
    m = load_mission(enclosed)
    assert plan(m.world, m.stl, PlanOptions(time_limit=10)).status == "infeasible"


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.floats(30, 60), thick=st.floats(0.5, 2.0), gap=st.floats(10, 30))
def test_no_plan_crosses_a_thin_wall_between_samples(tmp_path, x, thick, gap):
    from skyspec.planner import plan
    text = ENCLOSED.replace('G[0:40](~W1 & ~W2) & F[0:40](goal)', 'G[0:40](~W1) & F[0:40](goal)').replace(
        "start: {position: [5, 5]}", "start: {position: [5, 50]}").replace(
        "{x: [0, 12], y: [12, 14]}", f"{{x: [{x:.3f}, {x + thick:.3f}], y: [{gap:.3f}, 100]}}").replace(
        "    - {name: W2, kind: obstacle, box: {x: [12, 14], y: [0, 14]}}\n", "")
    f = tmp_path / f"wall{x:.3f}.mission.yaml"
    f.write_text(text)
    m = load_mission(f)
    p = plan(m.world, m.stl)
    if p.status != "infeasible":
        assert segments_clear(m.world, p)


@pytest.mark.sitl
def test_flying_the_enclosed_mission_never_passes(enclosed):
    """Whatever the planner says, the flown path through W2 is caught at the SITL's own rate."""
    proc = subprocess.run([sys.executable, "-m", "skyspec.gcs", "fly", "--mission", str(enclosed), "--time-limit", "10",
                           "--json"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    d = json.loads(proc.stdout)
    assert proc.returncode in (3, 4), proc.stderr[-2000:]
    if proc.returncode == 4:
        v = d["verification"]
        assert v["verdict"] == "FAIL"
        first = d["first_verification"] or v
        assert any("breach" in r for r in first["run_results"] + v["run_results"])
