"""Log blocks (port 5, channel 1 settings, channel 2 data) of one client.

Each block fetches TOC variables converted to the requested *fetch* type and streams
``<block> <u24 ms timestamp> <values>`` every period (10 ms units, fastest 10 ms). Replies
are ``<cmd> <block> <errno>`` with only the error codes cflib knows (it looks them up).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass, field

from fogpilot.sim.crtp import MalformedPacket
from fogpilot.sim.toc import LOG_CODES, CType, Toc, encode

CREATE, APPEND, DELETE, START, STOP, RESET, CREATE_V2, APPEND_V2 = range(8)
ENOENT, E2BIG, ENOEXEC, ENOMEM, EEXIST = 2, 7, 8, 12, 17
MAX_BLOCKS = 16
MAX_VALUES_BYTES = 26
GRID_S = 0.01  # log periods are whole 10 ms units
_EPSILON_S = 1e-6  # grid times and 1 ms tick times are both floats
# A server that wakes late sends the missed samples (see SimServer._log_until) up to this
# far back; beyond it the schedule restarts from now.
MAX_CATCH_UP_S = 0.1


@dataclass
class LogBlock:
    """One configured block: (fetch type, getter) per variable and its schedule (s)."""

    block_id: int
    items: list[tuple[CType, Callable[[], float]]] = field(default_factory=list)
    period_s: float = 0.01
    running: bool = False
    next_due_s: float = 0.0

    def size(self) -> int:
        return sum(struct.calcsize(t.fmt) for t, _ in self.items)

    def payload(self, now_s: float) -> bytes:
        stamp = int(now_s * 1000.0) & 0xFFFFFF
        values = b"".join(encode(t, get()) for t, get in self.items)
        return bytes((self.block_id,)) + stamp.to_bytes(3, "little") + values


class LogBlocks:
    """The block table. ``getters[i]`` reads TOC variable ``i``."""

    def __init__(self, toc: Toc, getters: list[Callable[[], float]]) -> None:
        self._toc, self._getters = toc, getters
        self.blocks: dict[int, LogBlock] = {}

    def reset(self) -> None:
        self.blocks.clear()

    def handle(self, data: bytes, now_s: float) -> bytes:
        """One settings command -> its reply payload; raises MalformedPacket if unreadable."""
        if not data:
            raise MalformedPacket("empty log settings packet")
        cmd = data[0]
        if cmd == RESET:
            self.reset()
            return bytes((RESET, 0, 0))
        if len(data) < 2:
            raise MalformedPacket("log settings command without block id")
        block_id, body = data[1], data[2:]
        if cmd in (CREATE, CREATE_V2, APPEND, APPEND_V2):
            err = self._configure(cmd, block_id, body)
        elif cmd == START:
            if len(body) != 1:
                raise MalformedPacket("log start needs a period byte")
            err = self._start(block_id, body[0], now_s)
        elif cmd in (STOP, DELETE):
            if body:
                raise MalformedPacket("trailing bytes in log stop/delete")
            err = self._stop(block_id, delete=cmd == DELETE)
        else:
            err = ENOEXEC
        return bytes((cmd, block_id, err))

    def _configure(self, cmd: int, block_id: int, body: bytes) -> int:
        v2 = cmd in (CREATE_V2, APPEND_V2)
        width = 3 if v2 else 2
        # The firmware takes (size - 2) // width items and ignores a partial one: cflib
        # leaves the type byte of the first item that did not fit at the end of a full
        # create packet (10+ variables in one block) and sends that item again in the append.
        body = body[: len(body) - len(body) % width]
        create = cmd in (CREATE, CREATE_V2)
        if create and block_id in self.blocks:
            return EEXIST
        if create and len(self.blocks) >= MAX_BLOCKS:
            return ENOMEM
        if not create and block_id not in self.blocks:
            return ENOENT
        items = []
        for i in range(0, len(body), width):
            fetch = LOG_CODES.get(body[i] & 0x0F)
            var_id = body[i + 1] | (body[i + 2] << 8 if v2 else 0)
            if fetch is None or var_id >= len(self._getters):
                return ENOENT
            items.append((fetch, self._getters[var_id]))
        block = self.blocks.get(block_id) or LogBlock(block_id)
        if block.size() + sum(struct.calcsize(t.fmt) for t, _ in items) > MAX_VALUES_BYTES:
            return E2BIG
        block.items.extend(items)
        self.blocks[block_id] = block
        return 0

    def _start(self, block_id: int, period_10ms: int, now_s: float) -> int:
        block = self.blocks.get(block_id)
        if block is None:
            return ENOENT
        block.period_s = max(1, period_10ms) * GRID_S
        block.running = True
        # On the 10 ms grid: blocks of one client (and of every vehicle of a swarm sim)
        # fall due together, one wake-up and one burst instead of one per block.
        block.next_due_s = (math.floor(now_s / GRID_S + 1e-6) + max(1, period_10ms)) * GRID_S
        return 0

    def _stop(self, block_id: int, delete: bool) -> int:
        block = self.blocks.pop(block_id, None) if delete else self.blocks.get(block_id)
        if block is None:
            return ENOENT
        block.running = False
        return 0

    def due(self, now_s: float) -> list[bytes]:
        """Data payloads of every running block whose period has come."""
        out = []
        for block in self.blocks.values():
            if block.running and now_s + _EPSILON_S >= block.next_due_s:
                out.append(block.payload(now_s))
                periods = round(block.period_s / GRID_S)
                slot = round(block.next_due_s / GRID_S) + periods
                if slot * GRID_S < now_s - MAX_CATCH_UP_S:  # far behind: skip, no burst
                    slot = math.floor(now_s / GRID_S + _EPSILON_S) + periods
                block.next_due_s = slot * GRID_S
        return out

    def next_due_s(self) -> float | None:
        times = [b.next_due_s for b in self.blocks.values() if b.running]
        return min(times) if times else None
