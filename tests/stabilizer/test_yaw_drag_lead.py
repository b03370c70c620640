"""Yaw lead against the rotor drag's yaw torque on an off-centre load (``yawdrag``):
the model against the sim's physics, the lead's high-pass, and the flight logic carrying
the lead in the firmware's setpoint without moving the heading target (units: deg, m/s,
mixer units, s)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.airspeed import AirEstimate
from fogpilot.services.stabilizer.config import FlightConfig
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import hover_motors_n
from fogpilot.services.stabilizer.flight import YAWRATE_SIGN, Command, FlightLogic
from fogpilot.services.stabilizer.yawdrag import (
    ATT_YAW_KP,
    INTEGRAL_TAU_S,
    RATE_YAW_KP,
    YawDragLead,
    drag_yaw_units,
)
from fogpilot.sim.params import CrazyflieParams, Payload, mass_properties
from fogpilot.sim.physics import QuadrotorPhysics

PAYLOAD = Payload.from_grams_mm(10.0, 26.5, -8.7)  # seed 1 run 32's load


def hover_case() -> tuple[tuple[float, float, float, float], float, float]:
    """Motor commands of the torque-free hover and the roll/pitch units the onboard then
    holds (command frame: pitch > 0 nose down, so the legacy pitch is negated)."""
    p = CrazyflieParams()
    forces = hover_motors_n(PAYLOAD, p)
    motors = tuple(float(f) / p.max_thrust_n * 65535.0 for f in forces)
    roll, pitch = p.trim_commands(mass_properties(p, PAYLOAD))
    assert len(motors) == 4
    return (motors[0], motors[1], motors[2], motors[3]), roll, -pitch


@pytest.mark.parametrize("air", [(1.0, 0.0), (0.0, 1.0), (-0.6, 0.8)])
def test_the_drag_yaw_need_cancels_the_physics_yaw_torque(air: tuple[float, float]) -> None:
    """The sim's rigid body, level, at the hover thrusts, in a wind that makes ``air`` the
    body-frame air velocity: its drag yaw torque (total minus the rotors' reaction) is
    what the predicted yaw command takes off, within 2 %."""
    motors, roll, pitch = hover_case()
    body = QuadrotorPhysics(payload=PAYLOAD)
    p = body.params
    s = body.state
    s.f1, s.f2, s.f3, s.f4 = (m / 65535.0 * p.max_thrust_n for m in motors)
    s.on_ground = False
    tz = body._forces_torques((-air[0], -air[1], 0.0))[5]  # level, at rest: air = -wind
    tz -= p.torque_per_thrust_m * (s.f1 - s.f2 + s.f3 - s.f4)
    need = drag_yaw_units(motors, roll, pitch, air)
    assert need is not None
    per_unit = 4.0 * p.torque_per_thrust_m * p.max_thrust_n / 65535.0
    assert abs(tz) > 500 * per_unit  # a real torque: hundreds of units per m/s
    assert need * per_unit == pytest.approx(-tz, rel=0.02)


def est(t: float, air_x: float, air_y: float, yaw: float = 0.0) -> Estimate:
    motors, roll, pitch = hover_case()
    return Estimate(
        t=t, roll=0.0, pitch=0.0, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=yaw, thrust=50000.0, z=0.5, vz=0.0,
        motors=motors, air=AirEstimate(air_x, air_y, 0.0, 0.0),
    )  # fmt: skip


def test_the_lead_feeds_a_change_forward_and_leaves_a_steady_torque_to_the_integral() -> None:
    _, roll, pitch = hover_case()
    lead = YawDragLead(max_lead_deg=10.0)
    assert lead.lead_deg(est(0.0, 0.0, 1.0), 0.0, roll, pitch) == 0.0  # starts absorbed
    first = lead.lead_deg(est(0.02, 0.0, 0.0), 0.02, roll, pitch)  # the air stops
    before, after = drag_yaw_units(*hover_case(), (0.0, 1.0)), 0.0
    assert before is not None
    change = after - before
    assert first == pytest.approx(change / (ATT_YAW_KP * RATE_YAW_KP), rel=0.01)
    t, value = 0.02, first
    while t < 0.02 + INTEGRAL_TAU_S - 1e-9:
        t += 0.02
        value = lead.lead_deg(est(t, 0.0, 0.0), t, roll, pitch)
    assert value == pytest.approx(first * 0.3679, rel=0.02)  # e^-1 after one tau


def test_the_lead_is_clamped() -> None:
    _, roll, pitch = hover_case()
    lead = YawDragLead(max_lead_deg=0.5)
    lead.lead_deg(est(0.0, 0.0, 3.0), 0.0, roll, pitch)
    assert abs(lead.lead_deg(est(0.02, 0.0, -3.0), 0.02, roll, pitch)) == pytest.approx(0.5)


def test_the_setpoint_carries_the_lead_and_a_stroke_starts_from_the_target() -> None:
    """Flying, a lead of 2 deg: the mirrored firmware setpoint moves 2 deg ahead of the
    target (which stays), and a stroke then sets the target to the setpoint minus the
    lead, not to the led setpoint."""
    flight = FlightLogic(dataclasses.replace(FlightConfig(), yaw_integral_cancel=False))
    flight.state = "flying"
    flight.z_goal = flight.z_target = 0.5
    flight.yaw_goal = flight.yaw_target = 0.0
    flight.yaw_lead = lambda e, t: 2.0
    flight.track_setpoint(Command("attitude"), 0.02, est(0.0, 0.0, 0.0))  # reset: 0
    t = 0.0
    for _ in range(10):
        t += 0.02
        cmd = flight.command(est(t, 0.0, 0.0), t)
        flight.track_setpoint(dataclasses.replace(cmd, thrust=40000.0), 0.02, est(t, 0.0, 0.0))
    assert flight.setpoint_yaw == pytest.approx(2.0)
    assert flight.yaw_target == 0.0
    assert YAWRATE_SIGN * cmd.yawrate == pytest.approx(0.0, abs=1e-9)  # it holds there
    assert flight.gesture("left")
    assert flight.yaw_target == pytest.approx(0.0)
    assert flight.yaw_goal == pytest.approx(30.0)
