"""skyspec doctor: does this machine have what the station window needs? Names each missing
Debian package. Exit 0 when it does, 1 when something is missing."""
from __future__ import annotations

from . import emit


def register(sub) -> None:
    p = sub.add_parser("doctor", help="check the system libraries the station window needs (names missing packages)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def run(args) -> int:
    from skyspec.gcs.doctor import check
    f = check()
    emit(args, f.to_dict(), f.text())
    return 0 if f.ok else 1
