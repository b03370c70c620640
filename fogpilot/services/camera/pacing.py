"""Absolute-deadline pacing: frame n is due at ``start + n / fps``, so no drift accumulates.

Pure logic: the caller passes the time in seconds (any monotonic clock).
"""

from __future__ import annotations

import math


class Pacer:
    """Schedules frames on absolute deadlines and says how many to shed when late."""

    def __init__(self, fps: float, start_s: float) -> None:
        if not fps > 0:
            raise ValueError("fps must be positive")
        self.period_s = 1.0 / fps
        self.start_s = start_s
        self.index = 0

    def due_s(self) -> float:
        """Deadline of the next frame."""
        return self.start_s + self.index * self.period_s

    def frames_late(self, now_s: float) -> int:
        """Whole periods the next frame is behind its deadline (0 when on time)."""
        lag = now_s - self.due_s()
        return max(0, math.floor(lag / self.period_s)) if lag > 0 else 0

    def advance(self, count: int = 1) -> None:
        self.index += count
