"""6-DOF rigid-body physics of a Crazyflie with motor lag, rotor drag and floor contact.

Frames: world x, y horizontal, z up, origin on the floor; body x forward, y left, z up. The
attitude is the unit quaternion (w, x, y, z) that rotates body vectors into the world. The
state origin is the centre of mass (which a payload moves off the frame centre), so on the
floor ``state.z`` is the CoM height (10 mm standing, bare drone); ``deck_height_m`` is the
height of the frame's underside (0 standing). The floor is a set of per-point unilateral
contacts (:mod:`fogpilot.sim.contact`): the drone stands, pivots and tips on its feet.

The hot path uses plain floats: on 3-vectors numpy costs more per call than the arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fogpilot.sim.contact import FloorContact
from fogpilot.sim.params import (
    GRAVITY_MS2,
    MOTOR_CMD_MAX,
    CrazyflieParams,
    MassProperties,
    Payload,
    mass_properties,
)

# Contact is solved when a contact point may come this close to the floor (m).
_NEAR_FLOOR_M = 0.01
# Resting detection: rotors stopped (total N), still (m/s, rad/s sums), for this many steps.
_IDLE_THRUST_N = 1e-4
_STILL_MS = 2e-3
_STILL_RADS = 2e-2
_SLEEP_AFTER = 50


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
        self._mass = mass_properties(self.params, payload)
        self._contact = FloorContact(self.params, self._mass)
        self._rest_steps = 0
        # Boot: standing level on the four feet, at rest.
        self.state.z = self._contact.rest_height_m(self._mass)

    @property
    def mass(self) -> MassProperties:
        return self._mass

    def set_payload(self, payload: Payload | None) -> None:
        """Attach (or remove with None) a payload; the CoM moves, the state keeps the frame."""
        old = self._mass
        self._mass = mass_properties(self.params, payload)
        self._contact.set_mass(self._mass)
        self._rest_steps = 0
        # Keep the frame where it is: the CoM moves within it. Velocities are kept (the
        # payload moves with the frame), so attaching it in flight is a step in torque.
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
        self._rest_steps = 0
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
        if self._asleep(s):
            self._store_specific_force(0.0, 0.0, 0.0)
            return
        fx, fy, fz, tx, ty, tz = self._forces_torques(wind)
        m = self._mass.mass_kg
        # World acceleration from the body-frame force; gravity added in the world frame.
        ax, ay, az = _rotate(s, fx / m, fy / m, fz / m)
        az -= GRAVITY_MS2
        vx0, vy0, vz0 = s.vx, s.vy, s.vz
        self._integrate_velocity(dt, ax, ay, az, tx, ty, tz)
        # One comparison in flight: the floor is out of reach of every contact point.
        if s.z - self._contact.reach_m < _NEAR_FLOOR_M + abs(s.vz) * dt:
            s.on_ground = self._floor_contact(dt)
            self._count_rest(s)
        else:
            s.on_ground = False
            self._rest_steps = 0
        self._integrate_pose(dt)
        # The accelerometer feels every force but gravity, the floor's included.
        inv = 1.0 / dt
        self._store_specific_force((s.vx - vx0) * inv, (s.vy - vy0) * inv, (s.vz - vz0) * inv)

    def _count_rest(self, s: RigidBodyState) -> None:
        """Count steps lying still on the floor with the rotors stopped."""
        still = (
            s.on_ground
            and s.f1 + s.f2 + s.f3 + s.f4 < _IDLE_THRUST_N
            and abs(s.vx) + abs(s.vy) + abs(s.vz) < _STILL_MS
            and abs(s.wx) + abs(s.wy) + abs(s.wz) < _STILL_RADS
        )
        self._rest_steps = self._rest_steps + 1 if still else 0

    def _asleep(self, s: RigidBodyState) -> bool:
        """Rest without solving: with the rotors stopped the only force is gravity, which the
        floor already balanced for ``_SLEEP_AFTER`` steps, so the pose cannot change. Wakes
        when the rotors spin (or on a payload change / spin-up, which reset the count)."""
        if self._rest_steps < _SLEEP_AFTER:
            return False
        if s.f1 + s.f2 + s.f3 + s.f4 >= _IDLE_THRUST_N:
            self._rest_steps = 0
            return False
        s.vx = s.vy = s.vz = s.wx = s.wy = s.wz = 0.0
        return True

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

    def _integrate_velocity(
        self, dt: float, ax: float, ay: float, az: float, tx: float, ty: float, tz: float
    ) -> None:
        s, inertia, inv = self.state, self._mass.inertia, self._mass.inverse
        wx, wy, wz = s.wx, s.wy, s.wz
        # Euler's equation: I dw/dt = tau - w x (I w)
        lx = inertia[0] * wx + inertia[1] * wy + inertia[2] * wz
        ly = inertia[3] * wx + inertia[4] * wy + inertia[5] * wz
        lz = inertia[6] * wx + inertia[7] * wy + inertia[8] * wz
        rx, ry, rz = tx - (wy * lz - wz * ly), ty - (wz * lx - wx * lz), tz - (wx * ly - wy * lx)
        s.wx = wx + (inv[0] * rx + inv[1] * ry + inv[2] * rz) * dt
        s.wy = wy + (inv[3] * rx + inv[4] * ry + inv[5] * rz) * dt
        s.wz = wz + (inv[6] * rx + inv[7] * ry + inv[8] * rz) * dt
        s.vx += ax * dt
        s.vy += ay * dt
        s.vz += az * dt

    def _integrate_pose(self, dt: float) -> None:
        """Position and attitude from the (contact-corrected) velocities: semi-implicit."""
        s = self.state
        wx, wy, wz = s.wx, s.wy, s.wz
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

    def _floor_contact(self, dt: float) -> bool:
        """Floor impulses on the contact points (see :mod:`fogpilot.sim.contact`), solved in
        the world frame: body rates and inverse inertia are rotated there and back."""
        s, rot = self.state, rotation_matrix(self.state)
        omega = list(_mat_vec(rot, s.wx, s.wy, s.wz))
        vel = [s.vx, s.vy, s.vz]
        touching = self._contact.solve(
            rot, s.z, vel, omega, 1.0 / self._mass.mass_kg, self._mass.inverse, dt
        )
        s.vx, s.vy, s.vz = vel
        s.wx, s.wy, s.wz = _mat_t_vec(rot, omega[0], omega[1], omega[2])
        return touching

    def deck_height_m(self) -> float:
        """Height (m) of the frame's underside at its centre, where a flow deck's range
        sensor sits: 0 when standing on the floor, whatever the payload."""
        s, mp = self.state, self._mass
        r = rotation_matrix(s)
        bx, by, bz = -mp.com_x_m, -mp.com_y_m, -self.params.foot_depth_m - mp.com_z_m
        return s.z + r[6] * bx + r[7] * by + r[8] * bz

    def lowest_point_m(self) -> float:
        """Height (m) of the lowest contact point (feet, motor tops) above the floor."""
        return self._contact.lowest_m(rotation_matrix(self.state), self.state.z)

    def _store_specific_force(self, ax: float, ay: float, az: float) -> None:
        sx, sy, sz = _rotate_inv(self.state, ax, ay, az + GRAVITY_MS2)
        sf = self.specific_force
        sf.x, sf.y, sf.z = sx, sy, sz


def rotation_matrix(s: RigidBodyState) -> tuple[float, ...]:
    """Row-major body->world rotation matrix of the attitude quaternion."""
    w, a, b, c = s.qw, s.qx, s.qy, s.qz
    return (
        1.0 - 2.0 * (b * b + c * c), 2.0 * (a * b - w * c), 2.0 * (a * c + w * b),
        2.0 * (a * b + w * c), 1.0 - 2.0 * (a * a + c * c), 2.0 * (b * c - w * a),
        2.0 * (a * c - w * b), 2.0 * (b * c + w * a), 1.0 - 2.0 * (a * a + b * b),
    )  # fmt: skip


def _mat_vec(m: tuple[float, ...], x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m[0] * x + m[1] * y + m[2] * z, m[3] * x + m[4] * y + m[5] * z,
            m[6] * x + m[7] * y + m[8] * z)  # fmt: skip


def _mat_t_vec(m: tuple[float, ...], x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m[0] * x + m[3] * y + m[6] * z, m[1] * x + m[4] * y + m[7] * z,
            m[2] * x + m[5] * y + m[8] * z)  # fmt: skip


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
