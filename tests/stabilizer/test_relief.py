"""Drag-relief lean (``relief``, ``TrimConfig.relief_speed_ms``) and the measured climb
headroom (``FlightConfig.z_headroom_measured``). Units: deg, m/s, motor units, s."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fogpilot.services.stabilizer.airspeed import drag_scale
from fogpilot.services.stabilizer.config import FlightConfig, StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalreach import Air, Rotors
from fogpilot.services.stabilizer.evalsuite import hover_motors_n
from fogpilot.services.stabilizer.flight import GRAVITY_MS2, FlightLogic
from fogpilot.services.stabilizer.relief import relief_tilt
from fogpilot.sim.params import MOTOR_CMD_MAX, CrazyflieParams, Payload, mass_properties

LOAD = Payload.from_grams_mm(8.0, 31.0, -25.0)  # front right: M1 the busiest
CLIPPED = (65535.0, 46000.0, 29700.0, 49500.0)  # M1 full, 60000 asked: no margin
ROOMY = (40000.0, 30000.0, 35000.0, 35000.0)


def loaded_estimate(
    motors: tuple[float, float, float, float] | None,
    vx: float = 0.0,
    vy: float = 0.0,
    thrust: float = 60000.0,
    yaw: float = 0.0,
) -> Estimate:
    """Flying at 0.4 m with ``LOAD``'s torque held by the onboard rate integrals (command
    frame: pitch negated), ground velocity (vx, vy), no air estimate (still air)."""
    p = CrazyflieParams()
    roll, pitch = p.trim_commands(mass_properties(p, LOAD))
    return Estimate(
        t=0.0, roll=0.0, pitch=0.0, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=yaw, thrust=thrust, z=0.4, vz=0.0, vx=vx, vy=vy,
        rate_roll_outi=roll, rate_pitch_outi=-pitch, att_roll_outi=0.0, att_pitch_outi=0.0,
        motors=motors,
    )  # fmt: skip


def sim_hover_units() -> tuple[float, float, float, float]:
    """The sim's torque-free hover of ``LOAD`` as motor commands."""
    p = CrazyflieParams()
    m1, m2, m3, m4 = (float(f) / p.max_thrust_n * MOTOR_CMD_MAX for f in hover_motors_n(LOAD))
    return m1, m2, m3, m4


def accel_direction(roll: float, pitch: float, yaw_deg: float) -> tuple[float, float]:
    """Unit world direction a (roll, pitch) tilt (cflib: pitch > 0 nose down, roll > 0
    right side down) accelerates the drone in."""
    forward, left = pitch, -roll
    yaw = math.radians(yaw_deg)
    x = math.cos(yaw) * forward - math.sin(yaw) * left
    y = math.sin(yaw) * forward + math.cos(yaw) * left
    norm = math.hypot(x, y)
    return x / norm, y / norm


def args(est: Estimate) -> tuple[Estimate, float, float]:
    assert est.rate_roll_outi is not None and est.rate_pitch_outi is not None
    return est, est.rate_roll_outi, est.rate_pitch_outi


@pytest.mark.parametrize("yaw", [0.0, 70.0])
def test_the_lean_drifts_the_drone_into_air_that_frees_the_busiest_motor(yaw: float) -> None:
    """On the sim's own rotor-drag model (``evalreach.Rotors``, the evaluator's physics):
    the largest collective that holds the torques is higher with 1 m/s of air along the
    direction the fog leans in than in still air, and lower the opposite way."""
    est = loaded_estimate(sim_hover_units(), yaw=yaw)
    roll, pitch = relief_tilt(*args(est), speed_ms=1.0, kp_deg=4.0, max_deg=6.0)
    assert math.hypot(roll, pitch) > 1.0
    wx, wy = accel_direction(roll, pitch, yaw)
    # the drone's air velocity along that direction, on its body axes
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    body = (c * wx + s * wy, -s * wx + c * wy)
    rotors = Rotors(LOAD)
    still, _ = rotors.max_collective(Air(), 0.0)
    along, _ = rotors.max_collective(Air(body[0], body[1]), 0.0)
    against, _ = rotors.max_collective(Air(-body[0], -body[1]), 0.0)
    assert along > still + 0.002 * rotors.weight_n  # > 0.2 % of the weight freed per m/s
    assert against < still


