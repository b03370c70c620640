"""Yaw lead against the rotor drag's yaw torque on an off-centre load (mode trim).

Why: the rotor drag of the air velocity acts at the rotor plane, and with the centre of
mass off the frame centre by (cx, cy) it puts a yaw torque ``k_d * sum(omega) * (cx * v_y
- cy * v_x)`` (body frame) on the drone -- at 10 g, 27 mm off centre ~1,650 units of the
mixer's yaw term per m/s of air speed across the load. The firmware holds yaw torque with
its rate loop: 720 units per deg of heading error (attitude kp 6 x rate kp 120) at once,
and its rate integral (ki 16.7) takes it over with a time constant of ~7 s (the attitude
yaw integral is cancelled by the flight logic, see ``FlightLogic._cancel_att_yaw_integral``).
A heading step in wind turns the body against the air and changes that torque by up to
a couple of thousand units within the turn: the heading ends the turn short by
change / 720 deg and creeps back over seconds (seed 1 run 32: 1.9-2.1 deg short 1.5 s
after the stroke, the drag's yaw torque falling from +1,660 to -500 units in it).

So the setpoint leads the heading target by the yaw command the predicted drag needs
that the integral does not hold yet, over 720: the drag's yaw term minus its low-pass at
the rate integral's time constant (what the integral has absorbed), so a steady torque
is left to the integral and only its changes are fed forward. The centre-of-mass offset
is read off the roll/pitch torque the onboard holds (as ``airspeed.drag_load_direction``),
the air velocity is ``AirspeedEstimator``'s. Time is an argument (s).
"""

from __future__ import annotations

import math

from fogpilot.services.stabilizer.airspeed import (
    ARM_M,
    MAX_THRUST_N,
    MOTOR_FULL,
    TORQUE_PER_THRUST_M,
    drag_scale,
)
from fogpilot.services.stabilizer.estimate import Estimate

ATT_YAW_KP = 6.0  # deg/s per deg, pid_attitude.yaw_kp
RATE_YAW_KP = 120.0  # units per deg/s, pid_rate.yaw_kp
RATE_YAW_KI = 16.7  # units per deg, pid_rate.yaw_ki
# Rate integral's time constant holding a torque change with the heading at its setpoint:
# it integrates ki x (attitude kp x the lead), and the lead is (need - integral) / (kp kp).
INTEGRAL_TAU_S = RATE_YAW_KP / RATE_YAW_KI


def drag_yaw_units(
    motors: tuple[float, float, float, float],
    roll_units: float,
    pitch_units: float,
    air_body: tuple[float, float],
) -> float | None:
    """Yaw command (mixer units, + counter-clockwise) that cancels the rotor drag's yaw
    torque for the body-frame air velocity ``air_body`` (m/s), the centre of mass taken
    from the roll/pitch torque the onboard holds (units, command frame); None without
    thrust."""
    n = MAX_THRUST_N / MOTOR_FULL
    weight = sum(max(0.0, m) for m in motors) * n
    scale = drag_scale(motors)
    if scale is None or weight <= 0.0:
        return None
    drag = weight / scale  # k_d * sum(omega), N per m/s
    cy = 2.0 * ARM_M * n * roll_units / weight
    cx = -2.0 * ARM_M * n * pitch_units / weight
    torque = drag * (cx * air_body[1] - cy * air_body[0])  # N m, + counter-clockwise
    return -torque / (4.0 * TORQUE_PER_THRUST_M * n)


class YawDragLead:
    """Feed ``lead_deg`` every tick (flying); ``reset`` on the floor and at landing."""

    def __init__(self, max_lead_deg: float, tau_s: float = INTEGRAL_TAU_S) -> None:
        self.max_lead_deg = max_lead_deg
        self.tau_s = tau_s
        self._absorbed: float | None = None  # units, the need's low-pass
        self._last_t: float | None = None
        self.need: float | None = None  # units, last drag yaw need

    def reset(self) -> None:
        self._absorbed = self._last_t = self.need = None

    def lead_deg(self, est: Estimate, t: float, roll_units: float, pitch_units: float) -> float:
        """deg the firmware's yaw setpoint should lead the heading target now (``roll_units``
        / ``pitch_units``: the roll/pitch torque the onboard holds, command frame). Without
        a fresh need (no air estimate or motors) the last one stands."""
        need = self._need(est, roll_units, pitch_units)
        if need is not None:
            if self._absorbed is None or self._last_t is None:
                self._absorbed = need
            else:
                k = 1.0 - math.exp(-max(0.0, t - self._last_t) / self.tau_s)
                self._absorbed += (need - self._absorbed) * k
            self._last_t, self.need = t, need
        if self.need is None or self._absorbed is None:
            return 0.0
        lead = (self.need - self._absorbed) / (ATT_YAW_KP * RATE_YAW_KP)
        return max(-self.max_lead_deg, min(self.max_lead_deg, lead))

    @staticmethod
    def _need(est: Estimate, roll_units: float, pitch_units: float) -> float | None:
        air = est.air
        if air is None or est.motors is None:
            return None
        yaw = math.radians(est.yaw)
        c, s = math.cos(yaw), math.sin(yaw)
        body = (c * air.air_x + s * air.air_y, -s * air.air_x + c * air.air_y)
        return drag_yaw_units(est.motors, roll_units, pitch_units, body)
