import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from skyspec.missions import stl
from skyspec.missions.errors import HorizonError, UnknownRegionError, WorldError
from skyspec.missions.regions import Prism, convex_polygon
from skyspec.missions.spec import bind
from skyspec.missions.world import load_mission, load_world

from locations import EXAMPLES, ROOT

GOOD = textwrap.dedent("""\
    name: t
    origin: {lat: 22.5, lon: 114.0, alt: 10}
    workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}
    planar_altitude: 10
    start: {position: [5, 5]}
    regions:
      - {name: A, kind: target, aliases: [alpha], box: {x: [10, 20], y: [10, 20]}}
      - {name: B, kind: no_fly, polygon: [[50, 50], [60, 50], [55, 60]]}
    """)


def write(tmp_path, text, name="w.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", ["task1", "task2", "task3", "sar", "sar3"])
def test_every_example_loads(name):
    files = sorted(EXAMPLES.glob(f"{name}.*yaml"))
    assert files
    for f in files:
        w = load_world(f)
        assert w.hi[0] - w.lo[0] == 100 and w.hi[1] - w.lo[1] == 100 and w.planar
        assert -90 < w.origin.lat < 90


@pytest.mark.parametrize("name", ["task1", "task2", "task3", "sar"])
def test_mission_stl_binds_to_its_world(name):
    m = load_mission(EXAMPLES / f"{name}.mission.yaml")
    spec = bind(m.stl, m.world)
    assert m.instruction and stl.atoms(spec.formula)


