"""The step bounds of ``eval stabilization`` in the air a run met (``evalreach``), against
cases worked by hand or by an independent solver (units: s, m, m/s, N, rad/s)."""

from __future__ import annotations

import dataclasses
import math

import pytest
from scipy.optimize import brentq, linprog

from fogpilot.services.stabilizer.config import THRUST_CAP
from fogpilot.services.stabilizer.evalreach import Air, Rotors, climb_s, turn_s
from fogpilot.services.stabilizer.evalsuite import (
    ALT_STEP_M,
    YAW_STEP_DEG,
    climb_accel,
    draw,
    fly,
    run_metrics,
    step_min_s,
    yaw_step_min_s,
)
from fogpilot.services.stabilizer.evaluate import Metrics, targets
from fogpilot.sim.params import (
    GRAVITY_MS2,
    MOTOR_CMD_MAX,
    CrazyflieParams,
    Payload,
    mass_properties,
)

P = CrazyflieParams()
DISTANCE = 0.9 * ALT_STEP_M
STILL = [Air()] * 400  # 4 s of still air, one sample per 10 ms
NEAR_FULL = Payload.from_grams_mm(10.0, 26.5, -8.7)  # busiest motor at 97.8 % in hover
CENTRED = Payload.from_grams_mm(17.0, 0.0, 0.0)  # equal split, 0.18 m/s^2 of margin


def _drag_climb_s(payload: Payload | None, wind_z: float) -> float:
    """By hand, for a load on the centre (equal split, no drag torque): the collective is
    the firmware cap, the drag k (v - w_z) with k = drag_z * 4 sqrt(T / 4 / kf), so
    v(t) = (a tau + w_z)(1 - exp(-t / tau)), tau = m / k; rest at the stopping point."""
    mass = P.mass_kg + (payload.mass_kg if payload else 0.0)
    thrust = 4.0 * P.max_thrust_n * THRUST_CAP / MOTOR_CMD_MAX
    k = P.rotor_drag_z * 4.0 * math.sqrt(thrust / 4.0 / P.thrust_coeff_n_per_rad2s2)
    tau, accel = mass / k, thrust / mass - GRAVITY_MS2
    top = accel * tau + wind_z

    def speed(t: float) -> float:
        return top * (1.0 - math.exp(-t / tau))

    def short_of_goal(t: float) -> float:
        height = top * (t - tau * (1.0 - math.exp(-t / tau)))
        return height + speed(t) ** 2 / (2.0 * GRAVITY_MS2) - DISTANCE

    t = brentq(short_of_goal, 1e-6, 10.0)
    return float(t + speed(t) / GRAVITY_MS2)


@pytest.mark.parametrize("payload", [None, NEAR_FULL, Payload.from_grams_mm(8.0, 30.0, -20.0)])
def test_still_air_without_climb_drag_is_the_still_air_bound(payload: Payload | None) -> None:
    no_drag = Rotors(payload, dataclasses.replace(P, rotor_drag_z=0.0))
    assert climb_s(no_drag, STILL, DISTANCE) == pytest.approx(step_min_s(climb_accel(payload)))


def test_a_climb_already_under_way_has_a_head_start() -> None:
    """By hand, no drag: from speed v0 at constant a, the stopping point
    v0 t + a t^2 / 2 + (v0 + a t)^2 / (2 g) reaches the distance, then it brakes at g."""
    rotors = Rotors(NEAR_FULL, dataclasses.replace(P, rotor_drag_z=0.0))
    accel, v0, distance = climb_accel(NEAR_FULL), 0.15, 0.3

    def short(t: float) -> float:
        v = v0 + accel * t
        return v0 * t + 0.5 * accel * t * t + v * v / (2.0 * GRAVITY_MS2) - distance

    t = brentq(short, 0.0, 10.0)
    by_hand = t + (v0 + accel * t) / GRAVITY_MS2
    assert climb_s(rotors, STILL, distance, speed_ms=v0) == pytest.approx(by_hand)
    from_rest = climb_s(rotors, STILL, distance)
    assert from_rest is not None and by_hand < from_rest


@pytest.mark.parametrize("payload", [NEAR_FULL, Payload.from_grams_mm(8.0, 30.0, -20.0)])
def test_a_turn_free_to_sag_is_faster_than_the_weight_holding_bound(
    payload: Payload | None,
) -> None:
    turn = turn_s(Rotors(payload), STILL, math.radians(0.9 * YAW_STEP_DEG))
    assert turn is not None and turn < yaw_step_min_s(payload)


