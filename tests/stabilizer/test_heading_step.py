"""Heading steps start from the heading the drone has: the flight logic mirrors the
firmware's yaw setpoint from the setpoints it sends, and a stroke with the heading target
at rest sets the goal to the heading plus the step and the target to that setpoint; the
firmware's attitude yaw integral is mirrored too and cancelled through the setpoint
(units: deg, deg/s, s)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fogpilot.services.stabilizer.config import (
    ATT_YAW_KI,
    ATT_YAW_KP,
    FlightConfig,
    StabilizerConfig,
)
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import LEFT_AT_S, YAW_STEP_DEG, draw, fly
from fogpilot.services.stabilizer.flight import YAWRATE_SIGN, Command, FlightLogic
from fogpilot.services.stabilizer.simloop import Event, Scenario, simulate


def est(t: float, yaw: float, z: float = 0.5) -> Estimate:
    return Estimate(
        t=t, roll=0.0, pitch=0.0, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=yaw, thrust=40000.0, z=z, vz=0.0,
    )  # fmt: skip


def flying(target: float) -> FlightLogic:
    flight = FlightLogic(FlightConfig())
    flight.state = "flying"
    flight.z_goal = flight.z_target = 0.5
    flight.yaw_goal = flight.yaw_target = target
    return flight


def test_setpoint_mirror_integrates_the_rates_sent_and_resets_at_zero_thrust() -> None:
    flight = flying(0.0)
    flight.track_setpoint(Command("attitude"), 0.02, est(0.0, yaw=5.0))  # thrust 0: reset
    assert flight.setpoint_yaw == pytest.approx(5.0)
    ccw = Command("attitude", yawrate=YAWRATE_SIGN * 50.0, thrust=40000.0)  # 50 deg/s CCW
    for _ in range(11):  # the first only starts the rate: it acts until the next one
        flight.track_setpoint(ccw, 0.02, est(0.0, yaw=5.0))
    assert flight.setpoint_yaw == pytest.approx(5.0 + 50.0 * 0.2)
    flight.track_setpoint(Command("stop"), 0.02, est(0.0, yaw=-3.0))
    assert flight.setpoint_yaw == pytest.approx(-3.0)


def test_a_stroke_at_rest_turns_from_the_heading_through_the_firmware_setpoint() -> None:
    flight = flying(target=0.0)
    hover = Command("attitude", thrust=40000.0)
    flight.track_setpoint(Command("attitude"), 0.02, est(0.0, yaw=-1.5))  # setpoint -1.5
    flight.track_setpoint(hover, 0.02, est(0.02, yaw=-1.5))
    flight.command(est(0.04, yaw=1.2), 0.04)  # the heading: 1.2 deg past the target
    assert flight.gesture("left")
    assert flight.yaw_goal == pytest.approx(1.2 + 30.0)
    assert flight.yaw_target == pytest.approx(-1.5)  # the profile moves the setpoint ...
    # ... by the goal minus the setpoint: the drone ends 30 deg past where it pointed.
    travelled, t = 0.0, 0.04
    for _ in range(200):
        t += 0.02
        cmd = flight.command(est(t, yaw=1.2), t)
        travelled += YAWRATE_SIGN * cmd.yawrate * 0.02
        if flight.yaw_target == flight.yaw_goal:
            break
    assert flight.yaw_target == pytest.approx(31.2)
    assert travelled == pytest.approx(32.7, abs=0.5)


def test_a_stroke_during_a_turn_adds_to_its_goal() -> None:
    flight = flying(target=0.0)
    flight.command(est(0.0, yaw=0.0), 0.0)
    assert flight.gesture("left")
    flight.command(est(0.02, yaw=0.0), 0.02)
    flight.command(est(0.04, yaw=0.5), 0.04)  # turning: the target is moving
    assert flight.gesture("left")
    assert flight.yaw_goal == pytest.approx(60.0)


def test_without_a_setpoint_mirror_the_target_jumps_to_the_heading() -> None:
    flight = flying(target=0.0)
    flight.command(est(0.0, yaw=2.0), 0.0)
    assert flight.gesture("right")
    assert flight.yaw_target == pytest.approx(2.0)
    assert flight.yaw_goal == pytest.approx(2.0 - 30.0)


@pytest.mark.slow
def test_heavy_drones_turn_the_step_from_where_they_point() -> None:
    """Seed 1 runs 6 and 32 (10 g @ 20-30 mm in wind, busiest motor at 97.8 %): after the
    take-off the heading sat 1.4-1.7 deg ahead of the target, and the turns ended 28.9 and
    28.0 deg past the heading at the stroke 1.5 s later; now within 1 deg of 30."""
    for index in (6, 32):
        run = fly(draw(index, 1), "trim")
        yaw = {round(s.t, 2): s.yaw_unwrapped for s in run.samples}
        turned = yaw[round(LEFT_AT_S + 1.5, 2)] - yaw[LEFT_AT_S]
        assert turned == pytest.approx(YAW_STEP_DEG, abs=1.0), index


@pytest.mark.parametrize("cancel", [True, False])
def test_the_attitude_yaw_integral_is_cancelled_by_moving_the_setpoint(cancel: bool) -> None:
    """The firmware's setpoint 3 deg off the heading (target at the heading: no drift
    correction): the mirrored integral gathers 3 deg s per s, and the setpoint is moved by
    -ki/kp x it, so it decays as 3 exp(-t ki/kp); without the cancel it stays."""
    flight = FlightLogic(dataclasses.replace(FlightConfig(), yaw_integral_cancel=cancel))
    flight.state = "flying"
    flight.z_goal = flight.z_target = 0.5
    flight.yaw_goal = flight.yaw_target = 0.0
    flight.track_setpoint(Command("attitude"), 0.02, est(0.0, yaw=3.0))  # reset: 3 deg
    t = 0.0
    for _ in range(60):
        t += 0.02
        cmd = flight.command(est(t, yaw=0.0), t)
        flight.track_setpoint(dataclasses.replace(cmd, thrust=40000.0), 0.02, est(t, yaw=0.0))
    assert flight.setpoint_yaw is not None
    expected = 3.0 * math.exp(-1.2 * ATT_YAW_KI / ATT_YAW_KP) if cancel else 3.0
    assert flight.setpoint_yaw == pytest.approx(expected, abs=0.05)


@pytest.mark.parametrize("seed", [0, 3])
def test_a_plain_take_off_keeps_the_heading_it_started_with(seed: int) -> None:
    """No load, still air: the floor's unloaded yaw target is not the heading goal, and
    the target leaves the floor at the drone's own yaw rate (it used to turn 7-8 deg on
    every take-off, or, with only the goal fixed, swing 40 deg and back)."""
    takeoff = (Event(0.0, action="arm"), Event(0.2, action="takeoff", height=0.5))
    run = simulate(Scenario(StabilizerConfig(), takeoff, 4.0, seed=seed))
    start = run.samples[0].yaw_unwrapped
    worst = max(abs(s.yaw_unwrapped - start) for s in run.samples)
    assert run.samples[-1].z > 0.4  # it did take off
    assert worst < 2.0, f"heading swung {worst:.1f} deg"
