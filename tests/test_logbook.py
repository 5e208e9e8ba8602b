"""The MCAP logbook: written, read back with the mcap reader, checked as a container."""
import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from skyspec.gcs.flight import Flight
from skyspec.gcs.log_schemas import schema_of
from skyspec.gcs.logbook import Logbook, LogbookError, validate
from skyspec.missions import qgc
from skyspec.missions.compile import compile_plan, to_global

from mcap_check import assert_clean, doctor_errors, schema_errors
from sample_plans import sar


def synthetic_flight(world, mission, plan):
    """A flight that follows the plan 1 s late, sampled at 5 Hz on the vehicle clock."""
    t = np.arange(0.0, 70.0, 0.2)
    tr = plan.trajectory
    p = np.stack([np.interp(t - 1.0, tr.t, tr.p[:, i]) for i in range(3)], axis=1)
    lat, lon, rel = np.array([to_global(world, mission.home, q) for q in p]).T
    return Flight(t + 100.0, lat, lon, rel, np.zeros((len(t), 3)), mission.home,
                  attitude=tuple((ti + 100.0, 1.0, 0.0, 0.0, 0.0) for ti in t[::5]),
                  battery=((100.0, 50.4, 1.0), (160.0, 49.8, 0.93)),
                  modes=((100.0, "TAKEOFF"), (101.0, "MISSION"), (165.0, "LAND")),
                  progress=((101.0, 1, 10), (130.0, 5, 10)),
                  status=((100.5, 6, "Takeoff detected"), (100.5, 4, "low battery")),
                  t_start=101.0)


@pytest.fixture()
def logfile(tmp_path):
    spec, plan = sar()
    c = compile_plan(plan, spec)
    plan_file = qgc.write_plan(c.mission, tmp_path / "sar.plan")
    path = tmp_path / "run.mcap"
    with Logbook(path) as log:
        log.instruction("Search the three rescue areas within 60 seconds.")
        log.stl(spec.dataset, None, spec.paper)
        log.scene(spec.world)
        log.plan(plan.to_dict(), spec.world)
        log.mission(c.mission, plan_file)
        log.scene(spec.world, c.mission)
        log.telemetry(synthetic_flight(spec.world, c.mission, plan), spec.world, t_offset=2.0)
        log.verification({"verdict": "PASS", "robustness": 0.9, "per_subformula": []}, log.at(80))
        log.note("verification passed")
    return path, spec, c


def test_logbook_reads_back_with_foxglove_schemas(logfile):
    path, spec, c = logfile
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        assert schemas["/world/regions"] == "foxglove.SceneUpdate"
        assert schemas["/world/geojson"] == "foxglove.GeoJSON"
        assert schemas["/plan/trajectory"] == "foxglove.PosesInFrame"
        assert schemas["/telemetry/location"] == "foxglove.LocationFix"
        assert schemas["/telemetry/pose"] == "foxglove.PoseInFrame"
        assert schemas["/statustext"] == "foxglove.Log"
        decoded = {}
        for _, ch, msg, proto in reader.iter_decoded_messages(topics=[t for t, s in schemas.items()
                                                                      if s.startswith("foxglove.")]):
            decoded.setdefault(ch.topic, []).append(proto)
        f.seek(0)
        records = {}
        ours = [t for t, s in schemas.items() if s.startswith("skyspec")]
        for _, ch, msg in make_reader(f).iter_messages(topics=ours):
            records.setdefault(ch.topic, []).append(json.loads(msg.data))
        f.seek(0)
        atts = list(make_reader(f).iter_attachments())
    poses = decoded["/plan/trajectory"][0].poses
    assert len(poses) == len(c.predicted)
    assert [poses[7].position.x, poses[7].position.y] == pytest.approx(records_plan_p(records, 7)[:2])
    regions = {e.id for e in decoded["/world/regions"][0].entities}
    assert regions == {r.name for r in spec.world.regions}
    with_fence = decoded["/world/regions"][-1].entities
    fence = [e for e in with_fence if e.id.startswith("fence/")]
    assert len(fence) == len(c.mission.geofence.polygons)
    workspace = next(e for e in fence if e.id.endswith("workspace")).lines[0].points
    assert {(round(p.x, 2), round(p.y, 2)) for p in workspace} == {(0, 0), (100, 0), (100, 100), (0, 100)}
    geo = json.loads(decoded["/world/geojson"][-1].geojson)
    assert {ft["properties"]["name"] for ft in geo["features"]} >= regions | {"workspace"}
    fixes = decoded["/telemetry/location"]
    assert len(fixes) == 350 and abs(fixes[0].latitude - c.mission.home.lat) < 1e-4
    assert [m.level for m in decoded["/statustext"]] == [2, 3]
    assert records["/stl"][0]["original"] == spec.dataset
    assert records["/mission/items"][0]["items"][0]["name"] == "NAV_TAKEOFF"
    assert records["/mission/items"][0]["items"][0]["param4"] is None          # NaN -> null
    assert records["/verification"][0]["verdict"] == "PASS"
    assert [r["mode"] for r in records["/telemetry/mode"]] == ["TAKEOFF", "MISSION", "LAND"]
    assert [a.name for a in atts] == ["conventions.md", "sar.plan"]
    attached = qgc.from_plan(json.loads(atts[1].data))
    assert [it.command for it in attached.items] == [it.command for it in c.mission.items]


