"""Flight logic: arm/take-off/land/stop/disarm, altitude and heading hold, gesture targets.

Frames and signs: angles in deg as cflib's ``send_setpoint`` takes them; yaw positive
counter-clockwise seen from above (firmware); z in m, up. The firmware negates the
yaw rate it receives from ``send_setpoint`` (``crtp.md``), so a counter-clockwise turn is
sent as a *negative* yaw rate (``YAWRATE_SIGN``). Time is an argument in s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from fogpilot.schemas.messages import Action, Gesture
from fogpilot.services.stabilizer.config import (
    ATT_YAW_I_LIMIT,
    ATT_YAW_KI,
    ATT_YAW_KP,
    RATE_KP,
    THRUST_CAP,
    FlightConfig,
)
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.hover import HoverObserver

FlightState = Literal["idle", "armed", "takeoff", "flying", "landing", "stopped"]
Kind = Literal["attitude", "stop"]
AIRBORNE: frozenset[str] = frozenset({"takeoff", "flying", "landing"})
GRAVITY_MS2 = 9.81
MOTOR_FULL = 65535.0  # motor command at full thrust
CLIP_EXCESS = 200.0  # units of thrust the mixer takes off beyond rounding: clipping
YAWRATE_SIGN = -1.0  # firmware yaw rate = -(send_setpoint yawrate)
# Tilt that accelerates the drone along +x / +y of its body (cflib convention): pitch
# positive is nose down (forward), roll positive is right side down (toward -y).
PITCH_FORWARD = 1.0
ROLL_LEFT = -1.0


@dataclass(frozen=True, slots=True)
class Command:
    """One setpoint before the envelope: deg, deg/s (cflib sign), thrust units."""

    kind: Kind
    roll: float = 0.0
    pitch: float = 0.0
    yawrate: float = 0.0
    thrust: float = 0.0


def slew(current: float, goal: float, max_step: float) -> float:
    """Move ``current`` toward ``goal`` by at most ``max_step``."""
    return current + max(-max_step, min(max_step, goal - current))


def profile(
    target: float,
    rate: float,
    goal: float,
    max_rate: float,
    max_accel: float,
    dt: float,
    max_brake: float | None = None,
) -> tuple[float, float]:
    """Move ``target`` toward ``goal`` with its rate limited to ``max_rate``, its speeding
    up to ``max_accel`` and its slowing down to ``max_brake`` (default ``max_accel``)
    (units, units/s, units/s^2; s): the rate starts to fall in time to arrive at rest, so
    the drone, which lags the target, does not overshoot the way it does after a
    constant-rate slew that stops dead. Returns (target, rate)."""
    if dt <= 0.0:
        return target, rate
    brake = max_accel if max_brake is None else max_brake
    error = goal - target
    # Braking distance reachable from here: the rate that still stops at the goal.
    wanted = math.copysign(min(max_rate, math.sqrt(2.0 * brake * abs(error))), error)
    speeding = abs(wanted) > abs(rate) and wanted * rate >= 0.0
    rate = slew(rate, wanted, (max_accel if speeding else brake) * dt)
    step = rate * dt
    if abs(step) >= abs(error) or abs(error) < 1e-6:
        return goal, 0.0
    return target + step, rate


def profile_accel_ahead(
    target: float,
    rate: float,
    limits: tuple[float, float, float, float, float],
    lead_s: float,
) -> float:
    """The acceleration (units/s^2) ``profile`` will give the target ``lead_s`` from now,
    stepping it forward from (``target``, ``rate``) with ``limits`` = (goal, max_rate,
    max_accel, dt, max_brake), no new goal assumed. Why (``FlightConfig.z_brake_lead_s``):
    the drone answers a change of the thrust sent ~60 ms late (half a fog tick, the link,
    the telemetry, the motors' 30 ms lag and the envelope's thrust slew), so a target brake
    fed forward as it happens is flown late, at the climb speed: the drone overshot an up
    step by 2.7 cm at 0.26 m/s (10 g near full motors) and 2.8 cm at 0.54 m/s (bare drone),
    beyond the step's 2 cm band."""
    dt = limits[3]
    steps = max(1, int(round(lead_s / dt)))
    previous = rate
    for _ in range(steps):
        previous = rate
        target, rate = profile(target, rate, *limits)
    return (rate - previous) / dt


def approach_rate(error: float, lag: float, brake: float, max_rate: float) -> float:
    """The climb rate (m/s) from which braking at ``brake`` (m/s^2) stops the drone ``lag``
    (m) short of a target ``error`` (m) above it, at most ``max_rate``; 0 within ``lag``,
    below the target, or with ``lag`` 0 (off). Continuous at ``lag``, so a drone that tracks
    its target closely is damped toward rest as before."""
    if lag <= 0.0 or brake <= 0.0 or error <= lag:
        return 0.0
    return min(max_rate, math.sqrt(2.0 * brake * (error - lag)))


