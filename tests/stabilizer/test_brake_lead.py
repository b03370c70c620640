"""An up step's target acceleration fed forward ahead of the profile (``z_brake_lead_s``):
the drone answers a thrust change late, so a brake fed forward as it happens is flown at
the climb speed and overshoots the step (units: m, s, thrust units)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.config import FlightConfig
from fogpilot.services.stabilizer.flight import FlightLogic, profile, profile_accel_ahead
from fogpilot.services.stabilizer.hover import GRAVITY_MS2
from fogtest.estimates import level

WEIGHT = 36500.0  # thrust units that hold the drone
DELAY_TICKS = 3  # 60 ms at the fog's 50 Hz: the thrust sent acts this late


def test_the_accel_ahead_is_the_brake_the_profile_has_not_begun() -> None:
    limits = (0.7, 0.5, 0.15, 0.02, 1.5)  # goal, max rate, speeding up, dt, brake
    target, rate = 0.675, 0.25  # cruising, 2.5 cm short: the brake starts in 2 ticks
    _, rate_now = profile(target, rate, *limits)
    assert rate_now >= rate  # now still speeding up ...
    assert profile_accel_ahead(target, rate, limits, 0.06) == pytest.approx(-1.5)  # ... soon not
    # one tick ahead is the next tick's own acceleration
    assert profile_accel_ahead(target, rate, limits, 0.02) == pytest.approx(
        (rate_now - rate) / 0.02
    )
    assert profile_accel_ahead(0.7, 0.0, limits, 0.06) == 0.0  # at rest at the goal


def step(config: FlightConfig) -> tuple[float, float]:
    """A +0.2 m up step of a drone that answers the thrust sent 60 ms late: the peak
    height and the time until it stays within 10 % of the step."""
    flight = FlightLogic(config)
    flight.state, flight.z_goal, flight.z_target = "flying", 0.5, 0.5
    flight.yaw_goal = flight.yaw_target = 0.0
    flight.hover_thrust = WEIGHT
    z, vz, dt = 0.5, 0.0, 0.02
    sent = [WEIGHT] * (DELAY_TICKS + 1)
    flight.command(level(0.0, z, vz, WEIGHT), 0.0)
    flight.z_goal = 0.7
    peak, inside_since = z, None
    for k in range(1, 150):
        t = k * dt
        sent.append(flight.command(level(t, z, vz, sent[-1]), t).thrust)
        vz += GRAVITY_MS2 * (sent[-1 - DELAY_TICKS] / WEIGHT - 1.0) * dt
        z += vz * dt
        peak = max(peak, z)
        inside = abs(z - 0.7) <= 0.02
        inside_since = (inside_since if inside_since is not None else t) if inside else None
    assert inside_since is not None
    return peak, inside_since


def test_a_late_drone_overshoots_an_up_step_less_with_the_brake_fed_forward_early() -> None:
    on = FlightConfig()
    off = dataclasses.replace(on, z_brake_lead_s=0.0)
    (peak_on, in_on), (peak_off, in_off) = step(on), step(off)
    assert peak_off > 0.72 > peak_on  # measured: 0.726 m against 0.705 m
    assert in_on < in_off - 0.1  # 0.62 s against 0.84 s
