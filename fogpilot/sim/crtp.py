"""CRTP packets as cflib's UDP driver carries them: one packet per datagram.

A datagram is a header byte ``port << 4 | 0b11 << 2 | channel`` followed by 0..30 payload
bytes; no length, no checksum. The scan probe is the single byte 0xFF.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

MAX_DATA = 30
LINK_BITS = 0b11 << 2
PROBE = b"\xff"


class Port(IntEnum):
    CONSOLE = 0
    PARAM = 2
    COMMANDER = 3
    MEM = 4
    LOGGING = 5
    LOCALIZATION = 6
    COMMANDER_GENERIC = 7
    SETPOINT_HL = 8
    SUPERVISOR = 9
    PLATFORM = 13
    LINKCTRL = 15


class MalformedPacket(ValueError):
    """A datagram or payload that no firmware command can be read from."""


@dataclass(frozen=True, slots=True)
class Packet:
    """One CRTP packet: port 0..15, channel 0..3, payload bytes."""

    port: int
    channel: int
    data: bytes

    def to_bytes(self) -> bytes:
        return build(self.port, self.channel, self.data)


def parse(datagram: bytes) -> Packet:
    """Datagram -> packet; raises :class:`MalformedPacket` if empty or too long."""
    if not 1 <= len(datagram) <= MAX_DATA + 1:
        raise MalformedPacket(f"datagram of {len(datagram)} bytes")
    header = datagram[0]
    return Packet(port=header >> 4, channel=header & 0x03, data=bytes(datagram[1:]))


def build(port: int, channel: int, data: bytes) -> bytes:
    """Packet fields -> datagram (link bits set, as the firmware does)."""
    if not 0 <= port <= 15 or not 0 <= channel <= 3:
        raise ValueError(f"port {port} / channel {channel} out of range")
    if len(data) > MAX_DATA:
        raise ValueError(f"{len(data)} payload bytes, at most {MAX_DATA}")
    return bytes((port << 4 | LINK_BITS | channel,)) + bytes(data)
