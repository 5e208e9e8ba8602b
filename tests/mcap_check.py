"""What every log the tests write must pass, checked by tools other than the logbook's own:
pymcap-cli's doctor (the MCAP container specification; log times in order within every chunk
as an error, not a note) finds no error, and every JSON message is valid against the JSON
schema its channel carries (jsonschema)."""
import json
from pathlib import Path

import jsonschema
from mcap.reader import make_reader
from pymcap_cli.doctor import Severity, examine_mcap


def doctor_errors(path: str | Path) -> list[str]:
    path = Path(path)
    with open(path, "rb") as f:
        report = examine_mcap(f, path.stat().st_size, str(path), strict_message_order=True)
    return [f"{x.code.name}: {x.message}" for x in report.findings if x.severity == Severity.ERROR]


def schema_errors(path: str | Path) -> list[str]:
    out = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        validators = {cid: jsonschema.Draft202012Validator(json.loads(summary.schemas[ch.schema_id].data))
                      for cid, ch in summary.channels.items() if ch.message_encoding == "json"}
        for v in validators.values():
            v.check_schema(v.schema)
        for _, ch, msg in reader.iter_messages(log_time_order=False):
            if ch.id in validators:
                out += [f"{ch.topic} at {msg.log_time}: {e.message}" for e in validators[ch.id].iter_errors(
                    json.loads(msg.data))]
    return out


def assert_clean(path: str | Path) -> None:
    problems = doctor_errors(path) + schema_errors(path)
    assert not problems, "\n".join(problems[:20])
