"""Regression suite files: the grid they describe and the located errors they refuse with
(no flights here; tests/test_regress.py flies)."""
import json
import math
import re

import pytest

from skyspec.gcs.cli import main
from skyspec.gcs.regress.flights import Node, Outcome, Task
from skyspec.gcs.regress.results import Case, Status
from skyspec.gcs.regress.suite import Cell, Fault, PassRule, Verdict, Wind, load_suite
from skyspec.missions.errors import InputError

from locations import EXAMPLES


def write(tmp_path, text: str):
    p = tmp_path / "s.suite.yaml"
    p.write_text(text.replace("EX/", f"{EXAMPLES}/"))
    return p


def test_the_example_suite_is_5_missions_x_4_wind_cells_x_5_seeds():
    s = load_suite(EXAMPLES / "examples.suite.yaml")
    assert [m.name for m in s.missions] == ["sar", "task1", "task2", "task3", "sar3"]
    assert len(s.cells) == 4 and s.seeds == (1, 2, 3, 4, 5) and s.flights == 100
    assert s.missions[3].repair.value == "auto"
    assert {c.turbulence for c in s.cells} == {1} and {c.gps_noise for c in s.cells} == {0.3}


def test_the_grid_is_the_product_of_its_axes_and_a_fault_reaches_the_sitl(tmp_path):
    s = load_suite(write(tmp_path, """
missions: [{mission: EX/task1.mission.yaml}]
grid:
  wind: [{speed: 0}, {speed: 4, from: 270}]
  gust: [none, {at: 15, speed: 6, from: 0, steady: 3}]
  fault: [none, {motor: {rotor: 2, efficiency: 0.8, at: 10}, link_drop: {at: 20, for: 15}},
          {gps_dropout: {at: 5, for: 2}}]
runs: 3
seed: 7
pass: {min_margin: 0.5, pass_fraction: 0.8}
"""))
    assert len(s.cells) == 2 * 2 * 3 and s.seeds == (7, 8, 9) and s.flights == 36
    assert s.missions[0].rule == PassRule(Verdict.PASS, 0.5, 0.8)
    env = s.cells[4].environment()          # wind 0, gust, motor + link
    assert env.gusts[0].at == 15 and env.gusts[0].north == pytest.approx(-6.0) and env.gusts[0].steady == 3
    assert env.motor_failures[0].rotor == 1 and env.motor_failures[0].efficiency == 0.8
    assert env.link_drops == [(20.0, 35.0)] and env.gps_dropouts == []
    assert "motor 2 at 80% from 10 s" in s.cells[4].label() and "link drop 20-35 s" in s.cells[4].label()


def test_wind_from_is_meteorological():
    # wind from the west blows toward the east; from the north, toward the south
    assert Wind(3.0, 270.0).toward == pytest.approx((3.0, 0.0))
    assert Wind(3.0, 0.0).toward == pytest.approx((0.0, -3.0))
    e, n = Wind(5.0, 225.0).toward
    assert e > 0 and n > 0 and math.hypot(e, n) == pytest.approx(5.0)


def outcome(seed: int, passed: bool, margin):
    return Outcome(Task(0, 0, seed), passed, margin, (Node("0.0", "F[0:50](R_g)", margin or -1.0, 34),))


def test_a_case_is_judged_by_its_rule_and_names_the_failing_subformula():
    runs = (outcome(1, True, 0.8), outcome(2, True, 0.2), outcome(3, False, -0.4), outcome(4, True, 1.0))
    loose = Case("task1", Cell(), PassRule(Verdict.PASS, 0.0, 0.75), runs)
    assert loose.met == 3 and loose.status is Status.PASSED
    strict = Case("task1", Cell(), PassRule(Verdict.PASS, 0.5, 0.75), runs)
    assert strict.met == 2 and strict.status is Status.FAILED
    msg = strict.message()
    assert "task1" in msg and "2/4" in msg and "seed 3" in msg and "F[0:50](R_g) violated, margin -0.40 m" in msg
    assert Case("task1", Cell(), PassRule(Verdict.ANY, -1.0, 1.0), runs).status is Status.PASSED


@pytest.mark.parametrize("text, line, col, what", [
    ("missions: [{mission: EX/task1.mission.yaml}]\ngrid: {wind: [{speed: 3}]}\n", 2, 15, "from"),
    ("missions: [{mission: EX/task1.mission.yaml}]\ngrid:\n  fault: [{battery: {at: 3}}]\n", 3, 21,
     "not supported by the SITL"),
    ("missions: [{mission: EX/task1.mission.yaml}]\ngrid:\n  fault: [{motor: {rotor: 5, efficiency: 0.8, at: 1}}]\n",
     3, 27, "out of range"),
    ("missions:\n  - mission: EX/task1.mission.yaml\n  - mission: EX/task1.mission.yaml\n", 3, 5, "used twice"),
    ("missions: [{mission: EX/nope.mission.yaml}]\n", 1, 22, "not found"),
    ("missions: [{world: EX/sar.world.yaml}]\n", 1, 12, "a world alone"),
    ("missions: [{mission: EX/task1.mission.yaml}]\nruns: 0\n", 2, 7, "out of range"),
    ("missions: [{mission: EX/task1.mission.yaml}]\npass: {pass_fraction: 1.5}\n", 2, 23, "out of range"),
    ("missions: [{mission: EX/task1.mission.yaml}]\nseeds: 3\n", 2, 8, "unknown field 'seeds'"),
    ("missions: [{mission: EX/task1.mission.yaml}]\ngrid: {turbulence: []}\n", 2, 20, "empty list"),
    ("missions: [{mission: EX/task1.mission.yaml}\n", 2, 1, "not valid YAML"),
])
def test_a_malformed_suite_is_refused_at_its_line_and_column(tmp_path, text, line, col, what):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        load_suite(p)
    assert e.value.where == f"{p}:{line}:{col}", str(e.value)
    assert what in str(e.value)


def test_the_cli_says_where_a_suite_is_wrong_with_exit_2_and_one_json_object(tmp_path, capsys):
    p = write(tmp_path, "missions: [{mission: EX/task1.mission.yaml}]\ngrid:\n  fault: [{battery: 0.5}]\n")
    assert main(["regress", str(p), "--json"]) == 2
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    d = json.loads(out[0])
    assert d["exit_code"] == 2 and re.fullmatch(re.escape(str(p)) + r":3:21", d["where"])
    assert "battery" in d["error"] and "motor" in d["expected"]


def test_flags_that_cannot_work_are_refused_before_anything_flies(tmp_path, capsys):
    suite = str(EXAMPLES / "examples.suite.yaml")
    assert main(["regress", suite, "--mcap"]) == 2
    assert main(["regress", suite, "--ray-cpus", "2"]) == 2
    assert main(["regress", suite, "--junit", str(tmp_path / "no" / "r.xml")]) == 2
    with pytest.raises(SystemExit) as e:
        main(["regress", suite, "--workers", "2", "--ray", "local"])
    assert e.value.code == 2
    assert "--mcap without --out" in capsys.readouterr().err


def test_an_empty_fault_axis_entry_is_no_fault(tmp_path):
    s = load_suite(write(tmp_path, "missions: [{mission: EX/task1.mission.yaml}]\ngrid: {fault: [none]}\n"))
    assert s.cells[0].fault == Fault() and s.cells[0].label() == "calm"
