"""Drag-relief lean of mode ``trim``: near full motors, fly into the air that lifts the load.

Why: a load that arrives in hover near the motors' limit (8 g @ 40 mm: the busiest motor
at 99.8 % in a level, torque-free hover) leaves the drone no collective to stop the sag
it caused, let alone to climb, except what rotor drag gives back. The drag of the air
through the rotors (``F = -k_d * sum(omega) * v_air``) acts at the rotor plane, above and
beside the off-centre centre of mass, so its torque carries part of the load's torque in
one half-plane of air directions and adds to it in the other (``airspeed``, statics: 1-5
% of a motor per m/s). Drifting toward the load at ~0.9 m/s gave seed 1 run 47 a true-air
climb bound of 1.5 s where still air allows 4.8 s. That drift used to come by accident:
the rate gain's relax let the drone lean, and the firmware's attitude integral then
levelled it, so the drift decayed while the drone still sank (measured, trim: 0.5 ->
0.235 m between the attachment at 3 s and the step at 5 s, the step then 2.65 s).

How: the tilt the thrust priority takes away from station keeping (``priority``) goes,
in a flight where a load was caught arriving, to holding an air velocity of
``relief_speed_ms`` along the direction whose drag relieves the busiest motor
(``airspeed.drag_load_direction``'s opposite): the tilt that holds that speed against the
drag (``atan(v / drag_scale)``, the drag over the weight) plus ``relief_kp_deg`` per m/s
still missing, clamped. Leaning toward the load frees the busiest motor at once (less
counter-torque), and the drift then keeps it free. Time-free: a function of one estimate.
"""

from __future__ import annotations

import math

from fogpilot.services.stabilizer.airspeed import drag_load_direction, drag_scale, tilt_against
from fogpilot.services.stabilizer.estimate import Estimate


def relief_tilt(
    est: Estimate,
    roll_units: float,
    pitch_units: float,
    speed_ms: float,
    kp_deg: float,
    max_deg: float,
    static_band: float = 0.0,
) -> tuple[float, float]:
    """(roll, pitch) deg (command frame) that drives the air velocity toward ``speed_ms``
    along the busiest motor's relieving direction; ``roll_units`` / ``pitch_units``: the
    torque the onboard holds (mixer units, command frame), which places the load. Level
    without motor telemetry, velocity or with ``speed_ms`` <= 0. ``static_band``: motors
    this close to the busiest in the static hover share the direction
    (``airspeed.drag_load_direction``)."""
    if speed_ms <= 0.0 or est.motors is None:
        return 0.0, 0.0
    load = drag_load_direction(est.motors, roll_units, pitch_units, static_band)
    scale = drag_scale(est.motors)
    if load is None or scale is None:
        return 0.0, 0.0
    if est.air is not None:
        vx, vy = est.air.air_x, est.air.air_y
    elif est.vx is not None and est.vy is not None:
        vx, vy = est.vx, est.vy
    else:
        return 0.0, 0.0
    yaw = math.radians(est.yaw)
    gx = math.cos(yaw) * load[0] - math.sin(yaw) * load[1]
    gy = math.sin(yaw) * load[0] + math.cos(yaw) * load[1]
    relieving = -(vx * gx + vy * gy)  # m/s along the relieving direction
    hold = math.degrees(math.atan(speed_ms / scale))
    tilt = max(0.0, min(max_deg, hold + kp_deg * (speed_ms - relieving)))
    # tilt_against accelerates against (gx, gy): along the relieving direction.
    return tilt_against(gx, gy, est.yaw, tilt, max_deg)
