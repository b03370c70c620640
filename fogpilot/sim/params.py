"""Physical parameters of a Crazyflie 2.1 and of an optional payload.

Frames: body x forward, y left, z up (FLU), origin at the geometric centre of the frame in
the rotor plane's projection; world x, y horizontal, z up, origin on the floor. Motors sit on
the diagonals: M1 front right (+x, -y), M2 back right, M3 back left, M4 front left.

The numbers are picked inside the ranges of ``shared/reference/crtp.md`` so that they are
self-consistent: the stock 27 g (Bitcraze's Crazyflie 2.1 figure, battery included) hovers
at 55 % of the 4 x 0.12 N maximum thrust, i.e. at command 36,200 (the firmware's hover
thrust base is 36,000).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY_MS2 = 9.81
MOTOR_CMD_MAX = 65535


@dataclass(frozen=True, slots=True)
class CrazyflieParams:
    """Rigid body, rotor and battery constants (SI units unless the name says otherwise)."""

    mass_kg: float = 0.027  # stock Crazyflie 2.1; 27-32 g across simulators
    arm_m: float = 0.0325  # moment arm per axis: motor at 46 mm on the diagonal
    ixx_kgm2: float = 1.6e-5
    iyy_kgm2: float = 1.6e-5
    izz_kgm2: float = 2.6e-5
    max_thrust_n: float = 0.12  # per motor at command 65535; thrust is linear in command
    torque_per_thrust_m: float = 0.006  # rotor drag torque / thrust
    motor_tau_s: float = 0.030  # first-order lag from command to thrust
    # thrust = kf * omega^2: with 0.12 N at max this gives ~3,060 rad/s, a Crazyflie figure
    thrust_coeff_n_per_rad2s2: float = 1.28e-8
    # Rotor drag: F = -k * sum(omega) * v_air (body frame), at the rotor plane.
    rotor_drag_xy: float = 9.2e-7  # N / (rad/s * m/s)
    rotor_drag_z: float = 9.2e-7  # N / (rad/s * m/s)
    rotor_plane_height_m: float = 0.017  # above the body origin
    # Floor contact (fogpilot.sim.contact): feet under the motors a few mm below the frame
    # centre, motor tops above it; plastic on a hard floor.
    foot_depth_m: float = 0.010
    top_height_m: float = 0.020
    floor_friction: float = 0.5
    battery_capacity_mah: float = 250.0
    battery_resistance_ohm: float = 0.12
    battery_full_v: float = 4.15
    battery_empty_v: float = 3.3
    hover_current_a: float = 2.0  # whole drone at hover thrust

    def hover_command(self, mass_kg: float | None = None) -> float:
        """Per-motor command (0..65535) whose thrust carries ``mass_kg`` (default: own mass)."""
        mass = self.mass_kg if mass_kg is None else mass_kg
        return mass * GRAVITY_MS2 / (4.0 * self.max_thrust_n) * MOTOR_CMD_MAX

    def trim_commands(self, mass: MassProperties) -> tuple[float, float]:
        """Static (roll, pitch) mixer commands (command units, the rate loop's output) that
        cancel the torque of the weight about the frame centre when the CoM is off centre.

        A roll command r moves each motor by r/2 at the per-axis arm, so the four give a
        moment of 2 a r (N/unit); roll > 0 lifts the left side, pitch > 0 the front.
        """
        weight = mass.mass_kg * GRAVITY_MS2
        per_unit = 2.0 * self.arm_m * self.max_thrust_n / MOTOR_CMD_MAX
        return mass.com_y_m * weight / per_unit, mass.com_x_m * weight / per_unit


@dataclass(frozen=True, slots=True)
class Payload:
    """A point mass fixed to the frame, body coordinates in metres (x forward, y left).

    Front right is ``+x, -y``. ``z_m`` defaults to a little below the frame, where tape holds
    a load under the battery.
    """

    mass_kg: float = 0.0
    x_m: float = 0.0
    y_m: float = 0.0
    z_m: float = -0.005

    @classmethod
    def from_grams_mm(cls, grams: float, x_mm: float, y_mm: float) -> Payload:
        """The CLI's units: grams and millimetres."""
        return cls(mass_kg=grams / 1000.0, x_m=x_mm / 1000.0, y_m=y_mm / 1000.0)


@dataclass(frozen=True, slots=True)
class MassProperties:
    """Mass, centre of mass (body frame, m) and inertia about it (body axes, kg m^2).

    ``inertia`` and ``inverse`` are row-major 3x3 tuples: the payload adds products of
    inertia, so neither is diagonal in general.
    """

    mass_kg: float
    com_x_m: float
    com_y_m: float
    com_z_m: float
    inertia: tuple[float, ...]
    inverse: tuple[float, ...]


def mass_properties(params: CrazyflieParams, payload: Payload | None = None) -> MassProperties:
    """Combine the drone and a payload: shifted centre of mass, parallel-axis inertia."""
    base = (params.ixx_kgm2, 0.0, 0.0, 0.0, params.iyy_kgm2, 0.0, 0.0, 0.0, params.izz_kgm2)
    if payload is None or payload.mass_kg <= 0.0:
        return MassProperties(params.mass_kg, 0.0, 0.0, 0.0, base, _invert3(base))
    m0, mp = params.mass_kg, payload.mass_kg
    total = m0 + mp
    com = (mp * payload.x_m / total, mp * payload.y_m / total, mp * payload.z_m / total)
    inertia = list(base)
    # Base body (its own centre at the origin) and payload point, both about the new CoM.
    for mass, point in ((m0, (0.0, 0.0, 0.0)), (mp, (payload.x_m, payload.y_m, payload.z_m))):
        d = (point[0] - com[0], point[1] - com[1], point[2] - com[2])
        d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        for row in range(3):
            for col in range(3):
                delta = d2 if row == col else 0.0
                inertia[row * 3 + col] += mass * (delta - d[row] * d[col])
    frozen = tuple(inertia)
    return MassProperties(total, com[0], com[1], com[2], frozen, _invert3(frozen))


def _invert3(m: tuple[float, ...]) -> tuple[float, ...]:
    """Inverse of a row-major 3x3 matrix (adjugate / determinant)."""
    a, b, c, d, e, f, g, h, i = m
    co_a, co_b, co_c = e * i - f * h, -(d * i - f * g), d * h - e * g
    det = a * co_a + b * co_b + c * co_c
    if math.isclose(det, 0.0, abs_tol=1e-30):
        raise ValueError("singular inertia tensor")
    inv = (
        co_a,
        -(b * i - c * h),
        b * f - c * e,
        co_b,
        a * i - c * g,
        -(a * f - c * d),
        co_c,
        -(a * h - b * g),
        a * e - b * d,
    )
    return tuple(x / det for x in inv)
