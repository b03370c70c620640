"""6-DOF rigid-body physics of a Crazyflie with motor lag, rotor drag and floor contact.

Frames: world x, y horizontal, z up, origin on the floor; body x forward, y left, z up. The
attitude is the unit quaternion (w, x, y, z) that rotates body vectors into the world. The
state origin is the centre of mass (which a payload moves off the frame centre).

The hot path uses plain floats: on 3-vectors numpy costs more per call than the arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fogpilot.sim.params import (
    GRAVITY_MS2,
    MOTOR_CMD_MAX,
    CrazyflieParams,
    MassProperties,
    Payload,
    mass_properties,
)

# Beyond this tilt the drone lies on its side or back when it touches the floor.
_LYING_COS_TILT = 0.5


@dataclass(slots=True)
class RigidBodyState:
    """True state. Position (m) and velocity (m/s) of the CoM in the world frame; attitude
    quaternion body->world; body angular rates (rad/s); lagged motor thrusts (N)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    qw: float = 1.0
    qx: float = 0.0
    qy: float = 0.0
    qz: float = 0.0
    wx: float = 0.0
    wy: float = 0.0
    wz: float = 0.0
    f1: float = 0.0
    f2: float = 0.0
    f3: float = 0.0
    f4: float = 0.0
    on_ground: bool = True


@dataclass(slots=True)
class SpecificForce:
    """What an accelerometer at the CoM measures, body frame, m/s^2 (1 g up when resting)."""

    x: float = 0.0
    y: float = 0.0
    z: float = GRAVITY_MS2


