"""The firmware's PID objects and the cascaded attitude -> rate controller (platform cf2).

Angles are in the firmware's *legacy* stabilizer convention: roll > 0 right side down,
pitch > 0 nose up, yaw > 0 counter-clockwise seen from above, all in degrees; rates deg/s.
Outputs are motor command units (the mixer's roll/pitch/yaw terms).
"""

from __future__ import annotations

from dataclasses import dataclass

INT16_MAX = 32767.0


def wrap_deg(angle: float) -> float:
    """Wrap to (-180, 180] degrees."""
    angle = angle % 360.0
    return angle - 360.0 if angle > 180.0 else angle


class Pid:
    """PID with a clamped integral, derivative on measurement and an optional output limit.

    ``integral`` is the stored integral of the error (its limit is ``i_limit``), so the
    integral *output* is at most ``ki * i_limit``. Wrapped PIDs (yaw) take the measurement
    difference modulo 360 deg so a wrap does not kick the derivative.
    """

    __slots__ = (
        "kp",
        "ki",
        "kd",
        "i_limit",
        "out_limit",
        "wrap",
        "integral",
        "prev",
        "out_p",
        "out_i",
        "out_d",
        "output",
    )

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        i_limit: float,
        out_limit: float = 0.0,
        wrap: bool = False,
    ) -> None:
        self.kp, self.ki, self.kd = kp, ki, kd
        self.i_limit, self.out_limit, self.wrap = i_limit, out_limit, wrap
        self.integral = self.prev = 0.0
        self.out_p = self.out_i = self.out_d = self.output = 0.0

    def reset(self, measured: float = 0.0) -> None:
        self.integral = 0.0
        self.prev = measured
        self.out_p = self.out_i = self.out_d = self.output = 0.0

    def update(self, error: float, measured: float, dt: float) -> float:
        """One step: ``error`` = desired - measured (already wrapped for yaw)."""
        integral = self.integral + error * dt
        lim = self.i_limit
        if integral > lim:
            integral = lim
        elif integral < -lim:
            integral = -lim
        self.integral = integral
        delta = measured - self.prev
        if self.wrap:
            delta = wrap_deg(delta)
        self.prev = measured
        self.out_p = p = self.kp * error
        self.out_i = i = self.ki * integral
        self.out_d = d = -self.kd * delta / dt
        out = p + i + d
        limit = self.out_limit
        if limit > 0.0:
            out = limit if out > limit else (-limit if out < -limit else out)
        self.output = out
        return out


@dataclass(frozen=True, slots=True)
class PidDefaults:
    """Gains and integral limit of one loop."""

    kp: float
    ki: float
    kd: float
    i_limit: float


# crtp.md, firmware defaults for cf2.
ATTITUDE_ROLL = PidDefaults(6.0, 3.0, 0.0, 20.0)
ATTITUDE_PITCH = PidDefaults(6.0, 3.0, 0.0, 20.0)
ATTITUDE_YAW = PidDefaults(6.0, 1.0, 0.35, 360.0)
RATE_ROLL = PidDefaults(250.0, 500.0, 2.5, 33.3)
RATE_PITCH = PidDefaults(250.0, 500.0, 2.5, 33.3)
RATE_YAW = PidDefaults(120.0, 16.7, 0.0, 166.7)


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def _make(d: PidDefaults, out_limit: float = 0.0, wrap: bool = False) -> Pid:
    return Pid(d.kp, d.ki, d.kd, d.i_limit, out_limit, wrap)


class AttitudeRateController:
    """Attitude PIDs (deg -> deg/s) feeding rate PIDs (deg/s -> command units), one update
    per call at the controller rate (500 Hz, dt 2 ms)."""

    def __init__(self) -> None:
        self.att_roll = _make(ATTITUDE_ROLL)
        self.att_pitch = _make(ATTITUDE_PITCH)
        self.att_yaw = _make(ATTITUDE_YAW, wrap=True)
        self.rate_roll = _make(RATE_ROLL, INT16_MAX)
        self.rate_pitch = _make(RATE_PITCH, INT16_MAX)
        self.rate_yaw = _make(RATE_YAW, INT16_MAX)
        self.rate_roll_desired = self.rate_pitch_desired = self.rate_yaw_desired = 0.0

    def pids(self) -> dict[str, Pid]:
        """Name -> PID, names as in the firmware's param groups."""
        return {
            "pid_attitude.roll": self.att_roll,
            "pid_attitude.pitch": self.att_pitch,
            "pid_attitude.yaw": self.att_yaw,
            "pid_rate.roll": self.rate_roll,
            "pid_rate.pitch": self.rate_pitch,
            "pid_rate.yaw": self.rate_yaw,
        }

    def reset(
        self,
        roll: float,
        pitch: float,
        yaw: float,
        roll_rate: float,
        pitch_rate: float,
        yaw_rate: float,
    ) -> None:
        self.att_roll.reset(roll)
        self.att_pitch.reset(pitch)
        self.att_yaw.reset(yaw)
        self.rate_roll.reset(roll_rate)
        self.rate_pitch.reset(pitch_rate)
        self.rate_yaw.reset(yaw_rate)

    def preload(self, roll_cmd: float, pitch_cmd: float) -> None:
        """Wind the integrators up to a steady trim (command units, the rate loops' outputs)
        at zero attitude error and zero rate: the rate integrators first, up to their
        limit, then the attitude integrators for what is left (the rate P term then sees a
        steady rate error equal to the attitude integrator's output)."""
        for rate, att, cmd in (
            (self.rate_roll, self.att_roll, roll_cmd),
            (self.rate_pitch, self.att_pitch, pitch_cmd),
        ):
            i_rate = _clamp(cmd / rate.ki, rate.i_limit) if rate.ki else 0.0
            rate.integral = i_rate
            rate.out_i = rate.ki * i_rate
            left = cmd - rate.out_i
            if rate.kp and att.ki:
                att.integral = _clamp(left / rate.kp / att.ki, att.i_limit)
                att.out_i = att.ki * att.integral

    def update(
        self,
        dt: float,
        roll: float,
        pitch: float,
        yaw: float,
        roll_des: float,
        pitch_des: float,
        yaw_des: float,
        roll_rate: float,
        pitch_rate: float,
        yaw_rate: float,
    ) -> tuple[float, float, float]:
        """Measured angles (deg) and rates (deg/s) and desired angles -> (roll, pitch, yaw)
        commands, each clamped to int16 like the firmware's ``control_t``."""
        rr = self.att_roll.update(roll_des - roll, roll, dt)
        pr = self.att_pitch.update(pitch_des - pitch, pitch, dt)
        yr = self.att_yaw.update(wrap_deg(yaw_des - yaw), yaw, dt)
        self.rate_roll_desired, self.rate_pitch_desired, self.rate_yaw_desired = rr, pr, yr
        return self.update_rates(dt, rr, pr, yr, roll_rate, pitch_rate, yaw_rate)

    def update_rates(
        self,
        dt: float,
        rr: float,
        pr: float,
        yr: float,
        roll_rate: float,
        pitch_rate: float,
        yaw_rate: float,
    ) -> tuple[float, float, float]:
        return (
            self.rate_roll.update(rr - roll_rate, roll_rate, dt),
            self.rate_pitch.update(pr - pitch_rate, pitch_rate, dt),
            self.rate_yaw.update(yr - yaw_rate, yaw_rate, dt),
        )
