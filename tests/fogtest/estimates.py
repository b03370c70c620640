"""A level drone's state estimate, the input of the stabilizer's flight-logic tests."""

from __future__ import annotations

from fogpilot.services.stabilizer.estimate import Estimate


def level(
    t: float, z: float, vz: float = 0.0, thrust: float = 40000.0, yaw: float = 0.0
) -> Estimate:
    """The estimate of a drone flying level at height ``z`` (m) and vertical speed ``vz``
    (m/s) at time ``t`` (s), with collective ``thrust`` (units) and heading ``yaw`` (deg)."""
    return Estimate(
        t=t, roll=0.0, pitch=0.0, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=yaw, thrust=thrust, z=z, vz=vz,
    )  # fmt: skip
