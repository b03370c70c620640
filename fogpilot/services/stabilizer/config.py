"""Tunables of the stabilizer, in one frozen dataclass (units in every name or comment).

Firmware constants come from ``shared/reference/crtp.md`` (cf2 defaults): the fog needs
them to read integrator telemetry as a fraction of its range.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

CorrectionMode = Literal["off", "paper", "trim"]
CORRECTION_MODES: tuple[CorrectionMode, ...] = ("off", "paper", "trim")

# Firmware (crazyflie-firmware, platform cf2 defaults); limits are compile-time.
RATE_KP = 250.0  # motor units per deg/s, pid_rate.roll_kp / pitch_kp
RATE_KI_DEFAULT = 500.0  # motor units per deg, pid_rate.roll_ki / pitch_ki
RATE_I_LIMIT = 33.3  # deg, clamp of the stored rate integral
ATT_KP = 6.0  # deg/s per deg, pid_attitude.roll_kp
ATT_KI = 3.0  # deg/s per deg s
ATT_I_LIMIT = 20.0  # deg s
THRUST_CAP = 60000  # firmware caps commanded thrust here
ATT_YAW_KP = 6.0  # deg/s per deg, pid_attitude.yaw_kp
ATT_YAW_KI = 1.0  # deg/s per deg s, pid_attitude.yaw_ki
ATT_YAW_I_LIMIT = 360.0  # deg s, clamp of the stored attitude yaw integral


@dataclass(frozen=True)
class FlightConfig:
    """Flight logic: targets, their rate limits and the hold loops."""

    hover_height_m: float = 0.5
    altitude_step_m: float = 0.2  # per up/down gesture
    heading_step_deg: float = 30.0  # per left/right gesture (left = counter-clockwise)
    mirror: bool = False  # swap left/right (camera facing the user)
    min_height_m: float = 0.2
    max_height_m: float = 2.0
    z_rate_ms: float = 0.5  # altitude target slew, m/s
    yaw_target_rate_dps: float = 90.0  # heading target slew, deg/s
    yaw_accel_dps2: float = 180.0  # heading target acceleration limit, deg/s^2
    # On the floor during take-off the yaw target tracks the measured heading (see
    # ``FlightLogic._follow_floor_heading``), led by this (link + tick delay) ...
    floor_yaw_lead_s: float = 0.03
    floor_yaw_rate_dps: float = 120.0  # ... at a yaw rate of at most this (the envelope's)
    # ... until the centre of mass is this high (m): ~2 cm clear of the floor, more than
    # the ~1.8 cm a turn near full motors sags the drone (measured, 8 g @ 40 mm)
    floor_heading_height_m: float = 0.03
    z_accel_ms2: float = 1.0  # altitude target acceleration limit (flying), m/s^2
    z_accel_min_ms2: float = 0.1  # ... never below this, whatever the motor headroom
    z_headroom_use: float = 0.5  # fraction of the busiest motor's headroom a step may use
    # ... the headroom taken off the logged motors (the busiest one's offset above their
    # mean), not from the onboard integrals (False; also without motor telemetry)
    z_headroom_measured: bool = True
    z_brake_ms2: float = 1.5  # slowing a climb (thrust off) / speeding a descent, m/s^2
    # Lagging climb (``flight.approach_rate``): the drone still this far (m) below a target
    # at rest is damped toward a climb that brakes at ``z_approach_brake_ms2`` over the
    # rest, not toward zero speed (0 m: off)
    z_approach_lag_m: float = 0.05
    # An up stroke that comes while the take-off still climbs (a heavy drone late off the
    # floor) makes that climb the step's: ``climbing_to_goal`` holds there too, so the
    # drag-relief lean of a step's climb (``TrimConfig.relief_when_climbing``) applies.
    # Off by default: it meets steps but costs the heavy-end tilt margin. Measured over 100
    # runs (session 12, ``eval stabilization --modes off trim``): altitude steps met seed
    # 97 61/62 -> 63/64 (run 71 2.11 -> 1.92 s, run 31 now judged and met 1.98 s, run 96
    # now climbing, judged, 2.70 s), seeds 7, 107 identical (66/67, 68/70), 93 66/66, 1
    # 63/63, 99 67/67; heavy-end in-air peak tilt reduction 97 0.370 -> 0.322, 1 0.329 ->
    # 0.312, 93 ~0.31 -> 0.316, 99 0.326 -> 0.326 (the lean asked 4 deg; the estimator's
    # acceleration error made it 5.5 deg true; with ``TrimConfig.onboard_drift_comp`` 4.1-
    # 4.3 deg, but then 97:71 2.05 s and 93:58 2.04 s miss).
    late_takeoff_climb: bool = False
    z_approach_brake_ms2: float = 0.75
    # ... also while the target brakes into a goal above (``flight._lagging_climb``; its
    # brake not fed forward either). False: only once the target is at rest. Measured:
    # the capped climb of ``test_lagging_climb`` 1.58 -> 1.40 s; in the sim eval no effect
    # beyond +-0.02 s on the nine heavy runs probed (seeds 7/43/91/93: 7:97 2.06 -> 2.08,
    # 43:97, 93:71, 93:74, 91:84, 7:31/32/84/99 unchanged). Session 11, off alone over
    # 100 runs: seed 101 no run changed, but seed 97's 10 g attach runs 87 / 35 climbed
    # 1.62 -> 1.78 / 1.89 -> 1.94 s without it (counts equal), and with the brake lead
    # below (which feeds the brake 60 ms early, a lagging climb's too, without it) it is
    # what keeps that brake off a lagging climb: kept.
    z_approach_while_braking: bool = True
    # Flying an up step, the target's acceleration is fed forward this far (s) ahead of
    # the profile (``flight.profile_accel_ahead``; 0: as it happens): the drone answers a
    # thrust change ~60 ms late (half a tick, link, telemetry, the motors' 30 ms lag), so
    # the brake into the goal came late and it overshot the 2 cm band (bare drone 2.8 cm,
    # 10 g near full motors 2.7 cm: seed 101 run 84 2.04 s). 60 ms is that delay, not
    # tuned. Measured (``eval stabilization --runs 100 --modes off trim``, seeds 1/7/23/43/
    # 89/91/93/95/97/99/101; off flies the same flight logic, so it gains too): altitude
    # steps met 63/63, 66/67, 67/67, 68/68, 64/64, 64/64, 66/66, 66/66, 61/62, 67/67, 64/64
    # (before: equal but 101 63/64; run 84 2.04 -> 1.62 s; 7:97 2.07 s and 97:71 2.11 s
    # still missed); most steps 0.2-0.4 s faster (bare drone 0.88 -> 0.62 s), the slowest
    # change +0.06 s (91:74 1.53 -> 1.59 s; 43:97 1.92 -> 1.96 s); every heading step; no
    # flip; in-air heavy-end reduction 0.330/0.335/0.341/0.341/0.384/0.366/0.306/0.374/
    # 0.366/0.318/0.359 -> 0.329/0.344/0.347/0.350/0.386/0.374/0.310/0.381/0.370/0.326/
    # 0.366, whole flight 0.48-0.54 as before; no run's trim peak tilt up > 0.53 deg.
    z_brake_lead_s: float = 0.06
    land_rate_ms: float = 0.3  # descent of the target while landing, m/s
    landed_height_m: float = 0.06  # below this (while landing) the motors stop
    hover_thrust: float = 36500.0  # initial estimate (stock 27 g: 55 % of 65535), learnt
    z_kp: float = 60000.0  # units per m
    z_kd: float = 28000.0  # units per m/s
    z_ki: float = 30000.0  # units per m s, adapts the hover-thrust estimate
    hover_observer_rad_s: float = 3.0  # weight from the vertical speed (0: off), see hover
    # ... and, while holding a height (target at rest this long), a residual acceleration
    # beyond this over the window is a load arriving: the weight is taken at once (0: off).
    # 1 m/s^2 is a 10 % change of weight. Measured holding (seed 1, 9 runs without an
    # attachment, wind up to 1.3 m/s with gusts): the slope's median 0.14-0.20 m/s^2, its
    # largest 0.76, no catch; the 8 g attachment: 2.5 m/s^2, caught 40 ms after.
    load_catch_ms2: float = 1.0
    load_catch_window_s: float = 0.06
    load_catch_after_s: float = 0.5
    # The observer's collective under clipping: the thrust sent capped at 65535 minus the
    # busiest motor's offset (``flight.acting_collective``); False: minus the last
    # telemetry's excess, the previous setpoint's (a clipped climb's brake then read as
    # a load 10 % lighter, seed 7 run 97 with the session-10 mechanisms off; and after an
    # 8 g attachment, seed 7 run 21, two extra catches rang 50,900 -> 57,100 -> 47,100).
    # Measured (100 runs, off+trim, seeds 1/7/23/43/89/91/93): altitude 63/63, 66/67,
    # 67/67, 68/68, 64/64, 64/64, 66/66 (equal), heading all, no flip; 7:97 2.08 -> 2.07 s;
    # in-air heavy-end reduction 0.330/0.335/0.341/0.341/0.384/0.366/0.306 (seed 93 was
    # 0.323: run 58 now catches a steady 0.5 m/s^2 residual plus noise while clipped at
    # 8.08 s, 50,100 -> 45,600, and leans; not a thrust change of its own).
    hover_clip_from_offset: bool = True
    yaw_kp: float = 0.5  # deg/s per deg beyond the deadband: heading drift correction
    yaw_deadband_deg: float = 1.0  # heading error the drift correction leaves alone
    # Cancel the firmware's attitude yaw integral (mirrored from the setpoints sent) by
    # moving its setpoint against it (see ``FlightLogic.track_setpoint``); False: off.
    yaw_integral_cancel: bool = True
    yaw_lead_return_dps: float = 5.0  # out of flight the yaw lead (``yawdrag``) returns
    velocity_kp_deg: float = 6.0  # deg of tilt per m/s of horizontal speed (damping)
    velocity_tilt_max_deg: float = 8.0
    min_flying_thrust: float = 15000.0
    takeoff_climb_ms: float = 0.4  # target slew during take-off
    liftoff_height_m: float = 0.05  # below this during take-off, thrust at least ...
    liftoff_boost: float = 1.15  # ... this many times the hover-thrust estimate
    liftoff_ramp_per_s: float = 10000.0  # hover estimate climb while stuck on the floor
    touchdown_s: float = 0.3  # flying, resting below liftoff_height_m this long: touched down


@dataclass(frozen=True)
class EnvelopeConfig:
    """Safety envelope applied to every outgoing setpoint."""

    max_tilt_deg: float = 20.0  # commanded roll/pitch
    max_yawrate_dps: float = 120.0
    max_thrust: int = THRUST_CAP
    thrust_slew_per_s: float = 150000.0  # units/s (0 -> full in ~0.4 s)
    tilt_slew_dps: float = 300.0  # commanded roll/pitch slew
    stop_tilt_deg: float = 60.0  # measured tilt beyond this -> stop the motors
    gesture_stale_s: float = 1.0  # heartbeat is >= 3 Hz
    telemetry_stale_s: float = 0.3
    failsafe_descent_thrust: float = 2500.0  # below the hover estimate while blind, units
    failsafe_descent_ms: float = 0.25  # blind: the deficit lasts until this sink rate, m/s
    failsafe_cut_s: float = 5.0  # blind for this long after going stale -> motors off
    telemetry_resume_s: float = 3.0  # telemetry back within this (and airborne): resume
    gesture_land_after_s: float = 2.0  # gesture input lost this long (after holding): land
    failsafe_land_rate_ms: float = 0.4  # descent of the target in a failsafe landing, m/s


@dataclass(frozen=True)
class TrimConfig:
    """Outer trim estimator and rate-gain adaptation (mode ``trim``)."""

    saturation_fraction: float = 0.7  # |integral| / limit that counts as "near the limit"
    lookahead_s: float = 0.3  # predict the integral this far from its slope (early raise)
    ki_target_fraction: float = 0.7  # raise ki until the onboard torque sits here
    att_fraction: float = 0.8  # attitude integral output / its 60 deg/s limit: running out
    ki_ramp_per_s: float = 150.0  # ki slew: at the clamp the output rises <= 5,000 units/s
    # While the busiest motor has no margin (the mixer clips the collective) off the floor,
    # ki slews back to stock: the drone leans and drifts toward the load, and the rotor
    # drag of the drift relieves the busiest motor (``gains``). Relaxing after heavy
    # take-offs too (they clip after lift-off and lean the same way) cost the heavy-end
    # flight peak tilt reduction (seed 1: 0.51 -> 0.24 at 1500/s), hence
    # ``relax_needs_catch``: only in a flight where the hover observer caught a load
    # arriving (a weight step while holding a height, ``hover``). The 11 deg attach peaks
    # once blamed on the relax came from the load detector's ki jump afterwards (see
    # ``ki_step_max_units``). Measured then on six attach runs of seeds 1/7/23 (slowest
    # step / flight peak tilt): 1500/s 2.33 s / 6.3 deg, 3000/s 2.18 s / 6.9 deg, 6000/s
    # 1.94 s / 7.9 deg (stock ~10); over 100 runs 6000/s met one more altitude step on
    # seeds 1 and 23 and lowered the heavy-end flight peak tilt reduction 0.51 -> 0.43,
    # 0.56 -> 0.50 (target >= 0.30).
    # Off by default since the drag-relief lean (``relief_speed_ms``): the relax's lean and
    # drift toward the load were what freed the motor, and the lean now comes commanded,
    # held by the raised gain, without the relax's tilt transient (attach runs of seeds
    # 1/7/23: flight peak 7.4-7.9 -> 5.9-6.6 deg; the relax on top of the lean: 9.9 deg).
    ki_relax_per_s: float = 0.0
    relax_needs_catch: bool = True  # False: relax whenever clipped (also heavy take-offs)
    relax_margin_units: float = 2000.0  # ... i.e. the busiest motor's margin is below this
    relax_after_s: float = 0.0  # ... for this long
    ki_step_max_units: float = 3000.0  # in flight a ki jump may step the torque this much
    ki_send_every_s: float = 0.1  # at most one write per axis this often while ramping
    # The integral *range* stops growing at 1200 (1200 x 33.3 = 40,000 > the +-32,767 rate
    # output range) but its wind-up speed does not: the radio allows up to 2000.
    ki_max: float = 2000.0
    param_retries: int = 2  # a refused gain write is retried this often, then given up
    param_retry_s: float = 0.2
    trim_gain_per_s: float = 1.5  # deg of trim per deg s of attitude error
    trim_max_deg: float = 12.0  # anti-windup clamp
    trim_leak_s: float = 3.0  # decay time constant while the onboard has room
    error_deadband_deg: float = 2.0  # without integrator telemetry: "saturated" beyond this
    takeoff_ff_decay_s: float = 0.6  # learnt trim fed forward after take-off, decays
    takeoff_ff_z_m: float = 0.03  # ... from when the centre of mass is this high, m
    # Measured (tuning seeds): feeding the learnt trim forward after lift-off adds to what
    # the integrators wound up on the floor and raised the take-off peak (8.0 -> 12.1
    # deg at 8 g / 42 mm), so it is off; the learnt trim still preloads ki.
    takeoff_ff_scale: float = 0.0  # fraction of the learnt trim fed forward
    ground_tilt_deg: float = 1.5  # tilt on the floor during take-off: an off-centre load
    ground_ki: float = 1200.0  # ... then rate ki at least this (0: no ground detection)
    load_tilt_deg: float = 2.0  # in flight, a low-passed tilt error beyond this: a new load
    load_ki: float = 1200.0  # ... then rate ki at least this
    torque_lpf_s: float = 1.0  # low-pass of the onboard output used to learn the trim
    # Take-off (see ``takeoff``): rate ki preset on the floor, where the integrals are zero
    # and a gain step is harmless; restored on landing. A load arriving in flight is then
    # caught 2.4x faster from its first millisecond (the fog needs >= 30 ms to react).
    takeoff_ki: float = 2000.0  # 0: stock ki until a load is detected
    spool: bool = True  # tilt-paced thrust ramp on the floor until lift-off
    spool_fraction: float = 0.75  # fast spool to this x the hover estimate: no foot lifts
    spool_rate_per_s: float = 30000.0  # ramp above it while level, units/s
    spool_tilt_deg: float = 2.0  # pivot tilt at which the ramp stops (reverses beyond)
    spool_floor_tilt_deg: float = 3.0  # resting tilt taken as the floor's, at most
    spool_liftoff_m: float = 0.02  # centre of mass this far above its resting height: off
    # (or a quarter of it while rising at > 3 cm/s); the weight is the thrust this long ago
    spool_liftoff_lag_s: float = 0.15
    spool_timeout_s: float = 8.0  # no lift-off by then (motors cannot level it): abort
    spool_abort_tilt_deg: float = 12.0  # lifted but tipping this far near the floor: abort
    spool_clear_m: float = 0.1  # ... until this high above the floor, m
    spool_clear_s: float = 2.0  # ... or this long after lift-off
    # Spooling on the floor, the setpoint cancels the onboard attitude integrals' share of
    # the rate demand (``correction.floor_attitude``): the pinned frame cannot turn, so that
    # share (3.4 deg/s after the pivot, seed 1 run 32) only wound the rate integral ~2,700
    # units past the airborne need, all of it off the busiest motor's lift margin. Off:
    # measured with the yaw unload below over 100 runs of seeds 1/7/23/43, it met 59/59,
    # 61/63, 65/65, 62/63 altitude steps and 65/66 heading steps on seed 43 (a turn's
    # overshoot at the band edge), the unload alone 58/59, 62/63, 65/65, 62/63 and every
    # heading step (before both: 57/59, 62/63, 64/65, 63/63); alone it met seed 23 run 84
    # but not the other three take-offs it was meant for (seed 1 runs 32/97, seed 7 run 97).
    floor_att_cancel: bool = False
    # ... but once the spool has reached the thrust cap on the floor (``SpoolUp.pinned``),
    # on. There the frame sits level on its feet at the most thrust the fog may send, and
    # the attitude integral the pivot left (-3.6 deg/s, seed 26 run 97: 10 g @ 30 mm, 0.8
    # m/s wind, busiest motor at 99.5 %) asks for a roll rate the pinned frame cannot make:
    # the rate integral (ki 2000) wound ~7,000 units/s past the airborne need, to -65,000,
    # the mixer took it out of the collective (the busiest motor's margin -20,000) and the
    # drone never left the floor (8 s: take-off aborted; every step missed). With the
    # cancel the rate loop answers the pivot tilt alone -- a pinned level frame holds its
    # integral, a frame tipping toward the light side (integral past the need) unwinds it.
    # Only when pinned: runs that lift before the cap are untouched.
    floor_att_cancel_pinned: bool = True
    # On the floor during a take-off the yaw target sits behind the heading by this (deg per
    # 1000 units of the firmware's yaw command read off the motors, at most the max): the
    # firmware's yaw loop pulls its command, wound up against the floor spin, toward zero
    # (``TrimCorrection.floor_yaw_offset``; 0: off; not in a touchdown's relift, see
    # ``FlightLogic._floor_yaw_unload``). Measured over 100 runs of seeds 1/7/23/43: 58/59,
    # 62/63, 65/65, 62/63 altitude steps met (0: 57/59, 62/63, 64/65, 63/63; seed 43 run 97
    # now hovers before the step and climbs it from rest in 3.9 s), every heading step.
    floor_yaw_unload_deg: float = 8.0
    floor_yaw_unload_max_deg: float = 10.0
    # ... low-passed over this (s; 0: at once). With the firmware's yaw kp the unload is a
    # loop of gain ~5.8 with ~40 ms of delay: at once it rings at the floor target's rate
    # limit (+-1,750 units of yaw on the motors, 80 ms period, every take-off; a low-pass
    # of tau puts the crossover near 5.7 / tau rad/s, 45 deg of phase margin from ~0.25 s).
    # Off: at 0.3 (0.05-0.1 alike) the ringing is gone (bare drone: +-60 units) and seed 1
    # met the same steps (59/59, 61/61, no flip; runs 32 / 97 1.95 -> 1.80 / 1.58 -> 1.28
    # s), but its seven 9 g arm-axis take-offs (not holdable by the firmware) then peak at
    # 16.8-18.1 deg instead of 8.7-11.1: the ringing, clipping the two full motors, had
    # held them on the floor ~3.5 s longer; heavy-end flight reduction 0.418 -> 0.405.
    floor_yaw_unload_lpf_s: float = 0.0
    # Thrust priority (see ``priority``): the commanded tilt (velocity damping) fades out
    # as the busiest motor's margin before the mixer clips falls below this (0: off).
    # Why not 6500 (~10 % of a motor), as before: a 10 g drone at 95-98 % of its motors
    # hovers with a margin of ~1,500-3,500 units, so it kept only 20-50 % of its damping
    # and rode the turbulence (Dryden sigma 0.3-1 m/s even where the mean wind was ~0):
    # over the windy 10 g @ 20-30 mm runs it drifted 2-3x as far as onboard-only (mean
    # 6.7 / 4.2 / 5.9 m on seeds 1 / 23 / 7, off 2.6 / 2.0 / 2.0 m), mostly downwind.
    # Measured at 3000 (``eval stabilization --runs 100 --modes off trim``, seeds 1 / 23 /
    # 7 / 26): the same steps met (alt 60/61, 65/66, 63/66, 62/65; heading 62/63, 67/67,
    # 67/67, 66/66), six altitude steps 0.15-0.31 s faster and two slower (seed 7 run 32
    # 1.54 -> 1.67 s, seed 26 run 84 1.00 -> 1.27 s), no flip where holdable, heavy-end
    # flight peak tilt reduction 0.405 / 0.487 / 0.471 / 0.414 (6500: 0.416 / 0.485 /
    # 0.462 / 0.438), that drift 5.2 / 3.1 / 4.6 / 4.1 m (lifted runs), 8 g attached in
    # hover 3.3 / 1.3 / 2.6 / 2.9 m (6500: 3.8 / 1.8 / 2.9 / 3.3). At 1500 one more step
    # was lost (seed 23 run 97, tuning probe) for little more drift gained.
    priority_full_margin: float = 3000.0  # units, ~5 % of a motor
    priority_lpf_s: float = 0.3  # low-pass of that margin, s
    # ... the margin being the smaller of the momentary one and the busiest motor's at the
    # hover thrust (``priority.hover_margin``; False: the momentary one alone): a brake's
    # thrust cut is not room for tilt. Measured alone on the five altitude steps missed at
    # the start of session 10 (seed:run 7:97, 43:97, 91:84, 93:71, 93:74): 2.17 / 2.07 /
    # 2.02 / 2.20 / 2.10 -> 2.15 / 2.45 / 1.16 / 2.02 / 1.73 s (43:97 had climbed on the
    # drift the brake-time damping gave it by accident); with everything else of this
    # session on, off instead made 7:32 1.64 -> 1.47 s and 7:99 1.26 -> 1.07 s (met
    # either way). Seed totals: see ``relief_when_climbing``. Session 11, off alone (100
    # runs, near-full-motor runs rerun): seed 1 lost run 84 (1.96 -> 2.02 s), in-air
    # heavy-end reduction 0.330 -> 0.316; seed 101 gained run 84 (2.04 -> 1.59 s: the
    # brake-time tilt leaned it into relieving air by accident) and seed 97 run 19 (2.89 s,
    # not judged -> 1.69 s judged); seed 93 lost run 74 (1.73 -> 2.08 s); the other eight
    # equal; in-air reduction within +-0.005 elsewhere. Kept.
    priority_hover_margin: bool = True
    # Air-relative damping (``airspeed``): the tilt the thrust priority takes away from the
    # station keeping goes to damping the air-relative velocity the accelerometer
    # measures -- only its part that loads the busiest motor (``air_tilt_loading_only``):
    # the rotor drag of an air velocity puts pitch, roll and yaw torque on an off-centre
    # load, onto the busiest motor in one half-plane of directions and off it in the other
    # (statics: 1-5 % of a motor per m/s), so the drone is steered out of the loading
    # direction and left free in the relieving one. deg of tilt per m/s (0: off), clamped
    # per axis. Measured at 6 with the yaw lead below over 100 runs of seeds 1/7/23/43:
    # 59/59, 62/63, 65/65, 62/63 altitude steps (off: 58/59, 62/63, 65/65, 62/63; seed 1
    # run 32 2.58 -> 1.95 s met, seed 7 run 97 4.60 -> 2.25 s, seed 43 run 97 3.55 -> 2.41
    # s), every heading step, no flip, heavy-end flight peak tilt reduction 0.418 / 0.462 /
    # 0.485 / 0.503 (off 0.425 / 0.473 / ~0.50 / 0.510). Damping the whole air velocity
    # (loading-only False) lost seed 7 run 84 (1.82 -> 3.35 s: its drift toward the load
    # relieved the motor) and 7 points of the seed 1 tilt reduction. Without the yaw lead
    # seed 1 run 32 ended its heading step 1.9-2.1 deg short 1.5 s after the stroke
    # (``test_heavy_drones_turn_the_step_from_where_they_point``): the damping held its air
    # velocity ~0.5 m/s lower along the pre-turn loading direction, which after the turn
    # lay across the load -- a different rotor-drag yaw torque (see ``yawdrag``), not a
    # starved mixer (no clipping in the turn; the firmware's mixer keeps the yaw split).
    air_tilt_kp_deg: float = 6.0
    air_tilt_max_deg: float = 8.0
    # ... weighted by the estimated wind speed: 0 up to ``air_tilt_wind_from_ms``, 1 from
    # ``air_tilt_wind_full_ms``. In still air the air velocity is the ground velocity, and
    # a loaded drone's drift toward its load (after a clipped climb) is rotor drag that
    # relieves the busiest motor: damping it slowed such climbs (seed 1 runs 73 / 99:
    # 8 g attached in hover, 1.89 -> 3.92 s, 1.88 -> 2.00 s at 6 deg per m/s ungated, whole
    # air velocity).
    air_tilt_wind_from_ms: float = 0.3
    air_tilt_wind_full_ms: float = 0.8
    air_tilt_loading_only: bool = True  # damp only the part that loads the busiest motor
    # ... that motor (its loading direction) picked in the static hover, as the relief
    # lean's (``relief_static_band``; False: by command). Measured with it, see there.
    air_tilt_static: bool = True
    # Yaw lead (``yawdrag``): flying, the firmware's yaw setpoint leads the heading target by
    # the change of the yaw command the rotor drag on the load needs (air estimate and the
    # centre of mass the onboard's trim implies) that its rate integral has not yet taken
    # over, at most this (deg; 0: off). Seed 1 run 32 (10 g in 1.2 m/s turbulent wind):
    # the fog's drag yaw need follows the physics' within 206 units rms (its own spread
    # 1,280); the turn 1.5 s after the stroke 28.15 -> 30.00 deg with the damping, 29.14 ->
    # 30.52 without; run 6 29.70 -> 30.44. Step counts: see ``air_tilt_kp_deg``.
    yaw_drag_lead_max_deg: float = 4.0
    # Drag-relief lean (``relief``): in a flight where a load was caught arriving, the tilt
    # the thrust priority takes from the station keeping holds an air velocity of this
    # (m/s; 0: off) along the direction whose rotor drag relieves the busiest motor ...
    # Measured on the 29 attach runs of seeds 7/23 (with ``ki_relax_per_s`` 0 and the
    # measured climb headroom, ``FlightConfig.z_headroom_measured``): 1.0 m/s (kp 2, max 4)
    # met 20/24 judged steps, 1.25 (kp 4, max 6) 23/24, flight peak tilt mean 6.1 deg,
    # drift 4.7 m; 1.5 m/s also 23/24, 6.8 deg, 5.6 m (the brake from it tilts more).
    # Over 100 runs (true-air judging; before: relax on, headroom from the integrals):
    # altitude steps met seed 1 60/61 -> 63/63, 7 63/66 -> 66/67, 23 65/66 -> 66/67, fresh
    # 11 63/68 -> 67/68, 14 60/62 -> 62/62; every heading step before and after; no flip;
    # heavy-end flight peak tilt reduction 0.42/0.46/0.49/0.46/0.51 -> 0.49/0.52/0.54/
    # 0.52/0.56. The cost: drift in the attach conditions 1.3-3.8 -> 3.1-7.7 m.
    # With ``onboard_drift_comp`` on, 1.5 restores the air speed the biased lean used to
    # reach (see there); measured only with it. Session 13, 1.5 with the static directions
    # (``relief_static_band``) and no compensation: seed 107 run 48 2.02 -> 1.84 s (69/70),
    # 97:35 1.89 -> 1.74 s, but seed 107's in-air heavy-end reduction 0.341 -> 0.292
    # (10 g attach flight peak median 5.9 -> 6.8 deg): kept at 1.25.
    relief_speed_ms: float = 1.25
    relief_kp_deg: float = 4.0  # ... plus this many deg per m/s still missing
    relief_max_deg: float = 6.0  # ... at most this tilt
    # The relief direction relieves the motors that are busiest in the static hover (the
    # weight held at zero torque about the centre of mass the onboard's held torque
    # implies), each within this fraction of the largest share weighted 1 - gap / band
    # (``airspeed.static_share_weights``; 0: the busiest by command, as before). By
    # command, a load near the axis between two motors flipped the direction whenever
    # the firmware's own torque made the other one the higher: seed 89 run 74 (10 g at
    # (30, -1) mm) leaned +-5 deg in roll every 60 ms, the mean motor swinging 0.72-0.81
    # with the busiest pinned. 0.05: what the relief's own drag moves a motor at 1-1.5 m/s
    # (1-5 % per m/s), so motors that close would trade places under it; 0.02-0.1 gave the
    # same single runs, 0.2 slowed 107:48 2.02 -> 2.04 s. Measured with ``air_tilt_static``
    # (session 13; trim re-flown on the 8 g+ holdable runs of 100, the light and
    # unholdable runs unchanged -- 0 of 40 light runs changed on a full seed-89 re-fly):
    # altitude steps met seeds 1/7/23/43/89/91/93/95/97/99/101/103/107 63/63, 66/67,
    # 67/67, 68/68, 64/64, 64/64, 66/66, 66/66, 62/62 (was 61/62: run 71 2.11 -> 1.93 s),
    # 67/67, 64/64, 65/65, 68/70 (all as before otherwise; 43 steps faster, 4 slower by
    # <= 0.03 s; attach climbs 1.5 -> 1.0-1.1 s: 89:74 1.47 -> 1.04, 93:74 1.73 -> 1.05);
    # every heading step; no flip; heavy-end in-air peak tilt reduction 0.329 -> 0.331,
    # 0.344 -> 0.344, 0.347 -> 0.349, 0.350 -> 0.353, 0.386 -> 0.396, 0.374 -> 0.375,
    # 0.310 -> 0.312, 0.381 -> 0.392, 0.370 -> 0.371, 0.326 -> 0.338, 0.366 -> 0.374,
    # 0.366 -> 0.366, 0.324 -> 0.341 (whole flight equal or up, 0.478-0.539); seed 89
    # attach drift median 5.31 m (8 g) / 5.71 m (10 g), unchanged.
    relief_static_band: float = 0.05
    # False: in any flight (heavy take-offs too, in wind). Measured on the heavy carried
    # conditions (8 g still air, 10 g @ 20-30 mm in wind) of seeds 1/7/23: 42/43 judged
    # steps met either way (seed 7 run 97 2.29 -> 2.00 s), flight peak tilt mean 3.4 ->
    # 4.6 deg, max 10.6 -> 16.0 deg, drift 2.9 -> 4.0 m: the heavy-end tilt is worth more.
    relief_needs_catch: bool = True
    # ... but also, without a catch, in the climb of an up stroke until within
    # ``FlightConfig.z_approach_lag_m`` of its goal (``FlightLogic.climbing_to_goal``,
    # ``correction._relief_tilt``), at most ``relief_climb_max_deg``: there the climb is
    # what the flight needs and rotor drag is all a full motor has to give. Measured over
    # 100 runs (``eval stabilization --runs 100 --modes off trim``), session 10's start ->
    # all its mechanisms on: altitude steps met seed 1 63/63 -> 63/63, 7 66/67 -> 66/67
    # (run 97 2.17 -> 2.08 s), 23 67/67 -> 67/67, 43 67/68 -> 68/68, 89 64/64 -> 64/64,
    # 91 63/64 -> 64/64, 93 64/66 -> 66/66; every heading step; no flip; heavy-end peak
    # tilt reduction in the air 0.313/0.356/0.368/0.362/0.425/0.380/0.362 -> 0.329/0.335/
    # 0.340/0.341/0.383/0.365/0.323 (whole flight 0.45-0.54 -> 0.48-0.54). The lean in
    # any climb to a goal > 5 cm above (the take-off's end too) at 6 deg: seeds 7/43 met
    # 67/67, 68/68 but the in-air reduction fell to 0.291/0.292 (target >= 0.30); only
    # after an up stroke, 6 deg: 7:97 2.07 s, 7:31/83/84 peaks 3.9-5.0 deg (2.5-3.5
    # without); at 3 deg 43:97 1.96 s, 7:97 2.10 s. Lean only while lagging the profile
    # by > 5 cm: 7:97 2.08, 43:97 2.43 s (it comes too late to build the air speed).
    # Everything else on, this off (seeds 1/7/43/93): 63/63, 66/67 (7:97 2.20 s), 67/67
    # (43:97 then not judged: its true-air bound 2.08 s), 65/66 (93:71 2.02 s); in-air
    # reduction 0.374/0.355/0.371/0.359 -- the lean costs 0.02-0.045 of it. Session 11,
    # off alone over the 11 tuning seeds: 43:97 1.92 -> 2.38 s (then out of the judged set,
    # true-air bound 2.08 s), 7:97 2.07 -> 2.18 s, 101:84 2.04 -> 1.78 s; other counts
    # equal; in-air reduction 0.330/0.335/0.341/0.341/0.384/0.366/0.306/0.374/0.366/0.318/
    # 0.359 -> 0.376/0.355/0.368/0.371/0.423/0.360/0.338/0.397/0.388/0.361/0.366 (seeds
    # 1/7/23/43/89/91/93/95/97/99/101). Kept: a step lost outweighs the tilt margin.
    relief_when_climbing: bool = True
    relief_climb_max_deg: float = 4.0  # ... that lean (no catch) at most this tilt
    # The air damping plus the relief lean: their sum's magnitude at most the larger of
    # ``air_tilt_max_deg`` and ``relief_max_deg`` (``correction._air_sum``; False: unclamped).
    # Measured with the lean while climbing at 6 deg: seed 7 run 97 flight peak 15.5 ->
    # 11.1 deg (step 1.93 -> 1.95 s); the other four target runs unchanged.
    air_sum_clamp: bool = True
    # The setpoint carries the onboard estimate's error while the drone accelerates
    # (``onboarddrift``: the stock complementary filter reads a horizontal acceleration as
    # tilt), so the true tilt is the one the fog asks for; the trim compares the command
    # with the true attitude. ``onboard_kp_per_s``: the stock sensfusion6 Kp (0.4). The
    # model matches the sim firmware's estimate to 0.08-0.11 deg RMS (2.9/1.0 deg without,
    # seed 7 run 97 / 107 run 48). Off by default: it raises the heavy-end tilt margin but
    # costs steps. Measured over 100 runs (session 12, with relief_speed_ms 1.5, which
    # keeps the attach climbs: with 1.25 seed 97 run 35 went 1.89 -> 2.16 s): altitude
    # steps met seed 7 66/67 -> 66/67, 97 61/62 -> 62/63, 107 68/70 -> 69/70 (run 6 2.02 ->
    # 1.76 s), 93 66/66 -> 64/66 (runs 48 1.49 -> 2.18 s, 58 1.98 -> 2.34 s: a 0.5 deg
    # lean the estimate's error gave by accident relieved the busiest motor), 1 63/63 ->
    # 63/63, 99 67/67 -> 67/67; heavy-end in-air peak tilt reduction 0.344 -> 0.377, 0.370
    # -> 0.387, 0.324 -> 0.333, 0.31 -> 0.322, 0.33 -> 0.363, 0.33 -> 0.336 (seed 7 run 97's
    # peak 10.7 -> 7.9 deg). Only the part of the true tilt past the fog's 8 deg limit
    # (7:97: 8.2 deg, step 2.07 -> 2.14 s) or relief_kp_deg 8 instead (97:35 2.01 s, 97:22
    # 1.47 -> 1.68 s) did not do better.
    # Session 13, with ``relief_static_band``: 89:74 1.05 s and 93:48 1.03 s, no longer
    # lost (the attach climbs had lived on the accidental lean because the by-command
    # relief direction flipped); still lost with relief_speed_ms 1.5: 7:97 2.17, 107:48
    # 2.08, 93:58 2.34 (a take-off climb, no relief lean there), 97:71 2.00 s (without it
    # 2.07, 2.02, 1.98, 1.93), 107:6 met (2.02 -> 1.76 s). Withholding it while the relief
    # lean acts: 107:6 1.76 s, but 93:58 2.34, 97:71 2.00 s; while the thrust priority
    # acts: 107:6 1.80, 93:58 2.01, 97:71 1.99 s (single runs). Off.
    onboard_drift_comp: bool = False
    onboard_kp_per_s: float = 0.4
    # ... only while holding a height: none in the take-off, in an up stroke's climb
    # (``FlightLogic.climbing_to_goal``) or while the relief lean acts. Why: holding, the
    # error feeds itself (a lean the firmware does not see accelerates the drone, which
    # grows the error: seed 107 run 6 drifted 17 m and sagged 5 cm before its step); in a
    # climb at the thrust cap the tilt serves the air speed whose rotor drag relieves the
    # busiest motor, and the error's extra lean along the acceleration builds it sooner.
    # Single runs (with the static directions): 107:6 2.02 -> 1.87 s, 7:97 2.07 -> 2.09,
    # 107:48/93:58/97:71/97:35/89:74/93:48 unchanged. Over 100 runs (trim re-flown, all
    # runs; against the static directions alone): seed 107 68/70 -> 69/70 (run 6 1.87 s),
    # 7 66/67 -> 66/67 (run 97 2.09 s), 97 62/62 -> 62/63 (run 19 newly judged, 2.06 s);
    # in-air heavy-end reduction 0.341 -> 0.332, 0.344 -> 0.333, 0.371 -> 0.363 (107:97
    # peak 6.8 -> 8.6 deg: the setpoint steps by the whole error when the phase changes;
    # ramped over 0.5 s: 7.4 deg, but 93:58 2.01 s). Off.
    onboard_drift_hold_only: bool = False


@dataclass(frozen=True)
class ThrustLockConfig:
    """Take-off thrust the drone does not run (see ``thrustlock``)."""

    detect_s: float = 0.4  # telemetry latency is 10-100 ms; the motors answer in one tick
    min_thrust: float = 10000.0  # units sent, well above the firmware's 1000 floor
    idle_thrust: float = 1000.0  # units reported: the firmware treats less as zero
    retries: int = 3  # handshakes per take-off command before it is aborted
    fresh_s: float = 0.1  # telemetry older than this decides nothing


@dataclass(frozen=True)
class StabilizerConfig:
    """Everything the stabilizer logic needs."""

    correction: CorrectionMode = "trim"
    flight: FlightConfig = FlightConfig()
    envelope: EnvelopeConfig = EnvelopeConfig()
    trim: TrimConfig = TrimConfig()
    thrust_lock: ThrustLockConfig = ThrustLockConfig()
    paper_min_estimate_deg: float = 1.0  # |E| below this: delta undefined, taken as 0
