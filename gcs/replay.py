"""A recorded session read back from its MCAP log (the station's logbook) for replay: the
planned path, the last flight's track on the log's clock, the vehicle's modes and status text,
the STL and the verification. No Qt here; the window renders it with a time slider."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from skyspec.missions.errors import InputError

PROTO_TOPICS = ("/telemetry/pose", "/statustext", "/station/log")


@dataclass(frozen=True)
class Replay:
    """A session log read back for the window's replay: the flown track, the last plan, modes, verdicts."""
    path: Path
    t: np.ndarray                      # (N,) s from the first telemetry sample
    p: np.ndarray                      # (N, 3) flown, world ENU metres
    planned: np.ndarray | None = None  # (K, 3) the last plan's path
    planned_t: np.ndarray | None = None
    stl: str | None = None
    instruction: str | None = None
    verification: dict | None = None
    modes: tuple[tuple[float, str], ...] = ()
    status: tuple[tuple[float, str], ...] = ()
    notes: tuple[str, ...] = field(default=())
    real_flight: dict | None = None    # the last flight of the vehicle, judged against the STL
    flights: int = 0                   # flights in the log; t and p are the last one's

    def __len__(self) -> int:
        return len(self.t)

    def mode_at(self, t: float) -> str:
        """The flight mode the vehicle was in at time ``t``."""
        now = [m for s, m in self.modes if s <= t]
        return now[-1] if now else "-"


def load(path: str | Path) -> Replay:
    """Read a station log (also one cut off mid-write) for replay; a located error when it is not one."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no log file {path}", where=str(path), expected="an MCAP file the station wrote")
    t, p, modes, status, notes = [], [], [], [], []
    last: dict[str, dict] = {}
    try:
        with open(path, "rb") as f:
            protobuf, decoders = DecoderFactory(), {}
            for schema, channel, message in make_reader(f).iter_messages():
                topic = channel.topic
                if channel.message_encoding == "protobuf" and topic in PROTO_TOPICS:
                    if channel.id not in decoders:
                        decoders[channel.id] = protobuf.decoder_for(channel.message_encoding, schema)
                    decoded = decoders[channel.id](message.data)
                if channel.message_encoding == "json":
                    record = json.loads(message.data)
                    if topic == "/verification":      # a SITL verification, its first attempt, or a flight judged
                        topic = next((f"/verification/{k}" for k in ("real_flight", "first_attempt") if k in record),
                                     topic)
                    last[topic] = record
                    if topic == "/telemetry/mode":
                        modes.append((message.log_time, last[topic]["mode"]))
                elif topic == "/telemetry/pose":
                    q = decoded.pose.position
                    t.append(message.log_time)
                    p.append((q.x, q.y, q.z))
                elif topic == "/statustext":
                    status.append((message.log_time, decoded.message))
                elif topic == "/station/log":
                    notes.append(decoded.message)
    except (McapError, OSError, ValueError) as e:
        raise InputError(f"cannot read {path} as an MCAP log: {e}", where=str(path),
                         expected="an MCAP file the station wrote") from None
    flights = _flights(t, p)
    if flights:
        t, p = t[flights[-1]:], p[flights[-1]:]
    t0 = t[0] if t else 0
    sec = lambda ns: (ns - t0) / 1e9
    plan = (last.get("/plan") or {}).get("trajectory")
    stl_rec = last.get("/stl") or {}
    return Replay(path, np.array([sec(x) for x in t]), np.asarray(p, dtype=float).reshape(-1, 3),
                  np.asarray(plan["p"], dtype=float) if plan else None,
                  np.asarray(plan["t"], dtype=float) if plan and "t" in plan else None,
                  stl_rec.get("repaired") or stl_rec.get("original"), (last.get("/instruction") or {}).get("text"),
                  last.get("/verification"), tuple((sec(s), m) for s, m in modes),
                  tuple((sec(s), m) for s, m in status), tuple(notes),
                  (last.get("/verification/real_flight") or {}).get("real_flight"), len(flights))


MAX_SPEED = 30.0    # m/s: faster than any multirotor of this class
MAX_GAP_S = 5.0     # s without telemetry: another flight (a flight streams at 2 Hz or more)


def _flights(t: list[int], p: list[tuple]) -> list[int]:
    """Where each logged flight's telemetry starts (t in ns). The logbook writes each flight after
    the one before it (``Logbook.telemetry``): a new flight is where the track jumps further than
    a vehicle can fly in the time between, or resumes after a silence."""
    starts = []
    for i in range(len(t)):
        dt = (t[i] - t[i - 1]) / 1e9 if i else math.inf
        step = float(np.linalg.norm(np.subtract(p[i], p[i - 1]))) if i else 0.0
        if dt > MAX_GAP_S or (step > 2.0 and step > MAX_SPEED * dt):
            starts.append(i)
    return starts