def test_the_bare_drone_turns_fastest_with_every_motor_at_half() -> None:
    """By hand: equal shares T / 4; the counter-clockwise margin min(full - T / 4, T / 4)
    peaks at half thrust (the clockwise one too): rest to rest 2 sqrt(angle / accel)."""
    rotors = Rotors(None)
    ccw, cw = rotors.yaw_margins(Air())
    half = 0.5 * P.max_thrust_n * rotors.yaw_accel_per_n
    assert ccw == pytest.approx(half) and cw == pytest.approx(half)
    angle = math.radians(0.9 * YAW_STEP_DEG)
    assert turn_s(rotors, STILL, angle) == pytest.approx(2.0 * math.sqrt(angle / half))
    assert turn_s(rotors, STILL, angle) < yaw_step_min_s(None)  # that one holds the weight


def test_a_drag_torque_shifts_the_turn_margins() -> None:
    """The yaw-torque margin at the best collective, against a brute-force scan of the
    collective: a sideways air's drag adds roll and yaw torque the split must hold."""
    rotors = Rotors(NEAR_FULL)
    for air in (Air(), Air(0.0, 1.0), Air(-1.0, 0.0)):
        ccw, _ = rotors.yaw_margins(air)
        omega = rotors.omega_sum([rotors.weight_n / 4.0] * 4)
        _, tx, ty, tz = rotors.drag(omega, air, 0.0)
        best = 0.0
        for step in range(20001):
            f = rotors.split(rotors.collective_cap_n * step / 20000, (tx, ty, tz))
            if all(0.0 <= x <= P.max_thrust_n for x in f):
                room = min(P.max_thrust_n - f[0], P.max_thrust_n - f[2], f[1], f[3])
                best = max(best, room * rotors.yaw_accel_per_n)
        assert ccw == pytest.approx(best, rel=1e-3)


@pytest.mark.parametrize("payload", [None, CENTRED])
def test_the_climb_s_own_drag_lengthens_the_still_air_bound(payload: Payload | None) -> None:
    bound = climb_s(Rotors(payload), STILL, DISTANCE)
    assert bound is not None
    # acceleration held over each 10 ms sample vs the exponential: within 0.1 %
    assert bound == pytest.approx(_drag_climb_s(payload, 0.0), rel=1e-3)
    assert bound > step_min_s(climb_accel(payload))


def test_a_downdraft_lengthens_the_climb_and_an_updraft_shortens_it() -> None:
    rotors = Rotors(CENTRED)
    still = climb_s(rotors, STILL, DISTANCE)
    down = climb_s(rotors, [Air(wind_z=-0.5)] * 400, DISTANCE)
    up = climb_s(rotors, [Air(wind_z=0.3)] * 400, DISTANCE)
    assert down == pytest.approx(_drag_climb_s(CENTRED, -0.5), rel=1e-3)
    assert up == pytest.approx(_drag_climb_s(CENTRED, 0.3), rel=1e-3)
    assert still is not None and up is not None and down is not None
    assert up < still < 2.0 <= down  # 0.5 m/s takes two thirds of this margin
    # a downdraft the margin cannot climb against: not within the window at all
    assert climb_s(rotors, [Air(wind_z=-1.0)] * 400, DISTANCE) is None


def _best_collective_by_lp(payload: Payload, air: Air) -> float:
    """The same question to scipy's LP: the largest motor sum holding the horizontal drag's
    torques (no climb, no vertical wind), the rotor speed sum iterated from the LP's split."""
    rotors = Rotors(payload)
    mp = mass_properties(P, payload)
    a, cx, cy, c = P.arm_m, mp.com_x_m, mp.com_y_m, P.torque_per_thrust_m
    hz = P.rotor_plane_height_m - mp.com_z_m
    forces = [rotors.weight_n / 4.0] * 4
    total = 0.0
    for _ in range(6):
        omega = sum(math.sqrt(f / P.thrust_coeff_n_per_rad2s2) for f in forces)
        fx, fy = -P.rotor_drag_xy * omega * air.body_x, -P.rotor_drag_xy * omega * air.body_y
        # drag at the rotor plane's centre, (-cx, -cy, hz) from the centre of mass
        torque = (-hz * fy, hz * fx, -cx * fy + cy * fx)
        result = linprog(
            [-1.0] * 4,
            A_ub=[[1.0] * 4],
            b_ub=[4.0 * P.max_thrust_n * THRUST_CAP / MOTOR_CMD_MAX],
            A_eq=[
                [-a - cy, -a - cy, a - cy, a - cy],
                [-a + cx, a + cx, a + cx, -a + cx],
                [c, -c, c, -c],
            ],
            b_eq=[-t for t in torque],
            bounds=[(0.0, P.max_thrust_n)] * 4,
        )
        assert result.success
        forces, total = list(result.x), float(-result.fun)
    return total


