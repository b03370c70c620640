"""Kalman filters (filterpy) for attitude and altitude telemetry.

Each attitude axis is a 3-state filter ``[angle (deg), rate (deg/s), gyro bias (deg/s)]``:
the onboard estimator's angle measures ``angle``, a gyro sample (when telemetry has one)
measures ``rate + bias``. Without a gyro the bias is unobservable and stays near its prior,
which is harmless. Yaw is filtered *unwrapped*: each wrapped measurement is moved to the
branch nearest the current estimate, so a crossing of +-180 deg is a small step, never a
360 deg jump. Altitude is ``[z (m), vz (m/s)]`` with a constant-velocity model.

Time is an argument (s); the filters never read the clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import KalmanFilter

_ANGLE_ONLY = np.array([[1.0, 0.0, 0.0]])
_ANGLE_GYRO = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
_MAX_DT_S = 0.5  # a longer gap re-initialises rather than extrapolating blindly


def wrap_deg(angle: float) -> float:
    """Wrap to (-180, 180] deg."""
    wrapped = math.fmod(angle + 180.0, 360.0)
    if wrapped <= 0.0:
        wrapped += 360.0
    return wrapped - 180.0


def unwrap_near(measured_wrapped: float, reference: float) -> float:
    """The representative of ``measured_wrapped`` (deg) closest to ``reference`` (deg)."""
    return reference + wrap_deg(measured_wrapped - reference)


@dataclass(frozen=True)
class AxisNoise:
    """Noise model of one attitude axis (standard deviations)."""

    angle_meas_deg: float = 0.5
    gyro_meas_dps: float = 2.0
    accel_dps2: float = 400.0  # rate random walk, deg/s^2 (white angular acceleration)
    bias_walk_dps: float = 0.05  # deg/s per sqrt(s)


class AttitudeAxisFilter:
    """One axis: angle, rate and slowly varying gyro bias. Angles in deg, time in s."""

    def __init__(self, noise: AxisNoise | None = None, *, unwrap: bool = False) -> None:
        self.noise = noise or AxisNoise()
        self.unwrap = unwrap
        self._kf = KalmanFilter(dim_x=3, dim_z=2)
        self._r_angle = np.array([[self.noise.angle_meas_deg**2]])
        self._r_both = np.diag([self.noise.angle_meas_deg**2, self.noise.gyro_meas_dps**2])
        self._t: float | None = None

    @property
    def initialised(self) -> bool:
        return self._t is not None

    @property
    def angle(self) -> float:
        """Filtered angle, deg (unwrapped for yaw)."""
        return float(self._kf.x[0, 0])

    @property
    def rate(self) -> float:
        """Filtered rate, deg/s."""
        return float(self._kf.x[1, 0])

    @property
    def bias(self) -> float:
        """Estimated gyro bias, deg/s."""
        return float(self._kf.x[2, 0])

    def reset(self, angle: float, t: float) -> None:
        self._kf.x = np.array([[angle], [0.0], [0.0]])
        self._kf.P = np.diag([self.noise.angle_meas_deg**2, 100.0, 4.0])
        self._t = t

    def _predict(self, dt: float) -> None:
        kf = self._kf
        kf.F = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        q = self.noise.accel_dps2**2
        kf.Q = np.array(
            [
                [q * dt**3 / 3.0, q * dt**2 / 2.0, 0.0],
                [q * dt**2 / 2.0, q * dt, 0.0],
                [0.0, 0.0, self.noise.bias_walk_dps**2 * dt],
            ]
        )
        kf.predict()

    def update(self, angle: float, t: float, gyro: float | None = None) -> float:
        """Fuse one sample taken at ``t`` (s); returns the filtered angle (deg)."""
        if self._t is None or not 0.0 <= t - self._t <= _MAX_DT_S:
            reference = self.angle if self._t is not None else angle
            self.reset(unwrap_near(angle, reference) if self.unwrap else angle, t)
        dt = t - (self._t if self._t is not None else t)
        if dt > 0.0:
            self._predict(dt)
        self._t = t
        z_angle = unwrap_near(angle, self.angle) if self.unwrap else angle
        if gyro is None:
            self._kf.update(np.array([[z_angle]]), R=self._r_angle, H=_ANGLE_ONLY)
        else:
            self._kf.update(np.array([[z_angle], [gyro]]), R=self._r_both, H=_ANGLE_GYRO)
        return self.angle


class AltitudeFilter:
    """Altitude ``z`` (m, up) and vertical speed ``vz`` (m/s) from z and optional vz."""

    def __init__(self, z_std_m: float = 0.01, vz_std_ms: float = 0.05, accel_ms2: float = 3.0):
        self._kf = KalmanFilter(dim_x=2, dim_z=2)
        self._r_z = np.array([[z_std_m**2]])
        self._r_both = np.diag([z_std_m**2, vz_std_ms**2])
        self._accel = accel_ms2
        self._t: float | None = None

    @property
    def initialised(self) -> bool:
        return self._t is not None

    @property
    def z(self) -> float:
        return float(self._kf.x[0, 0])

    @property
    def vz(self) -> float:
        return float(self._kf.x[1, 0])

    def update(self, z: float, t: float, vz: float | None = None) -> None:
        """Fuse one altitude sample taken at ``t`` (s)."""
        kf = self._kf
        if self._t is None or not 0.0 <= t - self._t <= _MAX_DT_S:
            kf.x = np.array([[z], [vz or 0.0]])
            kf.P = np.diag([self._r_z[0, 0], 1.0])
            self._t = t
        dt = t - self._t
        if dt > 0.0:
            kf.F = np.array([[1.0, dt], [0.0, 1.0]])
            q = self._accel**2
            kf.Q = np.array([[q * dt**3 / 3.0, q * dt**2 / 2.0], [q * dt**2 / 2.0, q * dt]])
            kf.predict()
        self._t = t
        if vz is None:
            kf.update(np.array([[z]]), R=self._r_z, H=np.array([[1.0, 0.0]]))
        else:
            kf.update(np.array([[z], [vz]]), R=self._r_both, H=np.eye(2))
