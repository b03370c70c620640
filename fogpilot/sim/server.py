"""The UDP CRTP server: the virtual Crazyflie in real time for an unmodified cflib.

One thread, one socket per vehicle. Each wake-up: advance the model to the wall clock,
take in every waiting datagram (through the link fault model), answer, stream due log
blocks, flush delayed packets, then sleep in ``select`` until the next packet or deadline.
Simulated time is wall time since start, so log timestamps and outage schedules share one
clock. :func:`serve_swarm` runs several vehicles (each on its own UDP port, as separate
drones) in that same one thread: one ``select`` over every socket, one wake-up for all
the log blocks that fall due together (their periods sit on a common 10 ms grid).
"""

from __future__ import annotations

import heapq
import logging
import random
import select
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from fogpilot.sim.crtp import PROBE, MalformedPacket, Packet, Port, parse
from fogpilot.sim.link import Direction, LinkFaults, LinkModel
from fogpilot.sim.protocol import CrtpProtocol
from fogpilot.sim.tables import LogVariable
from fogpilot.sim.vehicle import VirtualCrazyflie

logger = logging.getLogger(__name__)

Address = tuple[str, int]
IDLE_WAKE_S = 0.05  # keep the physics close to the clock even with no client
MAX_LAG_S = 0.25  # physics owed to the clock beyond this is dropped (see _bound_lag)
STREAMING = {
    (Port.COMMANDER, 0),
    (Port.COMMANDER_GENERIC, 0),
    (Port.LOGGING, 2),
    (Port.LINKCTRL, 0),
}


@dataclass
class ServerStats:
    received: int = 0
    sent: int = 0
    malformed: int = 0
    clients: int = 0


@dataclass(order=True)
class _Queued:
    due_s: float
    seq: int
    datagram: bytes = field(compare=False)
    address: Address = field(compare=False)


def parse_udp_uri(uri: str) -> Address:
    """``udp://HOST:PORT`` -> (host, port)."""
    if not uri.startswith("udp://"):
        raise ValueError(f"{uri!r}: expected udp://HOST:PORT")
    host, sep, port = uri[len("udp://") :].rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"{uri!r}: expected udp://HOST:PORT")
    return host, int(port)


