"""Telemetry -> filtered estimate: the Kalman filters of ``filters`` behind one call.

Frame change at the door: telemetry carries ``stabilizer.pitch`` in the firmware's legacy
convention (nose up positive) while ``send_setpoint`` takes pitch nose *down* positive.
Everything downstream works in the setpoint ("command") frame, so the estimate negates
pitch, the pitch gyro mapping and the pitch integrator outputs here, once.
"""

from __future__ import annotations

from dataclasses import dataclass

from fogpilot.schemas import Telemetry
from fogpilot.services.stabilizer.airspeed import AirEstimate, AirspeedEstimator
from fogpilot.services.stabilizer.filters import (
    AltitudeFilter,
    AttitudeAxisFilter,
    unwrap_near,
)


@dataclass(frozen=True, slots=True)
class Estimate:
    """What the fog believes at ``t`` (s). Angles deg in the command frame (roll > 0 right
    side down, pitch > 0 nose down, yaw > 0 counter-clockwise, unwrapped);
    rates deg/s; ``z`` m up, ``vz`` m/s, both None without a flow deck; integrator
    outputs in the same frame (pitch negated), None when not logged."""

    t: float
    roll: float
    pitch: float
    yaw: float
    roll_rate: float
    pitch_rate: float
    yaw_rate: float
    roll_raw: float
    pitch_raw: float
    yaw_raw: float  # unwrapped onto the estimate's branch
    thrust: float  # stabilizer.thrust, units
    z: float | None = None
    vz: float | None = None
    vx: float | None = None  # m/s, world frame
    vy: float | None = None
    rate_roll_outi: float | None = None
    rate_pitch_outi: float | None = None
    att_roll_outi: float | None = None
    att_pitch_outi: float | None = None
    # motor commands M1..M4 (units, 0..65535) as the mixer set them; None when not logged
    motors: tuple[float, float, float, float] | None = None
    # air-relative velocity and wind (m/s, world) from the accelerometer (``airspeed``);
    # None without accelerometer telemetry, on the floor, or before the first sample
    air: AirEstimate | None = None


class Estimator:
    """Filters every Telemetry message; ``estimate`` is the latest belief."""

    def __init__(self) -> None:
        self.roll = AttitudeAxisFilter()
        self.pitch = AttitudeAxisFilter()
        self.yaw = AttitudeAxisFilter(unwrap=True)
        self.altitude = AltitudeFilter()
        self.airspeed = AirspeedEstimator()
        self.estimate: Estimate | None = None
        self.received_t: float | None = None  # s, arrival time of the last telemetry
        # Set by the owner before each update: the drone stands on the floor, rotors
        # stopped (the accelerometer's x/y then read its bias).
        self.resting = True

    def update(self, tel: Telemetry, t: float) -> Estimate:
        """Fuse one message that arrived at ``t`` (s)."""
        # The drone's own clock spaces the samples exactly; arrival jitter would not.
        sample_t = tel.drone_ms / 1000.0 if tel.drone_ms is not None else t
        roll = self.roll.update(tel.roll, sample_t, tel.gyro_x)
        # Legacy pitch rate is -gyro.y, so the command-frame pitch rate is +gyro.y.
        pitch = self.pitch.update(-tel.pitch, sample_t, tel.gyro_y)
        yaw = self.yaw.update(tel.yaw, sample_t, tel.gyro_z)
        z = vz = None
        if tel.z is not None:
            self.altitude.update(tel.z, sample_t, tel.vz)
            z, vz = self.altitude.z, self.altitude.vz
        self.received_t = t
        motors = _motors(tel)
        acc = None
        if tel.acc_x is not None and tel.acc_y is not None and tel.acc_z is not None:
            acc = (tel.acc_x, tel.acc_y, tel.acc_z)
        stopped = motors is None or max(motors) <= 0.0
        ground = (tel.vx, tel.vy) if tel.vx is not None and tel.vy is not None else None
        air = self.airspeed.update(sample_t, acc, motors, yaw, ground, self.resting and stopped)
        self.estimate = Estimate(
            t=t,
            roll=roll,
            pitch=pitch,
            yaw=yaw,
            roll_rate=self.roll.rate,
            pitch_rate=self.pitch.rate,
            yaw_rate=self.yaw.rate,
            roll_raw=tel.roll,
            pitch_raw=-tel.pitch,
            yaw_raw=unwrap_near(tel.yaw, yaw),
            thrust=tel.thrust,
            z=z,
            vz=vz,
            vx=tel.vx,
            vy=tel.vy,
            rate_roll_outi=tel.rate_roll_outi,
            rate_pitch_outi=_negate(tel.rate_pitch_outi),
            att_roll_outi=tel.att_roll_outi,
            att_pitch_outi=_negate(tel.att_pitch_outi),
            motors=motors,
            air=air,
        )
        return self.estimate


def _motors(tel: Telemetry) -> tuple[float, float, float, float] | None:
    if tel.m1 is None or tel.m2 is None or tel.m3 is None or tel.m4 is None:
        return None
    return (tel.m1, tel.m2, tel.m3, tel.m4)


def _negate(value: float | None) -> float | None:
    return None if value is None else -value