def acting_collective(est: Estimate, sent: float, from_offset: bool = True) -> float:
    """The collective thrust (units, per motor) that acts. Near full thrust the mixer takes
    any excess over 65535 off all four motors, so the thrust sent (60000) is not what
    lifts: an observer fed with it learnt a weight 20 % too high while a heavy drone
    climbed clipped (its hover estimate pinned at the 1.6x clamp), and the drone overshot
    the altitude step by 6 cm. Without clipping (or motor telemetry) the thrust sent
    stands, with its timing (the observer's delay is that of a sent setpoint).

    ``from_offset``: what the mixer leaves of *this* thrust is ``65535 - offset``, the
    busiest motor's torque offset over the mean (``busiest_offset``; the excess comes off
    all four alike, so the offset survives the clipping and the attitude loop moves it
    slowly). The excess the last telemetry shows (``mixer_excess``, the previous
    setpoint's) is not this one's: as the altitude loop cut a clipped thrust (62,400 ->
    47,000 units in 0.24 s, a lagging climb arriving at its target) it was taken off
    thrusts the mixer no longer clipped, the model was told 1,000-2,600 units less than
    lifted, the drone climbed faster than it predicted, and the load catch took that for
    a load 10 % lighter (seed 7 run 97, the session-10 mechanisms off: 50,100 -> 45,100
    at 7.06 s). False: the last telemetry's excess, as before."""
    capped = min(sent, float(THRUST_CAP))
    if from_offset:
        offset = busiest_offset(est)
        return capped if offset is None else min(capped, MOTOR_FULL - offset)
    excess = mixer_excess(est)
    return capped - (max(0.0, excess) if excess is not None else 0.0)


def mixer_excess(est: Estimate) -> float | None:
    """Units the mixer took off each motor: the firmware's thrust minus the mean of the
    logged motor commands (None without motor telemetry or thrust)."""
    if est.motors is None or est.thrust <= 0.0:
        return None
    return est.thrust - sum(est.motors) / 4.0


def busiest_offset(est: Estimate) -> float | None:
    """Units the mixer puts on the busiest motor above the mean of the four: the torque
    (roll, pitch and yaw) the firmware holds, as it loads that motor. The mixer's clipping
    takes its excess off all four alike, so the offset survives it. None without motor
    telemetry or with the motors stopped."""
    if est.motors is None or est.thrust <= 0.0:
        return None
    return max(est.motors) - sum(est.motors) / 4.0


def collective_limited(est: Estimate) -> bool:
    """The collective cannot rise: the thrust is at the firmware's cap or the mixer is
    clipping the busiest motor (the mean of the motors is below the thrust)."""
    if est.thrust >= THRUST_CAP - 1.0:
        return True
    excess = mixer_excess(est)
    return excess is not None and excess > CLIP_EXCESS


