"""Payload regimes, ground contact and air start: what the stabilizer evaluation relies on.

Every expected outcome is derived from statics (motor fractions, trim units) or read off the
flight itself; none is written into the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from fogpilot.sim.params import MOTOR_CMD_MAX, Payload
from fogpilot.sim.pid import Pid
from fogpilot.sim.vehicle import VirtualCrazyflie

DIAG = math.sqrt(0.5)


def diagonal(grams: float, mm: float) -> Payload:
    """A payload ``mm`` from the centre toward the front-right motor (M1)."""
    return Payload.from_grams_mm(grams, mm * DIAG, -mm * DIAG)


def front(grams: float, mm: float) -> Payload:
    """A payload ``mm`` ahead of the centre, on the x axis (between M1 and M4)."""
    return Payload.from_grams_mm(grams, mm, 0.0)


def busiest_motor_fraction(v: VirtualCrazyflie) -> float:
    """Statics: the mixer's hover thrust plus its trim on the heaviest motor, over the max
    (the torque-free, yaw-balanced hover is unique for four motors)."""
    thrust = v.params.hover_command(v.physics.mass.mass_kg)
    roll, pitch = v.params.trim_commands(v.physics.mass)
    motors = (
        thrust - roll / 2 + pitch / 2,
        thrust - roll / 2 - pitch / 2,
        thrust + roll / 2 - pitch / 2,
        thrust + roll / 2 + pitch / 2,
    )
    return max(motors) / MOTOR_CMD_MAX


@dataclass
class Flight:
    """What a flight showed: peak and final tilt (deg), seconds any roll/pitch rate integral
    sat at its limit, lowest contact point (m), tilt after 1 s."""

    peak_tilt: float = 0.0
    tilt_1s: float = 0.0
    saturated_s: float = 0.0
    lowest_m: float = 1.0
    lifted: bool = False


def _saturated(pid: Pid) -> bool:
    return abs(pid.integral) >= pid.i_limit - 1e-9


def fly(v: VirtualCrazyflie, seconds: float, thrust: int | None = None) -> Flight:
    """Stream level setpoints at 100 Hz: attitude at ``thrust``, or hover at 0.5 m (None)."""
    out, t0 = Flight(), v.time_s
    rate = v.firmware.attitude
    for _ in range(int(round(seconds / 0.01))):
        if thrust is None:
            v.send_hover_setpoint(0.0, 0.0, 0.0, 0.5)
        else:
            v.send_setpoint(0.0, 0.0, 0.0, thrust)
        v.step(0.01)
        out.peak_tilt = max(out.peak_tilt, v.tilt_deg)
        if v.time_s - t0 <= 1.0:
            out.tilt_1s = v.tilt_deg
        if _saturated(rate.rate_roll) or _saturated(rate.rate_pitch):
            out.saturated_s += 0.01
        out.lowest_m = min(out.lowest_m, v.physics.lowest_point_m())
        out.lifted = out.lifted or v.physics.deck_height_m() > 0.05
    return out


def hover_thrust(v: VirtualCrazyflie) -> int:
    return int(min(60000, v.params.hover_command(v.physics.mass.mass_kg)))


@pytest.mark.parametrize("payload", [None, diagonal(10.0, 40.0), front(15.0, 45.0)])
def test_at_rest_it_stands_level_on_its_feet(payload: Payload | None) -> None:
    v = VirtualCrazyflie(seed=11, payload=payload)
    v.step(2.0)
    assert v.tilt_deg < 0.01
    assert abs(v.physics.lowest_point_m()) < 1e-4 and v.physics.state.on_ground
    assert abs(v.log("stabilizer.roll")) < 0.5 and abs(v.log("stabilizer.pitch")) < 0.5
    assert v.log("acc.z") == pytest.approx(1.0, abs=0.02)
    assert v.log("range.zrange") == pytest.approx(0.0, abs=1.0)  # mm, from the underside
    assert v.log("stateEstimate.z") == pytest.approx(v.physics.state.z, abs=0.01)


def test_heavy_front_payload_tips_over_at_take_off() -> None:
    """15 g at 45 mm ahead: the front motors would need more than their maximum, the back
    lifts first, the body pivots on its front feet and turns turtle; the tumble stop
    latches. The estimator saw the real tilt all along."""
    v = VirtualCrazyflie(seed=12, payload=front(15.0, 45.0))
    assert busiest_motor_fraction(v) > 1.0
    v.send_setpoint(0, 0, 0, 0)
    pivot_seen = False
    for _ in range(150):
        v.send_hover_setpoint(0.0, 0.0, 0.0, 0.5)
        v.step(0.01)
        # pivoting: tilted, yet a foot still on the floor (the front edge)
        pivot_seen |= 10.0 < v.tilt_deg < 60.0 and v.physics.lowest_point_m() < 1e-3
        assert v.physics.lowest_point_m() > -0.001
        if v.locked:
            break
    assert pivot_seen
    assert v.locked and v.firmware.tumbled and v.firmware.lock_reason == "tumble"
    assert v.firmware.motors == (0, 0, 0, 0)
    assert v.tilt_deg > 90.0 and v.firmware.estimator.cos_tilt() < 0.0
    v.step(1.0)  # lies on its back, on the motor tops
    assert v.tilt_deg > 120.0 and v.physics.lowest_point_m() > -0.001


def test_holdable_payload_takes_off_and_levels() -> None:
    v = VirtualCrazyflie(seed=13, payload=diagonal(5.0, 30.0))
    v.send_setpoint(0, 0, 0, 0)
    flight = fly(v, 3.0)
    assert flight.lifted and not v.locked
    assert flight.peak_tilt < 8.0 and v.tilt_deg < 1.5
    assert abs(v.log("stateEstimate.z") - 0.5) < 0.1


def test_ten_grams_at_40_mm_diagonal_cannot_be_held_and_sinks_level() -> None:
    """Statics: the heavy corner needs over 100 % (the brief's 93 % left out the moment of
    M2 and M4 about the shifted CoM). In the air: the trim saturates the rate integrator,
    the mixer takes the excess off all four motors, so it keeps attitude and loses lift."""
    v = VirtualCrazyflie(seed=14, payload=diagonal(10.0, 40.0), start_z_m=1.0,
                         start_hovering=True)  # fmt: skip
    assert 1.05 < busiest_motor_fraction(v) < 1.2
    flight = fly(v, 4.0, hover_thrust(v))
    assert flight.saturated_s > 1.0 and not v.locked
    assert flight.peak_tilt < 20.0 and v.tilt_deg < 2.0
    assert v.physics.state.on_ground  # came down, upright


def _regime_10g_30mm_front(ki_scale: float) -> tuple[VirtualCrazyflie, Flight]:
    v = VirtualCrazyflie(seed=15, payload=front(10.0, 30.0), start_z_m=1.0,
                         start_hovering=True)  # fmt: skip
    for axis in ("roll", "pitch"):
        name = f"pid_rate.{axis}_ki"
        v.set_param(name, v.param(name) * ki_scale)
    return v, fly(v, 6.0, hover_thrust(v))


def test_saturating_yet_holdable_payload_and_what_raising_rate_ki_changes() -> None:
    """10 g at 30 mm ahead: holdable (front motors under 100 %), but its trim is beyond
    the stock rate integrator (ki x limit). Stock: saturated, tilted while the attitude
    integrator takes up the rest (tau ~ 2 s), level in the end. Rate ki x 2: the rate
    integrator alone holds the trim, so it levels within a second."""
    stock, flight = _regime_10g_30mm_front(1.0)
    pid = stock.firmware.attitude.rate_pitch
    _, trim_units = stock.params.trim_commands(stock.physics.mass)
    assert busiest_motor_fraction(stock) < 0.97
    assert pid.ki * pid.i_limit < trim_units < 2.0 * pid.ki * pid.i_limit
    assert not stock.locked and flight.peak_tilt < 20.0
    assert flight.saturated_s > 4.0 and _saturated(pid)
    assert flight.tilt_1s > 2.0 and stock.tilt_deg < 1.0
    boosted, flight2 = _regime_10g_30mm_front(2.0)
    assert not boosted.locked and flight2.tilt_1s < 1.0 and boosted.tilt_deg < 1.0
    assert not _saturated(boosted.firmware.attitude.rate_pitch)
    assert abs(boosted.physics.state.x) < 0.5 * abs(stock.physics.state.x)  # less drift


def test_air_start_hovers_without_a_thrust_zero_packet() -> None:
    v = VirtualCrazyflie(seed=16, start_z_m=0.5, start_hovering=True)
    assert v.flying or v.time_s == 0.0
    fly(v, 2.0, hover_thrust(v))
    assert abs(v.physics.state.z - 0.5) < 0.1 and v.tilt_deg < 1.0 and not v.locked
    with pytest.raises(ValueError):
        VirtualCrazyflie(start_hovering=True)


def test_trimmed_air_start_holds_a_payload_from_the_first_tick() -> None:
    payload = diagonal(5.0, 30.0)
    v = VirtualCrazyflie(seed=17, payload=payload, start_z_m=1.0, start_hovering=True,
                         start_trimmed=True)  # fmt: skip
    roll, pitch = v.params.trim_commands(v.physics.mass)
    assert v.log("pid_rate.roll_outI") == pytest.approx(roll)
    assert v.log("pid_rate.pitch_outI") == pytest.approx(pitch)
    flight = fly(v, 2.0, hover_thrust(v))
    assert flight.peak_tilt < 1.0
    untrimmed = VirtualCrazyflie(seed=17, payload=payload, start_z_m=1.0, start_hovering=True)
    assert fly(untrimmed, 2.0, hover_thrust(untrimmed)).peak_tilt > 3.0


def test_payload_attached_in_flight_winds_the_integrator_up() -> None:
    v = VirtualCrazyflie(seed=18, start_z_m=0.5, start_hovering=True)
    fly(v, 1.0)
    assert abs(v.log("pid_rate.roll_outI")) < 500
    v.set_payload(diagonal(5.0, 30.0))
    flight = fly(v, 3.0)
    roll, _ = v.params.trim_commands(v.physics.mass)
    assert abs(v.log("pid_rate.roll_outI") - roll) < 0.2 * abs(roll)
    assert 2.0 < flight.peak_tilt < 8.0 and v.tilt_deg < 1.5 and not v.locked
    assert abs(v.log("stateEstimate.z") - 0.5) < 0.1
