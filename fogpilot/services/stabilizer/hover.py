"""Hover-thrust observer: the drone's weight (in thrust units) from its vertical speed.

The altitude loop's integrator learns a new weight (a payload picked up in flight, a
battery sagging) only through a position error it has to integrate first, and it has to
be frozen while a step moves the target (tracking lag is not a wrong weight): after an
8 g attachment it took ~6 s and a 15 cm sag. The vertical speed tells faster: with the
thrust ``T`` that was sent (``delay_s`` ago, for the link and the motor lag), the model
climbs at ``g (T cos(tilt) / H - 1)``; the observer predicts the vertical speed with it and
moves ``H`` by the innovation (a two-state observer, speed and weight, bandwidth about
``bandwidth_rad_s``). It runs only in the air (on the floor the speed says nothing) and
at any target motion: the model already contains the thrust that moved it.

Time is an argument (s); thrusts in command units, speeds m/s.
"""

from __future__ import annotations

from collections import deque

GRAVITY_MS2 = 9.81


class HoverObserver:
    """Feed ``update`` once per tick with the speed measured and the thrust sent."""

    def __init__(self, bandwidth_rad_s: float = 3.0, delay_s: float = 0.04) -> None:
        self.l1 = 2.0 * bandwidth_rad_s  # 1/s, speed innovation gain (damping ~1)
        self.l2 = bandwidth_rad_s**2  # 1/s^2, weight innovation gain
        self.delay_s = delay_s
        self.vz_hat: float | None = None
        self._sent: deque[tuple[float, float]] = deque()  # (t s, thrust x cos tilt)

    def reset(self) -> None:
        self.vz_hat = None
        self._sent.clear()

    def sent(self, t: float, thrust: float, tilt_cos: float) -> None:
        """The thrust (units) that went out at ``t`` and the attitude it acts through."""
        self._sent.append((t, thrust * tilt_cos))
        while len(self._sent) > 2 and self._sent[1][0] <= t - self.delay_s:
            self._sent.popleft()

    def update(self, t: float, vz: float, hover: float, dt: float) -> float:
        """The hover thrust (units) corrected by one step of the observer."""
        if self.vz_hat is None or not self._sent or dt <= 0.0:
            self.vz_hat = vz
            return hover
        acting = self._sent[0][1]  # the oldest kept: sent about ``delay_s`` ago
        accel = GRAVITY_MS2 * (acting / max(hover, 1.0) - 1.0)
        self.vz_hat += accel * dt
        innovation = vz - self.vz_hat
        self.vz_hat += self.l1 * innovation * dt
        # Climbing faster than the model: the weight is less than it believes.
        return hover * (1.0 - self.l2 * innovation * dt / GRAVITY_MS2)
