"""Air-relative velocity and wind from the accelerometer: what the rotor drag says.

Why it can be measured: a quadrotor's thrust acts along body z, so the only horizontal
force in the body frame is the rotor drag, ``F = -k_d * sum(omega) * v_air`` (blade
flapping and induced drag, linear in the air-relative velocity; ``reference/crtp.md``:
k_d ~ 9.2e-7 N per rad/s per m/s). The accelerometer feels every force but gravity, so
its body x/y reading *is* that drag over the mass, whatever the tilt and whatever the
drone's acceleration over the ground. Dividing by its z reading (thrust over mass) cancels
the mass the fog does not know:

    v_air_body_xy = -(acc_xy / acc_z) * sum(f_i) / (k_d * sum(omega_i))

with the motor thrusts f_i from the logged motor commands (linear, 0.12 N at 65535) and
omega_i = sqrt(f_i / k_f). The scale (k_d, k_f) is a model and may be wrong by tens of
percent on a real drone; *zero* air speed reads zero whatever the scale, and that is what
the mechanism using it (``air_tilt``) drives toward.

The accelerometer reaches the fog in the radio's 10 Hz slow block (a single firmware
sample, not an average: noisy), while the ground velocity (flow deck) comes at 100 Hz.
So the wind (ground velocity minus air velocity) is what is low-passed -- it changes
slowly apart from gusts -- and the air velocity is the 100 Hz ground velocity minus that
wind. A fresh slow sample is told from a carried one by its value changing.

Bias: an accelerometer's zero-g offset and the board's mounting tilt read as a steady
x/y value; standing on the floor before a take-off the true reading is zero, so the mean
over the resting samples is taken as the bias (a sloping floor would add to it).

Time is an argument (s); the estimator never reads the clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Physical model of the Crazyflie 2.1 (``reference/crtp.md``; k_f as in the simulators
# that report 0.12 N per motor at ~29,000 rpm).
MOTOR_FULL = 65535.0
MAX_THRUST_N = 0.12  # per motor at command 65535, linear in the command
THRUST_COEFF = 1.28e-8  # N / (rad/s)^2
ROTOR_DRAG = 9.2e-7  # N / (rad/s * m/s)


@dataclass(frozen=True)
class AirConfig:
    """Tunables of the air-speed estimate (``AirspeedEstimator``)."""

    wind_lpf_s: float = 0.3  # low-pass of the wind (ground - air) per fresh sample
    bias_samples_min: int = 5  # resting samples needed before the bias is trusted
    min_acc_z_g: float = 0.5  # below this the thrust is too low to read drag from
    max_air_ms: float = 8.0  # a reading beyond this is taken as a knock, not air


@dataclass(frozen=True, slots=True)
class AirEstimate:
    """Air-relative velocity of the drone and the wind, world frame, m/s."""

    air_x: float
    air_y: float
    wind_x: float
    wind_y: float


def drag_scale(motors: tuple[float, float, float, float]) -> float | None:
    """sum(f) / (k_d * sum(omega)) (m/s per unit of acc_xy / acc_z) for the motor
    commands (units); None with the rotors stopped."""
    forces = [max(0.0, m) / MOTOR_FULL * MAX_THRUST_N for m in motors]
    omega = sum(math.sqrt(f / THRUST_COEFF) for f in forces)
    if omega <= 1.0:
        return None
    return sum(forces) / (ROTOR_DRAG * omega)


def body_air_velocity(
    acc: tuple[float, float, float], motors: tuple[float, float, float, float]
) -> tuple[float, float] | None:
    """Air-relative velocity in the body frame (m/s, x forward, y left) from one
    accelerometer sample (g, bias removed) and the motor commands; None without thrust."""
    ax, ay, az = acc
    scale = drag_scale(motors)
    if scale is None or az <= 0.0:
        return None
    return -ax / az * scale, -ay / az * scale


class AirspeedEstimator:
    """Feed ``update`` with every telemetry's fields; ``estimate`` is the latest belief."""

    def __init__(self, config: AirConfig | None = None) -> None:
        self.config = config or AirConfig()
        self.estimate: AirEstimate | None = None
        self.bias_x = self.bias_y = 0.0
        self._bias_sum_x = self._bias_sum_y = 0.0
        self._bias_n = 0
        self.last_acc: tuple[float, float, float] | None = None
        self._last_sample_t: float | None = None
        self._wind: tuple[float, float] | None = None

    def reset_flight(self) -> None:
        """Forget the wind (a new flight); the bias is kept."""
        self._wind, self.estimate = None, None

    def update(
        self,
        t: float,
        acc: tuple[float, float, float] | None,
        motors: tuple[float, float, float, float] | None,
        yaw_deg: float,
        ground_v: tuple[float, float] | None,
        resting: bool,
    ) -> AirEstimate | None:
        """One telemetry message at ``t`` (s): accelerometer (g, body), motor commands
        (units), heading (deg, counter-clockwise), ground velocity (m/s, world) and whether
        the drone stands still on the floor with the rotors stopped."""
        fresh = acc is not None and acc != self.last_acc
        if acc is not None:
            self.last_acc = acc
        if fresh and acc is not None and resting:
            self._learn_bias(acc)
        if resting or ground_v is None:
            self.reset_flight()
            return None
        if fresh and acc is not None and motors is not None:
            self._fuse(t, acc, motors, yaw_deg, ground_v)
        if self._wind is None:
            self.estimate = None
            return None
        wx, wy = self._wind
        self.estimate = AirEstimate(ground_v[0] - wx, ground_v[1] - wy, wx, wy)
        return self.estimate

    def _learn_bias(self, acc: tuple[float, float, float]) -> None:
        self._bias_sum_x += acc[0]
        self._bias_sum_y += acc[1]
        self._bias_n += 1
        if self._bias_n >= self.config.bias_samples_min:
            self.bias_x = self._bias_sum_x / self._bias_n
            self.bias_y = self._bias_sum_y / self._bias_n

    def _fuse(
        self,
        t: float,
        acc: tuple[float, float, float],
        motors: tuple[float, float, float, float],
        yaw_deg: float,
        ground_v: tuple[float, float],
    ) -> None:
        cfg = self.config
        dt = 0.0 if self._last_sample_t is None else max(0.0, t - self._last_sample_t)
        self._last_sample_t = t
        if acc[2] < cfg.min_acc_z_g:
            return
        body = body_air_velocity((acc[0] - self.bias_x, acc[1] - self.bias_y, acc[2]), motors)
        if body is None or math.hypot(*body) > cfg.max_air_ms:
            return
        yaw = math.radians(yaw_deg)
        c, s = math.cos(yaw), math.sin(yaw)
        air_x, air_y = c * body[0] - s * body[1], s * body[0] + c * body[1]
        meas = (ground_v[0] - air_x, ground_v[1] - air_y)
        if self._wind is None:
            self._wind = meas
            return
        k = 1.0 - math.exp(-dt / cfg.wind_lpf_s) if cfg.wind_lpf_s > 0.0 else 1.0
        self._wind = (
            self._wind[0] + (meas[0] - self._wind[0]) * k,
            self._wind[1] + (meas[1] - self._wind[1]) * k,
        )


