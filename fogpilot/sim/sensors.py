"""IMU with noise and a drifting gyro bias, the Mahony complementary estimator, the battery.

Units follow the firmware logs: gyro in deg/s (body x forward, y left, z up), accelerometer
in g (1 g on z when resting level), battery in volts.

The accelerometer reads the specific force at the centre of mass (``physics``): thrust,
rotor drag and floor contact over the mass. Its body x/y reading is therefore the rotor
drag of the air-relative velocity -- as on a real quadrotor, whose thrust has no
horizontal body component -- and not the tilt. Checked effects left out: the IMU sits at
the frame centre, not at the CoM a payload moves (measured in a 10 g / 28 mm windy eval
flight: the angular-acceleration lever term is 0.0003-0.0008 g RMS, below the 0.003 g
noise; the centripetal term is smaller still); the firmware's 30 Hz accelerometer low-pass
(the log carries the raw sample here: noisier than the drone's, not cleaner).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from fogpilot.sim.params import GRAVITY_MS2, CrazyflieParams


@dataclass(frozen=True, slots=True)
class ImuNoise:
    """BMI088-like noise per sample at the firmware's sampling rates."""

    gyro_noise_dps: float = 0.15  # white noise, per sample
    gyro_bias_walk_dps_per_sqrt_s: float = 0.01  # random walk of the bias
    gyro_bias_max_dps: float = 0.5  # a real gyro's bias stays bounded (temperature)
    accel_noise_g: float = 0.003
    # Constant accelerometer offset (g, body x, y, z): a MEMS part's zero-g offset plus the
    # board's mounting tilt, which the stock firmware does not calibrate (it scales the
    # gravity magnitude at rest, not the axes). The reference has no figure for it, so the
    # default drone has none; a test or a scenario sets one (the fog learns it standing).
    accel_bias_g: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(slots=True)
class ImuSample:
    """Latest IMU reading: gyro deg/s, accelerometer g, body frame."""

    gx: float = 0.0
    gy: float = 0.0
    gz: float = 0.0
    ax: float = 0.0
    ay: float = 0.0
    az: float = 1.0


class ImuModel:
    """Turns true body rates (rad/s) and specific force (m/s^2) into noisy readings.

    The bias at boot is zero because the firmware calibrates the gyro while the drone rests;
    what remains is the drift after that calibration.
    """

    def __init__(self, rng: random.Random, noise: ImuNoise | None = None) -> None:
        self._rng = rng
        self.noise = noise or ImuNoise()
        self.sample = ImuSample()
        self.bias_x = self.bias_y = self.bias_z = 0.0
        self._acc_bias = self.noise.accel_bias_g

    def drift(self, dt: float) -> None:
        """Random-walk the gyro bias over ``dt`` seconds (call at a slow rate, e.g. 10 Hz)."""
        n, g = self.noise, self._rng.gauss
        step = n.gyro_bias_walk_dps_per_sqrt_s * math.sqrt(dt)
        lim = n.gyro_bias_max_dps
        self.bias_x = max(-lim, min(lim, self.bias_x + step * g(0.0, 1.0)))
        self.bias_y = max(-lim, min(lim, self.bias_y + step * g(0.0, 1.0)))
        self.bias_z = max(-lim, min(lim, self.bias_z + step * g(0.0, 1.0)))

    def read(self, wx: float, wy: float, wz: float, fx: float, fy: float, fz: float) -> ImuSample:
        """Sample the gyro (true rates rad/s) and accelerometer (specific force m/s^2)."""
        n, g, s = self.noise, self._rng.gauss, self.sample
        sg, sa = n.gyro_noise_dps, n.accel_noise_g
        s.gx = math.degrees(wx) + self.bias_x + sg * g(0.0, 1.0)
        s.gy = math.degrees(wy) + self.bias_y + sg * g(0.0, 1.0)
        s.gz = math.degrees(wz) + self.bias_z + sg * g(0.0, 1.0)
        bx, by, bz = self._acc_bias
        s.ax = fx / GRAVITY_MS2 + bx + sa * g(0.0, 1.0)
        s.ay = fy / GRAVITY_MS2 + by + sa * g(0.0, 1.0)
        s.az = fz / GRAVITY_MS2 + bz + sa * g(0.0, 1.0)
        return s