@pytest.mark.parametrize("air", [Air(-1.0, 0.0), Air(1.0, 0.0), Air(0.0, 1.0), Air(0.7, -0.7)])
def test_the_collective_holding_a_drag_torque_matches_a_linear_programme(air: Air) -> None:
    collective, omega = Rotors(NEAR_FULL).max_collective(air, 0.0)
    assert collective == pytest.approx(_best_collective_by_lp(NEAR_FULL, air), rel=1e-6)
    assert omega > 0.0


def test_a_saturating_drag_torque_lengthens_the_climb() -> None:
    """Front-right load, motor 1 nearly full: a drone moving backwards through the air has
    drag forward above its centre of mass, a nose-down torque the front motors must
    answer, and motor 1 has no room left: less collective, a slower climb."""
    rotors = Rotors(NEAR_FULL)
    still = climb_s(rotors, STILL, DISTANCE)
    back = climb_s(rotors, [Air(-0.5, 0.0)] * 400, DISTANCE)
    forward = climb_s(rotors, [Air(0.5, 0.0)] * 400, DISTANCE)
    assert still is not None and back is not None and forward is not None
    assert forward < still < back
    collective, _ = rotors.max_collective(Air(-1.5, 0.0), 0.0)
    assert collective < rotors.weight_n  # cannot even hover there
    assert climb_s(rotors, [Air(-1.5, 0.0)] * 400, DISTANCE) is None
    # a gust only for the first 0.5 s: the bound still lengthens, then the climb goes on
    gust = climb_s(rotors, [Air(-1.5, 0.0)] * 50 + STILL, DISTANCE)
    assert gust is not None and gust > still + 0.3


def test_a_still_air_run_s_bound_is_the_still_air_bound_plus_climb_drag() -> None:
    d = draw(0, 1)  # bare drone in still air (the drone's own drift: ~0 air speed)
    assert d.condition == "no payload, still air"
    m = run_metrics(d, fly(d, "trim"))
    assert m["alt_step_air_min_s"] == pytest.approx(_drag_climb_s(None, 0.0), abs=2e-3)
    angle = math.radians(0.9 * YAW_STEP_DEG)
    assert m["yaw_step_air_min_s"] == pytest.approx(turn_s(Rotors(None), STILL, angle), abs=2e-3)


def _metrics(alt: float | None, air_bound_s: float) -> Metrics:
    return {"lifted": True, "flipped": False, "alt_step_s": alt, "yaw_step_s": 0.5,
            "peak_tilt_deg": 1.0, "flight_peak_tilt_deg": 1.0, "takeoff_peak_tilt_deg": 1.0,
            "flying_at_up": True, "flying_at_left": True, "alt_step_air_min_s": air_bound_s,
            "yaw_step_air_min_s": 0.5}  # fmt: skip


def test_the_altitude_verdict_uses_the_true_air_bound_and_reports_the_still_air_one() -> None:
    """Three holdable runs with still-air bounds under 2 s, all missing the step: one in
    still air (a miss), one whose air ruled the step out (excused, listed with both
    bounds), one whose updraft made a still-air-excused step reachable (a miss)."""
    base = draw(6, 1)  # 10 g @ 20-30 mm, wind 0-2 m/s
    assert base.feasible and base.firmware_holdable and base.alt_step_min_s < 2.0
    calm = dataclasses.replace(base, index=1)
    gusty = dataclasses.replace(base, index=2)
    helped = dataclasses.replace(base, index=3, alt_step_min_s=2.1)
    rows = [
        (calm, {"off": _metrics(None, 1.3), "trim": _metrics(2.4, 1.3)}),
        (gusty, {"off": _metrics(None, 2.5), "trim": _metrics(2.4, 2.5)}),
        (helped, {"off": _metrics(None, 1.9), "trim": _metrics(None, 1.9)}),
    ]
    result = targets(rows)
    step = result["alt_step"]
    assert result["alt_step_within_10pct_under_2s"] is False
    assert step["judged_by"] == "true-air bound"
    assert (step["judged_runs"], step["met_runs"]) == (2, 0)
    assert [f["index"] for f in step["failed"]] == [1, 3]
    (excused,) = step["not_judged"]
    assert excused["index"] == 2 and excused["true_air_bound_s"] == 2.5
    assert excused["bound_s"] == round(base.alt_step_min_s, 2)
    assert "true-air bound 2.50 s >= 2 s" in excused["reason"]
    assert (step["still_air_judged_runs"], step["still_air_met_runs"]) == (2, 0)
    assert step["still_air_failed"] == [1, 2]
    # with the excused run's step made, the true-air verdict still fails on the others
    rows[0] = (calm, {"off": _metrics(None, 1.3), "trim": _metrics(1.5, 1.3)})
    rows[2] = (helped, {"off": _metrics(None, 1.9), "trim": _metrics(1.8, 1.9)})
    assert targets(rows)["alt_step_within_10pct_under_2s"] is True
    assert targets(rows)["alt_step"]["still_air_failed"] == [2]
