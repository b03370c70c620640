"""The firmware's commander: decodes setpoints, thrust lock, setpoint watchdog.

Setpoints arrive as cflib puts them on the wire (``send_setpoint`` already has its pitch
negated by cflib); decoding applies the firmware's own sign flips so the result is in the
legacy stabilizer convention of :mod:`fogpilot.sim.pid`. Times are seconds, passed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

MIN_THRUST = 1000  # below this a thrust command means 0
MAX_THRUST = 60000  # the firmware caps thrust here
WATCHDOG_LEVEL_S = 0.5
WATCHDOG_STOP_S = 2.0


class Mode(Enum):
    """What the current setpoint asks of the controller."""

    IDLE = "idle"  # nothing received since boot
    ATTITUDE = "attitude"  # roll, pitch, yaw rate, thrust (send_setpoint)
    HOVER = "hover"  # body vx, vy, yaw rate, absolute z (generic type 10)
    STOP = "stop"  # motors off (stop setpoint, or a timed-out notify-stop)


class Watchdog(Enum):
    OK = "ok"
    LEVEL = "level"  # no setpoint for 500 ms: level, yaw rate 0, thrust/height kept
    STOP = "stop"  # no setpoint for 2 s: motors off


@dataclass(slots=True)
class Setpoint:
    """One decoded setpoint, legacy convention: roll > 0 right down, pitch > 0 nose up,
    yaw rate > 0 counter-clockwise (deg, deg/s); thrust 0..60000; vx, vy body m/s; z m."""

    mode: Mode = Mode.IDLE
    roll: float = 0.0
    pitch: float = 0.0
    yaw_rate: float = 0.0
    thrust: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    z: float = 0.0
    stamp_s: float = 0.0


class Commander:
    """Holds the latest setpoint and answers what the controller should track at a time."""

    def __init__(self) -> None:
        self.setpoint = Setpoint()
        self.thrust_locked = True
        self._release_at_s: float | None = None  # notify-stop: valid until then
        self.received = 0

    def attitude(
        self, roll: float, pitch_wire: float, yawrate_wire: float, thrust: int, now_s: float
    ) -> None:
        """A ``send_setpoint`` packet (port 3) as on the wire; the firmware negates yaw rate.

        Thrust stays 0 until one packet with thrust exactly 0 unlocks it (a client that
        starts with full thrust must not launch the drone); below 1000 means 0; capped.
        """
        if self.thrust_locked:
            if thrust == 0:
                self.thrust_locked = False
            thrust = 0
        value = 0.0 if thrust < MIN_THRUST else float(min(thrust, MAX_THRUST))
        self._store(
            Setpoint(
                Mode.ATTITUDE,
                roll=roll,
                pitch=pitch_wire,
                yaw_rate=-yawrate_wire,
                thrust=value,
                stamp_s=now_s,
            )
        )

    def hover(self, vx: float, vy: float, yawrate: float, z: float, now_s: float) -> None:
        """Generic setpoint type 10: body velocities (m/s), yaw rate (deg/s, CCW > 0, not
        negated: cflib and firmware agree for the generic types), height (m)."""
        self._store(Setpoint(Mode.HOVER, yaw_rate=yawrate, vx=vx, vy=vy, z=z, stamp_s=now_s))

    def stop(self, now_s: float) -> None:
        """Generic setpoint type 0: motors off now (not latched; a new setpoint flies)."""
        self._store(Setpoint(Mode.STOP, stamp_s=now_s))

    def notify_stop(self, remain_valid_ms: int, now_s: float) -> None:
        """The client stops streaming: keep the last setpoint ``remain_valid_ms``, then stop
        the motors without tripping the watchdog latch (a deliberate hand-over)."""
        self._release_at_s = now_s + remain_valid_ms / 1000.0

    def _store(self, setpoint: Setpoint) -> None:
        self.setpoint = setpoint
        self._release_at_s = None
        self.received += 1

    def age_s(self, now_s: float) -> float:
        """Seconds since the last setpoint (inf before the first)."""
        if self.setpoint.mode is Mode.IDLE:
            return float("inf")
        return now_s - self.setpoint.stamp_s

    def current(self, now_s: float) -> tuple[Setpoint, Watchdog]:
        """The setpoint to track at ``now_s`` and the watchdog's verdict."""
        sp = self.setpoint
        if sp.mode is Mode.IDLE or sp.mode is Mode.STOP:
            return sp, Watchdog.OK
        if self._release_at_s is not None:
            if now_s >= self._release_at_s:
                return Setpoint(Mode.STOP, stamp_s=now_s), Watchdog.OK
            return sp, Watchdog.OK
        age = now_s - sp.stamp_s
        if age > WATCHDOG_STOP_S:
            return Setpoint(Mode.STOP, stamp_s=now_s), Watchdog.STOP
        if age > WATCHDOG_LEVEL_S:
            return self._levelled(sp), Watchdog.LEVEL
        return sp, Watchdog.OK

    @staticmethod
    def _levelled(sp: Setpoint) -> Setpoint:
        """Watchdog level: attitude 0, yaw rate 0, horizontal velocity 0; thrust (attitude
        mode) or height (hover mode) kept, as the firmware does."""
        return Setpoint(
            sp.mode,
            roll=0.0,
            pitch=0.0,
            yaw_rate=0.0,
            thrust=sp.thrust,
            vx=0.0,
            vy=0.0,
            z=sp.z,
            stamp_s=sp.stamp_s,
        )
