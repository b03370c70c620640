"""Fidelity of the model against Crazyflie facts, faster than real time via the Python API."""

from __future__ import annotations

import math

import pytest

from fogpilot.sim.params import GRAVITY_MS2, MOTOR_CMD_MAX, CrazyflieParams, Payload
from fogpilot.sim.pid import RATE_ROLL
from fogpilot.sim.vehicle import VirtualCrazyflie


def airborne(payload: Payload | None = None, seed: int = 1) -> tuple[VirtualCrazyflie, int]:
    """A drone hovering at 1 m (air start, integrators at zero) and the thrust that carries
    its mass."""
    v = VirtualCrazyflie(seed=seed, start_z_m=1.0, payload=payload, start_hovering=True)
    thrust = int(min(60000, v.params.hover_command(v.physics.mass.mass_kg)))
    return v, thrust


def fly(
    v: VirtualCrazyflie,
    seconds: float,
    roll: float,
    thrust: int,
    dt: float = 0.01,
    names: tuple[str, ...] = (),
) -> list[dict[str, float]]:
    """Stream setpoints at 1/dt Hz; sample logs (plus true tilt) after each step."""
    rows = []
    for _ in range(int(round(seconds / dt))):
        v.send_setpoint(roll, 0, 0, thrust)
        v.step(dt)
        row = v.log_values(names)
        row["t"], row["tilt"] = v.time_s, v.tilt_deg
        rows.append(row)
    return rows


def trim_units(params: CrazyflieParams, grams: float, arm_axis_m: float) -> float:
    """First principles: rate-loop output that balances a payload's torque on one axis.
    A roll command r changes four motors by r/2 each, at the per-axis moment arm."""
    torque = grams / 1000.0 * GRAVITY_MS2 * arm_axis_m
    newton_per_unit = params.max_thrust_n / MOTOR_CMD_MAX
    return torque / (4.0 * 0.5 * params.arm_m * newton_per_unit)


def test_hover_thrust_matches_mass() -> None:
    v = VirtualCrazyflie(seed=2)
    thrusts, forces = [], []
    for i in range(800):
        v.send_hover_setpoint(0, 0, 0, 0.5)
        v.step(0.01)
        if i >= 600:
            s = v.physics.state
            thrusts.append(v.log("stabilizer.thrust"))
            forces.append(s.f1 + s.f2 + s.f3 + s.f4)
    expected = v.params.hover_command()
    mean_thrust = sum(thrusts) / len(thrusts)
    weight = v.params.mass_kg * GRAVITY_MS2
    assert abs(mean_thrust - expected) / expected < 0.03, (mean_thrust, expected)
    assert abs(sum(forces) / len(forces) - weight) / weight < 0.03
    assert abs(v.log("stateEstimate.z") - 0.5) < 0.05


def test_roll_step_rise_time_and_overshoot() -> None:
    v, thrust = airborne()
    fly(v, 1.0, 0.0, thrust)
    t0 = v.time_s
    rows = fly(v, 1.5, 5.0, thrust, dt=0.002, names=("stabilizer.roll",))
    roll = [(r["t"] - t0, r["stabilizer.roll"]) for r in rows]
    t10 = next(t for t, r in roll if r >= 0.5)
    t90 = next(t for t, r in roll if r >= 4.5)
    overshoot = (max(r for _, r in roll) - 5.0) / 5.0
    assert 0.15 <= t90 - t10 <= 0.4, (t10, t90)
    assert overshoot < 0.15, overshoot


def test_small_payload_is_trimmed_by_the_rate_integrators() -> None:
    d = 0.030 / math.sqrt(2.0)  # 30 mm off centre, front right diagonal
    v, thrust = airborne(Payload(0.005, d, -d))
    names = ("pid_rate.roll_outI", "pid_rate.pitch_outI")
    rows = fly(v, 1.0, 0.0, thrust, names=names)
    trim = trim_units(v.params, 5.0, d)
    assert 8000 < trim < 9400  # the crtp.md figure (~8,700) from first principles
    assert max(r["tilt"] for r in rows) < 8.0
    assert rows[-1]["tilt"] < 2.0
    for name in names:  # the integrators carry most of the trim after 1 s
        assert abs(rows[-1][name]) > 0.7 * trim, (name, rows[-1][name], trim)
    assert abs(rows[-1][names[0]]) / (RATE_ROLL.ki * RATE_ROLL.i_limit) < 0.6
    late = fly(v, 2.0, 0.0, thrust, names=names)
    assert abs(abs(late[-1][names[0]]) - trim) / trim < 0.1


def test_watchdog_levels_at_half_a_second_and_stops_at_two() -> None:
    v, thrust = airborne()
    fly(v, 1.0, 8.0, thrust)
    t_last = v.time_s
    v.advance(t_last + 0.45)
    assert v.log("controller.roll") == pytest.approx(8.0)
    v.advance(t_last + 0.55)
    assert v.log("controller.roll") == 0.0
    assert v.log("stabilizer.thrust") == thrust  # thrust kept while levelling
    v.advance(t_last + 1.95)
    assert not v.locked and any(v.firmware.motors)
    v.advance(t_last + 2.05)
    assert v.locked and v.firmware.motors == (0, 0, 0, 0)
    fly(v, 0.5, 0.0, thrust)  # latched: new setpoints do not restart the motors
    assert v.firmware.motors == (0, 0, 0, 0)


def test_yaw_wraps_at_180() -> None:
    v, thrust = airborne()
    yaws = []
    for _ in range(300):
        v.send_setpoint(0, 0, -120.0, thrust)  # cflib yawrate < 0: counter-clockwise
        v.step(0.01)
        yaws.append(v.log("stabilizer.yaw"))
    assert all(-180.0 < y <= 180.0 for y in yaws)
    assert max(yaws) > 170.0 and min(yaws) < -170.0
    rates = [v.log("gyro.z")]
    assert rates[0] == pytest.approx(120.0, abs=15.0)  # no kick at the wrap


def test_cannot_sink_through_the_floor() -> None:
    v = VirtualCrazyflie(seed=3, start_z_m=0.6)  # thrust locked: it falls from 0.6 m
    lowest, peak_g = 1.0, 0.0
    for _ in range(1000):
        v.step(0.001)
        lowest = min(lowest, v.physics.lowest_point_m())
        peak_g = max(peak_g, v.log("acc.z"))
    assert lowest > -0.001  # no foot ever more than 1 mm into the floor, even at 3.4 m/s
    assert peak_g > 5.0  # the impact is felt
    assert v.physics.state.on_ground and abs(v.physics.state.vz) < 1e-3
    v.send_setpoint(0, 0, 0, 0)
    fly(v, 1.0, 0.0, 30000)  # below hover thrust: stays on its feet
    assert abs(v.physics.deck_height_m()) < 0.001 and v.tilt_deg < 0.5
    assert v.log("acc.z") == pytest.approx(1.0, abs=0.02)
    assert v.log("range.zrange") == pytest.approx(0.0, abs=1.0)  # mm, from the underside
    assert v.log("stateEstimate.z") == pytest.approx(v.physics.state.z, abs=0.01)
