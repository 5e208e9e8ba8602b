"""The safety gate without a vehicle: hostile files and numbers end in a located exit 2 (never a
traceback or a hang), linear predicates work in every verb, the time limit is a limit, a crash
leaves a readable log, a path through a wall between samples fails verification, and the
pre-flight identity checks refuse the wrong vehicle."""
import json

import numpy as np
import pytest

from skyspec.gcs.cli import main
from skyspec.missions.errors import InputError

from locations import EXAMPLES

TASK3 = (EXAMPLES / "task3.mission.yaml").read_text()
STL3 = 'stl: "G_[0,40] !R_o & F_[0,20] R_g"'


def cli(capsys, *argv):
    try:
        code = main([*map(str, argv), "--json"])
    except SystemExit as e:     # argparse refused a flag
        code = e.code
    out = capsys.readouterr().out
    return code, json.loads(out)


def _laughs() -> str:
    text, prev = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n', "a"
    for name in "bcdefghij":
        text += f"{name}: &{name} [" + ",".join(["*" + prev] * 9) + "]\n"
        prev = name
    return text


HOSTILE = {
    "laughs.yaml": (_laughs(), "expands to more than"),
    "recursive.yaml": ("world: &w\n  name: x\n  self: *w\n", "recursive"),
    "deep.yaml": ("world: " + "[" * 20000 + "]" * 20000 + "\n", "nested deeper"),
    "tag.yaml": (TASK3.replace("name: task3\n", "name: !custom task3\n", 1), "tag '!custom'"),
    "pytag.yaml": (TASK3.replace("name: task3\n", "name: !!python/object:os.system echo\n", 1), "tag"),
    "mapkey.yaml": (TASK3.replace("name: task3\n", "? [a, b]\n: 1\nname: task3\n", 1), "mapping key"),
    "self.mission.yaml": ('name: s\nstl: "F[0:5](R_g)"\nworld: self.mission.yaml\n', "mission file, not a world"),
    "dt.mission.yaml": (TASK3.replace("dt: 1.0", "dt: 1.0e+300"), "out of range"),
    "dt_text.mission.yaml": (TASK3.replace("dt: 1.0", "dt: 1e-3"), "YAML 1.1"),
    "tiny_dt.mission.yaml": (TASK3.replace("dt: 1.0", "dt: 1.0e-9"), "time step"),
    "alt.mission.yaml": (TASK3.replace("alt: 30.0", "alt: 1.0e+7"), "out of range"),
    "far.mission.yaml": (TASK3.replace("x: [0, 100]", "x: [0, 1.0e+9]"), "out of range"),
    "vmax.mission.yaml": (TASK3.replace("planar_altitude: 10.0", "planar_altitude: 10.0\n  vehicle: {v_max: 1.0e+6}"),
                          "out of range"),
}


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_world_files_are_refused_with_a_location(tmp_path, capsys, name):
    text, needle = HOSTILE[name]
    f = tmp_path / name
    f.write_text(text)
    code, d = cli(capsys, "world", "check", f)
    assert code == 2, d
    assert needle in d["error"] + (d["expected"] or "")
    assert d["where"].startswith(str(f))


def test_a_file_over_the_size_limit_is_refused_before_it_is_parsed(tmp_path, capsys):
    f = tmp_path / "big.world.yaml"
    f.write_text("name: big\n" + "# padding\n" * 120_000)
    code, d = cli(capsys, "world", "check", f)
    assert code == 2 and "larger than" in d["error"] and d["where"] == str(f)


def test_too_many_regions_are_refused(tmp_path, capsys):
    regions = "".join(f"    - {{name: r{i}, kind: obstacle, box: {{x: [1, 2], y: [1, 2]}}}}\n" for i in range(1001))
    f = tmp_path / "many.world.yaml"
    f.write_text("name: m\norigin: {lat: 0, lon: 0}\nworkspace: {x: [0, 100], y: [0, 100], z: [0, 50]}\n"
                 "start: {position: [50, 50, 10]}\nregions:\n" + regions)
    code, d = cli(capsys, "world", "check", f)
    assert code == 2 and "1001 regions" in d["error"]


@pytest.mark.parametrize("stl, needle, column", [
    ("F[0:20](nan*x >= 0)", "number nan", 9),
    ("F[0:20](inf*x >= 0)", "number inf", 9),
    ("F[0:20](1e300*x >= 0)", "number 1e+300", 9),
    ("F[0:20](x >= 1e999)", "bad term", 9),
    ("F[0:" + "9" * 5000 + "](R_g)", "5000 digits", 5),
])
def test_absurd_numbers_in_the_stl_are_located(tmp_path, capsys, stl, needle, column):
    f = tmp_path / "m.mission.yaml"
    f.write_text(TASK3.replace(STL3, f'stl: "{stl}"'))
    code, d = cli(capsys, "plan", "--mission", f, "--time-limit", 5)
    assert code == 2 and needle in d["error"]
    assert d["where"] == f"{f}:stl:1:{column}"


