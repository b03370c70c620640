"""Safety envelope: every outgoing setpoint passes through here.

Clamps commanded tilt, yaw rate and thrust, limits their slew per tick, and detects a
measured tilt beyond the stop angle. A magnitude clamp that changes a value counts as one
hit (one per tick at most; slew limiting is routine and not counted), reported in
StabilizerState.
"""

from __future__ import annotations

import math

from fogpilot.services.stabilizer.config import EnvelopeConfig
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.flight import Command, slew


def tilt_deg(roll: float, pitch: float) -> float:
    """Angle between body z and world z for roll/pitch (deg): acos(cos r cos p)."""
    c = math.cos(math.radians(roll)) * math.cos(math.radians(pitch))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


class Envelope:
    """Stateful (slew needs the previous setpoint) limiter for one drone."""

    def __init__(self, config: EnvelopeConfig) -> None:
        self.config = config
        self.hits = 0
        self._last = Command("stop")

    def tumbled(self, est: Estimate) -> bool:
        """Measured (filtered and raw) tilt beyond the stop angle."""
        limit = self.config.stop_tilt_deg
        return max(tilt_deg(est.roll, est.pitch), tilt_deg(est.roll_raw, est.pitch_raw)) > limit

    def apply(self, cmd: Command, dt: float) -> Command:
        """The command clamped into the envelope, slewed from the last one sent."""
        cfg = self.config
        if cmd.kind == "stop" or cmd.thrust <= 0.0:
            # Cutting thrust is never slewed: zero means zero (and unlocks the thrust lock).
            out = Command(cmd.kind)
        else:
            clamped = Command(
                "attitude",
                roll=_clamp(cmd.roll, cfg.max_tilt_deg),
                pitch=_clamp(cmd.pitch, cfg.max_tilt_deg),
                yawrate=_clamp(cmd.yawrate, cfg.max_yawrate_dps),
                thrust=min(float(cfg.max_thrust), cmd.thrust),
            )
            if _differs(cmd, clamped):
                self.hits += 1
            tilt_step = cfg.tilt_slew_dps * dt
            out = Command(
                "attitude",
                roll=slew(self._last.roll, clamped.roll, tilt_step),
                pitch=slew(self._last.pitch, clamped.pitch, tilt_step),
                yawrate=clamped.yawrate,
                thrust=slew(self._last.thrust, clamped.thrust, cfg.thrust_slew_per_s * dt),
            )
        self._last = out
        return out


def _differs(a: Command, b: Command) -> bool:
    return (
        abs(a.roll - b.roll) > 1e-9
        or abs(a.pitch - b.pitch) > 1e-9
        or abs(a.yawrate - b.yawrate) > 1e-9
        or abs(a.thrust - b.thrust) > 1e-6
    )
