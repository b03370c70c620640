"""The end of a climb that lags its target (mode-independent flight logic): with the target
at rest and the drone still well below it, the hold loop damps toward a braking approach,
not toward rest, so it does not brake ~kd/kp x the speed short (units: m, s, thrust units)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.config import FlightConfig
from fogpilot.services.stabilizer.flight import FlightLogic, approach_rate
from fogpilot.services.stabilizer.hover import GRAVITY_MS2
from fogtest.estimates import level

WEIGHT = 50000.0  # thrust units that hold the loaded drone
MOST = 51000.0  # the collective the busiest motor still allows: ~0.2 m/s^2 of climb


def test_approach_rate_is_zero_within_the_lag_continuous_and_capped() -> None:
    assert approach_rate(0.04, 0.05, 0.75, 0.5) == 0.0
    assert approach_rate(-0.3, 0.05, 0.75, 0.5) == 0.0
    assert approach_rate(0.3, 0.0, 0.75, 0.5) == 0.0  # off
    assert approach_rate(0.0501, 0.05, 0.75, 0.5) == pytest.approx(0.0, abs=0.02)
    assert approach_rate(0.10, 0.05, 0.75, 0.5) == pytest.approx((2 * 0.75 * 0.05) ** 0.5)
    assert approach_rate(2.0, 0.05, 0.75, 0.5) == 0.5


def flying_at(config: FlightConfig, goal: float, z: float) -> FlightLogic:
    flight = FlightLogic(config)
    flight.state, flight.z_goal, flight.z_target = "flying", goal, goal
    flight.yaw_goal = flight.yaw_target = 0.0
    flight.hover_thrust = WEIGHT
    return flight


def test_far_below_a_target_at_rest_a_climb_is_not_braked() -> None:
    """0.17 m below, climbing 0.45 m/s: the thrust stays above the hover (the damping
    toward rest took it 2,000+ units below); within the lag both damp toward rest."""
    on, off = FlightConfig(), dataclasses.replace(FlightConfig(), z_approach_lag_m=0.0)
    far = [flying_at(c, 0.7, 0.53).command(level(5.0, 0.53, 0.45, WEIGHT), 5.0) for c in (on, off)]
    assert far[0].thrust > WEIGHT > far[1].thrust + 2000.0
    near = [flying_at(c, 0.7, 0.67).command(level(5.0, 0.67, 0.3, WEIGHT), 5.0) for c in (on, off)]
    assert near[0].thrust == pytest.approx(near[1].thrust)
    assert near[0].thrust < WEIGHT


def climb(config: FlightConfig) -> tuple[float, float]:
    """A +0.2 m step of a drone whose collective is capped at ``MOST`` (the profile, without
    motor telemetry, plans 1 m/s^2; the drone makes ~0.2): the time to within 10 % of the
    step and the peak height."""
    flight = flying_at(config, 0.5, 0.5)
    z, vz, dt, sent = 0.5, 0.0, 0.02, [WEIGHT, WEIGHT]
    flight.command(level(0.0, z, vz, WEIGHT), 0.0)
    flight.z_goal = 0.7
    reached, peak = None, z
    for k in range(1, 400):
        t = k * dt
        thrust = min(flight.command(level(t, z, vz, sent[-1]), t).thrust, MOST)
        sent.append(thrust)
        vz += GRAVITY_MS2 * (sent[-3] / WEIGHT - 1.0) * dt  # link and motor lag
        z += vz * dt
        peak = max(peak, z)
        if reached is None and z >= 0.68:
            reached = t
    assert reached is not None
    return reached, peak


def test_a_capped_climb_reaches_the_step_sooner_without_overshooting() -> None:
    on, peak_on = climb(FlightConfig())
    off, peak_off = climb(dataclasses.replace(FlightConfig(), z_approach_lag_m=0.0))
    assert on < off - 0.15  # measured: 1.40 s against 1.84 s (1.58 s before the braking rule)
    assert peak_on < 0.7 + 0.03 and peak_on <= peak_off + 0.005


def test_a_target_braking_ahead_of_a_lagging_climb_does_not_cut_its_thrust() -> None:
    """The target brakes into its goal (its rate falling) while the drone is still 6 cm
    below and climbing: with ``z_approach_while_braking`` the brake is not fed forward and
    the damping follows the approach, so the thrust stays above the hover; without it the
    thrust fell below the hover (and within the lag both are alike)."""

    def thrust_at(config: FlightConfig, z: float, vz: float) -> float:
        flight = flying_at(config, 0.7, z)
        flight.z_target, flight._target_z_rate = 0.69, 0.19
        flight.command(level(6.0, z, vz, WEIGHT), 6.0)
        flight._target_z_rate = 0.1  # braking: 0.19 -> 0.1 in one 20 ms tick
        flight._last_t = 6.0
        return flight.command(level(6.02, z, vz, WEIGHT), 6.02).thrust

    on = FlightConfig()
    off = dataclasses.replace(on, z_approach_while_braking=False)
    assert thrust_at(on, 0.63, 0.15) > WEIGHT > thrust_at(off, 0.63, 0.15)
    assert thrust_at(on, 0.68, 0.15) == pytest.approx(thrust_at(off, 0.68, 0.15))


def test_the_braking_target_rule_shortens_a_capped_climb() -> None:
    on, peak_on = climb(FlightConfig())
    off, _ = climb(dataclasses.replace(FlightConfig(), z_approach_while_braking=False))
    assert on < off - 0.1  # measured: 1.40 s against 1.58 s
    assert peak_on < 0.7 + 0.03