def records_plan_p(records, k):
    return records["/plan"][0]["trajectory"]["p"][k]


def test_timestamps_are_ns_and_increase_per_topic(logfile):
    path, *_ = logfile
    report = validate(path)
    assert report["attachments"] == ["conventions.md", "sar.plan"]
    assert report["messages"]["/telemetry/location"] == 350
    with open(path, "rb") as f:
        times = {}
        for _, ch, msg in make_reader(f).iter_messages(log_time_order=False):
            times.setdefault(ch.topic, []).append(msg.log_time)
    for topic, ts in times.items():
        assert all(b > a for a, b in zip(ts, ts[1:])), topic
        assert ts[0] > 1.5e18, "log times are unix ns"
    loc = np.diff(times["/telemetry/location"])
    assert np.allclose(loc, 0.2e9, atol=10)                       # the vehicle clock, in ns
    # Two STATUSTEXTs in the same vehicle millisecond still get increasing times.
    assert len(times["/statustext"]) == 2


def test_validator_catches_a_corrupt_file(logfile, tmp_path):
    path, *_ = logfile
    data = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[0]
    inside = bytearray(data)
    inside[chunk.chunk_start_offset + chunk.chunk_length - 20] ^= 0xFF      # in a chunk's records
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(inside))
    with pytest.raises(Exception):
        validate(bad)
    data[len(data) // 2] ^= 0xFF                                            # wherever it lands
    bad.write_bytes(bytes(data))
    assert doctor_errors(bad)
    with pytest.raises(LogbookError):
        validate_truncated(path, tmp_path)


def validate_truncated(path, tmp_path):
    """A log whose statistics were tampered with must not pass."""
    from mcap.reader import make_reader as mk
    from mcap.writer import Writer
    out = tmp_path / "resummed.mcap"
    with open(path, "rb") as f, open(out, "wb") as g:
        r = mk(f)
        w = Writer(g)
        w.start()
        s = r.get_summary()
        ids = {}
        for sid, sc in s.schemas.items():
            ids[sid] = w.register_schema(sc.name, sc.encoding, sc.data)
        chans = {cid: w.register_channel(ch.topic, ch.message_encoding, ids[ch.schema_id])
                 for cid, ch in s.channels.items()}
        for _, ch, msg in r.iter_messages(log_time_order=False):
            w.add_message(chans[ch.id], msg.log_time, msg.data, msg.publish_time)
            w.add_message(chans[ch.id], msg.log_time, msg.data, msg.publish_time)   # a repeated time
        w.finish()
    return validate(out)


def _matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_attitude_goes_from_ned_frd_to_enu_flu():
    from skyspec.gcs.logbook import _enu_flu
    ned_to_enu = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])
    flu_to_frd = np.diag([1.0, -1.0, -1.0])
    rng = np.random.default_rng(0)
    for q in [*rng.normal(size=(50, 4)), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1), (0, 0.7071, 0.7071, 0)]:
        q = np.asarray(q, float) / np.linalg.norm(q)
        out = np.asarray(_enu_flu(q))
        assert abs(np.linalg.norm(out) - 1) < 1e-9
        assert np.allclose(_matrix(out), ned_to_enu @ _matrix(q) @ flu_to_frd, atol=1e-9)
    assert np.allclose(_enu_flu((1, 0, 0, 0)), (np.sqrt(0.5), 0, 0, np.sqrt(0.5)))   # facing north = ENU yaw 90


