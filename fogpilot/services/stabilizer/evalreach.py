"""How fast a step *could* be made in the air a run actually met (evaluator side only).

``eval stabilization`` judges the altitude and heading steps ("within 10 % in under 2 s")
only where physics leaves a controller the chance, exactly as the flip rule only counts
payloads the motors can hold. The still-air bounds of :mod:`evalsuite` take the motor
margin of a torque-free hover in still air. In wind that margin is not what the motors
have: the rotor drag of the air through the rotors (``F = -k * sum(omega) * v_air``, at the
rotor plane, above and beside the shifted centre of mass) puts roll, pitch and yaw torque
on the drone that the motors must hold with the same thrust budget, and a vertical air
speed -- a downdraft, and the climb itself -- takes lift. Near full motors a gust or a
0.5 m/s downdraft takes most of the margin, and no controller climbs faster than the
motors allow.

These bounds re-solve, for every 10 ms sample of the step, the best the four motors can do
while holding the drag torques of the run's true (sim-side) air velocity, with the sim's
own rotor, drag and firmware-cap model. They read ground truth, which is why they live in
the evaluator: the product's stabilizer never sees it.

They are optimistic on purpose, so that they stay *lower* bounds on the step time: the
drone is level (all thrust vertical), the motors have no lag, commands no delay, nothing
is spared for attitude control, the climb brakes with the motors off; the turn may use
any collective (altitude is not its target) and brakes with the strongest clockwise
torque of its window. Two things are not optimistic: the drag torques are held sample by
sample, where a drone could ride a gust of a few tenths of a second on its inertia
(tilting a little), and the air is the judged run's own (drone - wind: a controller that
drifted otherwise would meet another air; in still air it is the drift alone, 0.7 m/s
after one mid-flight attachment). In still air the climb's bound
is the still-air bound plus the climb's own vertical drag; the turn's is at most the
still-air one, which holds the weight (and which near-full runs beat, see
:meth:`Rotors.yaw_margins`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from fogpilot.services.stabilizer.config import THRUST_CAP
from fogpilot.services.stabilizer.simloop import TELEMETRY_PERIOD_S, Sample
from fogpilot.sim.params import (
    GRAVITY_MS2,
    MOTOR_CMD_MAX,
    CrazyflieParams,
    MassProperties,
    Payload,
    mass_properties,
)

_OMEGA_ITERATIONS = 4  # rotor speed <-> drag fixed point: drag is ~1 % of thrust, converges fast


@dataclass(frozen=True)
class Air:
    """The air one sample met: the drone's velocity through the horizontal air (drone -
    wind) on its body axes (x forward, y left), and the vertical wind (up +); m/s."""

    body_x: float = 0.0
    body_y: float = 0.0
    wind_z: float = 0.0


def air_of(samples: Sequence[Sample]) -> list[Air]:
    """The true air of ``samples`` on the body axes (level: rotated by the true yaw)."""
    out = []
    for s in samples:
        yaw = math.radians(s.yaw)
        cos, sin = math.cos(yaw), math.sin(yaw)
        body_x = cos * s.air_vx + sin * s.air_vy
        body_y = -sin * s.air_vx + cos * s.air_vy
        out.append(Air(body_x, body_y, s.wind_z))
    return out


def thrust_mix(p: CrazyflieParams, mp: MassProperties) -> np.ndarray:
    """Rows: the collective (N) and the roll, pitch and yaw torques (N m) of the motor
    thrusts M1..M4 (N) of a drone whose centre of mass is at ``mp`` (the sim's layout)."""
    a, cx, cy, c = p.arm_m, mp.com_x_m, mp.com_y_m, p.torque_per_thrust_m
    return np.array(
        [
            [1.0, 1.0, 1.0, 1.0],
            [-a - cy, -a - cy, a - cy, a - cy],
            [-a + cx, a + cx, a + cx, -a + cx],
            [c, -c, c, -c],
        ]
    )


class Rotors:
    """The four motors of one loaded drone: which thrust splits hold a given torque, and
    the drag forces and torques of the air through them (the sim's physics model)."""

    def __init__(self, payload: Payload | None, params: CrazyflieParams | None = None) -> None:
        p = params or CrazyflieParams()
        mp = mass_properties(p, payload)
        mix = thrust_mix(p, mp)
        unmix = np.linalg.inv(mix)
        # f = per_collective * T + per_torque @ (torque the thrusts must give)
        self._per_collective = [float(x) for x in unmix[:, 0]]
        self._per_torque = [[float(x) for x in row[1:]] for row in unmix]
        self.mass_kg = mp.mass_kg
        self.weight_n = mp.mass_kg * GRAVITY_MS2
        self.full_n = p.max_thrust_n
        self.collective_cap_n = 4.0 * p.max_thrust_n * THRUST_CAP / MOTOR_CMD_MAX
        self.drag_xy = p.rotor_drag_xy
        self.drag_z = p.rotor_drag_z
        self._inv_kf = 1.0 / p.thrust_coeff_n_per_rad2s2
        # From the centre of mass to the rotor plane's centre, where the drag acts.
        self._lever = (-mp.com_x_m, -mp.com_y_m, p.rotor_plane_height_m - mp.com_z_m)
        # (+1, -1, +1, -1) N on M1..M4 changes only the yaw torque; its yaw acceleration:
        self.yaw_accel_per_n = 4.0 * p.torque_per_thrust_m * mp.inverse[8]

    def omega_sum(self, thrusts: Sequence[float]) -> float:
        """Sum of the rotor speeds (rad/s) giving ``thrusts`` (N): the drag scales with it."""
        return sum(math.sqrt(max(0.0, f) * self._inv_kf) for f in thrusts)

    def drag(self, omega: float, air: Air, climb_ms: float) -> tuple[float, float, float, float]:
        """Vertical drag force (N, up +) and the drag torques about the centre of mass
        (N m, body x, y, z) with rotor speed sum ``omega`` while climbing at ``climb_ms``."""
        fx = -self.drag_xy * omega * air.body_x
        fy = -self.drag_xy * omega * air.body_y
        fz = -self.drag_z * omega * (climb_ms - air.wind_z)
        hx, hy, hz = self._lever
        return fz, hy * fz - hz * fy, hz * fx - hx * fz, hx * fy - hy * fx

    def split(self, collective_n: float, torque: tuple[float, float, float]) -> list[float]:
        """Motor thrusts (N) giving ``collective_n`` and cancelling ``torque`` (N m)."""
        tx, ty, tz = torque
        return [
            u * collective_n - (w[0] * tx + w[1] * ty + w[2] * tz)
            for u, w in zip(self._per_collective, self._per_torque, strict=True)
        ]

    def max_collective(self, air: Air, climb_ms: float) -> tuple[float, float]:
        """The largest collective thrust (N) whose split holds the drag torques of ``air``
        while climbing at ``climb_ms``, every motor within 0..full and the collective within
        the firmware's cap, and its rotor speed sum (rad/s). (0, 0): no split holds them."""
        collective = self.weight_n
        omega = self.omega_sum([collective / 4.0] * 4)
        for _ in range(_OMEGA_ITERATIONS):
            _, tx, ty, tz = self.drag(omega, air, climb_ms)
            offsets = self.split(0.0, (tx, ty, tz))
            top, bottom = self._collective_range(offsets)
            if top < bottom:
                return 0.0, 0.0
            collective = top
            omega = self.omega_sum(self.split(top, (tx, ty, tz)))
        return collective, omega

    def _collective_range(self, offsets: Sequence[float]) -> tuple[float, float]:
        """Largest and smallest collective (N) keeping every motor thrust
        ``share * collective + offset`` within 0..full, the largest also within the cap."""
        top, bottom = self.collective_cap_n, 0.0
        for u, w in zip(self._per_collective, offsets, strict=True):
            if u > 0.0:  # the usual case: every motor carries a share of the weight
                top, bottom = min(top, (self.full_n - w) / u), max(bottom, -w / u)
            elif u < 0.0:
                top, bottom = min(top, -w / u), max(bottom, (self.full_n - w) / u)
            elif not 0.0 <= w <= self.full_n:
                return 0.0, 1.0  # a motor out of range whatever the collective
        return top, bottom

    def yaw_margins(self, air: Air) -> tuple[float, float]:
        """Largest counter-clockwise and clockwise yaw accelerations (rad/s^2) holding the
        roll and pitch torque (the drag's included) at any collective the motors allow:
        along (+1, -1, +1, -1) on M1..M4, what the split leaves. The collective is free
        because a turn need not hold the altitude: near full motors a little less collective
        for under a second frees the busiest motor for the turn (seed 43 run 86, 8 g at
        40 mm: 27 deg in 0.88 s for 1.2 cm of sag, where the weight-holding bound says
        1.36 s)."""
        omega = self.omega_sum([self.weight_n / 4.0] * 4)
        _, tx, ty, tz = self.drag(omega, air, 0.0)
        offsets = self.split(0.0, (tx, ty, tz))
        high, low = self._collective_range(offsets)
        if high < low:
            return 0.0, 0.0
        u, w, full = self._per_collective, offsets, self.full_n
        # Each margin is the least of four lines in the collective T (slope, value at 0).
        ccw = [(-u[0], full - w[0]), (-u[2], full - w[2]), (u[1], w[1]), (u[3], w[3])]
        cw = [(u[0], w[0]), (u[2], w[2]), (-u[1], full - w[1]), (-u[3], full - w[3])]
        per_n = self.yaw_accel_per_n
        return (
            max(0.0, _max_of_least(ccw, low, high) * per_n),
            max(0.0, _max_of_least(cw, low, high) * per_n),
        )


def _max_of_least(lines: Sequence[tuple[float, float]], low: float, high: float) -> float:
    """Maximum over T in [low, high] of the least of the lines ``slope * T + value``: a
    concave function, so at an end or where two lines cross."""
    candidates = [low, high]
    for i, (si, vi) in enumerate(lines):
        for sj, vj in lines[i + 1 :]:
            if si != sj and low < (vj - vi) / (si - sj) < high:
                candidates.append((vj - vi) / (si - sj))
    return max(min(s * t + v for s, v in lines) for t in candidates)


def rest_to_rest_s(
    accel: Callable[[int, float], float],
    samples: int,
    distance: float,
    brake: float,
    dt: float = TELEMETRY_PERIOD_S,
    speed: float = 0.0,
) -> float | None:
    """Earliest time (s) to cover ``distance`` and stop, starting at ``speed``: full
    acceleration ``accel(k, v)`` (over sample k, at speed v; held over the sample), then
    braking at ``brake``. None: not within ``samples`` samples (or no braking at all)."""
    if brake <= 0.0:
        return None
    x, v = 0.0, speed
    for k in range(samples):
        a = accel(k, v)
        crossing = _stop_crossing(x, v, a, dt, distance, brake)
        if crossing is not None:
            return k * dt + crossing
        x += v * dt + 0.5 * a * dt * dt
        v += a * dt
    return None


def _stop_crossing(
    x: float, v: float, a: float, dt: float, distance: float, brake: float
) -> float | None:
    """Within one sample of constant acceleration ``a`` from (x, v): the time from the
    sample's start until the motion, braking at ``brake`` from the first instant its
    stopping point ``x + v^2 / (2 brake)`` reaches ``distance``, comes to rest."""
    start = 0.0
    if v < 0.0:  # moving back: only once it turns (within this sample) can it get closer
        if a <= 0.0 or -v / a >= dt:
            return None
        start = -v / a
        x, v = x + v * start + 0.5 * a * start * start, 0.0
    span = dt - start
    if v + a * span < 0.0:  # it stops turning back inside the sample: stop there
        span = -v / a
    ratio = 1.0 + a / brake  # d(stopping point)/ds = v(s) * ratio
    if ratio <= 0.0:
        return None
    # stopping point over s: q0 + q1 s + q2 s^2, rising while v(s) >= 0
    q0 = x + v * v / (2.0 * brake) - distance
    q1, q2 = v * ratio, 0.5 * a * ratio
    if q0 + q1 * span + q2 * span * span < 0.0:
        return None
    s = 0.0 if q0 >= 0.0 else -2.0 * q0 / (q1 + math.sqrt(max(0.0, q1 * q1 - 4.0 * q2 * q0)))
    return start + s + (v + a * s) / brake


def climb_s(
    rotors: Rotors,
    air: Sequence[Air],
    distance_m: float,
    brake_ms2: float = GRAVITY_MS2,
    speed_ms: float = 0.0,
) -> float | None:
    """Fastest climb (s) of ``distance_m`` to rest in ``air`` (one per 10 ms sample) from
    ``speed_ms``: the largest collective that holds the drag torques, less the vertical
    drag of the climb speed against the vertical wind, then braking at ``brake_ms2``
    (motors off). None: not within the samples."""

    def accel(k: int, v: float) -> float:
        collective, omega = rotors.max_collective(air[k], v)
        lift, *_ = rotors.drag(omega, air[k], v)
        return (collective + lift) / rotors.mass_kg - GRAVITY_MS2

    return rest_to_rest_s(accel, len(air), distance_m, brake_ms2, speed=speed_ms)


def turn_s(rotors: Rotors, air: Sequence[Air], angle_rad: float) -> float | None:
    """Fastest rest-to-rest counter-clockwise turn (s) of ``angle_rad`` in ``air``: the
    counter-clockwise yaw torque the motors can give each sample (any collective, roll and
    pitch torque held), braking with the largest clockwise one of the window (optimistic).
    None: not within the samples."""
    margins = [rotors.yaw_margins(point) for point in air]
    if not margins:
        return None
    brake = max(cw for _, cw in margins)
    return rest_to_rest_s(lambda k, _v: margins[k][0], len(margins), angle_rad, brake)
