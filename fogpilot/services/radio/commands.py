"""Commands the radio hands to the Crazyflie link: one class per cflib commander call."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True)
class Attitude:
    """``send_setpoint``: roll, pitch in deg, yawrate in deg/s, thrust 0..65535."""

    roll: float
    pitch: float
    yawrate: float
    thrust: int


@dataclass(frozen=True)
class Hover:
    """``send_hover_setpoint``: vx, vy in m/s (body frame), yawrate in deg/s, z in m."""

    vx: float
    vy: float
    yawrate: float
    z: float


@dataclass(frozen=True)
class Stop:
    """``send_stop_setpoint``: motors off now."""


Command = Attitude | Hover | Stop

# The firmware's thrust lock opens on one setpoint with thrust 0 (cflib's handshake).
UNLOCK = Attitude(0.0, 0.0, 0.0, 0)


class CommandLink(Protocol):
    """What the sender needs from a Crazyflie link; cflib and the test fake implement it."""

    def send(self, command: Command) -> None:
        """Hand one commander packet to the link (must not block on the drone)."""

    def notify_stop(self) -> None:
        """``send_notify_setpoint_stop``: hand priority back to the onboard commander."""