def test_the_lean_holds_the_goal_speed_against_the_drag_and_no_more() -> None:
    motors = sim_hover_units()
    at_rest = loaded_estimate(motors)
    roll, pitch = relief_tilt(*args(at_rest), speed_ms=1.0, kp_deg=2.0, max_deg=6.0)
    scale = drag_scale(motors)
    assert scale is not None
    hold = math.degrees(math.atan(1.0 / scale))  # drag = weight x tan(tilt) at 1 m/s
    assert 1.0 < hold < 3.0
    assert math.hypot(roll, pitch) == pytest.approx(hold + 2.0, rel=1e-6)
    wx, wy = accel_direction(roll, pitch, 0.0)
    at_goal = loaded_estimate(motors, vx=wx, vy=wy)  # 1 m/s along the lean already
    roll, pitch = relief_tilt(*args(at_goal), speed_ms=1.0, kp_deg=2.0, max_deg=6.0)
    assert math.hypot(roll, pitch) == pytest.approx(hold, rel=1e-6)
    fast = loaded_estimate(motors, vx=3.0 * wx, vy=3.0 * wy)  # far past it: no lean
    assert relief_tilt(*args(fast), speed_ms=1.0, kp_deg=2.0, max_deg=6.0) == (0.0, 0.0)
    roll, pitch = relief_tilt(*args(at_rest), speed_ms=1.0, kp_deg=20.0, max_deg=4.0)
    assert max(abs(roll), abs(pitch)) <= 4.0 + 1e-9
    assert relief_tilt(*args(at_rest), speed_ms=0.0, kp_deg=2.0, max_deg=6.0) == (0.0, 0.0)
    blind = dataclasses.replace(at_rest, motors=None)
    assert relief_tilt(*args(blind), speed_ms=1.0, kp_deg=2.0, max_deg=6.0) == (0.0, 0.0)


def lean_of(correction: TrimCorrection, motors: tuple[float, float, float, float]) -> float:
    """deg of tilt the trim correction adds to a level command, trim excluded."""
    thrust = 60000.0 if motors is CLIPPED else 35000.0
    est = loaded_estimate(motors, thrust=thrust)
    out = correction.correct(Attitude(0.0, 0.0, 0.0), est, 0.0, True)
    return math.hypot(out.roll - correction.trim[0], out.pitch - correction.trim[1])


def test_trim_leans_only_after_a_load_caught_and_while_the_busiest_motor_is_full() -> None:
    """A heavy take-off clips the motors too, and its lean is what the heavy-end tilt
    target judges: no lean without a load caught arriving in this flight; with one, a
    lean while the busiest motor has no margin (the thrust priority's share), none while
    it has room; landing forgets the catch."""
    correction = TrimCorrection(StabilizerConfig())
    assert lean_of(correction, CLIPPED) == 0.0
    correction.on_load_caught(0.0)
    assert lean_of(correction, CLIPPED) > 2.0
    assert lean_of(TrimCorrection(StabilizerConfig()), CLIPPED) == 0.0
    roomy = TrimCorrection(StabilizerConfig())
    roomy.on_load_caught(0.0)
    assert lean_of(roomy, ROOMY) == 0.0
    correction.on_ground(1.0)
    assert lean_of(correction, CLIPPED) == 0.0
    off = dataclasses.replace(StabilizerConfig(), trim=TrimConfig(relief_speed_ms=0.0))
    no_relief = TrimCorrection(off)
    no_relief.on_load_caught(0.0)
    assert lean_of(no_relief, CLIPPED) == 0.0
    ungated = dataclasses.replace(StabilizerConfig(), trim=TrimConfig(relief_needs_catch=False))
    assert lean_of(TrimCorrection(ungated), CLIPPED) > 2.0  # no catch needed


