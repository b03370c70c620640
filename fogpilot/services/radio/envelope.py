"""The flight envelope: the radio's last check on every setpoint before it reaches the drone.

Decoding at the trust boundary already refused NaN, inf, wrong types and values outside the
schema. The envelope is tighter and per deployment: it clamps what is legal on the wire but
more than this airframe should ever be asked for, and refuses (defence in depth) anything
non-finite that might reach it by another path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fogpilot.schemas import Setpoint
from fogpilot.services.radio.commands import Attitude, Command, Hover, Stop

FIRMWARE_MAX_THRUST = 60000  # the firmware caps thrust here anyway


@dataclass(frozen=True)
class Envelope:
    """Limits applied to every forwarded setpoint."""

    max_tilt_deg: float = 30.0  # deg, |roll| and |pitch|
    max_yawrate_dps: float = 200.0  # deg/s, |yawrate|
    max_thrust: int = FIRMWARE_MAX_THRUST  # firmware units, 0..65535
    max_speed_mps: float = 1.0  # m/s, |vx| and |vy| of hover setpoints
    max_z_m: float = 2.5  # m, hover height

    def __post_init__(self) -> None:
        for name in ("max_tilt_deg", "max_yawrate_dps", "max_speed_mps", "max_z_m"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, not {value}")
        if not 0 <= self.max_thrust <= 65535:
            raise ValueError(f"max_thrust must be in 0..65535, not {self.max_thrust}")


class EnvelopeError(ValueError):
    """A setpoint the radio refuses outright (never clamped into something flyable)."""


def _limit(value: float, bound: float) -> float:
    return max(-bound, min(bound, value))


def _check_finite(setpoint: Setpoint) -> None:
    values = (setpoint.roll, setpoint.pitch, setpoint.yawrate, setpoint.vx, setpoint.vy)
    if not all(math.isfinite(v) for v in values) or (
        setpoint.z is not None and not math.isfinite(setpoint.z)
    ):
        raise EnvelopeError("non-finite value in setpoint")


def _hover(setpoint: Setpoint, envelope: Envelope, z: float) -> tuple[Hover, bool]:
    command = Hover(
        vx=_limit(setpoint.vx, envelope.max_speed_mps),
        vy=_limit(setpoint.vy, envelope.max_speed_mps),
        yawrate=_limit(setpoint.yawrate, envelope.max_yawrate_dps),
        z=max(0.0, min(envelope.max_z_m, z)),
    )
    wanted = (setpoint.vx, setpoint.vy, setpoint.yawrate, z)
    return command, (command.vx, command.vy, command.yawrate, command.z) != wanted


def _attitude(setpoint: Setpoint, envelope: Envelope) -> tuple[Attitude, bool]:
    if not 0 <= setpoint.thrust <= 65535:
        raise EnvelopeError(f"thrust {setpoint.thrust} outside 0..65535")
    command = Attitude(
        roll=_limit(setpoint.roll, envelope.max_tilt_deg),
        pitch=_limit(setpoint.pitch, envelope.max_tilt_deg),
        yawrate=_limit(setpoint.yawrate, envelope.max_yawrate_dps),
        thrust=min(setpoint.thrust, envelope.max_thrust),
    )
    wanted = (setpoint.roll, setpoint.pitch, setpoint.yawrate, setpoint.thrust)
    return command, (command.roll, command.pitch, command.yawrate, command.thrust) != wanted


def apply_envelope(setpoint: Setpoint, envelope: Envelope) -> tuple[Command, bool]:
    """The command to send for ``setpoint`` and whether any field had to be clamped.

    Raises :class:`EnvelopeError` for a setpoint that must not be forwarded at all.
    """
    _check_finite(setpoint)
    if setpoint.kind == "stop":
        return Stop(), False
    if setpoint.kind == "hover":
        if setpoint.z is None:
            raise EnvelopeError("hover setpoint without z")
        return _hover(setpoint, envelope, setpoint.z)
    return _attitude(setpoint, envelope)
