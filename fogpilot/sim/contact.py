"""Floor contact per point: the drone stands on four feet and can pivot, tip and lie down.

The frame touches the floor only at eight points (body frame, from the frame centre): the
four feet under the motors at (+-a, +-a, -foot depth) and the four motor tops at (+-a, +-a,
+top height). A drone at rest stands on its feet; with an off-centre load the light side
can lift while the heavy side's feet stay down, so the body pivots about a foot or an edge
and can turn over onto its motor tops.

Each touching point is a rigid, inelastic, unilateral constraint with Coulomb friction,
solved on velocities by sequential impulses (projected Gauss-Seidel) with warm starting:
a foot can push but never pull, and slides only when friction is exceeded. A point that
is still above the floor but would cross it within the step is constrained speculatively
(it may approach exactly to the floor), so nothing sinks even at impact speed; a point
already below (numerical drift) is pushed out over a few steps.

Frames and units as :mod:`fogpilot.sim.physics`: world z up with the floor at z = 0, state
at the centre of mass, metres, seconds, kilograms, impulses in N s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fogpilot.sim.params import CrazyflieParams, MassProperties

_ITERATIONS = 4  # warm-started: a resting drone converges in one or two
_PUSH_OUT = 0.2  # fraction of a penetration removed per step (more would bounce)
_MARGIN_M = 0.005  # points closer than this (plus the step's travel) are checked
_REUSE_ROT = 1e-5  # rotation-matrix change (~rad) below which the point geometry is reused
_CONVERGED_NS = 1e-7  # stop iterating when a sweep changes the impulses less (N s)


@dataclass(slots=True)
class _Point:
    """One contact point: lever arm from the CoM (body frame, m) and warm-start impulses."""

    bx: float
    by: float
    bz: float
    normal: float = 0.0  # accumulated impulse of the last step (N s), world z
    fric_x: float = 0.0  # world x
    fric_y: float = 0.0  # world y


def frame_points(params: CrazyflieParams) -> tuple[tuple[float, float, float], ...]:
    """The eight contact points, body frame from the frame centre (m): feet, then tops."""
    a, low, high = params.arm_m, -params.foot_depth_m, params.top_height_m
    corners = ((a, -a), (-a, -a), (-a, a), (a, a))  # under M1..M4
    return tuple((x, y, low) for x, y in corners) + tuple((x, y, high) for x, y in corners)


class FloorContact:
    """Impulses that keep the contact points above the floor (z = 0)."""

    def __init__(self, params: CrazyflieParams, mass: MassProperties) -> None:
        self.friction = params.floor_friction
        self._frame = frame_points(params)
        self._points: list[_Point] = []
        self._geometry: list[_Row] = []
        self._geometry_rot: tuple[float, ...] | None = None
        self.reach_m = 0.0  # farthest contact point from the CoM
        self.set_mass(mass)

    def set_mass(self, mass: MassProperties) -> None:
        """Re-anchor the lever arms at the (new) centre of mass."""
        self._points = [
            _Point(x - mass.com_x_m, y - mass.com_y_m, z - mass.com_z_m) for x, y, z in self._frame
        ]
        self.reach_m = max(math.sqrt(p.bx**2 + p.by**2 + p.bz**2) for p in self._points)
        self._geometry_rot = None

    def rest_height_m(self, mass: MassProperties) -> float:
        """Height of the CoM when standing level on the feet."""
        return mass.com_z_m - self._frame[0][2]

    def lowest_m(self, rot: tuple[float, ...], z: float) -> float:
        """Height of the lowest contact point for rotation ``rot`` (row-major body->world)."""
        r6, r7, r8 = rot[6], rot[7], rot[8]
        return min(z + r6 * p.bx + r7 * p.by + r8 * p.bz for p in self._points)

    def solve(
        self,
        rot: tuple[float, ...],
        pos_z: float,
        vel: list[float],
        omega: list[float],
        inv_mass: float,
        inv_inertia_body: tuple[float, ...],
        dt: float,
    ) -> bool:
        """Correct world velocity ``vel`` and world angular velocity ``omega`` (both 3-lists,
        m/s and rad/s) in place for the points near the floor. ``rot`` is the row-major
        body->world rotation, ``inv_inertia_body`` the body-frame inverse inertia about the
        CoM. True when the floor pushes on at least one point."""
        if self._geometry_rot is None or _moved(rot, self._geometry_rot):
            self._build_geometry(rot, inv_mass, inv_inertia_body)
        margin = _MARGIN_M + abs(vel[2]) * dt
        rows = []
        for row in self._geometry:
            height = pos_z + row[3]
            if height > margin:
                p = row[0]
                p.normal = p.fric_x = p.fric_y = 0.0
                continue
            # Speculative above the floor (may close the gap this step), push-out below.
            rows.append((row, -height / dt if height >= 0.0 else -_PUSH_OUT * height / dt))
        if not rows:
            return False
        state = vel + omega
        for row, _ in rows:  # warm start with last step's impulses
            p = row[0]
            _apply(state, row, inv_mass, p.normal, p.fric_x, p.fric_y)
        for _ in range(_ITERATIONS):
            if _sweep(rows, state, inv_mass, self.friction) < _CONVERGED_NS:
                break
        vel[:] = state[:3]
        omega[:] = state[3:]
        return any(row[0].normal > 0.0 for row, _ in rows)

    def _build_geometry(
        self, rot: tuple[float, ...], inv_mass: float, inv_inertia_body: tuple[float, ...]
    ) -> None:
        """World lever arms and effective masses of every point for attitude ``rot``: kept
        while the attitude stays within ``_REUSE_ROT`` (a resting drone barely moves)."""
        inv_i = _similarity(rot, inv_inertia_body)
        self._geometry = [
            _row(p, *_mul(rot, p.bx, p.by, p.bz), inv_mass, inv_i) for p in self._points
        ]
        self._geometry_rot = rot


# A row: (point, rx, ry, rz, kn, kx, ky, un, ux, uy), where r is the world lever arm (m),
# k the effective masses along world z, x, y (kg) and u = I^-1 (r x d) the angular velocity
# change per unit impulse along d.
_Vec = tuple[float, float, float]
_Row = tuple[_Point, float, float, float, float, float, float, _Vec, _Vec, _Vec]


def _row(p: _Point, rx: float, ry: float, rz: float, inv_mass: float,
         inv_i: tuple[float, ...]) -> _Row:  # fmt: skip
    un, ux, uy = _mul(inv_i, ry, -rx, 0.0), _mul(inv_i, 0.0, rz, -ry), _mul(inv_i, -rz, 0.0, rx)
    # K = 1 / (1/m + d . ((I^-1 (r x d)) x r))
    kn = 1.0 / (inv_mass + un[0] * ry - un[1] * rx)
    kx = 1.0 / (inv_mass + ux[1] * rz - ux[2] * ry)
    ky = 1.0 / (inv_mass + uy[2] * rx - uy[0] * rz)
    return (p, rx, ry, rz, kn, kx, ky, un, ux, uy)


def _moved(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return any(abs(x - y) > _REUSE_ROT for x, y in zip(a, b, strict=True))


def _similarity(r: tuple[float, ...], m: tuple[float, ...]) -> tuple[float, ...]:
    """R M R^T for row-major 3x3 tuples (a body-frame tensor seen in the world frame)."""
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = r
    a = _mul(m, r0, r1, r2)  # M times row i of R = column i of R^T
    b = _mul(m, r3, r4, r5)
    c = _mul(m, r6, r7, r8)
    return (
        r0 * a[0] + r1 * a[1] + r2 * a[2], r0 * b[0] + r1 * b[1] + r2 * b[2],
        r0 * c[0] + r1 * c[1] + r2 * c[2], r3 * a[0] + r4 * a[1] + r5 * a[2],
        r3 * b[0] + r4 * b[1] + r5 * b[2], r3 * c[0] + r4 * c[1] + r5 * c[2],
        r6 * a[0] + r7 * a[1] + r8 * a[2], r6 * b[0] + r7 * b[1] + r8 * b[2],
        r6 * c[0] + r7 * c[1] + r8 * c[2],
    )  # fmt: skip


def _apply(state: list[float], row: _Row, inv_mass: float, jn: float, jx: float,
           jy: float) -> None:  # fmt: skip
    un, ux, uy = row[7], row[8], row[9]
    state[0] += jx * inv_mass
    state[1] += jy * inv_mass
    state[2] += jn * inv_mass
    state[3] += jn * un[0] + jx * ux[0] + jy * uy[0]
    state[4] += jn * un[1] + jx * ux[1] + jy * uy[1]
    state[5] += jn * un[2] + jx * ux[2] + jy * uy[2]


def _sweep(
    rows: list[tuple[_Row, float]], state: list[float], inv_mass: float, friction: float
) -> float:
    """One Gauss-Seidel pass: normal impulse (push only), then friction within the cone
    (as a box on world x, y). Returns the sum of the impulse changes (N s)."""
    change = 0.0
    for row, target in rows:
        p, rx, ry, rz, kn, kx, ky, un, _, _ = row
        vz = state[2] + state[3] * ry - state[4] * rx
        total = max(0.0, p.normal + (target - vz) * kn)
        jn, p.normal = total - p.normal, total
        state[2] += jn * inv_mass
        state[3] += jn * un[0]
        state[4] += jn * un[1]
        state[5] += jn * un[2]
        limit = friction * total
        wx, wy, wz = state[3], state[4], state[5]
        fx = max(-limit, min(limit, p.fric_x - (state[0] + wy * rz - wz * ry) * kx))
        fy = max(-limit, min(limit, p.fric_y - (state[1] + wz * rx - wx * rz) * ky))
        jx, jy = fx - p.fric_x, fy - p.fric_y
        p.fric_x, p.fric_y = fx, fy
        _apply(state, row, inv_mass, 0.0, jx, jy)
        change += abs(jn) + abs(jx) + abs(jy)
    return change


def _mul(m: tuple[float, ...], x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m[0] * x + m[1] * y + m[2] * z, m[3] * x + m[4] * y + m[5] * z,
            m[6] * x + m[7] * y + m[8] * z)  # fmt: skip