class FlightLogic:
    """State machine and hold loops. Call ``control``/``gesture`` on events and
    ``targets``/``command`` every tick."""

    def __init__(self, config: FlightConfig) -> None:
        self.config = config
        self.state: FlightState = "idle"
        self.reason = ""
        self.hover_thrust = config.hover_thrust  # learnt, kept across flights
        self.z_goal: float | None = None  # m, where gestures want to be
        self.z_target: float | None = None  # m, slewed toward the goal
        self.yaw_goal: float | None = None  # deg unwrapped
        self.yaw_target: float | None = None
        self.zero_thrust_sent = 0  # thrust-lock handshake
        self._takeoff_pending: float | None = None
        self._takeoff_hover_thrust = self.hover_thrust  # the estimate a take-off began with
        self._last_t: float | None = None
        self._target_z_rate = 0.0  # m/s, feed-forward of the slew
        self._target_yaw_rate = 0.0  # deg/s
        self._last_z_rate = 0.0  # m/s, the target rate one tick ago
        # m/s^2, the target's acceleration ``z_brake_lead_s`` ahead (flying up), else None
        self._lead_z_accel: float | None = None
        self._land_rate: float | None = None  # m/s, a failsafe landing's faster descent
        self._spooled = False  # this take-off's thrust ramp already lifted the drone
        self._low_since: float | None = None  # s, flying and resting on the floor since
        # Taking off, the floor owns the heading (``_follow_floor_heading``) until the drone
        # is ``floor_heading_height_m`` up (see ``_floor_heading``) ...
        self._heading_free = False
        # ... and the heading goal follows the floor's heading, unless a gesture set it.
        self._floor_owns_goal = True
        self.hover_observer = HoverObserver(
            config.hover_observer_rad_s,
            catch_ms2=config.load_catch_ms2,
            catch_window_s=config.load_catch_window_s,
        )
        self._moved_t: float | None = None  # s, when the altitude target last moved
        self._asked_up = False  # an up stroke raised the goal, not yet reached
        # On the floor the yaw target sits this far (deg) behind the heading (mode trim).
        self.floor_yaw_offset: Callable[[Estimate], float] | None = None
        self._relifting = False  # this take-off is a touchdown's relift
        self._heading_yaw: float | None = None  # deg, the heading of the last estimate
        self.setpoint_yaw: float | None = None  # deg, the firmware's yaw setpoint (mirror)
        self._sent_yawrate = 0.0  # deg/s (cflib sign), of the last setpoint sent
        self._att_yaw_i = 0.0  # deg s, mirror of the firmware's attitude yaw integral
        self._yaw_cancel_rate = 0.0  # deg/s (firmware sign), see _cancel_att_yaw_integral
        # Flying, the firmware's yaw setpoint leads the target by this (deg, mode trim,
        # ``yawdrag``): the yaw command the rotor drag on the load needs, fed forward.
        self.yaw_lead: Callable[[Estimate, float], float] | None = None
        self._lead_deg = 0.0  # deg, the lead the setpoints sent so far carry
        self._lead_rate = 0.0  # deg/s (firmware sign) moving the setpoint to the lead
        self._sent_lead_rate = 0.0  # deg/s, the lead's part of the last setpoint's rate
        self._wanted_yawrate: float | None = None  # cflib sign, this tick's, before the envelope

    @property
    def airborne(self) -> bool:
        return self.state in AIRBORNE

    def _go(self, state: FlightState, reason: str) -> None:
        self.state, self.reason = state, reason

    def control(self, action: Action, est: Estimate | None, height: float | None) -> bool:
        """Apply an operator action; False (with ``reason``) when refused."""
        if action == "stop":
            self._go("stopped", "stop requested")
        elif action == "arm" and self.state == "idle":
            self.zero_thrust_sent = 0
            self._go("armed", "armed")
        elif action == "disarm" and not self.airborne:
            self._go("idle", "disarmed")
        elif action == "takeoff" and self.state == "armed":
            if est is None or est.z is None:
                self.reason = "take-off refused: no altitude telemetry (flow deck)"
                return False
            self._takeoff_pending = height or self.config.hover_height_m
        elif action == "land" and self.state in ("takeoff", "flying"):
            self._land_rate = None
            self._go("landing", "landing")
        else:
            self.reason = f"{action} ignored while {self.state}"
            return False
        return True

    def gesture(self, gesture: Gesture) -> bool:
        """One new gesture stroke: move the goal by one step (``none`` holds). True when a
        goal changed (False at an altitude limit, for ``none`` or when not airborne before
        landing). During a take-off a stroke is not lost either: a pilot who asks for
        higher while a heavy drone is still climbing expects it to end up higher (the
        stroke used to be dropped, and the drone hovered 0.2 m below where it was asked
        to be), and a heading step waits until the drone is off the floor (there the
        goal follows the heading), then turns."""
        cfg = self.config
        taking_off = self.state == "takeoff"
        if not (self.state == "flying" or taking_off) or self.z_goal is None:
            return False
        if self.yaw_goal is None:
            return False
        if gesture in ("up", "down"):
            step = cfg.altitude_step_m if gesture == "up" else -cfg.altitude_step_m
            before = self.z_goal
            self.z_goal = max(cfg.min_height_m, min(cfg.max_height_m, self.z_goal + step))
            self._asked_up = self.z_goal > before
            return self.z_goal != before
        if gesture in ("left", "right"):
            left = (gesture == "left") != cfg.mirror
            step = cfg.heading_step_deg if left else -cfg.heading_step_deg
            self._rebase_heading()
            # On the floor the goal follows the heading; from the heading the drone has now
            # it becomes the operator's, turned to once off the floor and kept through it.
            self.yaw_goal += step
            self._floor_owns_goal = False
            return cfg.heading_step_deg != 0.0
        return False

    def _rebase_heading(self) -> None:
        """Flying with the heading target at rest, a heading step starts from the heading
        the drone has, not from the target: the drift correction leaves the heading up to
        its deadband off the target (and more while it still converges after the take-off's
        floor handover), and the firmware's yaw setpoint -- which the target's rate moves --
        sits at the heading, so a step from the target turned the drone 30 deg plus that
        offset. Measured (seed 1, trim): the target 1.4-2.9 deg behind the heading at the
        stroke, the turn ending 26.6-28.1 deg past the start (band 27-33). So the goal
        becomes the heading plus the step and the target jumps to the firmware's setpoint
        (``track_setpoint``; the heading without one): the rate the profile then sends
        moves that setpoint from where it is to the goal. A light drone holds its setpoint
        (both are the heading); a heavy one near full motors may still be turning toward
        it after the take-off. Strokes during a turn (target moving) add to its goal."""
        if self.state != "flying" or self._heading_yaw is None or self.yaw_target is None:
            return
        if self._target_yaw_rate != 0.0 or self.yaw_goal != self.yaw_target:
            return
        base = self.setpoint_yaw if self.setpoint_yaw is not None else self._heading_yaw
        self.yaw_target, self.yaw_goal = base - self._lead_deg, self._heading_yaw

    def track_setpoint(self, sent: Command, dt: float, est: Estimate | None) -> None:
        """Mirror the firmware's yaw setpoint (``setpoint_yaw``, deg unwrapped) from the
        setpoint just sent and ``dt`` (s) since the one before: the firmware integrates
        every yaw rate it receives into it, and a zero-thrust setpoint resets it to its
        heading estimate (``crtp.md``)."""
        if sent.kind == "stop" or sent.thrust <= 0.0 or est is None:
            self.setpoint_yaw = est.yaw if est is not None else None
            self._att_yaw_i = self._yaw_cancel_rate = 0.0
            self._lead_deg = self._lead_rate = 0.0
        elif self.setpoint_yaw is not None:
            self.setpoint_yaw += YAWRATE_SIGN * self._sent_yawrate * dt
            self._lead_deg += self._sent_lead_rate * dt
            self._cancel_att_yaw_integral(est, dt)
        self._sent_yawrate = sent.yawrate if sent.kind == "attitude" else 0.0
        self._sent_lead_rate = self._delivered_lead_rate(sent)
        self._wanted_yawrate = None

    def _delivered_lead_rate(self, sent: Command) -> float:
        """The lead's part (deg/s, firmware sign) of the yaw rate ``sent``: all of it
        unless the envelope clipped the rate (then the clipped part is the lead's, which
        the next tick asks for again) or the setpoint was not the flight logic's."""
        if sent.kind != "attitude" or self._wanted_yawrate is None:
            return 0.0
        lost = YAWRATE_SIGN * (self._wanted_yawrate - sent.yawrate)
        part = self._lead_rate - lost
        low, high = min(0.0, self._lead_rate), max(0.0, self._lead_rate)
        return max(low, min(high, part))

    def _cancel_att_yaw_integral(self, est: Estimate, dt: float) -> None:
        """Mirror the firmware's attitude yaw integral (its setpoint minus its heading,
        integrated, clamped) and move its setpoint by -ki/kp x each change of it, so the
        attitude loop asks for kp x (the uncancelled setpoint - heading) alone. Why: during
        a turn the heading lags the setpoint (~rate/kp), the integral gathers ~30/6 deg s
        and, once the setpoint stops, holds the drone ~0.8 deg past it, decaying over
        kp/ki = 6 s; measured (trim, seeds 1/7/71) turns stood 1.2-1.3 deg past on average
        1.5 s after the stroke, inside the drift correction's deadband. The rate loop's
        own integral still holds any yaw torque."""
        if not self.config.yaw_integral_cancel or dt <= 0.0 or self.setpoint_yaw is None:
            self._yaw_cancel_rate = 0.0
            return
        before = self._att_yaw_i
        error = self.setpoint_yaw - est.yaw_raw
        self._att_yaw_i = max(-ATT_YAW_I_LIMIT, min(ATT_YAW_I_LIMIT, before + error * dt))
        # deg/s (firmware sign) that moves the setpoint by -ki/kp x the change over a tick
        self._yaw_cancel_rate = -ATT_YAW_KI * (self._att_yaw_i - before) / ATT_YAW_KP / dt

    def land(self, reason: str, rate_ms: float | None = None) -> None:
        """Land now (a failsafe), the target descending at ``rate_ms`` (m/s) if given."""
        if self.state in ("takeoff", "flying"):
            self._land_rate = rate_ms
            self._go("landing", reason)

    def abort_takeoff(self, reason: str) -> None:
        """Give up a take-off that never left the floor: back to armed (motors off)."""
        if self.state == "takeoff":
            self._takeoff_pending = None
            self._go("armed", reason)

    def retry_takeoff(self, reason: str) -> None:
        """The drone does not run the take-off's thrust (its thrust lock is closed): back
        to armed with the goal pending, so the next setpoint is the zero-thrust handshake
        and the take-off starts again from rest. The hover estimate the stuck take-off
        ramped up (``liftoff_ramp_per_s``) learnt nothing: it goes back."""
        if self.state != "takeoff":
            return
        self._takeoff_pending = self.z_goal or self.config.hover_height_m
        self.zero_thrust_sent = 0
        self.hover_thrust = self._takeoff_hover_thrust
        self._go("armed", reason)

    def resume(self, state: FlightState, z_goal: float | None, est: Estimate, reason: str) -> None:
        """Back to ``state`` (take-off or flying) after a blind spell: the targets restart
        where the drone is and slew back to the goals it held before (``z_goal``, m)."""
        self._land_rate = None
        self.z_goal = z_goal if z_goal is not None else self.z_goal
        self.z_target = est.z if est.z is not None else self.z_target
        self.yaw_target = est.yaw
        # Blind, the observer was not fed: its speed and the thrust it remembers are from
        # before the gap (a blind descent's sink would read as a weight change).
        self.hover_observer.reset()
        self._moved_t = None
        self._go(state, reason)

    def lifted_off(self, thrust: float, est: Estimate) -> None:
        """A take-off's thrust ramp (spool-up) just lifted the drone at ``thrust`` (units):
        that is its weight, so it becomes the hover estimate, and the climb starts from
        where the drone is (the target did not wait on the floor)."""
        if self.state != "takeoff":
            return
        tilt = math.cos(math.radians(est.roll)) * math.cos(math.radians(est.pitch))
        low, high = 0.5 * self.config.hover_thrust, 1.6 * self.config.hover_thrust
        self.hover_thrust = max(low, min(high, thrust * tilt))
        self.z_target = est.z if est.z is not None else self.z_target
        self._target_z_rate = self._last_z_rate = 0.0
        self._spooled = True

    def back_on_floor(self) -> None:
        """The spool-up found the drone back on its feet after a lift-off (too heavy to
        climb yet): the floor owns the heading again."""
        self._heading_free = False

    def touched_down(self, est: Estimate, t: float) -> bool:
        """Flying, yet resting on the floor for ``touchdown_s`` (a load that came in flight
        and sank it faster than the motors' last few percent could stop): back to the
        take-off, its goal kept; True on the tick it does. Why: pinned on its feet the frame
        cannot follow the tilt the onboard controller and the trim ask for, so their
        integrators wind up against the floor, the mixer clips the busiest motor and takes
        the collective with it -- measured: rate integrals past 39,000 units, the drone
        never lifted again. The take-off restarts them from zero thrust."""
        cfg = self.config
        z, vz = est.z, est.vz if est.vz is not None else 0.0
        resting = (
            self.state == "flying" and z is not None and z < cfg.liftoff_height_m and abs(vz) < 0.05
        )
        if not resting or z is None:
            self._low_since = None
            return False
        if self._low_since is None:
            self._low_since = t
        if t - self._low_since < cfg.touchdown_s:
            return False
        self._low_since = None
        self.z_target = z
        self._target_z_rate = self._last_z_rate = 0.0
        self._spooled = False
        self._heading_free, self._floor_owns_goal = False, True
        self.hover_observer.reset()
        self._relifting = True
        self._go("takeoff", "touched down in flight: taking off again")
        return True

    def hold(self) -> None:
        """Freeze the goals where the targets are (stale gesture input)."""
        self.z_goal = self.z_target if self.state == "flying" else self.z_goal
        self.yaw_goal = self.yaw_target

    def begin_takeoff_if_ready(self, est: Estimate) -> bool:
        """Start a pending take-off once the thrust lock is released; True when started."""
        if self._takeoff_pending is None or self.state != "armed" or self.zero_thrust_sent < 1:
            return False
        height, self._takeoff_pending = self._takeoff_pending, None
        self._takeoff_hover_thrust = self.hover_thrust
        self.z_target = est.z if est.z is not None else 0.0
        self.z_goal = height
        self.yaw_goal = self.yaw_target = est.yaw
        self._spooled = self._heading_free = False
        self._floor_owns_goal = True
        self._relifting = False
        self._go("takeoff", f"take-off to {height:.2f} m")
        return True

    def update_targets(self, est: Estimate, dt: float) -> None:
        """Slew the targets toward their goals; advance take-off and landing."""
        cfg = self.config
        self._lead_z_accel = None
        if self.z_target is None or self.z_goal is None:
            return
        if self.state == "landing":
            self.z_goal = 0.0
        z_rate = cfg.takeoff_climb_ms if self.state == "takeoff" else cfg.z_rate_ms
        if self.state == "landing":
            z_rate = self._land_rate if self._land_rate is not None else cfg.land_rate_ms
        if self._profiled:
            # Up, the busiest motor's headroom limits speeding up; slowing a climb only
            # takes thrust away (gravity brakes), so it may be quicker. Down, the reverse.
            headroom = min(cfg.z_accel_ms2, self.climb_headroom_ms2(est))
            if self.state == "takeoff":  # the climb off the floor may use all of it
                headroom = min(cfg.z_accel_ms2, headroom / max(cfg.z_headroom_use, 1e-3))
            easy = max(headroom, cfg.z_brake_ms2)
            up = self.z_goal >= self.z_target
            limits = (self.z_goal, z_rate, headroom if up else easy, dt, easy if up else headroom)
            self.z_target, self._target_z_rate = profile(
                self.z_target, self._target_z_rate, *limits
            )
            if self.state == "flying" and up and cfg.z_brake_lead_s > 0.0 and dt > 0.0:
                self._lead_z_accel = profile_accel_ahead(
                    self.z_target, self._target_z_rate, limits, cfg.z_brake_lead_s
                )
        else:  # take-off from the floor and landing: constant rate (lift-off keys on it)
            previous = self.z_target
            self.z_target = slew(self.z_target, self.z_goal, z_rate * dt)
            self._target_z_rate = (self.z_target - previous) / dt if dt > 0 else 0.0
        z = est.z if est.z is not None else self.z_target
        if self._floor_heading(est) and self.yaw_target is not None:
            self._follow_floor_heading(est, dt)
        elif self.yaw_target is not None and self.yaw_goal is not None:
            self.yaw_target, self._target_yaw_rate = profile(
                self.yaw_target,
                self._target_yaw_rate,
                self.yaw_goal,
                cfg.yaw_target_rate_dps,
                cfg.yaw_accel_dps2,
                dt,
            )
        if self.state == "takeoff" and self.z_target == self.z_goal and abs(z - self.z_goal) < 0.1:
            self._go("flying", "hovering")
        elif self.state == "landing" and z < cfg.landed_height_m:
            self._go("armed", "landed")

    def _follow_floor_heading(self, est: Estimate, dt: float) -> None:
        """On the floor the heading is the floor's: a drone pivoting on its heavy foot is
        swung round that foot by its own tilted thrust (measured: 55 deg in 1.5 s at 10 g),
        and a light one slides round on its feet. The yaw target -- which the firmware's
        yaw setpoint follows through our rate -- tracks the measured heading at once (led
        by the link and tick delay), not through the acceleration-limited profile: a
        profile lagging the spin by 8 deg made the firmware push ~13,000 units of yaw and
        wound its yaw integrators up, and after lift-off their ~1,500 units of yaw kept
        the busiest motor full and took ~6,000 units of collective for seconds (a heavy
        drone then hung at 0.15 m)."""
        assert self.yaw_target is not None
        cfg = self.config
        heading = est.yaw + est.yaw_rate * cfg.floor_yaw_lead_s
        goal = heading - self._floor_yaw_unload(est)
        if self._floor_owns_goal:
            # The heading, not the unloaded target: the unload is the firmware's yaw loop's
            # business on the floor, and a goal that kept it turned every take-off by the
            # offset of the moment it left the floor (7-8 deg, no load, still air).
            self.yaw_goal = heading
        limit = cfg.floor_yaw_rate_dps
        rate = max(-limit, min(limit, (goal - self.yaw_target) / dt)) if dt > 0.0 else 0.0
        self.yaw_target += rate * dt
        self._target_yaw_rate = rate

    def _floor_yaw_unload(self, est: Estimate) -> float:
        """deg the floor's yaw target sits behind the heading (``floor_yaw_offset``, set by
        the correction mode; 0 without one). Not in a relift after a touchdown: there the
        drone hovers a few mm up on a heavy load (busiest motor at 99 %+) and the offset
        turns it instead; measured (seed 7 run 99, seed 1 run 34 with the load catch off)
        it hung at 1-4 cm and never made the heading step."""
        if self.floor_yaw_offset is None or self._relifting:
            return 0.0
        return self.floor_yaw_offset(est)

    def _floor_heading(self, est: Estimate) -> bool:
        """The floor owns the heading: taking off, until the drone first reaches
        ``floor_heading_height_m``, and again only once the spool-up finds it back on its
        feet (``back_on_floor``). Why not ``liftoff_height_m``, both ways: a load that sank
        the drone to the floor leaves it a few per cent of climb, so it rises slowly, and a
        turn sags it by ~2 cm (near full motors yaw torque costs collective). Waiting for
        5 cm made heading steps ~1 s late (seed 1 run 34: 2.27 s), and a sag back under it
        handed a half-done turn to the floor, which braked it. Not from the spool's
        lift-off (2 cm up) either: the turn's sag put the drone back on its feet."""
        if self.state != "takeoff":
            return False
        z = est.z if est.z is not None else 0.0
        if z >= self.config.floor_heading_height_m and not self._heading_free:
            self._heading_free = True
            # The profile starts at the drone's own yaw rate: the floor's chase of the
            # unloaded target leaves its rate anywhere up to the 120 deg/s limit, and the
            # profile braking from there overshot the goal by ~40 deg.
            self._target_yaw_rate = est.yaw_rate
        return not self._heading_free

    @property
    def _profiled(self) -> bool:
        """The altitude target follows the acceleration-limited profile: in flight, and in
        a take-off that a spool-up already lifted off the floor."""
        return self.state == "flying" or (self.state == "takeoff" and self._spooled)

    def climb_headroom_ms2(self, est: Estimate) -> float:
        """Part (``z_headroom_use``) of the vertical acceleration (m/s^2) the busiest motor
        still leaves: hover thrust plus half of each trim torque the onboard holds (rate
        integral plus the attitude integral through the rate kp; the mixer's r/2, p/2),
        against the motor's full command. A step profiled faster than the motors can
        climb saturates them, and the lagging climb then overshoots.

        With motor telemetry (``z_headroom_measured``) the torque's load on the busiest
        motor is read off the motors (``busiest_offset``) instead: the integrals' sum
        of both axes overstates it (and misses the rate loop's P on a clamped integral).
        Measured after an 8 g attachment (seed 1 run 47, drifting into relieving air):
        the integrals put the headroom below zero, so the profile crept at its 0.1 m/s^2
        floor (0.2 m in 2.0 s) while the drone climbed 0.3 m/s^2 and caught it up, and
        every such step took 1.85-1.9 s; the motors said 2,000-2,600 units (~0.2-0.27
        m/s^2 at half)."""
        cfg = self.config
        offset = busiest_offset(est) if cfg.z_headroom_measured else None
        if offset is None:
            roll = (est.rate_roll_outi or 0.0) + RATE_KP * (est.att_roll_outi or 0.0)
            pitch = (est.rate_pitch_outi or 0.0) + RATE_KP * (est.att_pitch_outi or 0.0)
            offset = 0.5 * (abs(roll) + abs(pitch))
        headroom = MOTOR_FULL - (self.hover_thrust + offset)
        accel = cfg.z_headroom_use * GRAVITY_MS2 * headroom / max(self.hover_thrust, 1.0)
        return max(cfg.z_accel_min_ms2, accel)

    def command(self, est: Estimate | None, t: float) -> Command:
        """The setpoint this tick wants before correction and envelope."""
        dt = 0.0 if self._last_t is None else max(0.0, min(0.1, t - self._last_t))
        self._last_t = t
        if self.state in ("idle", "stopped"):
            return Command("stop")
        if self.state == "armed" or est is None:
            return Command("attitude")
        self._heading_yaw = est.yaw
        self.update_targets(est, dt)
        if not self.airborne:  # just landed
            return Command("attitude")
        roll, pitch = self._velocity_damping(est) if not self._on_floor(est) else (0.0, 0.0)
        self._update_lead(est, t, dt)
        return Command("attitude", roll, pitch, self._yawrate(est), self._thrust(est, dt))

    def _update_lead(self, est: Estimate, t: float, dt: float) -> None:
        """The rate (``_lead_rate``) that moves the firmware's setpoint to the yaw lead:
        flying only (not on the floor, whose yaw is ``_follow_floor_heading``'s); out of
        flight the lead returns to zero at ``yaw_lead_return_dps``."""
        want = 0.0
        if self.state == "flying" and self.yaw_lead is not None:
            want = self.yaw_lead(est, t)
        if dt <= 0.0:
            self._lead_rate = 0.0
            return
        limit = self.config.yaw_lead_return_dps * dt
        # the last setpoint's lead rate acts until this one (not yet in ``_lead_deg``)
        change = want - (self._lead_deg + self._sent_lead_rate * dt)
        if self.state != "flying":
            change = max(-limit, min(limit, change))
        self._lead_rate = change / dt

    def _on_floor(self, est: Estimate) -> bool:
        """Taking off, not yet off the floor: a tilt command cannot move the pinned frame,
        it only winds the onboard integrators up (a wind sliding the drone on its feet
        made the velocity damping ask 1.3 deg for seconds: the pitch output saturated)."""
        z = est.z if est.z is not None else 0.0
        return self.state == "takeoff" and z < self.config.liftoff_height_m

    def _thrust(self, est: Estimate, dt: float) -> float:
        cfg = self.config
        z_target = self.z_target if self.z_target is not None else 0.0
        z = est.z if est.z is not None else z_target
        error = z_target - z
        accel = (self._target_z_rate - self._last_z_rate) / dt if dt > 0 else 0.0
        self._last_z_rate = self._target_z_rate
        if self._lead_z_accel is not None:  # flying up: the brake fed forward early
            accel = self._lead_z_accel
        lagging = accel < 0.0 and self._lagging_climb(error)
        if lagging:
            accel = 0.0  # the target's brake is not the drone's (``_lagging_climb``)
        rate_error = self._reference_z_rate(error, lagging) - (est.vz or 0.0)
        # While a flying step moves the target the error is tracking lag, not a wrong hover
        # estimate: learning from it winds the estimate up and overshoots the step.
        stepping = self.state == "flying" and self._target_z_rate != 0.0
        # Gains in units per unit of the 27 g drone's weight: a heavier drone needs
        # proportionally more thrust for the same acceleration (gain scheduling on the
        # learnt hover thrust keeps the loop's bandwidth and damping).
        scale = max(1.0, self.hover_thrust / cfg.hover_thrust)
        tilt = math.cos(math.radians(est.roll)) * math.cos(math.radians(est.pitch))
        observing = z > 0.03 and est.vz is not None and cfg.hover_observer_rad_s > 0.0
        if self.state != "flying" or self._target_z_rate != 0.0 or self._moved_t is None:
            self._moved_t = est.t  # the target moved (or not holding): see holding
        if observing and est.vz is not None:
            self.hover_thrust = self.hover_observer.update(
                est.t, est.vz, self.hover_thrust, dt, self.holding(est.t)
            )
        else:
            self.hover_observer.reset()
        # Anti-windup: with the collective already at its limit (the firmware's cap, or the
        # mixer taking the busiest motor's excess off all four) more hover thrust cannot
        # lift; integrating the sag it cannot climb out of wound the estimate 14 % past the
        # weight (8 g attached in hover: 53,800 for a 47,300 load), which later overshot.
        limited = error > 0.0 and collective_limited(est)
        if z > 0.03 and not stepping and not limited:  # on the floor the error says nothing
            self.hover_thrust += scale * cfg.z_ki * error * dt
        self.hover_thrust = max(
            0.5 * cfg.hover_thrust, min(1.6 * cfg.hover_thrust, self.hover_thrust)
        )
        feedforward = self.hover_thrust * accel / GRAVITY_MS2  # the target's acceleration
        raw = self.hover_thrust + feedforward + scale * (cfg.z_kp * error + cfg.z_kd * rate_error)
        if self.state == "takeoff" and z < cfg.liftoff_height_m and not self._spooled:
            # Leave the floor decisively: hovering on the legs lets an off-centre load tip
            # the drone onto one leg while the onboard integrators wind up.
            # Still on the floor: the estimate is too low for this load, raise it.
            self.hover_thrust = min(
                1.6 * cfg.hover_thrust, self.hover_thrust + cfg.liftoff_ramp_per_s * dt
            )
            raw = max(raw, cfg.liftoff_boost * self.hover_thrust)
        thrust = max(cfg.min_flying_thrust, raw / max(tilt, 0.7))
        acting = acting_collective(est, thrust, cfg.hover_clip_from_offset)
        self.hover_observer.sent(est.t, acting, tilt)
        return thrust

    def _reference_z_rate(self, error: float, braking: bool = False) -> float:
        """The climb rate (m/s) the hold loop damps toward: the target's, except flying with
        the target at rest and the drone more than ``z_approach_lag_m`` below it, where it
        is ``approach_rate``. Why: a climb at the busiest motor's limit (a heavy load, a sag)
        lags the profiled target, which comes to rest while the drone is still far below;
        damped toward zero speed the drone was braked ~kd/kp x its speed short (0.2 m at
        0.45 m/s): measured (seed 23 run 22, 10 g attached) the thrust fell from 60,000 to
        48,000 at 0.17 m short and the climb crawled the last 0.15 m in 0.6 s. ``braking``:
        the target is braking into a goal above a lagging drone (``_lagging_climb``): the
        faster of its rate and the approach."""
        cfg = self.config
        lag, brake = cfg.z_approach_lag_m, cfg.z_approach_brake_ms2
        approach = approach_rate(error, lag, brake, cfg.z_rate_ms)
        if braking:  # the target braking into its goal, the drone lagging (``_lagging_climb``)
            return max(self._target_z_rate, approach)
        if self.state != "flying" or self._target_z_rate != 0.0 or self.z_target != self.z_goal:
            return self._target_z_rate
        return approach

    def climbing_to_goal(self, est: Estimate) -> bool:
        """Flying a climb an up stroke asked for, not yet within ``z_approach_lag_m`` of
        its goal. Not the take-off's climb, nor a height held (see
        ``TrimCorrection._relief_tilt``)."""
        lag = self.config.z_approach_lag_m
        late = self.config.late_takeoff_climb and self.state == "takeoff"
        if late and self._asked_up and self.z_goal is not None and est.z is not None:
            # The stroke came while the take-off still climbs (a heavy drone late off the
            # floor): its climb is now the step's too (``late_takeoff_climb``).
            return self.z_goal - est.z > lag
        if self.state != "flying" or self.z_goal is None or est.z is None:
            self._asked_up = self._asked_up and self.state == "takeoff"
            return False
        if self.z_goal - est.z <= lag:
            self._asked_up = False
        return self._asked_up

    def _lagging_climb(self, error: float) -> bool:
        """Flying, the target climbing to a goal above or braking into it, and the drone
        more than ``z_approach_lag_m`` below the target (``z_approach_while_braking``).
        Then the target's braking (its rate falling to rest, over the last ~0.13 s at
        ``z_brake_ms2``) is the deceleration a drone *tracking* it would need, not this
        one's: fed forward and damped toward, it cut the thrust below the hover while the
        drone was still 6.6 cm short and climbing at 0.15 m/s (measured, 10 g in wind: 57,600
        -> 47,000 units at a hover of 50,500). The hold loop damps toward the faster of the
        target's rate and the braking approach (``approach_rate``) instead, and the brake
        is not fed forward; within the lag the drone tracks the target as before."""
        cfg = self.config
        if not cfg.z_approach_while_braking or cfg.z_approach_lag_m <= 0.0:
            return False
        if self.state != "flying":
            return False
        if self.z_goal is None or self.z_target is None or self.z_goal < self.z_target:
            return False
        return self._target_z_rate >= 0.0 and error > cfg.z_approach_lag_m

    def holding(self, t: float) -> bool:
        """Flying with the altitude target at rest for ``load_catch_after_s`` (``t`` s): a
        change of weight now is a load arriving. Not during a step or just after it: the
        thrust's own transients there (motor lag, slew, the brake) look like one."""
        if self._moved_t is None:
            return False
        return t - self._moved_t >= self.config.load_catch_after_s

    def _yawrate(self, est: Estimate) -> float:
        """The heading target's rate, fed forward: the firmware integrates the yaw rate it
        receives into its own yaw setpoint and holds that with its attitude PID, so the
        rate alone moves its setpoint exactly with ours. Feedback on the measured heading
        would integrate on top of the firmware's loop (overshoot: 30 deg steps went ~12 deg
        past); it only removes a slow drift, with the target at rest, outside a deadband."""
        cfg = self.config
        target = self.yaw_target if self.yaw_target is not None else est.yaw
        rate = self._target_yaw_rate
        error = target - est.yaw
        if rate == 0.0 and abs(error) > cfg.yaw_deadband_deg:
            rate += cfg.yaw_kp * (error - math.copysign(cfg.yaw_deadband_deg, error))
        self._wanted_yawrate = YAWRATE_SIGN * (rate + self._yaw_cancel_rate + self._lead_rate)
        return self._wanted_yawrate

    def _velocity_damping(self, est: Estimate) -> tuple[float, float]:
        """Tilt against horizontal speed (flow deck); level without it."""
        if est.vx is None or est.vy is None or self.config.velocity_kp_deg <= 0.0:
            return 0.0, 0.0
        yaw = math.radians(est.yaw)
        v_forward = math.cos(yaw) * est.vx + math.sin(yaw) * est.vy
        v_left = -math.sin(yaw) * est.vx + math.cos(yaw) * est.vy
        limit = self.config.velocity_tilt_max_deg
        kp = self.config.velocity_kp_deg
        pitch = max(-limit, min(limit, -kp * v_forward * PITCH_FORWARD))
        roll = max(-limit, min(limit, -kp * v_left * ROLL_LEFT))
        return roll, pitch