@pytest.mark.parametrize("args, where", [
    (["plan", "--seed", "-5"], "--seed"),
    (["plan", "--time-limit", "nan"], "--time-limit"),
    (["plan", "--time-limit", "inf"], "--time-limit"),
    (["plan", "--out", "/nonexistent/dir/p.json"], "--out"),
    (["repair", "--time-limit", "-1"], "--time-limit"),
    (["verify", "--runs", "1000000"], "--runs"),
    (["verify", "--wind-speed", "1e308"], "--wind-speed"),
    (["verify", "--speed", "0"], "--speed"),
    (["fly", "--gps-noise", "nan"], "--gps-noise"),
    (["fly", "--wind", "1e9,0"], "--wind"),
])
def test_absurd_flags_are_refused_before_any_work(capsys, args, where):
    code, d = cli(capsys, *args, "--mission", EXAMPLES / "task3.mission.yaml")
    assert code == 2 and d["exit_code"] == 2 and d["where"] == where


def test_non_utf8_trace_and_eval_files_are_located(tmp_path, capsys):
    trace, lines = tmp_path / "t.csv", tmp_path / "e.jsonl"
    trace.write_bytes(b"t,x,y,z\n0,\xff\xfe,1,1\n")
    lines.write_bytes(b'{"sentence": "\xff"}\n')
    code, d = cli(capsys, "stl", "robustness", "F[0:5](R_g)", "--trace", trace,
                  "--world", EXAMPLES / "task3.mission.yaml")
    assert code == 2 and "UTF-8" in d["error"] and d["where"] == str(trace)
    from skyspec.translator.evaluate import read_jsonl
    with pytest.raises(InputError, match="UTF-8"):
        read_jsonl(lines)


@pytest.mark.parametrize("text", ["reach the goal within -5 seconds", "reach the goal within minus 5 s",
                                  "hold the goal for -3 steps", "reach the goal within \u22125 seconds"])
def test_negative_durations_are_refused(text):
    from skyspec.translator.units import to_steps
    with pytest.raises(InputError, match="negative duration") as e:
        to_steps(text)
    assert e.value.where.startswith("instruction:1:")


@pytest.mark.parametrize("text", ["reach the goal in 5-10 seconds", "visit the goal - 130 sec later"])
def test_ranges_and_dashes_are_not_negative(text):
    from skyspec.translator.units import to_steps
    assert "steps" in to_steps(text)[0]


def test_a_speed_limit_in_a_mission_spec_is_diagnosed(tmp_path, capsys):
    """`G[0:40](vx <= 1)`: a linear safety predicate, not a region (was 'unknown region')."""
    f = tmp_path / "v.mission.yaml"
    f.write_text(TASK3.replace(STL3, 'stl: "G[0:40](vx <= 1) & F[0:20](R_g)"'))
    code, d = cli(capsys, "plan", "--mission", f, "--time-limit", 20)
    assert code == 3, d
    mus = {c["mu"] for c in d["diagnosis"]["conflicts"]}
    assert "vx <= 1" in mus and "R_g" in mus
    # x reaches 85 from 5 at <= 1 m/s: 80 s at least, so the earliest deadline is >= 80 steps
    assert d["diagnosis"]["earliest_steps"]["0.1"] >= 80


@pytest.mark.timeout(60)
def test_a_formula_too_large_for_the_time_limit_is_refused_up_front(capsys):
    stl = "&".join(["G[0:40](~R_o)"] * 2000) + "&F[0:40](R_g)"
    code, d = cli(capsys, "plan", "--mission", EXAMPLES / "task3.mission.yaml", "--spec", stl, "--time-limit", 20)
    assert code == 2 and "solver rows" in d["error"] and d["where"] == "spec"


def test_the_row_estimate_bounds_the_built_model():
    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_mission
    from skyspec.planner import PlanOptions
    from skyspec.planner.encoding import build
    from skyspec.planner.inputs import estimate_rows
    for name in ("task1", "task3", "sar"):
        m = load_mission(EXAMPLES / f"{name}.mission.yaml")
        spec, o = bind(m.stl, m.world), PlanOptions(time_limit=20)
        rows = len(build(m.world, spec, o).records)
        assert rows <= estimate_rows(m.world, spec, o) <= 2 * rows


# --------------------------------------------------------------------------- crash-safe logs

