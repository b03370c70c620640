"""The firmware's CRTP services in front of a :class:`VirtualCrazyflie`, without sockets.

:meth:`CrtpProtocol.handle` takes one packet and returns the replies (none for commands
such as setpoints, exactly one for every request). A packet whose payload cannot be read
raises :class:`MalformedPacket`: the caller counts and drops it, nothing is answered.
"""

from __future__ import annotations

import logging
import math
import struct
from collections.abc import Callable
from dataclasses import dataclass

from fogpilot.sim.crtp import MalformedPacket, Packet, Port
from fogpilot.sim.logblocks import MAX_BLOCKS, LogBlocks
from fogpilot.sim.tables import LogVariable
from fogpilot.sim.toc import Toc, decode, encode, log_toc, param_toc
from fogpilot.sim.vehicle import VirtualCrazyflie

logger = logging.getLogger(__name__)

PROTOCOL_VERSION = 12
FIRMWARE_TAG = b"fogsim-2024.11"
LINK_SOURCE = b"Bitcraze Crazyflie".ljust(30, b"\0")
TOC_ITEM_V1, TOC_INFO_V1, TOC_ITEM_V2, TOC_INFO_V2 = 0, 1, 2, 3
MAX_LOG_OPS = 128
ENOENT, EACCES = 2, 13
GENERIC_STOP, GENERIC_HOVER = 0, 10
SUPERVISOR_INFO, SUPERVISOR_ARM, SUPERVISOR_RECOVER, SUPERVISOR_ESTOP = 0x0C, 1, 2, 3


@dataclass
class ProtocolStats:
    """Counters a test or an operator can read (also logged as ``fogsim.*``)."""

    handled: int = 0
    malformed: int = 0
    unsupported: int = 0
    setpoints: int = 0


