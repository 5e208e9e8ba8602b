"""A bare MAVLink 2 ground station over UDP, for tests that talk to the SITL vehicle without MAVSDK."""
import socket
import time

from pymavlink.dialects.v20 import common as mav


class Peer:
    """A bare GCS: a UDP socket listening where the vehicle sends, speaking MAVLink 2."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.mav = mav.MAVLink(self, srcSystem=255, srcComponent=190)
        self.addr = None

    def write(self, buf):
        self.sock.sendto(buf, self.addr)

    def raw(self, data: bytes):
        self.sock.sendto(data, self.addr)

    def recv(self, kind: str, timeout: float = 3.0, where=lambda m: True):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                data, addr = self.sock.recvfrom(65535)
            except socket.timeout:
                continue
            self.addr = addr
            for m in self.mav.parse_buffer(data) or []:
                if m.get_type() == kind and where(m):
                    return m
        raise AssertionError(f"no {kind} within {timeout} s")


def ack(peer, command):
    return peer.recv("COMMAND_ACK", where=lambda m: m.command == command).result
