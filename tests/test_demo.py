"""`skyspec demo` (what `make demo` runs) end to end, and the fence margin it plans with."""
import json
import subprocess
import sys

import pytest

from skyspec.gcs.logbook import validate
from skyspec.gcs.pipeline import inside_fence
from skyspec.missions import stl
from skyspec.missions.world import load_world

from locations import EXAMPLES, ROOT
from mcap_check import assert_clean


def test_fence_margin_shrinks_the_workspace_but_never_past_the_start():
    w = load_world(EXAMPLES / "sar.world.yaml")          # start (5, 5)
    f = inside_fence(w, 2.0)
    assert f.lo[:2] == (2.0, 2.0) and f.hi[:2] == (98.0, 98.0) and f.regions == w.regions
    f = inside_fence(w, 8.0)
    assert f.lo[:2] == (5.0, 5.0) and f.hi[:2] == (92.0, 92.0)


@pytest.mark.sitl
def test_demo_flies_sar_and_the_repaired_task3(tmp_path):
    r = subprocess.run([sys.executable, "-m", "skyspec.gcs", "demo", "--out", str(tmp_path), "--json"],
                       capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    d = json.loads(r.stdout)["missions"]
    assert d["sar"]["verification"]["verdict"] == "PASS" and d["sar"]["repaired_stl"] is None
    t3 = d["task3"]
    assert t3["verification"]["verdict"] == "PASS"
    # only the deadline moves; R_o stays avoided over at least the whole repaired mission (the
    # translated "always" ends at the deadline and moves with it, the mission file's runs to 40)
    repaired = stl.parse(t3["repaired_stl"])
    # the least feasible deadline is 23 s; the station may leave the waypoint vehicle a few
    # seconds more on it (gcs.pipeline._time_robust: the lag the PX4 model predicts, 2.1 s
    # measured, and 1 s of margin: 4 s)
    assert any(k in repaired.children for k in (stl.Eventually(0, b, stl.Atom("R_g")) for b in range(23, 28)))
    assert any(isinstance(k, stl.Always) and k.a == 0 and k.b >= 23 and k.child == stl.Not(stl.Atom("R_o"))
               for k in repaired.children)
    for name in ("sar", "task3"):
        assert d[name]["stl_source"] in ("translator", "mission file")
        validate(tmp_path / f"{name}.mcap")
        assert_clean(tmp_path / f"{name}.mcap")
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
        assert (tmp_path / f"{name}.plan").exists()
