"""Absolute-deadline pacing: tick n is due at ``start + n / rate``, so no drift accumulates.

Shared by the camera (frames at the source's fps) and the stabilizer (setpoints at 50 Hz).
A late tick runs at once but never shifts later deadlines; a loop a whole period or more
behind sheds the missed ticks (the caller counts them as dropped) rather than bursting.
Pure logic: the caller passes the time in seconds (any monotonic clock), so it is tested
without a clock.
"""

from __future__ import annotations

import math


class Pacer:
    """Schedules ticks on absolute deadlines and says how many to shed when late."""

    def __init__(self, fps: float, start_s: float) -> None:
        if not fps > 0:
            raise ValueError("fps must be positive")
        self.period_s = 1.0 / fps
        self.start_s = start_s
        self.index = 0

    def due_s(self) -> float:
        """Deadline of the next tick."""
        return self.start_s + self.index * self.period_s

    def frames_late(self, now_s: float) -> int:
        """Whole periods the next tick is behind its deadline (0 when on time)."""
        lag = now_s - self.due_s()
        return max(0, math.floor(lag / self.period_s)) if lag > 0 else 0

    def advance(self, count: int = 1) -> None:
        self.index += count
