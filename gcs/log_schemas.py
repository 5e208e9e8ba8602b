"""JSON schemas of the logbook's JSON channels: typed fields, so that Foxglove can plot them
and a reader can check a record. One schema per topic; a topic without one is refused."""
from __future__ import annotations

CONVENTIONS = """# skyspec log conventions

- Times: log and publish times in ns since the Unix epoch. Stage records (instruction, STL,
  plan, mission, verification, notes) carry the time they were written and never precede what
  the log already holds; flight telemetry is on the vehicle clock, placed where the flight ran.
- Frames: `world` is the mission world's local ENU frame (x east, y north, z up, metres) about
  its WGS84 origin; `base_link` is the vehicle body (x forward, y left, z up), given on `/tf`.
- Altitudes: `/telemetry/*` LocationFix altitudes are above the WGS84 ellipsoid; mission items
  (`/mission/items`) are MAVLink items: metres above home (frame 3) or above mean sea level
  (EGM96, frame 0); `home.alt` is above the ellipsoid.
- JSON channels: each schema (jsonschema) names its fields; null stands for a value that is not
  a finite number.
"""

NUM = {"type": ["number", "null"]}          # NaN and infinities are written as null
INT = {"type": "integer"}
STR = {"type": "string"}
OPT_STR = {"type": ["string", "null"]}
BOOL = {"type": "boolean"}
OBJ = {"type": "object"}
OPT_OBJ = {"type": ["object", "null"]}


def _obj(required: dict, optional: dict | None = None, **extra) -> dict:
    return {"type": "object", "properties": {**required, **(optional or {})}, "required": sorted(required), **extra}


def _list(items: dict) -> dict:
    return {"type": "array", "items": items}


_SUBFORMULA = _obj({}, {"id": STR, "formula": STR, "robustness": NUM, "role": STR, "kind": STR})
_CONFLICT = _obj({"node_id": STR, "mu": STR, "role": STR},
                 {"inequality": OPT_STR, "sigma": {"type": ["array", "null"], "items": INT}, "operator": OPT_STR,
                  "operator_id": OPT_STR, "kind": OPT_STR, "conjunct": OPT_STR,
                  "steps": {"type": ["array", "null"], "items": _list(INT)}})
_DIAGNOSIS = _obj({"method": STR, "explanation": STR},
                  {"seconds": NUM, "timings": OBJ, "groups": _list(STR), "conflicts": _list(_CONFLICT),
                   "earliest_steps": OBJ, "blocked": OBJ, "safety_only": BOOL})
_RUN = _obj({"verdict": {"enum": ["PASS", "FAIL"]}, "robustness": NUM},
            {"disturbance": _obj({}, {"wind": _list(NUM), "turbulence": INT, "gps_noise": NUM, "seed": INT}),
             "wall_s": NUM, "per_subformula": _list(_SUBFORMULA), "error": STR,
             "breach": _obj({"region": STR, "t": NUM, "depth_m": NUM}, {"samples": INT, "text": STR})})
_VERIFICATION = _obj({"verdict": {"enum": ["PASS", "FAIL"]}},
                     {"robustness": NUM, "stl": STR, "mode": STR, "per_subformula": _list(_SUBFORMULA),
                      "runs": INT, "passed": INT, "pass_fraction": NUM, "worst_margin": NUM,
                      "run_results": _list(_RUN), "diagnosis": OBJ, "suggestion": {}, "refined": OBJ})
_ITEM = _obj({"seq": INT, "frame": INT, "command": INT, "name": STR, "param1": NUM, "param2": NUM, "param3": NUM,
              "param4": NUM, "x": INT, "y": INT, "z": NUM},
             {"current": INT, "autocontinue": INT, "mission_type": INT, "t": NUM})

TOPICS: dict[str, dict] = {
    "/instruction": _obj({"text": OPT_STR, "source": STR}),
    "/stl": _obj({"original": STR}, {"repaired": OPT_STR, "paper": OPT_STR}),
    "/diagnosis": _DIAGNOSIS,
    "/repair": _obj({"status": {"enum": ["feasible", "repaired", "unrepairable", "infeasible"]}},
                    {"original_stl": STR, "repaired_stl": OPT_STR, "conflicts": _list(_CONFLICT),
                     "diagnosis": OPT_OBJ, "choices": _list(OBJ), "changes": _list(OBJ), "check": OPT_OBJ,
                     "safety_check": OBJ, "minimality": _list(OBJ), "message": STR, "timings": OBJ}),
    "/plan": _obj({"status": STR, "robustness": NUM,
                   "trajectory": _obj({"t": _list(NUM), "p": _list(_list(NUM)), "v": _list(_list(NUM))})},
                  {"stl": STR, "gamma": NUM, "solve_time_s": NUM, "first_feasible_s": NUM, "nodes": INT, "gap": NUM,
                   "binaries": INT, "rows": INT, "encoding": STR, "objective": NUM}),
    "/mission/items": _obj({"items": _list(_ITEM)},
                           {"home": {"type": ["object", "null"], "properties": {"lat": NUM, "lon": NUM, "alt": NUM}},
                            "geofence_notes": _list(STR)}),
    "/verification": _obj({}, {**_VERIFICATION["properties"], "first_attempt": _VERIFICATION,
                               "real_flight": _RUN}),
    "/telemetry/battery": _obj({"voltage_v": NUM, "remaining": NUM}),
    "/telemetry/mode": _obj({"mode": STR}),
    "/mission/progress": _obj({"current": INT, "total": INT}),
    "/preflight": _obj({}, {"refused": STR, "type": STR, "autopilot": STR, "home_offset_m": NUM,
                            "home_alt_offset_m": NUM}),
    "/station/interrupted": _obj({"signal": STR, "action": STR, "stage": STR}),
    "/station/repair_accepted": _obj({"before": STR, "after": STR, "vehicle": STR}),
}


def schema_of(topic: str) -> dict:
    """The JSON schema of a JSON topic (titled ``skyspec.<topic path>``)."""
    if topic not in TOPICS:
        raise KeyError(f"no JSON schema for log topic {topic}: add one to gcs.log_schemas")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "skyspec" + topic.replace("/", "."), **TOPICS[topic]}
