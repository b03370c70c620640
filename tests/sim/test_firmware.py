"""Firmware pieces: mixer, PID, thrust lock, integrator reset, commander, determinism."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fogpilot.sim.commander import Commander, Mode, Watchdog
from fogpilot.sim.firmware import mix
from fogpilot.sim.params import CrazyflieParams, Payload, mass_properties
from fogpilot.sim.pid import Pid, wrap_deg
from fogpilot.sim.vehicle import VirtualCrazyflie


def test_mixer_signs_and_excess_subtraction() -> None:
    assert mix(30000, 2000, 0, 0) == (29000, 29000, 31000, 31000)  # roll: left side up
    assert mix(30000, 0, 2000, 0) == (31000, 29000, 29000, 31000)  # pitch: front up
    assert mix(30000, 0, 0, 500) == (30500, 29500, 30500, 29500)
    m = mix(60000, -20000, 20000, 0)  # M1 would need 80000: 14465 comes off all four
    assert m == (65535, 45535, 25535, 45535)
    assert mix(1000, 10000, 0, 0) == (0, 0, 6000, 6000)


@given(st.floats(-180, 180), st.floats(-720, 720))
def test_wrap_deg_range(a: float, b: float) -> None:
    w = wrap_deg(a + b)
    assert -180.0 < w <= 180.0
    assert math.isclose(math.cos(math.radians(w)), math.cos(math.radians(a + b)), abs_tol=1e-9)


def test_pid_integral_limit_and_derivative_on_measurement() -> None:
    pid = Pid(kp=1.0, ki=10.0, kd=0.5, i_limit=2.0)
    for _ in range(1000):
        pid.update(error=5.0, measured=0.0, dt=0.01)
    assert pid.integral == 2.0 and pid.out_i == 20.0
    out = pid.update(error=0.0, measured=1.0, dt=0.01)  # measurement jumps by 1
    assert pid.out_d == pytest.approx(-50.0) and out == pytest.approx(20.0 - 50.0)


def test_thrust_lock_and_floor() -> None:
    c = Commander()
    c.attitude(0, 0, 0, 50000, now_s=0.0)
    assert c.setpoint.thrust == 0.0 and c.thrust_locked
    c.attitude(0, 0, 0, 0, now_s=0.01)
    c.attitude(0, 0, 0, 500, now_s=0.02)
    assert c.setpoint.thrust == 0.0  # below 1000 means 0
    c.attitude(0, 0, 0, 65535, now_s=0.03)
    assert c.setpoint.thrust == 60000.0  # capped


def test_notify_stop_stops_without_latching() -> None:
    c = Commander()
    c.attitude(0, 0, 0, 0, 0.0)
    c.attitude(0, 0, 0, 40000, 0.1)
    c.notify_stop(100, 0.2)
    assert c.current(0.25) == (c.setpoint, Watchdog.OK)
    sp, wd = c.current(5.0)
    assert sp.mode is Mode.STOP and wd is Watchdog.OK


def test_integrators_reset_at_thrust_zero() -> None:
    d = 0.02
    v = VirtualCrazyflie(seed=5, start_z_m=1.0, payload=Payload(0.005, d, -d))
    v.send_setpoint(0, 0, 0, 0)
    for _ in range(100):
        v.send_setpoint(0, 0, 0, 45000)
        v.step(0.01)
    assert abs(v.log("pid_rate.roll_outI")) > 1000
    v.send_setpoint(0, 0, 0, 0)
    v.step(0.01)
    assert v.log("pid_rate.roll_outI") == 0.0 and v.log("pid_attitude.roll_outI") == 0.0
    assert v.firmware.motors == (0, 0, 0, 0)


def test_params_change_the_model() -> None:
    def climb(kp: float) -> float:
        v = VirtualCrazyflie(seed=6, start_z_m=1.0)
        v.set_param("pid_attitude.roll_kp", kp)
        v.set_param("pid_attitude.roll_ki", 0.0)
        v.send_setpoint(0, 0, 0, 0)
        for _ in range(50):
            v.send_setpoint(10.0, 0, 0, 40000)
            v.step(0.01)
        return v.log("stabilizer.roll")

    assert climb(6.0) > 5.0 and abs(climb(0.0)) < 1.0
    v = VirtualCrazyflie()
    with pytest.raises(PermissionError):
        v.set_param("deck.bcFlow2", 0)


def test_same_seed_same_flight_other_seed_differs() -> None:
    def run(seed: int) -> tuple[float, float]:
        v = VirtualCrazyflie(seed=seed)
        for _ in range(200):
            v.send_hover_setpoint(0, 0, 0, 0.3)
            v.step(0.01)
        return v.physics.state.x, v.log("gyro.x")

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_payload_mass_properties() -> None:
    p = CrazyflieParams()
    mp = mass_properties(p, Payload(0.010, 0.03, -0.03, 0.0))
    total = p.mass_kg + 0.010
    assert mp.mass_kg == pytest.approx(total)
    assert mp.com_x_m == pytest.approx(0.010 * 0.03 / total)
    assert mp.com_y_m == pytest.approx(-0.010 * 0.03 / total)
    assert mp.inertia[0] > p.ixx_kgm2 and mp.inertia[1] != 0.0  # product of inertia
    identity = [
        sum(mp.inertia[r * 3 + k] * mp.inverse[k * 3 + c] for k in range(3))
        for r in range(3)
        for c in range(3)
    ]
    assert identity == pytest.approx([1, 0, 0, 0, 1, 0, 0, 0, 1], abs=1e-9)


def test_setpoint_api_rejects_non_finite_values() -> None:
    v = VirtualCrazyflie()
    with pytest.raises(ValueError):
        v.send_setpoint(float("inf"), 0, 0, 0)
    with pytest.raises(ValueError):
        v.send_hover_setpoint(0, 0, 0, float("nan"))


def test_faster_than_real_time() -> None:
    import time

    v = VirtualCrazyflie(seed=7)
    start = time.process_time()
    for _ in range(100):
        v.send_hover_setpoint(0, 0, 0, 0.5)
        v.step(0.02)
    ratio = v.time_s / (time.process_time() - start)
    assert ratio > 10.0, ratio  # the benchmark asserts nothing; it reports (>= 20x there)