class QuadrotorPhysics:
    """Integrates the rigid body with semi-implicit Euler at a fixed step (1 ms is plenty:
    the fastest mode, the rate loop, sits near 50 rad/s)."""

    def __init__(
        self, params: CrazyflieParams | None = None, payload: Payload | None = None
    ) -> None:
        self.params = params or CrazyflieParams()
        self.state = RigidBodyState()
        self.specific_force = SpecificForce()
        self._cmd_to_n = self.params.max_thrust_n / MOTOR_CMD_MAX
        self._inv_kf = 1.0 / self.params.thrust_coeff_n_per_rad2s2
        self.set_payload(payload)

    @property
    def mass(self) -> MassProperties:
        return self._mass

    def set_payload(self, payload: Payload | None) -> None:
        """Attach (or remove with None) a payload; the CoM moves, the state keeps the frame."""
        old = getattr(self, "_mass", None)
        self._mass = mass_properties(self.params, payload)
        if old is not None:  # keep the frame centre where it is: shift the CoM position
            s = self.state
            dx, dy, dz = _rotate(
                s,
                self._mass.com_x_m - old.com_x_m,
                self._mass.com_y_m - old.com_y_m,
                self._mass.com_z_m - old.com_z_m,
            )
            s.x += dx
            s.y += dy
            s.z += dz

    def spin_up(self, z_m: float, commands: tuple[int, int, int, int]) -> None:
        """Put the CoM at height ``z_m`` (m), at rest and level, with the lagged motor thrusts
        already settled at ``commands`` (0..65535, M1..M4)."""
        s, k = self.state, self._cmd_to_n
        s.z, s.on_ground = z_m, False
        s.f1, s.f2, s.f3, s.f4 = (c * k for c in commands)

    def step(
        self,
        dt: float,
        commands: tuple[float, float, float, float],
        wind: tuple[float, float, float],
    ) -> None:
        """Advance ``dt`` seconds with motor ``commands`` (0..65535, M1..M4) and ``wind``
        (world frame, m/s, the air's velocity)."""
        s = self.state
        self._motor_lag(dt, commands)
        fx, fy, fz, tx, ty, tz = self._forces_torques(wind)
        m = self._mass.mass_kg
        # World acceleration from the body-frame force; gravity added in the world frame.
        ax, ay, az = _rotate(s, fx / m, fy / m, fz / m)
        az -= GRAVITY_MS2
        self._integrate(dt, ax, ay, az, tx, ty, tz)
        self._floor_contact(ax, ay, az)

    def _motor_lag(self, dt: float, commands: tuple[float, float, float, float]) -> None:
        s = self.state
        alpha = dt / (self.params.motor_tau_s + dt)
        k = self._cmd_to_n
        c1, c2, c3, c4 = commands
        s.f1 += (c1 * k - s.f1) * alpha
        s.f2 += (c2 * k - s.f2) * alpha
        s.f3 += (c3 * k - s.f3) * alpha
        s.f4 += (c4 * k - s.f4) * alpha

    def _forces_torques(
        self, wind: tuple[float, float, float]
    ) -> tuple[float, float, float, float, float, float]:
        """Body-frame force (N) and torque about the CoM (N m) from rotors and drag."""
        s, p, mp = self.state, self.params, self._mass
        f1, f2, f3, f4 = s.f1, s.f2, s.f3, s.f4
        thrust = f1 + f2 + f3 + f4
        inv_kf = self._inv_kf
        omega_sum = (
            math.sqrt(f1 * inv_kf)
            + math.sqrt(f2 * inv_kf)
            + math.sqrt(f3 * inv_kf)
            + math.sqrt(f4 * inv_kf)
        )
        # Air-relative velocity in the body frame (transpose rotation).
        bx, by, bz = _rotate_inv(s, s.vx - wind[0], s.vy - wind[1], s.vz - wind[2])
        dxy = -p.rotor_drag_xy * omega_sum
        dfx, dfy, dfz = dxy * bx, dxy * by, -p.rotor_drag_z * omega_sum * bz
        a = p.arm_m
        cx, cy = mp.com_x_m, mp.com_y_m
        # Thrust along body z at motors (+-a, +-a): tau = d x F, d taken from the CoM.
        tx = a * (-f1 - f2 + f3 + f4) - cy * thrust
        ty = -a * (f1 - f2 - f3 + f4) + cx * thrust
        tz = p.torque_per_thrust_m * (f1 - f2 + f3 - f4)
        # Rotor drag acts in the rotor plane, above the CoM: a pendulum-like moment.
        hx, hy, hz = -cx, -cy, p.rotor_plane_height_m - mp.com_z_m
        tx += hy * dfz - hz * dfy
        ty += hz * dfx - hx * dfz
        tz += hx * dfy - hy * dfx
        return dfx, dfy, thrust + dfz, tx, ty, tz

    def _integrate(
        self, dt: float, ax: float, ay: float, az: float, tx: float, ty: float, tz: float
    ) -> None:
        s, inertia, inv = self.state, self._mass.inertia, self._mass.inverse
        wx, wy, wz = s.wx, s.wy, s.wz
        # Euler's equation: I dw/dt = tau - w x (I w)
        lx = inertia[0] * wx + inertia[1] * wy + inertia[2] * wz
        ly = inertia[3] * wx + inertia[4] * wy + inertia[5] * wz
        lz = inertia[6] * wx + inertia[7] * wy + inertia[8] * wz
        rx, ry, rz = tx - (wy * lz - wz * ly), ty - (wz * lx - wx * lz), tz - (wx * ly - wy * lx)
        wx += (inv[0] * rx + inv[1] * ry + inv[2] * rz) * dt
        wy += (inv[3] * rx + inv[4] * ry + inv[5] * rz) * dt
        wz += (inv[6] * rx + inv[7] * ry + inv[8] * rz) * dt
        s.wx, s.wy, s.wz = wx, wy, wz
        s.vx += ax * dt
        s.vy += ay * dt
        s.vz += az * dt
        s.x += s.vx * dt
        s.y += s.vy * dt
        s.z += s.vz * dt
        # dq/dt = q (x) (0, w) / 2, then renormalise against drift.
        h = 0.5 * dt
        qw, qx, qy, qz = s.qw, s.qx, s.qy, s.qz
        nw = qw + h * (-qx * wx - qy * wy - qz * wz)
        nx = qx + h * (qw * wx + qy * wz - qz * wy)
        ny = qy + h * (qw * wy - qx * wz + qz * wx)
        nz = qz + h * (qw * wz + qx * wy - qy * wx)
        norm = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        s.qw, s.qx, s.qy, s.qz = nw * norm, nx * norm, ny * norm, nz * norm
        self._accel_world = (ax, ay, az)

    def _floor_contact(self, ax: float, ay: float, az: float) -> None:
        """The floor holds the drone: no sinking, static friction, legs keep it level."""
        s = self.state
        if s.z > 0.0:
            s.on_ground = False
            self._store_specific_force(ax, ay, az)
            return
        s.z = 0.0
        if az > 0.0 and s.vz >= 0.0:  # lifting off: thrust beats weight
            s.on_ground = False
            self._store_specific_force(ax, ay, az)
            return
        s.on_ground = True
        s.vx = s.vy = s.vz = 0.0
        s.wx = s.wy = s.wz = 0.0
        cos_tilt = 1.0 - 2.0 * (s.qx * s.qx + s.qy * s.qy)
        if cos_tilt > _LYING_COS_TILT:  # standing on its legs: level, keep the heading
            yaw = math.atan2(
                2.0 * (s.qw * s.qz + s.qx * s.qy), 1.0 - 2.0 * (s.qy * s.qy + s.qz * s.qz)
            )
            s.qw, s.qx, s.qy, s.qz = math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)
        self._store_specific_force(0.0, 0.0, 0.0)

    def _store_specific_force(self, ax: float, ay: float, az: float) -> None:
        sx, sy, sz = _rotate_inv(self.state, ax, ay, az + GRAVITY_MS2)
        sf = self.specific_force
        sf.x, sf.y, sf.z = sx, sy, sz