def tilt_against(
    vx: float, vy: float, yaw_deg: float, kp_deg: float, limit_deg: float
) -> tuple[float, float]:
    """(roll, pitch) in deg, cflib convention (pitch > 0 nose down, roll > 0 right side
    down), that accelerates the drone against the world velocity (vx, vy) m/s: ``kp_deg``
    per m/s, each axis clamped to ``limit_deg``."""
    yaw = math.radians(yaw_deg)
    forward = math.cos(yaw) * vx + math.sin(yaw) * vy
    left = -math.sin(yaw) * vx + math.cos(yaw) * vy
    pitch = max(-limit_deg, min(limit_deg, -kp_deg * forward))
    roll = max(-limit_deg, min(limit_deg, kp_deg * left))
    return roll, pitch


# Statics of the drag's torque (``drag_load_direction``), ``reference/crtp.md``.
ARM_M = 0.0325  # moment arm per axis (motor at 46 mm on the diagonal)
TORQUE_PER_THRUST_M = 0.006  # rotor drag torque / thrust (0.005-0.007 m)
ROTOR_PLANE_M = 0.017  # rotor plane above the centre of mass (1.5-2 cm)


def drag_load_direction(
    motors: tuple[float, float, float, float],
    roll_units: float,
    pitch_units: float,
    static_band: float = 0.0,
) -> tuple[float, float] | None:
    """Unit direction (body x, y) of the air velocity whose rotor drag loads the busiest
    motor most (its opposite relieves it), from statics: the four thrusts that hold the
    weight with zero torque about the centre of mass, whose offset is read off the
    torque the onboard holds (``roll_units`` / ``pitch_units``, mixer units, command
    frame), with the drag's force at the rotor plane. None without thrust. A load on an
    arm axis makes two motors equally busy: the direction is then the one of whichever
    the mixer left higher (the other's differs), unless ``static_band`` > 0: then the
    busiest motor is the one of the static hover (``static_share_weights``), not of the
    commands, and motors whose static thrust is within that fraction of it share the
    direction (see ``TrimConfig.relief_static_band``)."""
    n = MAX_THRUST_N / MOTOR_FULL
    forces = [max(0.0, m) * n for m in motors]
    weight = sum(forces)
    scale = drag_scale(motors)
    if scale is None or weight <= 0.0:
        return None
    c = weight / scale  # k_d * sum(omega), N per m/s
    a, k, hz = ARM_M, TORQUE_PER_THRUST_M, ROTOR_PLANE_M
    cy = 2.0 * a * n * roll_units / weight
    cx = -2.0 * a * n * pitch_units / weight
    mix = np.array(
        [
            [1.0, 1.0, 1.0, 1.0],
            [-a - cy, -a - cy, a - cy, a - cy],
            [-a + cx, a + cx, a + cx, -a + cx],
            [k, -k, k, -k],
        ]
    )
    inv = np.linalg.inv(mix)
    if static_band <= 0.0:
        busiest = max(range(4), key=lambda i: motors[i])
        weights = [1.0 if i == busiest else 0.0 for i in range(4)]
    else:
        weights = static_share_weights(inv, weight, static_band)
    gx = gy = 0.0
    for i, w in enumerate(weights):
        if w > 0.0:
            gx += w * float(inv[i] @ np.array([0.0, 0.0, hz * c, c * cy]))
            gy += w * float(inv[i] @ np.array([0.0, -hz * c, 0.0, -c * cx]))
    norm = math.hypot(gx, gy)
    return None if norm <= 0.0 else (gx / norm, gy / norm)


def static_share_weights(inv: np.ndarray, weight_n: float, band: float) -> list[float]:
    """Weights (0-1) of the motors whose thrust in the static hover (weight held, zero
    torque about the offset centre of mass: ``inv @ (W, 0, 0, 0)``) is within ``band``
    (fraction of the largest) of the largest: ``1 - gap / (band * largest)``.

    Why static: the commands also carry the torque the firmware is applying this instant,
    and the relief lean itself is such a torque. A load near an axis between two motors
    leaves them a few per cent apart; picking the busier by its command made the lean
    toward one, whose roll torque made the other busier, and so on (seed 89 run 74, 10 g
    at (30, -1) mm: the lean's roll flipped +-5 deg every 60 ms, the mean motor swung
    0.72-0.81 with the busiest pinned). The static shares move only with the load's
    offset (the onboard integrals), and both near-equal motors are relieved at once."""
    static = [float(inv[i] @ np.array([weight_n, 0.0, 0.0, 0.0])) for i in range(4)]
    top = max(static)
    if top <= 0.0:
        return [0.0] * 4
    return [max(0.0, 1.0 - (top - f) / (band * top)) for f in static]
