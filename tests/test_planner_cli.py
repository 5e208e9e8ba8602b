"""skyspec plan: --json, --out, --plot and exit codes, through the real entry point."""
import json
import subprocess
import sys
import textwrap

import pytest

from locations import EXAMPLES, ROOT

MISSION = textwrap.dedent("""\
    name: hop
    stl: "F_[0,25] goal & G_[0,25] !wall"
    world:
      name: hop
      origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
      workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
      planar_altitude: 10.0
      start: {position: [10, 25]}
      regions:
        - {name: wall, kind: obstacle, box: {x: [30, 40], y: [0, 40]}}
        - {name: goal, kind: goal, box: {x: [55, 65], y: [20, 30]}}
    """)


def skyspec(*args):
    p = subprocess.run([sys.executable, "-m", "skyspec.gcs", "plan", *args], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture
def mission(tmp_path):
    f = tmp_path / "hop.mission.yaml"
    f.write_text(MISSION)
    return f


def test_plan_json_out_and_plot(mission, tmp_path):
    out, png = tmp_path / "plan.json", tmp_path / "plan.png"
    code, stdout, _ = skyspec("--mission", str(mission), "--json", "--out", str(out), "--plot", str(png))
    assert code == 0
    payload = json.loads(stdout)
    assert payload["status"] in ("optimal", "feasible")
    for key in ("gamma", "robustness", "solve_time_s", "binaries", "trajectory"):
        assert key in payload
    assert payload["robustness"] >= payload["gamma"] - 1e-4 > 0
    assert len(payload["trajectory"]["p"]) == 26
    assert json.loads(out.read_text())["trajectory"] == payload["trajectory"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_spec_overrides_the_mission_and_standard_encoding(mission):
    code, stdout, _ = skyspec("--mission", str(mission), "--spec", "F[0:30](goal)", "--encoding", "standard", "--json")
    assert code == 0
    payload = json.loads(stdout)
    assert payload["encoding"] == "standard" and payload["stl"] == "F[0:30](goal)"


def test_infeasible_exits_3_with_a_repair_hint(mission):
    code, stdout, _ = skyspec("--mission", str(EXAMPLES / "task3.mission.yaml"), "--json")
    assert code == 3
    payload = json.loads(stdout)
    assert payload["status"] == "infeasible" and "skyspec repair" in payload["hint"]
    code, stdout, _ = skyspec("--mission", str(mission), "--spec", "F_[0,8] goal & G_[0,8] !wall")
    assert code == 3 and "skyspec repair" in stdout


@pytest.mark.parametrize("args,needle", [
    (["--spec", "F[0:10](goal)"], "nothing to plan"),
    (["--mission", "{m}", "--spec", "F[0:10](gaol)"], "unknown region"),
    (["--mission", "{m}", "--spec", "F[0:10](goal"], "unbalanced"),
    (["--mission", "{m}", "--time-limit", "0"], "time limit"),
    (["--mission", "/nonexistent.yaml"], ""),
])
def test_bad_input_exits_2_without_traceback(mission, args, needle):
    code, stdout, stderr = skyspec(*[a.format(m=mission) for a in args], "--json")
    assert code == 2, (stdout, stderr)
    assert "Traceback" not in stderr
    if needle:
        assert needle in json.loads(stdout)["error"]