def test_good_world_and_polygon_orientation(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    assert w.region("ALPHA").name == "A" and w.region("b").kind == "no_fly"
    A, b = w.region("B").shape.halfspaces(2)
    assert np.allclose(np.linalg.norm(A, axis=1), 1)
    assert w.region("B").shape.contains(np.array([55.0, 53.0, 10.0]))
    assert w.start.p == (5.0, 5.0, 10.0)


@pytest.mark.parametrize("edit,line,fragment", [
    (lambda s: s.replace("name: t\n", ""), 1, "missing field 'name'"),
    (lambda s: s.replace("workspace: {x: [0, 100], y: [0, 100], z: [0, 50]}", "workspace: {x: [0, 100], y: [0, 100]}"),
     3, "missing field 'z'"),
    (lambda s: s.replace("lat: 22.5", "lat: north"), 2, "origin.lat: expected a number"),
    (lambda s: s.replace("lat: 22.5", "lat: 122.5"), 2, "latitude 122.5 out of range"),
    (lambda s: s.replace("name: B,", "name: alpha,"), 8, "already used by region"),
    (lambda s: s.replace("x: [10, 20]", "x: [90, 120]"), 7, "extends outside the workspace"),
    (lambda s: s.replace("kind: target", "kind: lake"), 7, "unknown kind 'lake'"),
    (lambda s: s.replace("[[50, 50], [60, 50], [55, 60]]", "[[50, 50], [60, 60], [60, 50], [50, 60]]"),
     8, "not convex"),
    (lambda s: s + "colour: red\n", 9, "unknown field 'colour'"),
    (lambda s: s.replace("start: {position: [5, 5]}", "start: {position: [500, 5]}"), 5, "outside the workspace"),
    (lambda s: s.replace("x: [10, 20]", "x: [20, 10]"), 7, "empty interval"),
    (lambda s: s + "name: again\n", 9, "duplicate key 'name'"),
])
def test_bad_world_names_file_line_and_field(tmp_path, edit, line, fragment):
    p = write(tmp_path, edit(GOOD))
    with pytest.raises(WorldError if "duplicate" not in fragment else Exception) as e:
        load_world(p)
    assert fragment in str(e.value)
    assert e.value.where.startswith(f"{p}:{line}:")


def test_unknown_region_lists_close_matches(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    with pytest.raises(UnknownRegionError) as e:
        bind("F[0:10](alpah)", w)
    assert "alpha" in e.value.candidates and e.value.where == "stl:1:9"


def test_a_name_without_the_space_before_its_number_is_the_same_name():
    w = load_world(Path(__file__).parent.parent / "missions" / "examples" / "sar.world.yaml")
    assert w.region("area1").name == w.region("Rescue Area 1").name == w.region("r_s1").name == "R_s1"
    assert w.find("area12") is None


def test_bounds_checked_against_horizon(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    with pytest.raises(HorizonError):
        bind("F[0:70](A)", w, horizon=60)
    assert bind("F[0:60](A)", w, horizon=60).horizon == 60


def test_self_intersecting_polygon_refused():
    with pytest.raises(WorldError, match="not convex or intersects"):
        convex_polygon([[0, 0], [10, 10], [10, 0], [0, 10]], where="x")
    with pytest.raises(WorldError, match="not convex"):
        convex_polygon([[0, 0], [10, 0], [10, 10], [5, 2], [0, 10]], where="x")


def test_prism_depth_and_signed_distance():
    box = Prism.box(0, 10, 0, 10, 0, 5)
    assert box.depth(np.array([5.0, 5.0, 2.5])) == pytest.approx(2.5)
    assert box.signed_distance(np.array([13.0, 14.0, 2.0]))[0] == pytest.approx(5.0)
    assert box.signed_distance(np.array([5.0, 9.0, 2.0]))[0] == pytest.approx(-1.0)


def test_latlon_polygon_is_converted_exactly(tmp_path):
    from skyspec.missions.geodesy import GeoPoint, LocalFrame
    f = LocalFrame(GeoPoint(22.5, 114.0, 10))
    pts = [f.from_enu([x, y, 0.0]) for x, y in [(30, 30), (40, 30), (40, 40), (30, 40)]]
    ll = ", ".join(f"[{lat:.10f}, {lon:.10f}]" for lat, lon, _ in pts)
    text = GOOD.replace("polygon: [[50, 50], [60, 50], [55, 60]]", f"polygon_latlon: [{ll}]")
    w = load_world(write(tmp_path, text))
    lo, hi = w.region("B").shape.bounds()
    np.testing.assert_allclose(lo[:2], [30, 30], atol=1e-3)
    np.testing.assert_allclose(hi[:2], [40, 40], atol=1e-3)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "skyspec.gcs", *args], capture_output=True, text=True, cwd=ROOT)


def test_cli_world_check_accepts_examples_and_rejects_bad(tmp_path):
    for f in EXAMPLES.glob("*.yaml"):
        if f.name.endswith(".suite.yaml"):       # a regression suite, not a world (tests/test_regress_suite.py)
            continue
        r = run_cli("world", "check", str(f))
        assert r.returncode == 0, r.stderr
    bad = write(tmp_path, GOOD.replace("kind: target", "kind: lake"))
    r = run_cli("world", "check", str(bad))
    assert r.returncode == 2 and f"{bad}:7:" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("world", "check", str(tmp_path / "missing.yaml"), "--json")
    assert r.returncode == 2 and json.loads(r.stdout)["error"] == "file not found"


def test_cli_stl_parse_json_and_error():
    r = run_cli("stl", "parse", "F[0:60](rescue area 1)&G[0:60](~R_nf1)", "--world",
                str(EXAMPLES / "sar.world.yaml"), "--json")
    d = json.loads(r.stdout)
    assert d["canonical"] == "F[0:60](R_s1)&G[0:60](~R_nf1)"
    assert {a["role"] for a in d["atoms"]} == {"task", "safety"}
    r = run_cli("stl", "parse", "F[0:3](a")
    assert r.returncode == 2 and "stl:1:" in r.stderr


def test_cli_stl_robustness_of_a_trace(tmp_path):
    trace = tmp_path / "t.csv"
    trace.write_text("t,x,y,z\n" + "\n".join(f"{k},{5 + 4.5 * k},50,10" for k in range(21)))
    r = run_cli("stl", "robustness", "F_[0,20] R_g & G_[0,20] !R_o", "--trace", str(trace),
                "--world", str(EXAMPLES / "task3.mission.yaml"), "--json")
    d = json.loads(r.stdout)
    assert d["robustness"] < 0 and not d["satisfied"]  # the straight line crosses the obstacle
    bad = tmp_path / "b.csv"
    bad.write_text("t,x,y\n0,1,2\n")
    r = run_cli("stl", "robustness", "F_[0,0] R_g", "--trace", str(bad),
                "--world", str(EXAMPLES / "task3.mission.yaml"))
    assert r.returncode == 2 and "missing columns" in r.stderr


def test_cli_stl_robustness_without_world_reads_atom_signals(tmp_path):
    trace = tmp_path / "s.csv"
    trace.write_text("t,a,b\n0,-1,2\n1,3,-4\n2,0.5,1\n")
    r = run_cli("stl", "robustness", "F[0:2](a) & G[0:1](b)", "--trace", str(trace), "--json")
    d = json.loads(r.stdout)
    assert d["robustness"] == -4.0
    r = run_cli("stl", "robustness", "F[0:2](c)", "--trace", str(trace))
    assert r.returncode == 2 and "missing columns ['c']" in r.stderr


def test_roles_of_leaves_regions_and_the_flight_envelope(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    spec = bind("G[0:9](z <= 30 & vx <= 3) & F[0:9](A & x >= 12) & G[0:9](~B)", w)
    leaves = {stl.to_dataset(n): spec.role(n) for _, n in stl.walk(spec.formula)
              if isinstance(n, (stl.Atom, stl.Linear))}
    assert leaves == {"z <= 30": "safety", "vx <= 3": "safety", "A": "task", "x >= 12": "task", "B": "safety"}
    g_env, f_task, g_nfz = spec.formula.children
    assert spec.all_safety(g_env) and spec.all_safety(g_nfz) and not spec.has_safety(f_task)
    assert spec.has_safety(spec.formula) and not spec.all_safety(spec.formula)