class MahonyEstimator:
    """The firmware's complementary filter (sensfusion6): gyro integration pulled toward the
    accelerometer's gravity direction with a PI correction (Kp 0.4, Ki 0.001)."""

    def __init__(self, kp: float = 0.4, ki: float = 0.001) -> None:
        self.two_kp = 2.0 * kp
        self.two_ki = 2.0 * ki
        self.qw, self.qx, self.qy, self.qz = 1.0, 0.0, 0.0, 0.0
        self._ix = self._iy = self._iz = 0.0

    def reset(self, qw: float, qx: float, qy: float, qz: float) -> None:
        self.qw, self.qx, self.qy, self.qz = qw, qx, qy, qz
        self._ix = self._iy = self._iz = 0.0

    def update(self, imu: ImuSample, dt: float) -> None:
        """One fusion step of ``dt`` seconds."""
        gx, gy, gz = math.radians(imu.gx), math.radians(imu.gy), math.radians(imu.gz)
        ax, ay, az = imu.ax, imu.ay, imu.az
        q0, q1, q2, q3 = self.qw, self.qx, self.qy, self.qz
        norm_sq = ax * ax + ay * ay + az * az
        if norm_sq > 1e-9:
            r = 1.0 / math.sqrt(norm_sq)
            ax, ay, az = ax * r, ay * r, az * r
            # Gravity direction the current estimate predicts, in the body frame (half).
            vx = q1 * q3 - q0 * q2
            vy = q0 * q1 + q2 * q3
            vz = q0 * q0 - 0.5 + q3 * q3
            ex, ey, ez = ay * vz - az * vy, az * vx - ax * vz, ax * vy - ay * vx
            ki = self.two_ki * dt
            self._ix += ki * ex
            self._iy += ki * ey
            self._iz += ki * ez
            kp = self.two_kp
            gx += kp * ex + self._ix
            gy += kp * ey + self._iy
            gz += kp * ez + self._iz
        h = 0.5 * dt
        gx, gy, gz = gx * h, gy * h, gz * h
        n0 = q0 - q1 * gx - q2 * gy - q3 * gz
        n1 = q1 + q0 * gx + q2 * gz - q3 * gy
        n2 = q2 + q0 * gy - q1 * gz + q3 * gx
        n3 = q3 + q0 * gz + q1 * gy - q2 * gx
        r = 1.0 / math.sqrt(n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3)
        self.qw, self.qx, self.qy, self.qz = n0 * r, n1 * r, n2 * r, n3 * r

    def cos_tilt(self) -> float:
        """Cosine of the angle between body z and world z (1 level, < 0 upside down)."""
        return 1.0 - 2.0 * (self.qx * self.qx + self.qy * self.qy)


class Battery:
    """A 1-cell LiPo: open-circuit voltage falls with charge used, sag through resistance.

    The current scales with thrust^1.5 (rotor power), set so that hover draws
    ``hover_current_a``.
    """

    def __init__(self, params: CrazyflieParams) -> None:
        self._p = params
        self.used_mah = 0.0
        self._hover_per_motor = params.mass_kg * GRAVITY_MS2 / 4.0
        self.current_a = 0.0
        self.voltage_v = params.battery_full_v

    def update(self, dt: float, thrusts_n: tuple[float, float, float, float]) -> float:
        """Integrate ``dt`` seconds at the given motor thrusts (N); returns volts."""
        p = self._p
        rel = sum((max(f, 0.0) / self._hover_per_motor) ** 1.5 for f in thrusts_n) / 4.0
        self.current_a = 0.05 + p.hover_current_a * rel  # 50 mA for the electronics
        self.used_mah += self.current_a * dt / 3.6
        soc = max(0.0, 1.0 - self.used_mah / p.battery_capacity_mah)
        open_v = p.battery_empty_v + (p.battery_full_v - p.battery_empty_v) * soc
        self.voltage_v = open_v - self.current_a * p.battery_resistance_ohm
        return self.voltage_v

    @property
    def level_percent(self) -> float:
        return max(0.0, 100.0 * (1.0 - self.used_mah / self._p.battery_capacity_mah))