def test_the_log_passes_the_mcap_doctor_and_its_json_schemas(logfile):
    path, *_ = logfile
    assert_clean(path)
    assert schema_of("/mission/progress")["properties"]["total"] == {"type": "integer"}
    with open(path, "rb") as f:
        schemas = {s.name: json.loads(s.data) for s in make_reader(f).get_summary().schemas.values()
                   if s.encoding == "jsonschema"}
    assert all(s.get("properties") for s in schemas.values()), "every JSON schema names its fields"


def test_a_record_that_breaks_its_schema_is_caught(tmp_path):
    with Logbook(tmp_path / "bad.mcap") as log:
        log.record("/mission/progress", {"current": "three", "total": 40})
    assert schema_errors(tmp_path / "bad.mcap") and not doctor_errors(tmp_path / "bad.mcap")
    with Logbook(tmp_path / "x.mcap") as log, pytest.raises(KeyError, match="/no/such"):
        log.record("/no/such", {})


def test_verdicts_come_after_the_flight_and_the_vehicle_frame_follows_it(logfile, tmp_path):
    path, spec, c = logfile
    with open(path, "rb") as f:
        msgs = [(ch.topic, m.log_time, m.data) for _, ch, m in make_reader(f).iter_messages(log_time_order=False)]
    last_sample = max(t for topic, t, _ in msgs if topic.startswith("/telemetry/"))
    assert min(t for topic, t, _ in msgs if topic == "/station/log") > last_sample
    # A verdict written without a time goes after everything the log holds, whatever the clock.
    spec, plan = sar()
    with Logbook(tmp_path / "late.mcap") as log:
        log.telemetry(synthetic_flight(spec.world, c.mission, plan), spec.world, t_offset=1e4)
        log.verification({"verdict": "PASS"})
    with open(tmp_path / "late.mcap", "rb") as f:
        times = {ch.topic: m.log_time for _, ch, m in make_reader(f).iter_messages()}
    assert times["/verification"] > times["/telemetry/location"]
    assert_clean(tmp_path / "late.mcap")
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        tf = [p for _, ch, _, p in reader.iter_decoded_messages(topics=["/tf"])]
        f.seek(0)
        poses = [p for _, ch, _, p in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
            topics=["/telemetry/pose"])]
    assert len(tf) == len(poses) == 350
    assert {(t.parent_frame_id, t.child_frame_id) for t in tf} == {("world", "base_link")}
    xyz = lambda v: (v.x, v.y, v.z)  # noqa: E731
    assert all(xyz(t.translation) == xyz(p.pose.position) and (t.rotation.w, *xyz(t.rotation)) ==
               (p.pose.orientation.w, *xyz(p.pose.orientation)) and t.timestamp.seconds == p.timestamp.seconds
               and t.timestamp.nanos == p.timestamp.nanos for t, p in zip(tf, poses))


def test_a_flight_logged_over_the_one_before_goes_after_it_whole_and_replays_alone(tmp_path):
    """A 20x verification logged from when it began reaches past the start of the flight after it
    (placed to end now): the second goes after the first with its own sample spacing, not squeezed
    1 ns apart, and the replay is the second flight alone."""
    from skyspec.gcs import replay
    spec, plan = sar()
    c = compile_plan(plan, spec)
    first, second = synthetic_flight(spec.world, c.mission, plan), synthetic_flight(spec.world, c.mission, plan)
    with Logbook(tmp_path / "two.mcap") as log:
        log.telemetry(first, spec.world, t_offset=0.0)       # spans 70 s of the log from its start
        log.telemetry(second, spec.world)                    # "ends now": would begin 70 s back
    with open(tmp_path / "two.mcap", "rb") as f:
        t = np.array([m.log_time for _, _, m in make_reader(f).iter_messages(topics=["/telemetry/pose"])]) / 1e9
    assert len(t) == 2 * len(first)
    np.testing.assert_allclose(np.diff(t[len(first):]), np.diff(second.t), atol=1e-6)   # 0.2 s apart, kept
    assert t[len(first)] > t[len(first) - 1]
    r = replay.load(tmp_path / "two.mcap")
    assert r.flights == 2 and len(r) == len(second)
    np.testing.assert_allclose(r.t, second.t - second.t[0], atol=1e-6)
    assert_clean(tmp_path / "two.mcap")
