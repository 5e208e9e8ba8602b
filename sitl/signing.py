"""MAVLink 2 message signing for the SITL vehicle (pymavlink's MAVLinkSigning).

The key is 32 bytes in a file, raw or as 64 hex digits; it is read once and never printed or
logged. With a key the vehicle signs what it sends and refuses every incoming frame that is
unsigned, signed with another key, or replayed (an older timestamp on the same link)."""
from __future__ import annotations

import re
import time
from pathlib import Path

from missions.errors import InputError

KEY_BYTES = 32
_EPOCH_2015 = 1420070400   # the signing timestamp counts 10 us units since 2015-01-01 UTC


def load_key(path: str | Path) -> bytes:
    """The secret key of a key file (errors name the file, never its content)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(f"cannot read the signing key: {e.strerror}", where=str(path)) from None
    text = data.strip()
    if re.fullmatch(rb"[0-9a-fA-F]{64}", text):
        return bytes.fromhex(text.decode())
    if len(data) == KEY_BYTES:
        return data
    raise InputError(f"a signing key file of {len(data)} bytes", where=str(path),
                     expected=f"{KEY_BYTES} raw bytes or {2 * KEY_BYTES} hex digits")


def timestamp_now() -> int:
    return int((time.time() - _EPOCH_2015) * 100_000)


def sign(mavlink, key: bytes, link_id: int = 0) -> None:
    """Make a pymavlink MAVLink object sign its outgoing frames."""
    mavlink.signing.secret_key = key
    mavlink.signing.link_id = link_id
    mavlink.signing.timestamp = timestamp_now()
    mavlink.signing.sign_outgoing = True
