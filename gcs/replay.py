"""A recorded session read back from its MCAP log (the station's logbook) for replay: the
planned path, the flown track on the log's clock, the vehicle's modes and status text, the STL
and the verification. No Qt here; the window renders it with a time slider."""
from __future__ import annotations

import json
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

    def __len__(self) -> int:
        return len(self.t)

    def mode_at(self, t: float) -> str:
        now = [m for s, m in self.modes if s <= t]
        return now[-1] if now else "-"


def load(path: str | Path) -> Replay:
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
                    last[topic] = json.loads(message.data)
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
    t0 = t[0] if t else 0
    sec = lambda ns: (ns - t0) / 1e9  # noqa: E731
    plan = (last.get("/plan") or {}).get("trajectory")
    stl_rec = last.get("/stl") or {}
    return Replay(path, np.array([sec(x) for x in t]), np.asarray(p, dtype=float).reshape(-1, 3),
                  np.asarray(plan["p"], dtype=float) if plan else None,
                  np.asarray(plan["t"], dtype=float) if plan and "t" in plan else None,
                  stl_rec.get("repaired") or stl_rec.get("original"), (last.get("/instruction") or {}).get("text"),
                  last.get("/verification"), tuple((sec(s), m) for s, m in modes),
                  tuple((sec(s), m) for s, m in status), tuple(notes))