class SimServer:
    """Serves one vehicle on a UDP address; the latest client's address gets the stream."""

    def __init__(
        self,
        vehicle: VirtualCrazyflie,
        address: Address,
        faults: LinkFaults | None = None,
        seed: int = 0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.vehicle = vehicle
        self.stats = ServerStats()
        self.link = LinkModel(faults or LinkFaults(), random.Random(seed ^ 0x5EED))
        self.protocol = CrtpProtocol(vehicle, self._stat_logs())
        self._clock = clock
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(address)
        self._sock.setblocking(False)
        self._client: Address | None = None
        self._uplink: list[_Queued] = []
        self._downlink: list[_Queued] = []
        self._seq = 0
        self._start = clock()
        self.paused_s = 0.0  # simulated time dropped because the host starved the model

    @property
    def uri(self) -> str:
        host, port = self._sock.getsockname()[:2]
        return f"udp://{host}:{port}"

    def _stat_logs(self) -> dict[str, LogVariable]:
        s = self.stats
        return {
            "fogsim.rxCount": LogVariable("uint32_t", lambda: float(s.received)),
            "fogsim.malformed": LogVariable("uint32_t", lambda: float(s.malformed)),
            "fogsim.clients": LogVariable("uint16_t", lambda: float(s.clients)),
        }

    def now_s(self) -> float:
        return self._clock() - self._start

    def serve(self, stop: threading.Event) -> None:
        """Run until ``stop`` is set (checked at least every 50 ms)."""
        serve_swarm([self], stop)

    def fileno(self) -> int:
        return self._sock.fileno()

    def poll(self, timeout_s: float) -> None:
        """One iteration: wait up to ``timeout_s`` for input, then do everything due."""
        readable, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        self.process(bool(readable))

    def process(self, readable: bool) -> None:
        """Everything due now; ``readable``: datagrams are waiting on the socket."""
        now = self.now_s()
        self._log_until(now)
        self.vehicle.advance(now)
        while self._uplink and self._uplink[0].due_s <= now:
            item = heapq.heappop(self._uplink)
            self.vehicle.advance(item.due_s)
            self._deliver(item.datagram, item.address, item.due_s)
        if readable:
            self._receive_all(now)
        self.vehicle.advance(now)
        if self._client is not None:
            for packet in self.protocol.due_log_data():
                self._send(packet, self._client, now)
        self._flush(now)

    def _log_until(self, now: float) -> None:
        """Log samples of every slot up to ``now``, each taken at its own time: a wake-up
        that comes late (a loaded host) still streams every period, as the firmware's
        timers would, rather than one sample for several periods."""
        if self._client is None:
            return
        blocks = self.protocol.log_blocks
        while (due := blocks.next_due_s()) is not None and due <= now + 1e-6:
            self.vehicle.advance(due)
            packets = self.protocol.due_log_data()
            if not packets:
                return
            for packet in packets:
                # on the air at its own time: a sample taken inside an outage is lost
                # even when the late wake-up that sends it falls after the outage
                self._send(packet, self._client, due)

    def next_wake(self) -> float:
        """Clock time (``clock()``) of the next deadline of this vehicle."""
        return self._start + self._next_wake_s()

    def _next_wake_s(self) -> float:
        now = self.now_s()
        times = [now + IDLE_WAKE_S]
        log_due = self.protocol.log_blocks.next_due_s()
        if log_due is not None:
            times.append(log_due)
        for queue in (self._uplink, self._downlink):
            if queue:
                times.append(queue[0].due_s)
        return min(times)

    def _receive_all(self, now: float) -> None:
        while True:
            try:
                datagram, address = self._sock.recvfrom(2048)
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:  # e.g. ICMP port unreachable from a client gone away
                logger.debug("recvfrom: %s", exc)
                continue
            self.stats.received += 1
            self._route_up(datagram, address[:2], now)

    def _route_up(self, datagram: bytes, address: Address, now: float) -> None:
        streaming = len(datagram) > 0 and (datagram[0] >> 4, datagram[0] & 3) in STREAMING
        due = self.link.delivery_time(Direction.UP, now, streaming)
        if due is None:
            return
        if due <= now:
            self._deliver(datagram, address, now)
        else:
            self._seq += 1
            heapq.heappush(self._uplink, _Queued(due, self._seq, datagram, address))

    def _deliver(self, datagram: bytes, address: Address, now: float) -> None:
        if datagram == PROBE:  # scan probe: answer it, but it is not a client
            self._send(Packet(Port.LINKCTRL, 3, b""), address, now)
            return
        try:
            packet = parse(datagram)
        except MalformedPacket:
            self.stats.malformed += 1
            return
        if address != self._client:
            self._client = address
            self.stats.clients += 1
            self.protocol.new_client()
            logger.info("client %s:%d connected: per-client state reset", *address)
        try:
            replies = self.protocol.handle(packet)
        except MalformedPacket as exc:
            self.stats.malformed += 1
            logger.debug("malformed packet %s: %s", datagram.hex(), exc)
            return
        for reply in replies:
            self._send(reply, address, now)

    def _send(self, packet: Packet, address: Address, now: float) -> None:
        streaming = (packet.port, packet.channel) in STREAMING
        due = self.link.delivery_time(Direction.DOWN, now, streaming)
        if due is None:
            return
        self._seq += 1
        heapq.heappush(self._downlink, _Queued(due, self._seq, packet.to_bytes(), address))

    def _flush(self, now: float) -> None:
        while self._downlink and self._downlink[0].due_s <= now:
            item = heapq.heappop(self._downlink)
            try:
                self._sock.sendto(item.datagram, item.address)
                self.stats.sent += 1
            except OSError as exc:
                logger.debug("sendto %s: %s", item.address, exc)

    def close(self) -> None:
        self._sock.close()


def serve_swarm(
    servers: list[SimServer], stop: threading.Event, clock: Callable[[], float] = time.monotonic
) -> None:
    """Serve every vehicle of ``servers`` from this one thread until ``stop`` is set.

    They share one start time (so their log grids coincide) and one ``select``; every
    wake-up lets each vehicle catch up with the clock, which is what it would do on its
    own wake-up anyway. The sockets are closed on the way out.
    """
    start = clock()
    for server in servers:
        server._start = start
    by_fd = {server.fileno(): server for server in servers}
    try:
        while not stop.is_set():
            wake = min(server.next_wake() for server in servers)
            readable, _, _ = select.select(list(by_fd), [], [], max(0.0, wake - clock()))
            start = _bound_lag(servers, start, clock())
            ready = set(readable)
            for fd, server in by_fd.items():
                server.process(fd in ready)
    finally:
        for server in servers:
            server.close()


def _bound_lag(servers: list[SimServer], start: float, now: float) -> float:
    """The shared start time, moved on if the models fell more than ``MAX_LAG_S`` behind the
    clock (a starved host): they pause for the excess instead of owing it, so one wake-up
    never has to simulate seconds of every vehicle's physics while no packet is answered
    (a debt that grows faster than a loaded core pays it). Simulated time stays continuous."""
    behind = now - start - min(server.vehicle.time_s for server in servers)
    if behind <= MAX_LAG_S:
        return start
    start += behind - MAX_LAG_S
    for server in servers:
        server._start = start
        server.paused_s += behind - MAX_LAG_S
    return start