class CrtpProtocol:
    """Dispatches packets by port/channel to the firmware services of one vehicle."""

    def __init__(
        self, vehicle: VirtualCrazyflie, extra_logs: dict[str, LogVariable] | None = None
    ) -> None:
        self.vehicle = vehicle
        self.stats = ProtocolStats()
        logs = dict(vehicle.log_table)
        logs.update(extra_logs or {})
        self.log_toc = log_toc({name: var.ctype for name, var in logs.items()})
        self.log_blocks = LogBlocks(self.log_toc, [var.get for var in logs.values()])
        params = vehicle.param_table
        self._params = list(params.values())
        self.param_toc = param_toc({n: (p.ctype, p.set is not None) for n, p in params.items()})
        self._param_defaults = [p.get() for p in self._params]
        self._handlers: dict[int, Callable[[Packet], list[Packet]]] = {
            Port.LINKCTRL: self._linkctrl,
            Port.PLATFORM: self._platform,
            Port.SUPERVISOR: self._supervisor,
            Port.LOGGING: self._logging,
            Port.PARAM: self._param,
            Port.MEM: self._mem,
            Port.COMMANDER: self._commander,
            Port.COMMANDER_GENERIC: self._generic,
        }

    def new_client(self) -> None:
        """A new source address: forget the previous client's log blocks."""
        self.log_blocks.reset()

    def handle(self, packet: Packet) -> list[Packet]:
        handler = self._handlers.get(packet.port)
        if handler is None:
            self.stats.unsupported += 1
            return []
        try:
            replies = handler(packet)
        except (struct.error, IndexError) as exc:
            raise MalformedPacket(str(exc)) from exc
        self.stats.handled += 1
        return replies

    def due_log_data(self) -> list[Packet]:
        now = self.vehicle.time_s
        return [Packet(Port.LOGGING, 2, data) for data in self.log_blocks.due(now)]

    # --- link control, platform, supervisor -----------------------------------------------
    def _linkctrl(self, p: Packet) -> list[Packet]:
        if p.channel == 0:  # echo: cflib's latency statistics
            return [p]
        if p.channel == 1:  # link source: the magic string selects the modern protocol
            return [Packet(Port.LINKCTRL, 1, LINK_SOURCE)]
        if p.channel == 3 and not p.data:  # null packet (the scan probe)
            return [Packet(Port.LINKCTRL, 3, b"")]
        return []

    def _platform(self, p: Packet) -> list[Packet]:
        if p.channel != 1:  # platform commands (continuous wave, notifications): no reply
            return []
        if p.data[0] == 0:
            return [Packet(Port.PLATFORM, 1, b"\0" + struct.pack("<i", PROTOCOL_VERSION))]
        if p.data[0] == 1:
            return [Packet(Port.PLATFORM, 1, b"\x01" + FIRMWARE_TAG)]
        return [Packet(Port.PLATFORM, 1, bytes((p.data[0],)))]

    def _supervisor(self, p: Packet) -> list[Packet]:
        fw, cmd = self.vehicle.firmware, p.data[0]
        if p.channel == 0 and cmd == SUPERVISOR_INFO:
            bits = fw.supervisor_bits(self.vehicle.flying)
            return [Packet(Port.SUPERVISOR, 0, bytes((0x80 | cmd,)) + struct.pack("<H", bits))]
        if p.channel != 1:
            return []
        if cmd == SUPERVISOR_ARM:  # the Crazyflie 2.1 auto-arms: always armed
            return [Packet(Port.SUPERVISOR, 1, bytes((0x81, 1, 1)))]
        if cmd == SUPERVISOR_RECOVER:
            ok = fw.recover()
            return [Packet(Port.SUPERVISOR, 1, bytes((0x82, int(ok), int(ok))))]
        if cmd == SUPERVISOR_ESTOP:
            self.vehicle.emergency_stop()
        return []

    # --- logging --------------------------------------------------------------------------
    def _logging(self, p: Packet) -> list[Packet]:
        if p.channel == 0:
            return [Packet(Port.LOGGING, 0, self._toc_reply(p.data, self.log_toc, log=True))]
        if p.channel == 1:
            reply = self.log_blocks.handle(p.data, self.vehicle.time_s)
            return [Packet(Port.LOGGING, 1, reply)]
        return []

    @staticmethod
    def _toc_reply(data: bytes, toc: Toc, log: bool) -> bytes:
        cmd = data[0]
        if cmd == TOC_INFO_V2 and len(data) == 1:
            tail = bytes((MAX_BLOCKS, MAX_LOG_OPS)) if log else b""
            return bytes((cmd,)) + struct.pack("<HI", len(toc), toc.crc) + tail
        if cmd == TOC_INFO_V1 and len(data) == 1:
            tail = bytes((MAX_BLOCKS, MAX_LOG_OPS)) if log else b""
            return bytes((cmd,)) + struct.pack("<BI", min(len(toc), 255), toc.crc) + tail
        if cmd == TOC_ITEM_V2 and len(data) == 3:
            index = data[1] | data[2] << 8
            item = toc.item(index) if index < len(toc) else b""
            return bytes((cmd,)) + data[1:3] + item
        if cmd == TOC_ITEM_V1 and len(data) == 2:
            item = toc.item(data[1]) if data[1] < len(toc) else b""
            return bytes((cmd, data[1])) + item
        raise MalformedPacket(f"TOC command {cmd} with {len(data)} bytes")

    # --- parameters -----------------------------------------------------------------------
    def _param(self, p: Packet) -> list[Packet]:
        if p.channel == 0:
            return [Packet(Port.PARAM, 0, self._toc_reply(p.data, self.param_toc, log=False))]
        if p.channel == 3:
            return [Packet(Port.PARAM, 3, self._param_misc(p.data))]
        if len(p.data) < 2:
            raise MalformedPacket("param packet without id")
        index = p.data[0] | p.data[1] << 8
        if index >= len(self._params):
            return [Packet(Port.PARAM, p.channel, p.data[:2] + bytes((ENOENT,)))]
        ctype = self.param_toc.entries[index].ctype
        var = self._params[index]
        if p.channel == 1:
            if len(p.data) != 2:
                raise MalformedPacket("param read with trailing bytes")
            return [Packet(Port.PARAM, 1, p.data[:2] + b"\0" + encode(ctype, var.get()))]
        if p.channel == 2:
            value = decode(ctype, p.data[2:])
            if not math.isfinite(value):
                raise MalformedPacket("non-finite parameter value")
            if var.set is not None:
                var.set(value)
                logger.info("param %s = %s", self._name(index), value)
            # The firmware echoes the write; cflib takes the value from the echo.
            return [Packet(Port.PARAM, 2, p.data[:2] + encode(ctype, var.get()))]
        return []

    def _name(self, index: int) -> str:
        e = self.param_toc.entries[index]
        return f"{e.group}.{e.name}"

    def _param_misc(self, data: bytes) -> bytes:
        cmd = data[0]
        if cmd == 0:  # set by name: 00 group\0 name\0 <type> <value>
            return self._set_by_name(data)
        if len(data) != 3:
            raise MalformedPacket("param misc command needs a u16 id")
        index = data[1] | data[2] << 8
        if index >= len(self._params):
            return data[:3] + bytes((ENOENT,))
        if cmd == 8:  # default value, v2: status then value
            ctype = self.param_toc.entries[index].ctype
            return data[:3] + b"\0" + encode(ctype, self._param_defaults[index])
        if cmd == 7:  # extended type v2: none is extended
            return data[:3] + b"\0\0"
        return data[:3] + bytes((ENOENT,))  # persistence is not emulated

    def _set_by_name(self, data: bytes) -> bytes:
        parts = data[1:].split(b"\0", 2)
        if len(parts) != 3 or len(parts[2]) < 1:
            raise MalformedPacket("param set-by-name without group, name and type")
        head = data[: len(parts[0]) + len(parts[1]) + 3]
        name = f"{parts[0].decode(errors='replace')}.{parts[1].decode(errors='replace')}"
        index = self.param_toc.ids.get(name)
        if index is None:
            return head + bytes((ENOENT,))
        var, ctype = self._params[index], self.param_toc.entries[index].ctype
        if var.set is None:
            return head + bytes((EACCES,))
        value = decode(ctype, parts[2][1:])
        if not math.isfinite(value):
            raise MalformedPacket("non-finite parameter value")
        var.set(value)
        return head + b"\0"

    # --- memory and commanders ------------------------------------------------------------
    def _mem(self, p: Packet) -> list[Packet]:
        if p.channel == 0 and p.data[0] == 1:  # number of memories: none
            return [Packet(Port.MEM, 0, b"\x01\x00")]
        if p.channel == 0:
            return [Packet(Port.MEM, 0, p.data[:2] + bytes((ENOENT,)))]
        if len(p.data) < 5:
            raise MalformedPacket("memory access without id and address")
        return [Packet(Port.MEM, p.channel, p.data[:5] + bytes((ENOENT,)))]

    def _commander(self, p: Packet) -> list[Packet]:
        if p.channel != 0:
            return []
        if len(p.data) != 14:
            raise MalformedPacket("setpoint must be <fffH")
        roll, pitch_wire, yawrate, thrust = struct.unpack("<fffH", p.data)
        try:  # the vehicle API takes cflib's user-side pitch: undo cflib's negation
            self.vehicle.send_setpoint(roll, -pitch_wire, yawrate, thrust)
        except ValueError as exc:
            raise MalformedPacket(str(exc)) from exc
        self.stats.setpoints += 1
        return []

    def _generic(self, p: Packet) -> list[Packet]:
        kind = p.data[0]
        try:
            if p.channel == 1 and kind == 0 and len(p.data) == 5:
                self.vehicle.send_notify_setpoint_stop(struct.unpack("<I", p.data[1:])[0])
            elif p.channel == 0 and kind == GENERIC_STOP and len(p.data) == 1:
                self.vehicle.send_stop_setpoint()
            elif p.channel == 0 and kind == GENERIC_HOVER and len(p.data) == 17:
                self.vehicle.send_hover_setpoint(*struct.unpack("<ffff", p.data[1:]))
            elif kind in (GENERIC_STOP, GENERIC_HOVER):
                raise MalformedPacket(f"generic setpoint {kind} of {len(p.data)} bytes")
            else:
                self.stats.unsupported += 1
                return []
        except ValueError as exc:
            raise MalformedPacket(str(exc)) from exc
        self.stats.setpoints += 1
        return []
