"""Onboard height and velocity controller for hover setpoints (the firmware's posCtl, 100 Hz).

Height: z error -> vertical velocity target -> thrust around a base. Horizontal: body-frame
velocity error -> roll/pitch targets (legacy convention: accelerating forward needs nose
down, i.e. negative pitch; accelerating left needs left side down, i.e. negative roll).
Units: m, m/s, deg, thrust command 0..60000.
"""

from __future__ import annotations

import math

from fogpilot.sim.pid import Pid

THRUST_MIN = 20000.0
THRUST_MAX = 60000.0
TILT_LIMIT_DEG = 20.0
VZ_LIMIT_MS = 1.0


class HoverController:
    """Cascaded PIDs with the firmware's structure and default gains (thrust base 36000,
    thrust scale 1000 per m/s of velocity-loop output)."""

    def __init__(self) -> None:
        self.z = Pid(2.0, 0.5, 0.0, 2.0)
        self.vz = Pid(25.0, 15.0, 0.0, 5.0)
        self.vx = Pid(25.0, 1.0, 0.0, 5.0)
        self.vy = Pid(25.0, 1.0, 0.0, 5.0)
        self.thrust_base = 36000.0
        self.thrust_scale = 1000.0
        self.thrust = 0.0
        self.roll = self.pitch = 0.0

    def pids(self) -> dict[str, Pid]:
        return {
            "posCtlPid.z": self.z,
            "velCtlPid.vz": self.vz,
            "velCtlPid.vx": self.vx,
            "velCtlPid.vy": self.vy,
        }

    def reset(self) -> None:
        for pid in (self.z, self.vz, self.vx, self.vy):
            pid.reset()
        self.thrust = 0.0
        self.roll = self.pitch = 0.0

    def update(
        self,
        dt: float,
        z_des: float,
        vx_des: float,
        vy_des: float,
        z: float,
        vx_world: float,
        vy_world: float,
        vz: float,
        yaw_deg: float,
        level: bool,
    ) -> tuple[float, float, float]:
        """Returns (roll deg, pitch deg, thrust). ``level`` (watchdog) holds height only."""
        vz_des = self.z.update(z_des - z, z, dt)
        vz_des = max(-VZ_LIMIT_MS, min(VZ_LIMIT_MS, vz_des))
        out = self.vz.update(vz_des - vz, vz, dt)
        thrust = self.thrust_base + self.thrust_scale * out
        self.thrust = max(THRUST_MIN, min(THRUST_MAX, thrust))
        if level:
            self.roll = self.pitch = 0.0
            return 0.0, 0.0, self.thrust
        cos_y, sin_y = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        vx_body = cos_y * vx_world + sin_y * vy_world
        vy_body = -sin_y * vx_world + cos_y * vy_world
        ax = self.vx.update(vx_des - vx_body, vx_body, dt)
        ay = self.vy.update(vy_des - vy_body, vy_body, dt)
        self.pitch = -max(-TILT_LIMIT_DEG, min(TILT_LIMIT_DEG, ax))
        self.roll = -max(-TILT_LIMIT_DEG, min(TILT_LIMIT_DEG, ay))
        return self.roll, self.pitch, self.thrust