def test_climb_headroom_reads_the_busiest_motors_offset_off_the_logged_motors() -> None:
    """Near full motors after an attachment the onboard integrals overstate what loads
    the busiest motor (their sum of both axes, and the rate loop's P on a clamped
    integral is not in them): from them the step's profile took the 0.1 m/s^2 floor,
    while the motors (M1 15,925 above their mean) leave 2,610 units at a 47,000 hover."""
    motors = (63300.0, 47800.0, 28200.0, 50200.0)
    est = dataclasses.replace(
        loaded_estimate(motors, thrust=47400.0),
        rate_roll_outi=-16400.0, rate_pitch_outi=-18700.0, att_roll_outi=-5.0,
        att_pitch_outi=-11.0,
    )  # fmt: skip
    logic = FlightLogic(FlightConfig())
    logic.hover_thrust = 47000.0
    offset = 63300.0 - sum(motors) / 4.0
    expected = 0.5 * GRAVITY_MS2 * (65535.0 - 47000.0 - offset) / 47000.0
    assert logic.climb_headroom_ms2(est) == pytest.approx(expected)
    assert expected > 0.25
    from_integrals = FlightLogic(dataclasses.replace(FlightConfig(), z_headroom_measured=False))
    from_integrals.hover_thrust = 47000.0
    assert from_integrals.climb_headroom_ms2(est) == pytest.approx(0.1)
    blind = dataclasses.replace(est, motors=None)
    assert logic.climb_headroom_ms2(blind) == pytest.approx(0.1)  # falls back


def test_without_a_catch_the_lean_comes_only_while_climbing_to_a_goal() -> None:
    """``relief_when_climbing``: a heavy drone holding its height at full motors keeps its
    station (no lean without a catch), one climbing to a goal well above it leans into the
    relieving air; off, neither leans."""

    def lean(config: StabilizerConfig, climbing: bool) -> float:
        correction = TrimCorrection(config)
        est = loaded_estimate(CLIPPED)
        out = correction.correct(Attitude(0.0, 0.0, 0.0), est, 0.0, True, climbing=climbing)
        return math.hypot(out.roll - correction.trim[0], out.pitch - correction.trim[1])

    on = StabilizerConfig()
    assert lean(on, climbing=False) == 0.0
    assert 2.0 < lean(on, climbing=True) <= on.trim.relief_climb_max_deg + 1e-9
    off = dataclasses.replace(on, trim=TrimConfig(relief_when_climbing=False))
    assert lean(off, climbing=True) == 0.0


def test_the_flight_logic_climbs_to_a_goal_only_after_an_up_stroke_until_near_it() -> None:
    """``climbing_to_goal``: flying, an up stroke raised the goal and the drone is not yet
    within the approach lag of it; a take-off's climb or a height held is not one."""
    logic = FlightLogic(FlightConfig())
    logic.state, logic.z_goal, logic.z_target = "flying", 0.5, 0.5
    logic.yaw_goal = logic.yaw_target = 0.0
    low = loaded_estimate(CLIPPED)  # z 0.4, 0.1 below the goal held: a sag, not a step
    assert not logic.climbing_to_goal(low)
    assert logic.gesture("up") and logic.z_goal == pytest.approx(0.7)
    assert logic.climbing_to_goal(low)
    near = dataclasses.replace(low, z=0.66)  # within the lag: the climb is over
    assert not logic.climbing_to_goal(near)
    assert not logic.climbing_to_goal(low)  # ... and stays over
    logic.gesture("up")
    logic.gesture("down")  # a down stroke is no climb either
    assert not logic.climbing_to_goal(low)
    logic.gesture("up")
    logic.state = "landing"
    assert not logic.climbing_to_goal(low)


def test_air_damping_and_relief_lean_together_stay_within_one_limit() -> None:
    """Their sum is clamped to the larger limit (``air_sum_clamp``), direction kept."""
    correction = TrimCorrection(StabilizerConfig())
    assert correction._air_sum(3.0, 4.0) == (3.0, 4.0)
    roll, pitch = correction._air_sum(-6.7, 13.5)
    assert math.hypot(roll, pitch) == pytest.approx(8.0)
    assert roll / pitch == pytest.approx(-6.7 / 13.5)
    off = TrimCorrection(
        dataclasses.replace(StabilizerConfig(), trim=TrimConfig(air_sum_clamp=False))
    )
    assert off._air_sum(-6.7, 13.5) == (-6.7, 13.5)
