"""Failsafe state machine for a setpoint stream that goes quiet. Pure: time is an argument.

``none``     fresh setpoints are forwarded as they come.
``level``    no fresh setpoint for ``stale_s``: zero attitude and held thrust (or a hover
             setpoint at the last known height) for up to ``level_s``. A fresh setpoint
             in this phase resumes normal flight: a short glitch must not land the drone.
``descend``  thrust ramps to zero over ``descent_s`` (or the hover height ramps down at
             ``descent_rate_mps``); the radio has committed to landing and ignores the stream.
``stopped``  stop setpoints only. Latched: only ``arm`` or a zero-thrust setpoint from
             upstream (the thrust-lock handshake) releases it, so a stream that comes back
             at flight thrust cannot restart the motors on its own.

All times are seconds on one monotonic clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from fogpilot.services.radio.commands import Attitude, Command, Hover, Stop

FailsafeState = Literal["none", "level", "descend", "stopped"]
HeightMode = Literal["auto", "attitude", "hover"]


@dataclass(frozen=True)
class FailsafeConfig:
    """Timings of the failsafe, in s (rates in m/s, heights in m)."""

    stale_s: float = 0.2  # no fresh setpoint for this long -> level
    level_s: float = 1.5  # level hold before the descent starts
    descent_s: float = 2.0  # attitude mode: thrust ramps from held to 0 over this
    descent_rate_mps: float = 0.3  # hover mode: height target falls at this rate
    ground_z_m: float = 0.05  # hover mode: the height target ends here
    landed_z_m: float = 0.1  # hover mode: stop once telemetry z is this low ...
    settle_s: float = 2.0  # ... or this long after the target reached the ground
    height_fresh_s: float = 0.3  # telemetry z older than this is not trusted
    height_mode: HeightMode = "auto"  # auto: hover when telemetry has a fresh z

    def __post_init__(self) -> None:
        if min(self.stale_s, self.level_s, self.descent_s, self.descent_rate_mps) <= 0:
            raise ValueError("failsafe timings and rates must be > 0")


def releases_latch(command: Command) -> bool:
    """A zero-thrust attitude setpoint is the upstream side of the thrust-lock handshake."""
    return isinstance(command, Attitude) and command.thrust == 0


class Failsafe:
    """Decides what to send at time ``now`` from the last fresh command and telemetry."""

    def __init__(self, config: FailsafeConfig) -> None:
        self.config = config
        self.state: FailsafeState = "none"
        self.reason = ""
        self._last: Command | None = None
        self._last_at = 0.0
        self._phase_at = 0.0  # when the current failsafe phase began
        self._hold: Command | None = None  # what level holds / descend starts from
        self._z: float | None = None
        self._z_at = 0.0

    def setpoint(self, command: Command, now: float) -> bool:
        """Take a fresh, enveloped command; False if the current state ignores it."""
        if self.state in ("descend", "stopped"):
            if not releases_latch(command):
                return False
            self.reason = "released by a zero-thrust setpoint"
        self.state = "none"
        self._last, self._last_at = command, now
        return True

    def height(self, z: float | None, now: float) -> None:
        """Latest telemetry height (m), or None when the drone does not report one."""
        if z is not None:
            self._z, self._z_at = z, now

    def stop(self, now: float, reason: str = "stop command") -> None:
        """Immediate, latched stop."""
        self._enter("stopped", now, reason)

    def arm(self, now: float) -> None:
        """Release a stop latch; nothing is sent until a new setpoint arrives."""
        if self.state in ("descend", "stopped"):
            self.state, self.reason, self._last = "none", "armed", None

    def age(self, now: float) -> float | None:
        """Seconds since the last fresh setpoint, None before the first."""
        return None if self._last is None else max(0.0, now - self._last_at)

    def update(self, now: float) -> FailsafeState:
        """Advance the timed transitions to ``now`` and return the state."""
        self._advance(now)
        return self.state

    def command(self, now: float) -> Command | None:
        """The command to send at ``now`` (None: nothing to send yet)."""
        self._advance(now)
        if self.state == "stopped":
            return Stop()
        if self.state == "none":
            return self._last
        hold = self._hold
        if self.state == "level" or hold is None or isinstance(hold, Stop):
            return hold
        return self._descent(hold, now)

    def _enter(self, state: FailsafeState, at: float, reason: str) -> None:
        self.state, self._phase_at, self.reason = state, at, reason

    def _advance(self, now: float) -> None:
        """Walk the timed transitions; phases start at their deadline, not at the tick."""
        cfg = self.config
        if self.state == "none" and self._last is not None:
            deadline = self._last_at + cfg.stale_s
            if now >= deadline:
                self._hold = self._level_command(self._last, now)
                self._enter("level", deadline, f"no setpoint for {cfg.stale_s * 1e3:.0f} ms")
                if isinstance(self._hold, Stop):
                    self._enter("stopped", deadline, "stream ended on a stop setpoint")
        if self.state == "level" and now >= self._phase_at + cfg.level_s:
            self._enter("descend", self._phase_at + cfg.level_s, "level hold timed out")
        if self.state == "descend" and self._hold is not None:
            if self._descent(self._hold, now) is None:
                self._enter("stopped", now, "descent complete")

    def _level_command(self, last: Command, now: float) -> Command:
        fresh_z = (
            self._z
            if self._z is not None and now - self._z_at <= self.config.height_fresh_s
            else None
        )
        mode = self.config.height_mode
        if isinstance(last, Stop):
            return last
        if mode != "attitude" and fresh_z is not None:
            return Hover(0.0, 0.0, 0.0, max(0.0, fresh_z))
        if isinstance(last, Hover):
            return Hover(0.0, 0.0, 0.0, last.z)
        return Attitude(0.0, 0.0, 0.0, last.thrust)

    def _descent(self, hold: Command, now: float) -> Command | None:
        """The descent command at ``now``; None once it has reached the ground."""
        elapsed = max(0.0, now - self._phase_at)
        if isinstance(hold, Hover):
            return self._hover_descent(hold, now, elapsed)
        if isinstance(hold, Attitude):
            # Without a height the radio cannot know when it has landed: a fixed ramp.
            thrust = int(hold.thrust * (1.0 - elapsed / self.config.descent_s))
            return None if thrust <= 0 else Attitude(0.0, 0.0, 0.0, thrust)
        return None

    def _hover_descent(self, hold: Hover, now: float, elapsed: float) -> Hover | None:
        """Height target ramps to the ground, then waits for the drone to get there.

        Cutting the motors when the *target* reaches the ground would drop a drone that
        lags behind it; the radio waits for telemetry to confirm (or ``settle_s``).
        """
        cfg = self.config
        z = hold.z - cfg.descent_rate_mps * elapsed
        if z > cfg.ground_z_m:
            return Hover(0.0, 0.0, 0.0, z)
        reached_at = self._phase_at + (hold.z - cfg.ground_z_m) / cfg.descent_rate_mps
        fresh = self._z is not None and now - self._z_at <= cfg.height_fresh_s
        if (fresh and self._z is not None and self._z <= cfg.landed_z_m) or (
            now - reached_at >= cfg.settle_s
        ):
            return None
        return Hover(0.0, 0.0, 0.0, cfg.ground_z_m)