def _rotate(s: RigidBodyState, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Body vector -> world vector."""
    w, a, b, c = s.qw, s.qx, s.qy, s.qz
    return (
        (1.0 - 2.0 * (b * b + c * c)) * x + 2.0 * (a * b - w * c) * y + 2.0 * (a * c + w * b) * z,
        2.0 * (a * b + w * c) * x + (1.0 - 2.0 * (a * a + c * c)) * y + 2.0 * (b * c - w * a) * z,
        2.0 * (a * c - w * b) * x + 2.0 * (b * c + w * a) * y + (1.0 - 2.0 * (a * a + b * b)) * z,
    )


def _rotate_inv(s: RigidBodyState, x: float, y: float, z: float) -> tuple[float, float, float]:
    """World vector -> body vector."""
    w, a, b, c = s.qw, s.qx, s.qy, s.qz
    return (
        (1.0 - 2.0 * (b * b + c * c)) * x + 2.0 * (a * b + w * c) * y + 2.0 * (a * c - w * b) * z,
        2.0 * (a * b - w * c) * x + (1.0 - 2.0 * (a * a + c * c)) * y + 2.0 * (b * c + w * a) * z,
        2.0 * (a * c + w * b) * x + 2.0 * (b * c - w * a) * y + (1.0 - 2.0 * (a * a + b * b)) * z,
    )


def euler_deg(s: RigidBodyState) -> tuple[float, float, float]:
    """ZYX Euler angles (roll, pitch, yaw) in degrees, right-handed: pitch > 0 is nose down."""
    w, a, b, c = s.qw, s.qx, s.qy, s.qz
    return quaternion_euler_deg(w, a, b, c)


def quaternion_euler_deg(w: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """ZYX Euler angles (deg) of quaternion (w, x, y, z); pitch > 0 is nose down."""
    roll = math.atan2(2.0 * (w * a + b * c), 1.0 - 2.0 * (a * a + b * b))
    sin_pitch = 2.0 * (w * b - c * a)
    pitch = math.asin(max(-1.0, min(1.0, sin_pitch)))
    yaw = math.atan2(2.0 * (w * c + a * b), 1.0 - 2.0 * (b * b + c * c))
    return math.degrees(roll), math.degrees(pitch), math.degrees(yaw)
