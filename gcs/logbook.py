"""One MCAP file per run, readable by Foxglove.

Protobuf channels use the foxglove schemas (SceneUpdate for regions and fence, GeoJSON for the
map, PosesInFrame for the planned trajectory, LocationFix / PoseInFrame for telemetry,
FrameTransform world -> base_link on /tf, Log for STATUSTEXT and the station's notes); the
station's own records (instruction, STL, diagnosis, repair, plan, mission items, verification,
battery, mode, progress, ...) are JSON channels whose JSON schemas name their typed fields
(``gcs.log_schemas``). Every timestamp is in ns since the Unix epoch: a stage record at the
moment it is written, and never before anything already in the log (a verdict comes after the
flight it judges); telemetry on the vehicle clock. Each topic's log times are strictly
increasing, and so are all log times within every chunk. The .plan is attached, and so is a
note of these conventions.

Crash-safe: chunks are small and every stage record (and at least once a second anything
else) is flushed to the file, so a station killed with kill -9 leaves a log whose records up
to the last flush are readable by a streaming reader (``readable``), only the summary missing.
"""
from __future__ import annotations

import json
import math
import struct
import threading
import time
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.GeoJSON_pb2 import GeoJSON
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from skyspec.missions import mission_items as mi
from skyspec.missions.world import World

from .flight import Flight
from .log_schemas import CONVENTIONS, schema_of

FRAME = "world"            # the world's local ENU frame (x east, y north, z up)
BODY = "base_link"         # the vehicle body (x forward, y left, z up), child of FRAME on /tf
CHUNK_BYTES = 64 * 1024    # small chunks: a crash loses at most the chunk in progress
FLUSH_S = 1.0              # telemetry is flushed at least this often
_COLORS = {"obstacle": (0.8, 0.1, 0.1, 0.5), "no_fly": (0.9, 0.2, 0.1, 0.4), "geofence": (0.2, 0.2, 0.9, 0.2),
           "home": (0.1, 0.6, 0.1, 0.4)}
_TASK_COLOR = (0.1, 0.5, 0.9, 0.4)
# MAV_SEVERITY 0..7 -> foxglove.Log level (1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL)
_LOG_LEVEL = {0: 5, 1: 5, 2: 5, 3: 4, 4: 3, 5: 2, 6: 2, 7: 1}


def _ts(ns: int) -> Timestamp:
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


