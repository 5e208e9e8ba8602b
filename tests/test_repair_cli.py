"""`skyspec repair`: the JSON of the issue, exit codes 0 / 2 / 3."""
from __future__ import annotations

import json

import pytest

from skyspec.gcs.cli import main
from skyspec.missions import stl

TASK3 = "missions/examples/task3.mission.yaml"

GOAL_IN_NFZ = """\
name: goal_in_nfz
origin: {lat: 22.5886, lon: 113.9706, alt: 30.0}
dt: 1.0
workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
planar_altitude: 10.0
start: {position: [5, 50]}
regions:
  - {name: N, kind: no_fly, box: {x: [70, 100], y: [30, 70]}}
  - {name: G, kind: goal, box: {x: [80, 90], y: [45, 55]}}
"""


def run_json(capsys, *argv) -> tuple[int, dict]:
    code = main(["repair", *argv, "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1, "exactly one JSON object on stdout"
    return code, json.loads(out[0])


def test_cli_repairs_task3_with_the_json_of_the_issue(capsys):
    code, d = run_json(capsys, "--mission", TASK3)
    assert code == 0 and d["status"] == "repaired"
    for key in ("original_stl", "conflicts", "choices", "repaired_stl", "changes", "plan"):
        assert key in d
    assert d["original_stl"] == "G[0:40](~R_o)&F[0:20](R_g)"
    repaired = stl.parse(d["repaired_stl"])          # dataset notation, parseable
    assert repaired.children[0] == stl.parse(d["original_stl"]).children[0]
    assert {c["node_id"] for c in d["conflicts"]} >= {"0.1.0", "0.0.0.0", "vehicle"}
    assert d["changes"][0]["what"] == "deadline" and d["changes"][0]["unit"] == "s"
    assert d["plan"]["trajectory"]["p"] and d["check"]["satisfied"]


def test_cli_unrepairable_exits_3_and_names_the_constraints(capsys, tmp_path):
    w = tmp_path / "goal_in_nfz.world.yaml"
    w.write_text(GOAL_IN_NFZ)
    code, d = run_json(capsys, "--world", str(w), "--spec", "F[0:30](G) & G[0:40](~N)")
    assert code == 3 and d["status"] == "unrepairable"
    assert d["repaired_stl"] is None and d["changes"] == [] and "N" in d["message"]


@pytest.mark.parametrize("argv", [["--world", TASK3], ["--mission", TASK3, "--advisor", "R_g=sideways"],
                                  ["--mission", TASK3, "--spec", "F[0:20](nowhere)"]])
def test_cli_bad_input_exits_2(capsys, argv):
    code = main(["repair", *argv, "--json"])
    assert code == 2
    d = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert d["exit_code"] == 2 and d["error"]


def test_cli_operator_override_on_safety_is_refused(capsys):
    code = main(["repair", "--mission", TASK3, "--advisor", "R_o=predicate", "--json"])
    assert code == 2
    d = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert "safety" in d["error"]
