"""Air-relative velocity from the accelerometer (``airspeed``) and the air-relative damping
near full motors (``TrimConfig.air_tilt_kp_deg``). Units: g, m/s, deg, motor units, s."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fogpilot.services.stabilizer.airspeed import (
    MAX_THRUST_N,
    MOTOR_FULL,
    ROTOR_DRAG,
    THRUST_COEFF,
    AirEstimate,
    AirspeedEstimator,
    body_air_velocity,
    tilt_against,
)
from fogpilot.services.stabilizer.config import StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import draw, scenario
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.simloop import SLOW_EVERY, Event, Scenario, simulate
from fogpilot.sim.params import GRAVITY_MS2
from fogpilot.sim.sensors import ImuNoise
from fogpilot.sim.vehicle import VirtualCrazyflie

HOVER = (45000.0, 44000.0, 43000.0, 44000.0)


def drag_acc(
    v_body: tuple[float, float], motors: tuple[float, ...], mass: float
) -> tuple[float, float, float]:
    """What a drag-only body feels (g): rotor drag over the mass on x/y, thrust on z."""
    forces = [m / MOTOR_FULL * MAX_THRUST_N for m in motors]
    omega = sum(math.sqrt(f / THRUST_COEFF) for f in forces)
    k = ROTOR_DRAG * omega / (mass * GRAVITY_MS2)
    return -k * v_body[0], -k * v_body[1], sum(forces) / (mass * GRAVITY_MS2)


def test_body_air_velocity_inverts_the_drag_whatever_the_mass() -> None:
    for mass in (0.027, 0.037, 0.05):
        acc = drag_acc((1.2, -0.7), HOVER, mass)
        air = body_air_velocity(acc, HOVER)
        assert air is not None
        assert air[0] == pytest.approx(1.2) and air[1] == pytest.approx(-0.7)
    assert body_air_velocity((0.0, 0.0, 1.0), HOVER) == (0.0, -0.0) or body_air_velocity(
        (0.0, 0.0, 1.0), HOVER
    ) == (-0.0, -0.0)  # still air reads zero, whatever the model's scale
    assert body_air_velocity((0.02, 0.0, 1.0), (0.0, 0.0, 0.0, 0.0)) is None  # rotors stopped


def feed(
    estimator: AirspeedEstimator,
    t: float,
    acc: tuple[float, float, float],
    yaw: float = 0.0,
    ground: tuple[float, float] = (0.0, 0.0),
    resting: bool = False,
) -> AirEstimate | None:
    return estimator.update(t, acc, HOVER, yaw, ground, resting)


def test_wind_is_ground_minus_air_rotated_by_the_heading() -> None:
    # Heading 90 deg (nose along world +y), moving 0.5 m/s along world +x (to its right),
    # air 1 m/s from its front: body air velocity (+1, 0) -> world (0, +1).
    est = AirspeedEstimator()
    acc = drag_acc((1.0, 0.0), HOVER, 0.037)
    out = feed(est, 0.1, acc, yaw=90.0, ground=(0.5, 0.0))
    assert out is not None
    assert out.air_x == pytest.approx(0.0, abs=1e-9) and out.air_y == pytest.approx(1.0)
    assert out.wind_x == pytest.approx(0.5) and out.wind_y == pytest.approx(-1.0)
    # Between slow samples the air velocity follows the 100 Hz ground velocity.
    carried = feed(est, 0.11, acc, yaw=90.0, ground=(0.8, 0.0))
    assert carried is not None and carried.air_x == pytest.approx(0.3)
    assert carried.wind_x == pytest.approx(0.5)  # a carried sample is not fused again


def test_bias_is_learnt_standing_and_removed_in_flight() -> None:
    est = AirspeedEstimator()
    bias = (0.012, -0.008, 0.0)
    for k in range(20):  # standing: the slow block's samples differ by their noise
        noisy = (bias[0] + 1e-4 * (k % 3), bias[1] - 1e-4 * (k % 2), 1.0 + 1e-5 * k)
        assert feed(est, 0.1 * k, noisy, resting=True) is None
    assert est.bias_x == pytest.approx(0.012, abs=2e-4)
    assert est.bias_y == pytest.approx(-0.008, abs=2e-4)
    still = drag_acc((0.0, 0.0), HOVER, 0.037)
    out = feed(est, 3.0, (still[0] + bias[0], still[1] + bias[1], still[2]))
    assert out is not None and math.hypot(out.air_x, out.air_y) < 0.02


def test_tilt_against_matches_the_velocity_damping_signs() -> None:
    # Moving forward (+x at heading 0): pitch nose up (negative); moving left: roll left
    # side down... i.e. roll positive is right side down, so leftward motion -> roll > 0.
    assert tilt_against(1.0, 0.0, 0.0, 6.0, 8.0) == (0.0, -6.0)
    assert tilt_against(0.0, 1.0, 0.0, 6.0, 8.0) == (6.0, -0.0)
    roll, pitch = tilt_against(0.0, 2.0, 90.0, 6.0, 8.0)  # +y is forward at heading 90
    assert pitch == pytest.approx(-8.0) and roll == pytest.approx(0.0, abs=1e-9)


def estimate(motors: tuple[float, float, float, float], air: AirEstimate | None) -> Estimate:
    return Estimate(
        t=0.0, roll=0.0, pitch=0.0, yaw=0.0, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=0.0, thrust=sum(motors) / 4.0, z=0.5, vz=0.0,
        motors=motors, air=air,
    )  # fmt: skip


def test_air_tilt_takes_the_share_the_priority_took_from_the_damping() -> None:
    on = dataclasses.replace(TrimConfig(), air_tilt_kp_deg=6.0, air_tilt_loading_only=False)
    config = dataclasses.replace(StabilizerConfig(), trim=on)
    lagging = AirEstimate(air_x=-1.0, air_y=0.0, wind_x=1.5, wind_y=0.0)  # air from behind
    full = (65535.0, 55000.0, 55000.0, 60000.0)  # no margin: share 0
    correction = TrimCorrection(config)
    out = correction.correct(Attitude(0.0, -3.0, 0.0), estimate(full, lagging), 0.0, True)
    # The ground damping's -3 deg is gone; the air damping pitches forward, downwind.
    assert out.pitch - correction.trim[1] == pytest.approx(6.0)
    roomy = (40000.0, 38000.0, 38000.0, 39000.0)
    calm = TrimCorrection(config).correct(
        Attitude(0.0, -3.0, 0.0), estimate(roomy, lagging), 0.0, True
    )
    assert calm.pitch == pytest.approx(-3.0)  # full margin: station keeping as before
    none = dataclasses.replace(TrimConfig(), air_tilt_kp_deg=0.0)
    off = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=none))
    level = off.correct(Attitude(0.0, -3.0, 0.0), estimate(full, lagging), 0.0, True)
    assert level.pitch == pytest.approx(off.trim[1])  # 0: the tilt fades to level
    # Still air: the air velocity is the ground velocity (a drift toward the load that
    # relieves the busiest motor): left alone, as without the mechanism.
    drifting = AirEstimate(air_x=-1.0, air_y=0.0, wind_x=0.1, wind_y=0.0)
    still = TrimCorrection(config)
    free = still.correct(Attitude(0.0, -3.0, 0.0), estimate(full, drifting), 0.0, True)
    assert free.pitch == pytest.approx(still.trim[1])


def test_sim_accelerometer_reads_rotor_drag_not_tilt() -> None:
    """The virtual Crazyflie's accelerometer, hovering level in a steady 1.5 m/s wind:
    body x/y read the rotor drag of the air-relative velocity over the mass (as a real
    quadrotor's do), so the fog's inversion recovers the true air velocity."""
    from fogpilot.sim.physics import _rotate_inv
    from fogpilot.sim.wind import WindConfig

    v = VirtualCrazyflie(
        wind=WindConfig(mean_ms=1.5, direction_deg=30.0, sigma_ms=0.0), seed=3,
        start_z_m=0.5, start_hovering=True,
    )  # fmt: skip
    thrust = int(v.params.hover_command(v.physics.mass.mass_kg))
    errors = []
    for _ in range(200):
        v.send_setpoint(0.0, 0.0, 0.0, thrust)
        v.step(0.01)
        s, w = v.physics.state, v.wind.last
        true = _rotate_inv(s, s.vx - w[0], s.vy - w[1], s.vz - w[2])
        motors = tuple(float(v.log(f"motor.m{i}")) for i in range(1, 5))
        acc = (v.log("acc.x"), v.log("acc.y"), v.log("acc.z"))
        got = body_air_velocity(acc, motors)  # type: ignore[arg-type]
        assert got is not None
        errors.append(math.hypot(got[0] - true[0], got[1] - true[1]))
    errors.sort()
    # One raw sample's noise (0.003 g) is ~0.1 m/s of air speed; no bias.
    assert errors[len(errors) // 2] < 0.15


@pytest.mark.slow
def test_estimate_follows_the_true_air_in_a_windy_flight_with_an_accelerometer_bias() -> None:
    """The load and air of seed 1, run 32 of the evaluation (10 g, ~2.5 m/s wind with
    gusts) with a 15 mg / -10 mg accelerometer offset on the drone, armed 1 s before the
    take-off: the offset (0.5 m/s of air speed) is learnt standing, and in the air the
    estimate stays within ~0.3 m/s of the truth (median)."""
    d = draw(32, 1)
    biased = ImuNoise(accel_bias_g=(0.015, -0.010, 0.0))
    events = (Event(0.0, action="arm"), Event(1.0, action="takeoff", height=0.5))
    run_scenario = dataclasses.replace(
        scenario(d, "trim"), imu_noise=biased, events=events, duration_s=9.0
    )
    pairs: list[tuple[float, float, float, float]] = []

    def observe(t: float, stab: Stabilizer) -> None:
        est = stab.estimate
        if est is not None and est.air is not None and est.z is not None and est.z > 0.2:
            pairs.append((t, est.air.air_x, est.air.air_y, 0.0))

    run = simulate(run_scenario, observe)
    truth = {round(s.t, 2): s for s in run.samples}
    errors = []
    for t, ax, ay, _ in pairs:
        s = truth[round(t, 2)]
        errors.append(math.hypot(ax - s.air_vx, ay - s.air_vy))
    assert len(errors) > 300
    errors.sort()
    assert errors[len(errors) // 2] < 0.3
    assert errors[int(0.9 * len(errors))] < 0.7  # gusts: the wind low-pass lags them


def test_simloop_carries_the_slow_block_like_the_radio() -> None:
    """acc reaches the stabilizer once per 10 telemetry periods, FP16-rounded, carried
    in between (what ``radio.telemetry``'s slow block does)."""
    seen: list[tuple[float, float, float] | None] = []

    def observe(t: float, stab: Stabilizer) -> None:
        seen.append(stab.estimator.airspeed.last_acc)

    simulate(Scenario(StabilizerConfig(), (), 1.0), observe)
    assert all(acc is not None for acc in seen)
    changes = sum(1 for a, b in zip(seen, seen[1:], strict=False) if a != b)
    assert 0 < changes <= len(seen) // SLOW_EVERY + 1
    for acc in seen:
        assert acc is not None and all(float(np.float16(x)) == x for x in acc)


def sim_statics_worst_deg(grams: float, x_mm: float, y_mm: float) -> float:
    """Brute force on the sim's own model: the body direction (deg) of 1 m/s of air speed
    whose rotor drag puts the busiest motor highest in a torque-free hover."""
    from fogpilot.sim.params import CrazyflieParams, Payload, mass_properties

    p = CrazyflieParams()
    mp = mass_properties(p, Payload.from_grams_mm(grams, x_mm, y_mm))
    w = mp.mass_kg * GRAVITY_MS2
    a, cx, cy = p.arm_m, mp.com_x_m, mp.com_y_m
    hz, k = p.rotor_plane_height_m - mp.com_z_m, p.torque_per_thrust_m
    c = p.rotor_drag_xy * 4.0 * math.sqrt(w / 4.0 / p.thrust_coeff_n_per_rad2s2)
    mix = np.array(
        [[1, 1, 1, 1], [-a - cy, -a - cy, a - cy, a - cy], [-a + cx, a + cx, a + cx, -a + cx],
         [k, -k, k, -k]]
    )  # fmt: skip

    def busiest(deg: float) -> float:
        dfx, dfy = -c * math.cos(math.radians(deg)), -c * math.sin(math.radians(deg))
        b = np.array([w, hz * dfy, -hz * dfx, -(-cx * dfy + cy * dfx)])
        return float(np.linalg.solve(mix, b).max())

    return float(max(range(0, 360, 2), key=busiest))


@pytest.mark.parametrize("x_mm, y_mm", [(26.5, -8.7), (20.0, -15.0), (15.0, -20.0)])
def test_drag_load_direction_from_a_flown_hover_matches_the_sims_statics(
    x_mm: float, y_mm: float
) -> None:
    """Hovering the virtual Crazyflie with a 10 g load: from the logged motors and the
    torque the onboard holds, the fog's loading direction is within 25 deg of the
    direction that loads the busiest motor most on the sim's own model. (Off the arm
    axes: a load on an axis makes two motors equally busy, and the direction is the one
    of whichever the mixer left higher -- a known limit.)"""
    from fogpilot.services.stabilizer.airspeed import drag_load_direction
    from fogpilot.services.stabilizer.config import RATE_KP
    from fogpilot.services.stabilizer.evalsuite import script
    from fogpilot.sim.params import Payload

    got: list[tuple[float, float]] = []

    def observe(t: float, stab: Stabilizer) -> None:
        e = stab.estimate
        if abs(t - 4.0) < 1e-6 and e is not None and e.motors is not None:
            roll = (e.rate_roll_outi or 0.0) + RATE_KP * (e.att_roll_outi or 0.0)
            pitch = (e.rate_pitch_outi or 0.0) + RATE_KP * (e.att_pitch_outi or 0.0)
            g = drag_load_direction(e.motors, roll, pitch)
            assert g is not None
            got.append(g)

    load = Payload.from_grams_mm(10.0, x_mm, y_mm)
    simulate(Scenario(StabilizerConfig(), script(), 4.2, payload=load, seed=1), observe)
    assert got
    fog = math.degrees(math.atan2(got[0][1], got[0][0]))
    worst = sim_statics_worst_deg(10.0, x_mm, y_mm)
    assert abs((fog - worst + 180.0) % 360.0 - 180.0) < 25.0


def test_loading_only_damps_the_air_velocity_that_loads_the_busiest_motor() -> None:
    from fogpilot.services.stabilizer.airspeed import drag_load_direction

    on = dataclasses.replace(TrimConfig(), air_tilt_kp_deg=6.0, air_tilt_loading_only=True)
    config = dataclasses.replace(StabilizerConfig(), trim=on)
    full = (65535.0, 52000.0, 48000.0, 62000.0)  # M1 (front right) busiest, no margin
    held = {"rate_roll_outi": -3600.0, "rate_pitch_outi": -11000.0}  # load front right
    g = drag_load_direction(full, held["rate_roll_outi"], held["rate_pitch_outi"])
    assert g is not None
    for sign, tilted in ((1.0, True), (-1.0, False)):
        air = AirEstimate(air_x=sign * g[0], air_y=sign * g[1], wind_x=1.5, wind_y=0.0)
        e = dataclasses.replace(estimate(full, air), **held)
        correction = TrimCorrection(config)
        out = correction.correct(Attitude(0.0, 0.0, 0.0), e, 0.0, True)
        roll = out.roll - correction.trim[0]
        pitch = out.pitch - correction.trim[1]
        # Loading: tilt against it (6 deg per m/s); relieving: left alone.
        assert math.hypot(roll, pitch) == (pytest.approx(6.0, rel=0.05) if tilted else 0.0)


def test_static_band_keeps_one_direction_when_two_motors_trade_places() -> None:
    """A load straight ahead (no roll torque held) leaves the two front motors (M1, M4)
    equally busy in the static hover. By command, whichever the firmware's torque left
    higher picks the direction, so it mirrors each time they trade places (seed 89 run
    74: the relief lean's roll flipped +-5 deg every 60 ms). With ``static_band`` both
    share it: one direction, straight along the body x axis, either way."""
    from fogpilot.services.stabilizer.airspeed import drag_load_direction

    held = (0.0, -25000.0)  # roll, pitch units: load straight ahead (as run 74 held)
    m1_high = (65535.0, 40000.0, 35000.0, 62000.0)  # the firmware rolling one way ...
    m4_high = (62000.0, 35000.0, 40000.0, 65535.0)  # ... and the other
    a = drag_load_direction(m1_high, *held)
    b = drag_load_direction(m4_high, *held)
    assert a is not None and b is not None
    assert a[1] == pytest.approx(-b[1]) and abs(a[1]) > 0.3  # by command: mirrored
    c = drag_load_direction(m1_high, *held, static_band=0.05)
    d = drag_load_direction(m4_high, *held, static_band=0.05)
    assert c is not None and d is not None
    assert c == pytest.approx(d, abs=1e-9)
    assert abs(c[1]) < 1e-6 and abs(c[0]) == pytest.approx(1.0)
    assert c[0] * a[0] > 0.0  # the same half-plane as either motor's own direction


def test_static_band_leaves_a_clearly_busiest_motor_alone() -> None:
    """Off the axes one motor is the busiest in the static hover by far more than the
    band: the direction is that motor's, as by command."""
    from fogpilot.services.stabilizer.airspeed import drag_load_direction

    full = (65535.0, 52000.0, 48000.0, 62000.0)  # M1 (front right) busiest
    held = (-3600.0, -11000.0)  # load front right
    by_command = drag_load_direction(full, *held)
    static = drag_load_direction(full, *held, static_band=0.05)
    assert by_command is not None and static is not None
    assert static == pytest.approx(by_command, abs=1e-9)


@pytest.mark.parametrize("static", [False, True])
def test_air_damping_with_air_tilt_static_does_not_mirror_with_the_firmwares_roll(
    static: bool,
) -> None:
    """The loading-only air damping picks its direction like the relief lean: with
    ``air_tilt_static`` from the static hover, so two near-equal front motors trading
    places under the firmware's roll torque leave the damping's tilt alone; by command
    its roll mirrors (it damps a different half-plane of air each time)."""
    trim = dataclasses.replace(
        TrimConfig(),
        air_tilt_kp_deg=6.0,
        air_tilt_loading_only=True,
        air_tilt_static=static,
        relief_static_band=0.05,
    )
    config = dataclasses.replace(StabilizerConfig(), trim=trim)
    held = {"rate_roll_outi": 0.0, "rate_pitch_outi": -25000.0}  # load straight ahead
    air = AirEstimate(air_x=-0.8, air_y=-0.6, wind_x=1.5, wind_y=0.0)  # from behind, aside
    outs = []
    for motors in ((65535.0, 40000.0, 35000.0, 62000.0), (62000.0, 35000.0, 40000.0, 65535.0)):
        e = dataclasses.replace(estimate(motors, air), **held)
        correction = TrimCorrection(config)
        out = correction.correct(Attitude(0.0, 0.0, 0.0), e, 0.0, True)
        outs.append((out.roll - correction.trim[0], out.pitch - correction.trim[1]))
    if static:
        assert outs[0] == pytest.approx(outs[1], abs=1e-9)
        assert math.hypot(*outs[0]) > 1.0  # it does damp
    else:
        assert outs[0] != pytest.approx(outs[1], abs=0.5)
