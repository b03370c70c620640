"""Tables of contents (log and param) and the little-endian value codecs of CRTP.

An item is answered as ``<u16 id> <type> group\\0 name\\0``. The TOC's CRC (CRC-32 over the
types and names) keys cflib's TOC cache, so it changes whenever the table does.
"""

from __future__ import annotations

import math
import struct
import zlib
from collections.abc import Iterable
from dataclasses import dataclass

from fogpilot.sim.crtp import MalformedPacket


@dataclass(frozen=True, slots=True)
class CType:
    """One C type: struct format, log type code, param type code, integer range."""

    fmt: str
    log_code: int
    param_code: int
    lo: float
    hi: float
    integer: bool


CTYPES: dict[str, CType] = {
    "uint8_t": CType("<B", 1, 0x08, 0, 0xFF, True),
    "uint16_t": CType("<H", 2, 0x09, 0, 0xFFFF, True),
    "uint32_t": CType("<I", 3, 0x0A, 0, 0xFFFFFFFF, True),
    "int8_t": CType("<b", 4, 0x00, -0x80, 0x7F, True),
    "int16_t": CType("<h", 5, 0x01, -0x8000, 0x7FFF, True),
    "int32_t": CType("<i", 6, 0x02, -0x80000000, 0x7FFFFFFF, True),
    "float": CType("<f", 7, 0x06, -3.4e38, 3.4e38, False),
    "FP16": CType("<e", 8, 0x05, -65504.0, 65504.0, False),
}
LOG_CODES: dict[int, CType] = {t.log_code: t for t in CTYPES.values()}
PARAM_READ_ONLY = 0x40


def encode(ctype: CType, value: float) -> bytes:
    """Value -> bytes of ``ctype``, saturating (a log must never raise on odd values)."""
    if ctype.integer:
        number = int(round(value)) if math.isfinite(value) else 0
        number = int(min(max(number, ctype.lo), ctype.hi))
        return struct.pack(ctype.fmt, number)
    if math.isnan(value):
        return struct.pack(ctype.fmt, value)
    return struct.pack(ctype.fmt, min(max(value, ctype.lo), ctype.hi))


def decode(ctype: CType, data: bytes) -> float:
    """Bytes of exactly ``ctype``'s size -> value; wrong size is malformed."""
    if len(data) != struct.calcsize(ctype.fmt):
        raise MalformedPacket(f"{len(data)} bytes for a {ctype.fmt} value")
    value: float = struct.unpack(ctype.fmt, data)[0]
    return value


@dataclass(frozen=True, slots=True)
class TocEntry:
    group: str
    name: str
    ctype: CType
    type_code: int  # as announced (param codes carry the read-only bit)


class Toc:
    """An ordered table; the index in it is the item id."""

    def __init__(self, entries: Iterable[TocEntry]) -> None:
        self.entries = list(entries)
        self.ids = {f"{e.group}.{e.name}": i for i, e in enumerate(self.entries)}
        blob = b"".join(
            bytes((e.type_code,)) + f"{e.group}.{e.name};".encode() for e in self.entries
        )
        self.crc = zlib.crc32(blob) & 0xFFFFFFFF
        for e in self.entries:
            if len(e.group) + len(e.name) + 2 > 30 - 4:
                raise ValueError(f"TOC name {e.group}.{e.name} too long for one packet")

    def __len__(self) -> int:
        return len(self.entries)

    def item(self, index: int) -> bytes:
        """``<type> group\\0 name\\0`` of item ``index`` (IndexError if none)."""
        e = self.entries[index]
        return bytes((e.type_code,)) + e.group.encode() + b"\0" + e.name.encode() + b"\0"


def log_toc(types: dict[str, str]) -> Toc:
    """Full name -> C type name, as a log TOC."""
    return Toc(_entry(name, CTYPES[ctype], CTYPES[ctype].log_code) for name, ctype in types.items())


def param_toc(types: dict[str, tuple[str, bool]]) -> Toc:
    """Full name -> (C type name, writable), as a param TOC."""
    entries = []
    for name, (ctype, writable) in types.items():
        t = CTYPES[ctype]
        entries.append(_entry(name, t, t.param_code | (0 if writable else PARAM_READ_ONLY)))
    return Toc(entries)


def _entry(full_name: str, ctype: CType, code: int) -> TocEntry:
    group, name = full_name.split(".", 1)
    return TocEntry(group, name, ctype, code)
