"""MAVLink 2 message signing for the SITL vehicle (pymavlink's MAVLinkSigning).

The key is 32 bytes in a file, raw or as 64 hex digits; it is read once and never printed or
logged. With a key the vehicle signs what it sends and refuses every incoming frame that is
unsigned, signed with another key, or replayed (an older timestamp on the same link)."""
from __future__ import annotations

import re
import time
from pathlib import Path

from skyspec.missions.errors import InputError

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


class SigningRelay:
    """A loopback UDP relay that lets a station without signing (MAVSDK 4's native binding has
    no signing API) talk to a signing vehicle: every frame from the station is re-packed signed
    with the key (its system, component and sequence kept), every frame from the vehicle is
    forwarded only when its signature checks (replays refused). ``url``: what the station
    connects to. Only UDP vehicle links (udpin://HOST:PORT to listen, udpout://HOST:PORT to
    send). Lives here because pymavlink stays in this room."""

    def __init__(self, vehicle_url: str, key: bytes):
        import socket
        from urllib.parse import urlparse

        from pymavlink.dialects.v20 import common as mav
        u = urlparse(vehicle_url)
        if u.scheme not in ("udpin", "udpout", "udp") or not u.port:
            raise InputError(f"signing needs a UDP link, got {vehicle_url!r}", where="--signing-key",
                             expected="udpin://HOST:PORT or udpout://HOST:PORT")
        self._mav = mav
        self.station = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.station.bind(("127.0.0.1", 0))
        self.vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if u.scheme == "udpout":
            self.vehicle.bind(("0.0.0.0", 0))
            self.vehicle_addr = (u.hostname, u.port)
        else:
            self.vehicle.bind((u.hostname or "0.0.0.0", u.port))
            self.vehicle_addr = None
        self.station_addr = None
        self.url = f"udpout://127.0.0.1:{self.station.getsockname()[1]}"
        self.signer = mav.MAVLink(None)
        sign(self.signer, key)
        self.check = mav.MAVLink(None).signing
        self.check.secret_key = key
        self.check.allow_unsigned_callback = None
        self.signed = self.refused = self.unknown = 0
        self._stop = False
        import threading
        self._thread = threading.Thread(target=self._run, name="signing-relay", daemon=True)

    def __enter__(self) -> "SigningRelay":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop = True
        self._thread.join(timeout=2)
        self.station.close()
        self.vehicle.close()

    def _run(self) -> None:
        import select
        while not self._stop:
            ready, _, _ = select.select([self.station, self.vehicle], [], [], 0.1)
            for sock in ready:
                try:
                    data, addr = sock.recvfrom(65535)
                except OSError:
                    continue
                if sock is self.station:
                    self.station_addr = addr
                    self._to_vehicle(data)
                elif self.vehicle_addr is None or addr == self.vehicle_addr:
                    self.vehicle_addr = self.vehicle_addr or addr
                    self._to_station(data)

    def _parse(self, data: bytes, signing=None) -> list:
        parser = self._mav.MAVLink(None)
        parser.robust_parsing = True
        if signing is not None:
            parser.signing = signing
        try:
            return parser.parse_buffer(data) or []
        except Exception:   # noqa: BLE001 - garbage is dropped, never fatal
            return []

    def _to_vehicle(self, data: bytes) -> None:
        if self.vehicle_addr is None:
            return
        for m in self._parse(data):
            if m.get_type() in ("BAD_DATA", "UNKNOWN") or not hasattr(m, "crc_extra"):
                self.unknown += 1
                continue
            h = m.get_header()
            self.signer.srcSystem, self.signer.srcComponent, self.signer.seq = h.srcSystem, h.srcComponent, h.seq
            self.vehicle.sendto(m.pack(self.signer), self.vehicle_addr)
            self.signed += 1

    def _to_station(self, data: bytes) -> None:
        for m in self._parse(data, self.check):
            if m.get_type() == "BAD_DATA":
                self.refused += 1
            elif self.station_addr is not None:
                self.station.sendto(bytes(m.get_msgbuf()), self.station_addr)
