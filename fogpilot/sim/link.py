"""Radio link faults between the client and the virtual Crazyflie: latency, jitter, loss,
scheduled outages. Times are simulated seconds since the server started.

- latency and jitter (ms) delay each packet in each direction by ``latency + U(0, jitter)``;
  order is kept, as on the real radio link.
- loss drops *streaming* packets (setpoints, log data, link echo) with the given
  probability. Requests and their replies (TOC, params, log settings) are not dropped: the
  real radio retries those, and cflib's UDP driver would otherwise wait forever.
- an outage drops every packet both ways between ``start`` and ``start + duration``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from enum import Enum


class Direction(Enum):
    UP = "up"  # client -> drone
    DOWN = "down"  # drone -> client


@dataclass(frozen=True, slots=True)
class Outage:
    start_s: float
    duration_s: float

    def covers(self, t_s: float) -> bool:
        return self.start_s <= t_s < self.start_s + self.duration_s

    @classmethod
    def parse(cls, text: str) -> Outage:
        """``START_S:DURATION_S`` -> Outage."""
        start, sep, duration = text.partition(":")
        if not sep:
            raise ValueError(f"outage {text!r}: expected START_S:DURATION_S")
        outage = cls(float(start), float(duration))
        if outage.start_s < 0 or outage.duration_s <= 0:
            raise ValueError(f"outage {text!r}: start >= 0 and duration > 0 required")
        return outage


@dataclass(frozen=True, slots=True)
class LinkFaults:
    latency_ms: float = 0.0
    jitter_ms: float = 0.0
    loss: float = 0.0  # probability 0..1 per streaming packet
    outages: tuple[Outage, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if self.latency_ms < 0 or self.jitter_ms < 0 or not 0.0 <= self.loss <= 1.0:
            raise ValueError("latency and jitter must be >= 0 and loss within 0..1")


@dataclass
class LinkCounters:
    lost: int = 0
    outage_dropped: int = 0
    delayed: int = 0


class LinkModel:
    """Decides, per packet, whether and when it arrives."""

    def __init__(self, faults: LinkFaults, rng: random.Random) -> None:
        self.faults = faults
        self.counters = LinkCounters()
        self._rng = rng
        self._last_due = {Direction.UP: 0.0, Direction.DOWN: 0.0}

    def in_outage(self, t_s: float) -> bool:
        return any(o.covers(t_s) for o in self.faults.outages)

    def delivery_time(self, direction: Direction, now_s: float, streaming: bool) -> float | None:
        """When a packet sent at ``now_s`` arrives, or None if it is lost."""
        f = self.faults
        if self.in_outage(now_s):
            self.counters.outage_dropped += 1
            return None
        if streaming and f.loss > 0.0 and self._rng.random() < f.loss:
            self.counters.lost += 1
            return None
        if f.latency_ms <= 0.0 and f.jitter_ms <= 0.0:
            return now_s
        delay = (f.latency_ms + self._rng.uniform(0.0, f.jitter_ms)) / 1000.0
        due = max(now_s + delay, self._last_due[direction])  # no reordering
        self._last_due[direction] = due
        self.counters.delayed += 1
        return due
