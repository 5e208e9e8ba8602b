"""skyspec doctor: does this machine have what the station needs (Qt's xcb libraries, PortAudio, SCIP, the
MAVSDK library, the translator's base and weights, espeak-ng and sox)? Names the Debian package or pip extra of
each missing piece. Exit 0 when every required piece is present, 4 when one is missing (the machine failed
its check, as verification failing does)."""
from __future__ import annotations

from . import emit

MISSING = 4


def register(sub) -> None:
    """Add `skyspec doctor`."""
    p = sub.add_parser("doctor", help="check what the station needs from this machine (names missing packages)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def run(args) -> int:
    """Check every piece and print the report; exit 4 when a required one is missing."""
    from skyspec.gcs.doctor import check
    report = check()
    emit(args, report.to_dict(), report.text())
    return 0 if report.ok else MISSING