class Logbook:
    """Open, write records as the run goes, ``close()`` (or use as a context manager)."""

    def __init__(self, path: str | Path, start_ns: int | None = None):
        self.path = Path(path)
        self._f = open(self.path, "wb")
        self._lock = threading.RLock()   # the live telemetry arrives on the link's threads
        self._w = Writer(self._f, compression=CompressionType.ZSTD, chunk_size=CHUNK_BYTES)
        self._w.start(profile="", library="skyspec")
        self._flushed = time.monotonic()
        self.start_ns = time.time_ns() if start_ns is None else start_ns
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._last: dict[str, int] = {}
        self._latest = self.start_ns - 1     # the latest log time written
        self._chunk_max = -1                 # the latest log time in the chunk in progress
        # A metadata record and an attachment from the start: the summary never points at an
        # empty metadata or attachment index (which MCAP checkers call an error).
        self._w.add_metadata("skyspec", {"frame": FRAME, "body_frame": BODY, "times": "ns since the Unix epoch"})
        self._w.add_attachment(create_time=self.start_ns, log_time=self.start_ns, name="conventions.md",
                               media_type="text/markdown", data=CONVENTIONS.encode())

    # ------------------------------------------------------------------ plumbing

    def now(self) -> int:
        """The log time of a record written now: the clock, and never before what the log holds."""
        with self._lock:
            return max(time.time_ns(), self._latest + 1)

    def _stamp(self, topic: str, ns: int | None) -> int:
        ns = self.now() if ns is None else int(ns)
        last = self._last.get(topic)
        if last is not None and ns <= last:
            ns = last + 1
        self._last[topic] = ns
        return ns

    def _write(self, channel: int, t: int, data: bytes) -> None:
        """A message; a new chunk starts where time goes back (a flight's record written after
        its live samples), so that log times increase within every chunk."""
        if t < self._chunk_max:
            self.flush()
        self._w.add_message(channel, log_time=t, data=data, publish_time=t)
        self._chunk_max = max(self._chunk_max, t)
        self._latest = max(self._latest, t)

    def _channel(self, topic: str, encoding: str, schema_key: str, make_schema) -> int:
        if topic not in self._channels:
            if schema_key not in self._schemas:
                self._schemas[schema_key] = make_schema()
            self._channels[topic] = self._w.register_channel(topic, encoding, self._schemas[schema_key])
        return self._channels[topic]

    def proto(self, topic: str, message, ns: int | None = None) -> None:
        """Write a protobuf message on ``topic`` (its schema registered on first use) at ``ns`` or now."""
        cls = type(message)
        with self._lock:
            if self._f.closed:
                return
            ch = self._channel(topic, "protobuf", cls.DESCRIPTOR.full_name, lambda: register_schema(self._w, cls))
            t = self._stamp(topic, ns)
            self._write(ch, t, message.SerializeToString())
            if time.monotonic() - self._flushed >= FLUSH_S:
                self.flush()

    def record(self, topic: str, payload: dict, ns: int | None = None) -> None:
        """A JSON record on a topic that ``gcs.log_schemas`` describes."""
        schema = schema_of(topic)
        with self._lock:
            ch = self._channel(topic, "json", schema["title"], lambda: self._w.register_schema(
                schema["title"], "jsonschema", json.dumps(schema).encode()))
            t = self._stamp(topic, ns)
            self._write(ch, t, json.dumps(_clean(payload), allow_nan=False).encode())
            self.flush()   # a stage's record is on disk before the next stage starts

    def flush(self) -> None:
        """The chunk in progress and everything before it to the file (the OS keeps it when
        the process dies)."""
        with self._lock:
            if not self._f.closed:
                self._w.flush()
                self._flushed = time.monotonic()
                self._chunk_max = -1

    def live(self, kind: str, row: tuple, home) -> None:
        """A telemetry position as it arrives (a Recorder listener), on /telemetry/live at the
        station's clock: what a crash mid-flight keeps. The flight's full record follows it."""
        if kind != "rows":
            return
        t, lat, lon, rel_alt = row[:4]
        ns = time.time_ns()          # when it arrived (a new chunk starts if that is before the last record)
        alt = rel_alt + (home.alt if home is not None else 0.0)
        self.proto("/telemetry/live", LocationFix(timestamp=_ts(ns), frame_id=FRAME, latitude=lat, longitude=lon,
                                                  altitude=alt), ns)

    def at(self, seconds: float) -> int:
        """Run-relative seconds -> log time (ns)."""
        return self.start_ns + int(round(seconds * 1e9))

    # ------------------------------------------------------------------ the run

    def instruction(self, text: str | None, source: str = "operator") -> None:
        """Record the operator's instruction and where it came from (typed, spoken, a mission file)."""
        self.record("/instruction", {"text": text, "source": source})

    def stl(self, original: str, repaired: str | None = None, paper: str | None = None) -> None:
        """Record the STL flown: as given, as repaired, and in the paper's notation."""
        self.record("/stl", {"original": original, "repaired": repaired, "paper": paper})

    def diagnosis(self, payload: dict) -> None:
        """Record why the STL was infeasible."""
        self.record("/diagnosis", payload)

    def repair(self, payload: dict) -> None:
        """Record the repair proposed or applied."""
        self.record("/repair", payload)

    def plan(self, plan_dict: dict, world: World) -> None:
        """Record the plan, and its trajectory as poses the 3D panel draws."""
        self.record("/plan", plan_dict)
        traj = plan_dict["trajectory"]
        poses = [Pose(position=Vector3(x=p[0], y=p[1], z=p[2]), orientation=Quaternion(w=1.0)) for p in traj["p"]]
        t = self.now()
        self.proto("/plan/trajectory", PosesInFrame(timestamp=_ts(t), frame_id=FRAME, poses=poses), t)

    def mission(self, mission: mi.WaypointMission, plan_path: str | Path | None = None) -> None:
        """Record the compiled mission items, and its QGroundControl .plan as an attachment when given."""
        self.record("/mission/items", {"home": vars(mission.home) if mission.home else None,
                                       "items": [{**it.to_mavlink(i), "name": it.name, "t": it.t}
                                                 for i, it in enumerate(mission.items)],
                                       "geofence_notes": list(mission.geofence.notes)})
        if plan_path is not None:
            data = Path(plan_path).read_bytes()
            with self._lock:
                t = self.now()
                self._w.add_attachment(create_time=t, log_time=t, name=Path(plan_path).name,
                                       media_type="application/json", data=data)

    def scene(self, world: World, mission: mi.WaypointMission | None = None) -> None:
        """Regions (and the fence) as a SceneUpdate in the local frame and as GeoJSON on the map."""
        t = self.now()
        entities = [self._region_entity(r, t) for r in world.regions]
        if mission is not None:
            entities += [self._fence_entity(world, i, p, t) for i, p in enumerate(mission.geofence.polygons)]
        self.proto("/world/regions", SceneUpdate(entities=entities), t)
        features = [_feature(world, r.shape.vertices, {"name": r.name, "kind": r.kind}) for r in world.regions]
        if mission is not None:
            for p in mission.geofence.polygons:
                ring = [[lon, lat] for lat, lon in p.vertices]
                features.append({"type": "Feature", "properties": {"name": p.name or "fence",
                                 "kind": "fence inclusion" if p.inclusion else "fence exclusion"},
                                 "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]}})
        collection = json.dumps({"type": "FeatureCollection", "features": features})
        self.proto("/world/geojson", GeoJSON(geojson=collection), t)

    def _region_entity(self, r, t: int) -> SceneEntity:
        c = Color(**dict(zip("rgba", _COLORS.get(r.kind, _TASK_COLOR))))
        lo, hi = r.shape.bounds()
        e = SceneEntity(timestamp=_ts(t), frame_id=FRAME, id=r.name)
        if r.shape.is_box:
            mid, size = (lo + hi) / 2, hi - lo
            e.cubes.append(CubePrimitive(pose=Pose(position=Vector3(x=mid[0], y=mid[1], z=mid[2]),
                                                   orientation=Quaternion(w=1.0)),
                                         size=Vector3(x=size[0], y=size[1], z=size[2]), color=c))
        else:
            for z in (lo[2], hi[2]):
                e.lines.append(LinePrimitive(type=LinePrimitive.LINE_LOOP, thickness=0.3, color=c,
                                             pose=Pose(orientation=Quaternion(w=1.0)),
                                             points=[Point3(x=x, y=y, z=z) for x, y in r.shape.vertices]))
        return e

    def _fence_entity(self, world: World, i: int, poly: mi.FencePolygon, t: int) -> SceneEntity:
        """A fence polygon as a line loop on the ground (PX4 fences have no altitude band)."""
        lat, lon = np.array(poly.vertices).T
        enu = world.frame.to_enu(lat, lon, world.origin.alt)
        color = Color(r=0.1, g=0.8, b=0.1, a=1.0) if poly.inclusion else Color(r=0.9, g=0.0, b=0.0, a=1.0)
        e = SceneEntity(timestamp=_ts(t), frame_id=FRAME, id=f"fence/{i}/{poly.name or 'polygon'}")
        e.lines.append(LinePrimitive(type=LinePrimitive.LINE_LOOP, thickness=0.4, color=color,
                                     pose=Pose(orientation=Quaternion(w=1.0)),
                                     points=[Point3(x=x, y=y, z=0.0) for x, y, _ in enu]))
        return e

    def telemetry(self, flight: Flight, world: World, t_offset: float | None = None) -> None:
        """Every sample at run time ``t_offset + (vehicle time - first sample time)``; without
        ``t_offset`` the flight ends now; never before the end of the flight logged before it.
        Written in time order across its topics."""
        if not len(flight):
            return
        t0 = float(flight.t[0])
        if t_offset is None:
            t_offset = (self.now() - self.start_ns) / 1e9 - (float(flight.t[-1]) - t0)
        # A SITL flight at 20x spans more vehicle time than wall time: placed from when it began, it
        # reaches past the start of the next flight. That one then goes after it, whole, rather than
        # having its first samples squeezed 1 ns apart (each topic's times increase).
        with self._lock:
            last = self._last.get("/telemetry/pose")
        if last is not None and self.at(t_offset) <= last:
            t_offset += (last - self.at(t_offset)) / 1e9 + 1e-3
        # A sample that came before the first position (vehicle time unknown then) is put at it.
        ns = lambda t: self.at(t_offset + max(t, t0) - t0)
        p, _ = flight.local(world)
        alt = flight.rel_alt + flight.home.alt
        att = np.asarray(flight.attitude, dtype=float).reshape(-1, 5)
        nearest = np.clip(np.searchsorted(att[:, 0], flight.t), 0, max(len(att) - 1, 0))
        out = []        # (log time, topic, proto message or JSON payload)
        for i, t in enumerate(flight.t):
            stamp = ns(t)
            q = _enu_flu(att[nearest[i], 1:]) if len(att) else (1.0, 0.0, 0.0, 0.0)
            position = Vector3(x=p[i, 0], y=p[i, 1], z=p[i, 2])
            rotation = Quaternion(w=q[0], x=q[1], y=q[2], z=q[3])
            out += [(stamp, "/telemetry/location", LocationFix(timestamp=_ts(stamp), frame_id=FRAME,
                                                               latitude=flight.lat[i], longitude=flight.lon[i],
                                                               altitude=alt[i])),
                    (stamp, "/telemetry/pose", PoseInFrame(timestamp=_ts(stamp), frame_id=FRAME,
                                                           pose=Pose(position=position, orientation=rotation))),
                    (stamp, "/tf", FrameTransform(timestamp=_ts(stamp), parent_frame_id=FRAME, child_frame_id=BODY,
                                                  translation=position, rotation=rotation))]
        out += [(ns(t), "/telemetry/battery", {"voltage_v": volts, "remaining": remaining})
                for t, volts, remaining in flight.battery]
        out += [(ns(t), "/telemetry/mode", {"mode": mode}) for t, mode in flight.modes]
        out += [(ns(t), "/mission/progress", {"current": current, "total": total})
                for t, current, total in flight.progress]
        out += [(ns(t), "/statustext", Log(timestamp=_ts(ns(t)), level=_LOG_LEVEL.get(int(severity), 2),
                                           message=text, name="vehicle")) for t, severity, text in flight.status]
        with self._lock:
            for stamp, topic, message in sorted(out, key=lambda m: m[0]):
                if isinstance(message, dict):
                    self.record(topic, message, stamp)
                else:
                    self.proto(topic, message, stamp)

    def verification(self, payload: dict, ns: int | None = None) -> None:
        """Record a verification's (or a flight's) verdict, after the flight it judges."""
        self.record("/verification", payload, ns)

    def note(self, text: str, level: int = 2, ns: int | None = None) -> None:
        """A station message (foxglove.Log) next to the vehicle's STATUSTEXT."""
        t = self.now() if ns is None else ns
        self.proto("/station/log", Log(timestamp=_ts(t), level=level, message=text, name="skyspec"), t)

    def close(self) -> Path:
        """Finish the MCAP (summary and index) and close the file; its path."""
        with self._lock:
            if not self._f.closed:
                self._w.finish()
                self._f.close()
        return self.path

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


def _enu_flu(q_ned_frd) -> tuple[float, float, float, float]:
    """MAVLink attitude (body FRD in NED, w x y z) -> body FLU in ENU, the frame of the scene."""
    w, x, y, z = q_ned_frd
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    m = _NED_TO_ENU @ r @ _FLU_TO_FRD
    qw = 0.5 * np.sqrt(max(1.0 + np.trace(m), 1e-12))
    # Shepperd's method, the branch with the largest diagonal term, for numerical safety.
    i = int(np.argmax([np.trace(m), m[0, 0], m[1, 1], m[2, 2]]))
    if i == 0:
        return (qw, (m[2, 1] - m[1, 2]) / (4 * qw), (m[0, 2] - m[2, 0]) / (4 * qw), (m[1, 0] - m[0, 1]) / (4 * qw))
    j, k = (i % 3) + 1, ((i + 1) % 3) + 1
    a, b, c = i - 1, j - 1, k - 1
    t = 0.5 * np.sqrt(max(1.0 + m[a, a] - m[b, b] - m[c, c], 1e-12))
    v = [0.0, 0.0, 0.0]
    v[a] = t
    v[b] = (m[b, a] + m[a, b]) / (4 * t)
    v[c] = (m[c, a] + m[a, c]) / (4 * t)
    return ((m[c, b] - m[b, c]) / (4 * t), *v)


def _feature(world: World, vertices, props: dict) -> dict:
    v = np.asarray(vertices, dtype=float)
    lat, lon, _ = world.frame.from_enu(np.column_stack([v, np.zeros(len(v))]))
    ring = [[float(b), float(a)] for a, b in zip(lat, lon)]
    return {"type": "Feature", "properties": props, "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]}}


def _clean(o):
    """JSON-ready: arrays to lists, NaN/inf to null (JSON has no NaN)."""
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, np.ndarray):
        return _clean(o.tolist())
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


class LogbookError(ValueError):
    """A log that fails ``validate``: a record pointing at an unknown channel or schema, log times out of order,
    a summary that disagrees with the records."""
    pass


def readable(path: str | Path) -> tuple[list[tuple[str, int, bytes]], bool]:
    """The messages of a log that may have been cut off (the station killed mid-write), read
    with the mcap library's streaming reader up to the first incomplete record: ([(topic,
    log_time, data)], whether the file was complete)."""
    from mcap import records as r
    from mcap.exceptions import McapError
    from mcap.stream_reader import StreamReader

    channels, out = {}, []
    with open(path, "rb") as f:
        try:
            for rec in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec, r.Channel):
                    channels[rec.id] = rec.topic
                elif isinstance(rec, r.Message):
                    out.append((channels[rec.channel_id], rec.log_time, rec.data))
                elif isinstance(rec, r.Footer):
                    return out, True
        except (McapError, EOFError, ValueError, struct.error):   # the record cut off by the crash
            pass
    return out, False


def validate(path: str | Path) -> dict:
    """Container check: walk every record with CRCs validated (data section, chunks, attachments),
    and check that messages refer to known channels and schemas, that each channel's log times
    increase, and that the summary's statistics and attachment index agree with the records."""
    from mcap import records as r
    from mcap.stream_reader import StreamReader

    schemas, channels, counts, last = {0}, {}, {}, {}
    attachments, stats, att_index = [], None, []
    with open(path, "rb") as f:
        for rec in StreamReader(f, validate_crcs=True).records:
            if isinstance(rec, r.Schema):
                schemas.add(rec.id)
            elif isinstance(rec, r.Channel):
                if rec.schema_id not in schemas:
                    raise LogbookError(f"channel {rec.topic} refers to unknown schema {rec.schema_id}")
                channels[rec.id] = rec.topic
            elif isinstance(rec, r.Message):
                topic = channels.get(rec.channel_id)
                if topic is None:
                    raise LogbookError(f"message on unknown channel {rec.channel_id}")
                if rec.log_time <= last.get(topic, -1):
                    raise LogbookError(f"{topic}: log time {rec.log_time} does not increase")
                last[topic] = rec.log_time
                counts[topic] = counts.get(topic, 0) + 1
            elif isinstance(rec, r.Attachment):
                attachments.append(rec.name)
            elif isinstance(rec, r.AttachmentIndex):
                att_index.append(rec.name)
            elif isinstance(rec, r.Statistics):
                stats = rec
    if stats is None:
        raise LogbookError("no statistics record in the summary")
    by_id = {channels[c]: n for c, n in stats.channel_message_counts.items()}
    if by_id != counts or stats.message_count != sum(counts.values()):
        raise LogbookError(f"statistics disagree with the messages: {by_id} vs {counts}")
    if sorted(att_index) != sorted(attachments) or stats.attachment_count != len(attachments):
        raise LogbookError("attachment index disagrees with the attachments")
    return {"messages": counts, "attachments": attachments}
