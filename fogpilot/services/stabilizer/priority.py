"""Thrust priority of mode ``trim``: the flight logic's tilt commands fade out as the
busiest motor runs out of thrust.

Why: the firmware's mixer keeps the attitude authority and takes any excess over 65535
off all four motors, so when the busiest motor is full every extra torque the onboard
controller asks for is paid for with collective thrust. A tilt commanded against the
drift in wind (velocity damping) is such a torque twice over: it holds the drone against
the air, and the rotor drag of that air speed acts at the rotor plane, above and beside
an off-centre centre of mass, so it adds pitch, roll *and* yaw torque (about 1,400 and
1,600 command units per m/s for 10 g at 27 mm). Measured (10 g @ 28 mm, 1.2 m/s wind,
busiest motor at 97.8 % in still air): with the damping the mixer clipped ~6,000 units
of the sum of the four motors, the drone stalled at 0.13 m; without it, it climbed to
its hover height and drifted with the wind. Near full thrust staying up comes first,
holding station second.

How: the margin is what the busiest motor would still have before the mixer's clipping
(65535 - its command - the excess taken off, i.e. the commanded thrust minus the mean of
the four); it is low-passed and maps linearly onto a factor on the commanded roll and
pitch, 1 at ``priority_full_margin`` and above, 0 at no margin. Without motor telemetry
the commands pass unchanged. Time is an argument (s).

Which margin: the momentary one is what the busiest motor has at the thrust sent *now*,
and the altitude loop moves that thrust by thousands of units within a tenth of a
second. When it cuts the thrust to brake -- at the end of a take-off's climb, at the end
of a step -- the margin jumps (measured: -1,000 to +14,500 units within 0.1 s, 10 g in
wind) although the drone will need that thrust again a few tenths later to hold its
height, and the low-passed margin then handed full station-keeping tilt (up to the 8
deg clamp) to a drone back at its limit a moment later: the tilt's own rate-loop torque
and the drag of the air it pushes against came off the collective and the drone sagged
3-13 cm just before or during its altitude step. So (``priority_hover_margin``) the
margin taken is the smaller of the momentary one and the one the busiest motor keeps at
the hover thrust (``65535 - hover - its offset above the mean``, the offset being the
torque held, which the collective does not change): a brake's thrust cut is not room
for tilt.
"""

from __future__ import annotations

import math

from fogpilot.services.stabilizer.config import TrimConfig
from fogpilot.services.stabilizer.estimate import Estimate

MOTOR_FULL = 65535.0


def motor_margin(est: Estimate) -> float | None:
    """Units the busiest motor has left before the mixer clips (negative: the excess it
    took off all four); None without motor telemetry or with the motors stopped."""
    if est.motors is None or est.thrust <= 0.0:
        return None
    busiest = max(est.motors)
    excess = max(0.0, est.thrust - sum(est.motors) / 4.0)
    return MOTOR_FULL - busiest - excess


def hover_margin(est: Estimate, hover_thrust: float | None) -> float | None:
    """Units the busiest motor would have left at the collective ``hover_thrust``: full
    less the hover thrust less the busiest motor's offset above the mean of the four (the
    torque held; the mixer's clipping takes its excess off all four alike, so the offset
    does not depend on the collective). None without motor telemetry or hover estimate."""
    if est.motors is None or est.thrust <= 0.0 or hover_thrust is None:
        return None
    offset = max(est.motors) - sum(est.motors) / 4.0
    return MOTOR_FULL - hover_thrust - offset


def motor_yaw(est: Estimate) -> float | None:
    """The firmware's yaw command (mixer units) from the logged motors: the mixer adds it
    to M1 and M3 and takes it off M2 and M4 (an excess over full thrust comes off all four
    alike, so it cancels); None without motor telemetry or with a motor clipped at 0."""
    if est.motors is None or est.thrust <= 0.0 or min(est.motors) <= 0.0:
        return None
    m1, m2, m3, m4 = est.motors
    return (m1 - m2 + m3 - m4) / 4.0


class ThrustPriority:
    """Feed ``factor`` every tick with the estimate; it returns the tilt command scale."""

    def __init__(self, config: TrimConfig) -> None:
        self.config = config
        self.margin: float | None = None  # low-passed, units
        self._last_t: float | None = None

    def reset(self) -> None:
        self.margin, self._last_t = None, None

    def factor(self, est: Estimate, t: float, hover_thrust: float | None = None) -> float:
        """0..1, the share of the commanded tilt to send; ``hover_thrust`` (units): the
        learnt hover estimate (see the module's "Which margin")."""
        cfg = self.config
        raw = motor_margin(est)
        if raw is None or cfg.priority_full_margin <= 0.0:
            self.reset()
            return 1.0
        at_hover = hover_margin(est, hover_thrust) if cfg.priority_hover_margin else None
        if at_hover is not None:
            raw = min(raw, at_hover)
        dt = 0.0 if self._last_t is None else max(0.0, min(0.1, t - self._last_t))
        self._last_t = t
        if self.margin is None:
            self.margin = raw
        else:
            self.margin += (raw - self.margin) * (1.0 - math.exp(-dt / cfg.priority_lpf_s))
        return max(0.0, min(1.0, self.margin / cfg.priority_full_margin))