def test_a_log_cut_anywhere_keeps_every_flushed_record(tmp_path):
    """The bytes on disk after each flush, cut at any later offset (a kill -9 mid-write), read
    back with every record flushed before the cut."""
    from skyspec.gcs.logbook import Logbook, readable
    path = tmp_path / "run.mcap"
    log = Logbook(path)
    sizes = []
    for i in range(40):
        log.record("/instruction", {"text": str(i), "source": "x" * (i * 97 % 3000)})
        sizes.append(path.stat().st_size)
    log.close()
    data = path.read_bytes()
    rng = np.random.default_rng(0)
    for cut in rng.integers(sizes[0], len(data), 60):
        (tmp_path / "cut.mcap").write_bytes(data[:cut])
        msgs, complete = readable(tmp_path / "cut.mcap")
        flushed = sum(s <= cut for s in sizes)
        got = [int(json.loads(m[2])["text"]) for m in msgs if m[0] == "/instruction"]
        assert got[:flushed] == list(range(flushed)) and not complete
    assert [int(json.loads(m[2])["text"]) for m in readable(path)[0] if m[0] == "/instruction"] == list(range(40))


# --------------------------------------------------------------------------- clearance

def _flight(world, truth_xy, samples_xy):
    from skyspec.gcs.flight import Flight
    from skyspec.missions.geodesy import GeoPoint
    z = world.planar_altitude
    lat, lon, alt = world.frame.from_enu(np.column_stack([samples_xy, np.full(len(samples_xy), z)]))
    n = len(samples_xy)
    truth = np.column_stack([np.linspace(0, n - 1, len(truth_xy)), truth_xy, np.full(len(truth_xy), z)])
    home = GeoPoint(*map(float, world.frame.from_enu(np.array([0.0, 0.0, 0.0]))))
    return Flight(np.arange(n, dtype=float), lat, lon, alt - home.alt, np.zeros((n, 3)), home, t_start=0.0,
                  truth=truth)


def test_a_path_through_a_wall_between_samples_is_a_breach(tmp_path):
    """Samples once per second on either side of a 2 m wall; the SITL's 10 Hz track crosses it."""
    from skyspec.gcs.verify import clearance
    from skyspec.missions.world import load_mission
    f = tmp_path / "wall.mission.yaml"
    f.write_text(TASK3.replace("x: [35, 65], y: [25, 75]", "x: [49, 51], y: [25, 75]"))
    world = load_mission(f).world
    samples = np.array([[44.0, 50.0], [47.0, 50.0], [53.0, 50.0], [56.0, 50.0]])
    dense = np.column_stack([np.linspace(44, 56, 31), np.full(31, 50.0)])
    assert clearance(world, _flight(world, samples, samples)) is None       # the plan grid sees nothing
    b = clearance(world, _flight(world, dense, samples))
    assert b is not None and b.region == "R_o" and b.depth == pytest.approx(1.0, abs=0.2)


def test_a_breach_fails_the_run_even_when_the_stl_held():
    from skyspec.gcs.verify import Breach, Disturbance, Run
    from skyspec.missions.robustness import Report
    ok = Report(1.0, True, ())
    assert Run(Disturbance(), None, None, ok).passed
    r = Run(Disturbance(), None, None, ok, breach=Breach("R_o", 3.0, 0.8, 2))
    assert not r.passed and r.robustness == pytest.approx(-0.8) and r.to_dict()["breach"]["region"] == "R_o"


def test_the_offboard_stream_carries_the_geofence():
    from skyspec.missions.compile import offboard_stream
    from skyspec.missions.world import load_mission
    from skyspec.planner import plan
    m = load_mission(EXAMPLES / "task1.mission.yaml")
    s = offboard_stream(plan(m.world, m.stl), m.world)
    names = {p.name for p in s.fence.polygons}
    assert "workspace" in names and {r.name for r in m.world.of_kind("obstacle", "no_fly")} <= names


# --------------------------------------------------------------------------- identity

def test_the_wrong_vehicle_or_place_is_refused():
    from skyspec.gcs.preflight import PreflightError, check_vehicle
    from skyspec.missions.geodesy import GeoPoint, LocalFrame
    home = GeoPoint(22.5886, 113.9706, 30.0)
    quad = {"type": 2, "autopilot": 12}
    near = LocalFrame(home).from_enu(np.array([6.0, 6.0, 1.0]))
    offset = check_vehicle(GeoPoint(*map(float, near)), home, quad, "udp")["home_offset_m"]
    assert offset == pytest.approx(8.49, abs=0.01)
    far = LocalFrame(home).from_enu(np.array([1100.0, 0.0, 0.0]))
    with pytest.raises(PreflightError, match="1100.0 m horizontally"):
        check_vehicle(GeoPoint(*map(float, far)), home, quad, "udp")
    with pytest.raises(PreflightError, match="not a multirotor"):
        check_vehicle(home, home, {"type": 1, "autopilot": 12}, "udp")      # fixed wing
    with pytest.raises(PreflightError, match="not PX4"):
        check_vehicle(home, home, {"type": 2, "autopilot": 3}, "udp")       # ArduPilot
    with pytest.raises(PreflightError, match="no HEARTBEAT"):
        check_vehicle(home, home, None, "udp")
