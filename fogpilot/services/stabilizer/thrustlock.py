"""Take-off thrust the drone does not run: the thrust-lock handshake, again.

Why: the firmware keeps its thrust locked at boot until a zero-thrust setpoint arrives
(crtp.md), and the radio's failsafe, once latched, forwards nothing but a zero-thrust
setpoint or an ``arm``. The flight logic sends that handshake when it is armed, but a
drone that reboots afterwards (battery swap, a brown-out, the virtual Crazyflie
restarted) or a stream that reached the drone only after it, leaves a take-off sending
thrust to motors that stay off. Seen in CI: the rebooted drone sat on the floor for the
spool-up's 8 s and the take-off was aborted as "cannot level the load".

How: while a take-off sends at least ``min_thrust`` and fresh telemetry reports the
firmware's thrust (``stabilizer.thrust``) below ``idle_thrust`` for ``detect_s``, the
drone is not running what it is sent: the take-off goes back to armed with the same
height pending, so the next setpoint is the zero-thrust handshake and the take-off starts
again from rest. After ``retries`` handshakes it is aborted with that reason. Time is an
argument (s).
"""

from __future__ import annotations

from fogpilot.services.stabilizer.config import ThrustLockConfig


class ThrustLockWatch:
    """Feed ``update`` every tick of a take-off; it says when a handshake is due."""

    def __init__(self, config: ThrustLockConfig | None = None) -> None:
        self.config = config or ThrustLockConfig()
        self.handshakes = 0  # this take-off command's
        self._since: float | None = None  # s, sending thrust that the drone does not run

    def new_takeoff(self) -> None:
        """An operator take-off (not a retry): the retry budget starts again."""
        self.handshakes = 0
        self._since = None

    def update(
        self, t: float, sent_thrust: float, reported_thrust: float, telemetry_age_s: float | None
    ) -> bool:
        """True when a handshake is due (the caller restarts the take-off behind it)."""
        cfg = self.config
        fresh = telemetry_age_s is not None and telemetry_age_s <= cfg.fresh_s
        if not fresh or sent_thrust < cfg.min_thrust or reported_thrust >= cfg.idle_thrust:
            self._since = None
            return False
        if self._since is None:
            self._since = t
        if t - self._since < cfg.detect_s:
            return False
        self._since = None
        self.handshakes += 1
        return True

    @property
    def exhausted(self) -> bool:
        return self.handshakes > self.config.retries
