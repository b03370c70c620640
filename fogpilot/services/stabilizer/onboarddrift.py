"""How far the onboard attitude estimate is off the true attitude while the drone accelerates.

Why: the stock firmware's complementary filter (sensfusion6, Mahony: Kp 0.4, Ki 0.001) pulls
its gravity estimate toward the accelerometer's direction. An accelerometer cannot tell a
horizontal acceleration from a tilt: it reads the specific force ``a - g``, which leans
``a_h / g`` rad toward the acceleration. A drone that leans into its acceleration (a gust
carrying it, a lean that builds air speed) therefore reads *less* tilt than it has, and
the firmware, which holds its estimate at the setpoint, tilts further: seed 7 run 97 (10 g,
a 3 m/s gust) pitched 9.6 deg true for a 7 deg estimate. In steady flight through the air
(drag balancing the thrust's horizontal part) the specific force is ``-g`` again and the
error decays.

How: the filter's correction turns the estimate at ``Kp`` rad/s per rad of error (the
``2 Kp`` gain acts on half-angle cross products), so the error ``e`` (estimate - truth, a
world-horizontal vector: with an exact gyro it does not turn with the body) obeys
``de/dt = Kp * (-a_h / g - e)``. With ``a_h = dv/dt`` that is a high-pass of the
horizontal velocity the flow deck reports: ``e = -(Kp / g) * (v - lowpass_Kp(v))``.
Measured on the sim's firmware model (``stabilizer.roll/pitch`` vs truth, in the air,
seed 7 run 97 / seed 107 run 48): 2.9 / 1.0 deg RMS error, 0.08 / 0.11 deg RMS after this
model. Rotated onto the body axes by the onboard yaw, it is the roll and pitch the
estimate reads too much (command frame: roll > 0 right down, pitch > 0 nose down).
Time is an argument (s).
"""

from __future__ import annotations

import math

GRAVITY_MS2 = 9.81


class OnboardDrift:
    """Call ``update`` with every estimate that has a horizontal velocity; ``roll_deg`` and
    ``pitch_deg`` are then the onboard estimate minus the true attitude."""

    def __init__(self, kp_per_s: float = 0.4) -> None:
        self.kp = kp_per_s
        self.roll_deg = 0.0
        self.pitch_deg = 0.0
        self._low: tuple[float, float] | None = None  # low-passed world velocity, m/s
        self._last_t: float | None = None

    def reset(self) -> None:
        """Forget the velocity history (the estimate is right again: at rest)."""
        self.roll_deg = self.pitch_deg = 0.0
        self._low = None
        self._last_t = None

    def update(self, t: float, vx: float, vy: float, yaw_deg: float) -> tuple[float, float]:
        """World velocity (m/s) and onboard yaw (deg) at ``t``; returns (roll, pitch) error
        in deg (estimate - truth)."""
        if self._low is None or self._last_t is None:
            self._low, self._last_t = (vx, vy), t
            return self.roll_deg, self.pitch_deg
        dt = max(0.0, t - self._last_t)
        self._last_t = t
        k = 1.0 - math.exp(-self.kp * dt)
        lx, ly = self._low
        lx, ly = lx + k * (vx - lx), ly + k * (vy - ly)
        self._low = (lx, ly)
        # World tilt-vector error (rad): the estimate leans away from the acceleration.
        ex = -(self.kp / GRAVITY_MS2) * (vx - lx)
        ey = -(self.kp / GRAVITY_MS2) * (vy - ly)
        yaw = math.radians(yaw_deg)
        cos, sin = math.cos(yaw), math.sin(yaw)
        body_x = cos * ex + sin * ey  # forward
        body_y = -sin * ex + cos * ey  # left
        # Accelerating forward (body_x < 0), the estimate reads less nose-down than truth.
        self.pitch_deg = math.degrees(body_x)
        self.roll_deg = -math.degrees(body_y)
        return self.roll_deg, self.pitch_deg
