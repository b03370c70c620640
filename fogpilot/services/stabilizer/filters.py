"""Kalman filters (filterpy) for attitude and altitude telemetry.

Each attitude axis is a 3-state filter ``[angle (deg), rate (deg/s), gyro bias (deg/s)]``:
the onboard estimator's angle measures ``angle``, a gyro sample (when telemetry has one)
measures ``rate + bias``. Without a gyro the bias is unobservable and stays near its prior,
which is harmless. Yaw is filtered *unwrapped*: each wrapped measurement is moved to the
branch nearest the current estimate, so a crossing of +-180 deg is a small step, never a
360 deg jump. Altitude is ``[z (m), vz (m/s)]`` with a constant-velocity model.

Speed: the models are linear and time-invariant for a fixed sample spacing, so after a
reset each filter runs filterpy's full ``predict``/``update`` for ``WARMUP_SAMPLES`` (the
covariance shrinks from its prior: fast initial convergence; the angle and rate gains
settle within a few percent, the slow bias gain does not need to), then switches to the
steady-state filter: ``x = F x`` plus filterpy's
functional ``update_steadystate`` with that fixed K. The steady-state gain comes from the
discrete Riccati equation for the nominal spacing (``NOMINAL_DT_MS``, the 100 Hz log
period; the drone stamps samples in whole ms) and is cached per process; any other
spacing falls back to the full filter. On this 2-core machine a full 3-state
predict/update costs ~45 us, filterpy's ``predict_steadystate``/``update_steadystate``
methods ~11 us (they deep-copy z and P every call), the steady-state path here ~7 us.

Time is an argument (s); the filters never read the clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import KalmanFilter
from filterpy.kalman import update_steadystate as kf_update_steadystate
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are

Matrix = NDArray[np.float64]  # 2-D

_ANGLE_GYRO = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
_MAX_DT_S = 0.5  # a longer gap re-initialises rather than extrapolating blindly
NOMINAL_DT_MS = 10  # telemetry log period; the steady-state gain is designed for it
WARMUP_SAMPLES = 200  # full predict/update after a reset (2 s at 100 Hz)
_DESIGNS: dict[tuple[object, ...], tuple[Matrix, Matrix]] = {}


def steady_state(f: Matrix, q: Matrix, h: Matrix, r: Matrix) -> tuple[Matrix, Matrix]:
    """Gain ``K`` and posterior covariance ``P`` a Kalman filter with fixed F, Q, H, R
    converges to (the stabilising solution of the discrete algebraic Riccati equation)."""
    prior = solve_discrete_are(f.T, h.T, q, r)
    gain = prior @ h.T @ np.linalg.inv(h @ prior @ h.T + r)
    return gain, (np.eye(len(f)) - gain @ h) @ prior


def white_accel_q(dt: float, accel: float) -> Matrix:
    """Process noise of [position, velocity] driven by white acceleration (std ``accel``)."""
    q = accel**2
    return np.array([[q * dt**3 / 3.0, q * dt**2 / 2.0], [q * dt**2 / 2.0, q * dt]])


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


class SteadyStateKalman:
    """A filterpy ``KalmanFilter`` that runs in full until its gain has converged, then
    as a steady-state filter (see the module docstring). Subclasses give the model."""

    def __init__(self, dim_x: int, dim_z: int) -> None:
        self._kf = KalmanFilter(dim_x=dim_x, dim_z=dim_z)
        self._steady: Matrix | None = None  # the fixed gain while in steady state
        self._full_updates = 0  # at the nominal spacing since the last reset
        self._z = np.zeros((dim_z, 1))  # reused measurement vector
        self._t: float | None = None

    @property
    def initialised(self) -> bool:
        return self._t is not None

    @property
    def steady(self) -> bool:
        """True while running on the fixed steady-state gain."""
        return self._steady is not None

    def model(self, dt: float) -> tuple[Matrix, Matrix]:
        """(F, Q) for samples ``dt`` s apart."""
        raise NotImplementedError

    def measurement(self, full: bool) -> tuple[Matrix, Matrix]:
        """(H, R) with every measurement (``full``) or with the first one only."""
        raise NotImplementedError

    def _design_key(self, full: bool) -> tuple[object, ...]:
        return (type(self).__name__, repr(self.__dict__.get("noise")), full)

    def _steady_gain(self, full: bool) -> Matrix:
        key = self._design_key(full)
        design = _DESIGNS.get(key)
        if design is None:
            f, q = self.model(NOMINAL_DT_MS / 1000.0)
            h, r = self.measurement(full)
            design = _DESIGNS[key] = steady_state(f, q, h, r)
        return design[0]

    def _restart(self, x: Matrix, p: Matrix, t: float) -> None:
        self._kf.x, self._kf.P, self._t, self._steady = x, p, t, None
        self._full_updates = 0

    def _fuse(self, t: float, full: bool) -> None:
        """Predict to ``t`` (s) and update with ``self._z`` (the unused row zeroed)."""
        kf = self._kf
        dt_ms = int(round((t - (self._t if self._t is not None else t)) * 1000.0))
        self._t = t
        steady = self._steady
        if steady is not None and full and dt_ms == NOMINAL_DT_MS:
            kf.x = kf_update_steadystate(kf.F @ kf.x, self._z, steady, kf.H)
            return
        self._steady = None
        if dt_ms > 0:
            kf.F, kf.Q = self.model(dt_ms / 1000.0)
            kf.predict()
        h, r = self.measurement(full)
        kf.update(self._z if full else self._z[:1], R=r, H=h)
        if full and dt_ms == NOMINAL_DT_MS:
            self._full_updates += 1
            if self._full_updates >= WARMUP_SAMPLES:
                kf.H, kf.F, self._steady = h, self.model(dt_ms / 1000.0)[0], self._steady_gain(full)


class AttitudeAxisFilter(SteadyStateKalman):
    """One axis: angle, rate and slowly varying gyro bias. Angles in deg, time in s."""

    def __init__(self, noise: AxisNoise | None = None, *, unwrap: bool = False) -> None:
        super().__init__(3, 2)
        self.noise = noise or AxisNoise()
        self.unwrap = unwrap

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

    def model(self, dt: float) -> tuple[Matrix, Matrix]:
        f = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        q = np.zeros((3, 3))
        q[:2, :2] = white_accel_q(dt, self.noise.accel_dps2)
        q[2, 2] = self.noise.bias_walk_dps**2 * dt
        return f, q

    def measurement(self, full: bool) -> tuple[Matrix, Matrix]:
        n = self.noise
        if full:
            return _ANGLE_GYRO, np.diag([n.angle_meas_deg**2, n.gyro_meas_dps**2])
        return _ANGLE_GYRO[:1], np.array([[n.angle_meas_deg**2]])

    def reset(self, angle: float, t: float) -> None:
        p = np.diag([self.noise.angle_meas_deg**2, 100.0, 4.0])
        self._restart(np.array([[angle], [0.0], [0.0]]), p, t)

    def update(self, angle: float, t: float, gyro: float | None = None) -> float:
        """Fuse one sample taken at ``t`` (s); returns the filtered angle (deg)."""
        if self._t is None or not 0.0 <= t - self._t <= _MAX_DT_S:
            reference = self.angle if self._t is not None else angle
            self.reset(unwrap_near(angle, reference) if self.unwrap else angle, t)
        self._z[0, 0] = unwrap_near(angle, self.angle) if self.unwrap else angle
        self._z[1, 0] = 0.0 if gyro is None else gyro
        self._fuse(t, gyro is not None)
        return self.angle


class AltitudeFilter(SteadyStateKalman):
    """Altitude ``z`` (m, up) and vertical speed ``vz`` (m/s) from z and optional vz."""

    def __init__(self, z_std_m: float = 0.01, vz_std_ms: float = 0.05, accel_ms2: float = 3.0):
        super().__init__(2, 2)
        self.noise = (z_std_m, vz_std_ms, accel_ms2)

    @property
    def z(self) -> float:
        return float(self._kf.x[0, 0])

    @property
    def vz(self) -> float:
        return float(self._kf.x[1, 0])

    def model(self, dt: float) -> tuple[Matrix, Matrix]:
        return np.array([[1.0, dt], [0.0, 1.0]]), white_accel_q(dt, self.noise[2])

    def measurement(self, full: bool) -> tuple[Matrix, Matrix]:
        z_std, vz_std, _ = self.noise
        if full:
            return np.eye(2), np.diag([z_std**2, vz_std**2])
        return np.array([[1.0, 0.0]]), np.array([[z_std**2]])

    def update(self, z: float, t: float, vz: float | None = None) -> None:
        """Fuse one altitude sample taken at ``t`` (s)."""
        if self._t is None or not 0.0 <= t - self._t <= _MAX_DT_S:
            self._restart(np.array([[z], [vz or 0.0]]), np.diag([self.noise[0] ** 2, 1.0]), t)
        self._z[0, 0], self._z[1, 0] = z, 0.0 if vz is None else vz
        self._fuse(t, vz is not None)
