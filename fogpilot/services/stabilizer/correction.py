"""Fog correction modes: ``off``, ``paper`` and ``trim`` (the default).

All three take the flight logic's attitude command and the filtered estimate and return
the command to send (deg, firmware frame), plus firmware parameter requests.

* ``off``: onboard stabilization only; the command passes through untouched.
* ``paper``: section V.A / Fig. 2 stage 3-5 of the paper. The error estimate is
  ``delta = (E - F) / E`` with E the fog's Kalman estimate and F the telemetry value of the
  same angle; it is added to the gesture-generated command (stage 5). The formula is
  undefined at E = 0, so ``|E| <`` ``paper_min_estimate_deg`` gives ``delta = 0``; delta is a
  ratio, added to degrees as the paper writes it, clamped to +-1.
* ``trim``: why a bias is not enough. At steady state the onboard PID (integral action in
  both loops) brings the attitude to *whatever* setpoint it gets, so a constant fog bias
  only tilts the drone. Authority runs out only when the onboard integrators clamp: the
  rate integral outputs at most ki x 33.3 units (16,650 at stock ki = 500) and the
  attitude integral at most 3 x 20 = 60 deg/s. Where the heavy end's peak tilt comes from
  (measured): the stock take-off lifts the drone with both integrators at zero -- on the
  floor the frame is held level, so they learn nothing -- and the whole load torque tips
  it until they wind up (8-10 deg at 8-10 g, a few mm off the floor); a load arriving in
  hover does the same (~10 deg at 0.26 s). So the fog:
  (1) presets ``pid_rate.*_ki`` (``takeoff_ki``, within the radio's bounds) on the floor
  at take-off, where the integrals are zero and a gain step is harmless: the integral
  range grows to the int16 output range and, above all, it winds up 4x faster (the
  paper's "new PID values"); stock gains come back on landing;
  (2) paces the take-off thrust by the pivot tilt (``takeoff.SpoolUp``): the onboard
  integrators wind up against the load while the floor still holds the frame, the lift-off
  thrust is a measurement of the weight, and a load that tips the frame off the floor is
  a take-off aborted, not a flip;
  (3) raises ki further (smoothly, ``gains``) while both onboard integrals run out in
  flight, and integrates the remaining attitude error into a setpoint trim only when the
  onboard has no authority left, clamped (anti-windup), leaking back when it has room;
  (4) can feed the learnt trim forward after take-off (off by default: measured worse).
  (5) can slew (off by default since (9)) ki back to stock while the busiest motor has
  no margin off the floor (the
  mixer then pays for the held torque with collective thrust; leaning and drifting
  toward the load lets rotor drag carry part of it, see ``gains``), in a flight where
  the hover observer caught a load arriving (``on_load_caught``; not after a heavy
  take-off alone, whose lean the heavy-end tilt target judges).
  (6) keeps the floor from winding the onboard integrators past the airborne need while
  it spools (``floor_attitude``, ``floor_yaw_offset``): at 98 % of its motors a heavy
  drone's whole lift margin is ~1,500 units on the busiest motor.
  (7) gives (``air_tilt_kp_deg``, see config) the tilt the thrust priority takes from the
  station keeping to damping the air-relative velocity the accelerometer measures
  (``airspeed``), in wind, and only its part whose rotor drag loads the busiest motor
  (``air_tilt_loading_only``): the drone is steered out of the air velocities that cost
  it thrust and left free in those that relieve it.
  (8) leads the firmware's yaw setpoint by the change of the yaw command that rotor drag
  on the load needs (``yaw_drag_lead``, ``yawdrag``), which its yaw loop would otherwise
  meet with heading error for seconds.
  (9) in a flight where a load was caught arriving, gives the tilt the thrust priority
  takes from the station keeping to a lean that holds an air velocity whose rotor drag
  relieves the busiest motor (``relief``): the drift that (5) let happen by accident,
  commanded and held by the raised gain, without (5)'s tilt transient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fogpilot.services.stabilizer.airspeed import drag_load_direction, tilt_against
from fogpilot.services.stabilizer.config import (
    ATT_I_LIMIT,
    ATT_KI,
    ATT_KP,
    RATE_I_LIMIT,
    RATE_KI_DEFAULT,
    RATE_KP,
    StabilizerConfig,
    TrimConfig,
)
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.gains import GainAdapter, ParamRequest
from fogpilot.services.stabilizer.onboarddrift import OnboardDrift
from fogpilot.services.stabilizer.priority import ThrustPriority, motor_yaw
from fogpilot.services.stabilizer.relief import relief_tilt
from fogpilot.services.stabilizer.takeoff import SpoolOutput, SpoolUp
from fogpilot.services.stabilizer.yawdrag import YawDragLead

__all__ = ["Attitude", "Correction", "ParamRequest", "make_correction", "paper_delta"]


@dataclass(slots=True)
class Attitude:
    """Attitude command: roll, pitch in deg (firmware frame), yaw target in deg unwrapped."""

    roll: float
    pitch: float
    yaw_target: float


class Correction:
    """``off``: the base class passes the command through."""

    mode = "off"

    def __init__(self, config: StabilizerConfig) -> None:
        self.config = config
        self.requests: list[ParamRequest] = []

    @property
    def trim(self) -> tuple[float, float]:
        """Current (roll, pitch) trim added to the command, deg."""
        return (0.0, 0.0)

    def correct(
        self,
        command: Attitude,
        est: Estimate,
        t: float,
        airborne: bool,
        taking_off: bool = False,
        hover_thrust: float | None = None,
        climbing: bool = False,
    ) -> Attitude:
        return command

    @property
    def respools(self) -> bool:
        """A touchdown in flight goes back through the take-off's spool-up."""
        return False

    def floor_yaw_offset(self, est: Estimate) -> float:
        """deg the yaw target sits behind the heading while the floor holds it (take-off)."""
        return 0.0

    def yaw_drag_lead(self, est: Estimate, t: float) -> float:
        """deg the firmware's yaw setpoint leads the heading target in flight."""
        return 0.0

    def on_takeoff(self, t: float) -> None:
        """Motors about to spin up: the onboard integrators restart from zero."""

    def takeoff_thrust(self, est: Estimate, t: float, hover: float) -> SpoolOutput | None:
        """During the take-off: the thrust to send instead of the flight logic's (None:
        the flight logic's). ``hover`` is its hover-thrust estimate (units)."""
        return None

    @property
    def spool_stall_detail(self) -> str:
        """Why the take-off's spool-up stalled (``takeoff_thrust`` said "stalled")."""
        return ""

    def on_ground(self, t: float) -> None:
        """Landed, stopped or disarmed: undo anything flight-specific."""

    def on_load_caught(self, t: float) -> None:
        """The flight logic's hover observer took a weight step while holding a height
        (a load arrived in the air) at ``t`` s."""

    def on_param_result(self, name: str, ok: bool, applied: float | None) -> None:
        """The radio's answer to one of our requests."""

    def take_requests(self) -> list[ParamRequest]:
        requests, self.requests = self.requests, []
        return requests


def paper_delta(estimate: float, feedback: float, min_estimate: float) -> float:
    """The paper's delta = (E - F) / E, 0 where |E| is too small for the ratio to mean
    anything, clamped to +-1."""
    if abs(estimate) < min_estimate:
        return 0.0
    return max(-1.0, min(1.0, (estimate - feedback) / estimate))


class PaperCorrection(Correction):
    """Section V.A of the paper, as written (see the module docstring)."""

    mode = "paper"

    def correct(
        self,
        command: Attitude,
        est: Estimate,
        t: float,
        airborne: bool,
        taking_off: bool = False,
        hover_thrust: float | None = None,
        climbing: bool = False,
    ) -> Attitude:
        floor = self.config.paper_min_estimate_deg
        return Attitude(
            roll=command.roll + paper_delta(est.roll, est.roll_raw, floor),
            pitch=command.pitch + paper_delta(est.pitch, est.pitch_raw, floor),
            yaw_target=command.yaw_target + paper_delta(est.yaw, est.yaw_raw, floor),
        )


@dataclass
class AxisTrim:
    """Trim state of one axis (roll or pitch)."""

    name: str  # roll | pitch
    integral_deg: float = 0.0  # saturation trim, deg
    feedforward_deg: float = 0.0  # learnt trim right after take-off, deg
    pending_ff_deg: float = 0.0  # learnt trim waiting for lift-off, deg
    torque_units: float = 0.0  # low-passed onboard output at hover, motor units
    error_lpf_deg: float = 0.0

    @property
    def total_deg(self) -> float:
        return self.integral_deg + self.feedforward_deg


class LowPass:
    """First-order low-pass of a value sampled at times ``t`` (s), starting from 0; a gap
    over ``GAP_S`` between samples (not called: off the floor) starts it from 0 again."""

    GAP_S = 0.1

    def __init__(self) -> None:
        self.value = 0.0
        self._t: float | None = None

    def update(self, target: float, t: float, tau_s: float) -> float:
        if self._t is not None and t - self._t > self.GAP_S:
            self.value = 0.0
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        k = 1.0 - math.exp(-dt / tau_s) if tau_s > 0.0 else 1.0
        self.value += (target - self.value) * k
        return self.value


class TrimCorrection(Correction):
    """Outer trim with anti-windup, gain adaptation and take-off feed-forward."""

    mode = "trim"

    def __init__(self, config: StabilizerConfig) -> None:
        super().__init__(config)
        self.axes = {"roll": AxisTrim("roll"), "pitch": AxisTrim("pitch")}
        self.gains = GainAdapter(config.trim)
        self._last_t: float | None = None
        self._lifting = False  # take-off commanded, not yet off the floor
        self.spool = SpoolUp(config.trim, float(config.envelope.max_thrust))
        self._spool_pending = False
        self.priority = ThrustPriority(config.trim)
        self._clipped_since: float | None = None  # mixer clipping the collective since
        # A load arrived in this flight (caught by the hover observer): only then may the
        # gain relax (a heavy take-off clips too, and its lean is what the tilt judges).
        self._load_caught = False
        self.yaw_lead = YawDragLead(config.trim.yaw_drag_lead_max_deg)
        self._floor_unload = LowPass()
        self.drift = OnboardDrift(config.trim.onboard_kp_per_s)

    @property
    def trim(self) -> tuple[float, float]:
        return (self.axes["roll"].total_deg, self.axes["pitch"].total_deg)

    @property
    def respools(self) -> bool:
        return self.config.trim.spool

    def correct(
        self,
        command: Attitude,
        est: Estimate,
        t: float,
        airborne: bool,
        taking_off: bool = False,
        hover_thrust: float | None = None,
        climbing: bool = False,
    ) -> Attitude:
        dt = 0.0 if self._last_t is None else max(0.0, min(0.1, t - self._last_t))
        self._last_t = t
        roll, pitch = self.axes["roll"], self.axes["pitch"]
        drift_roll, drift_pitch = self._drift(est, t)
        if self.config.trim.onboard_drift_hold_only and (
            taking_off or climbing or any(self._relief_tilt(est, airborne, taking_off, climbing))
        ):
            # A climb or the relief lean: the tilt serves the air speed there, not station
            # (``onboard_drift_hold_only``).
            drift_roll = drift_pitch = 0.0
        # Not during the take-off's climb: a heavy drone clips there too, and the lean the
        # relax costs is what the take-off tilt target judges (measured, seed 1: heavy-end
        # flight peak tilt reduction 0.51 -> 0.24 with the relax on in the climb).
        relaxing = airborne and self._collective_clipped(t, taking_off)
        self.gains.lowering = relaxing
        if airborne and dt > 0.0:
            # The trim compares the command with the true attitude (``drift``): the
            # estimate's acceleration error is sent on top (below), not a load to trim.
            true_roll, true_pitch = est.roll - drift_roll, est.pitch - drift_pitch
            self._step_axis(
                roll, command.roll, true_roll, est.rate_roll_outi, est.att_roll_outi, est, t, dt
            )
            self._step_axis(
                pitch, command.pitch, true_pitch, est.rate_pitch_outi, est.att_pitch_outi, est,
                t, dt,
            )  # fmt: skip
        if relaxing:
            for axis in self.axes.values():
                self.gains.relax(axis.name, t)
        # Near full thrust the flight logic's tilt (station keeping) yields to the collective,
        # and (``air_tilt_kp_deg``) to moving with the air.
        share = self.priority.factor(est, t, hover_thrust) if airborne else 1.0
        air_roll, air_pitch = self._air_tilt(est, airborne)
        lean_roll, lean_pitch = self._relief_tilt(est, airborne, taking_off, climbing)
        air_roll, air_pitch = self._air_sum(air_roll + lean_roll, air_pitch + lean_pitch)
        # Spooling on the floor: no tilt to ask for (the floor holds the frame); the
        # setpoint cancels the onboard attitude integrals instead (``floor_attitude``):
        # always (``floor_att_cancel``) or once the spool is pinned at the thrust cap
        # (``floor_att_cancel_pinned``).
        cancel = self.config.trim.floor_att_cancel or (
            self.config.trim.floor_att_cancel_pinned and self.spool.pinned
        )
        if airborne and self.spool.active and cancel:
            hold_roll, hold_pitch = floor_attitude(est)
            return Attitude(hold_roll, hold_pitch, command.yaw_target)
        out_roll = share * command.roll + (1.0 - share) * air_roll + roll.total_deg
        out_pitch = share * command.pitch + (1.0 - share) * air_pitch + pitch.total_deg
        if airborne:
            out_roll, out_pitch = out_roll + drift_roll, out_pitch + drift_pitch
        return Attitude(out_roll, out_pitch, command.yaw_target)

    def _drift(self, est: Estimate, t: float) -> tuple[float, float]:
        """The onboard estimate's roll and pitch error while the drone accelerates (deg,
        estimate - truth; ``onboarddrift``), or none (``onboard_drift_comp`` off, or no
        horizontal velocity in the telemetry). The firmware holds its estimate at the
        setpoint, so the setpoint carries this error on top of the tilt the fog wants."""
        if not self.config.trim.onboard_drift_comp or est.vx is None or est.vy is None:
            return 0.0, 0.0
        return self.drift.update(t, est.vx, est.vy, est.yaw)

    def _air_sum(self, roll: float, pitch: float) -> tuple[float, float]:
        """The air damping plus the relief lean (deg), their sum's magnitude clamped to
        the larger of the two limits (``air_sum_clamp``). Both steer the air velocity with
        the tilt the thrust priority frees, and in a gust on a climbing heavy drone they
        point the same way: summed they asked for 13.6 deg (8 + 5.6) and the drone pitched
        to 15.5 deg (10 g, seed 7 run 97)."""
        cfg = self.config.trim
        if not cfg.air_sum_clamp:
            return roll, pitch
        limit = max(cfg.air_tilt_max_deg, cfg.relief_max_deg)
        size = math.hypot(roll, pitch)
        if size <= limit or size <= 0.0:
            return roll, pitch
        return roll * limit / size, pitch * limit / size

    def _air_tilt(self, est: Estimate, airborne: bool) -> tuple[float, float]:
        """The tilt (deg) that damps the air-relative velocity, in wind only (see
        ``air_tilt_wind_from_ms``); none on the floor (a tilt there only winds the onboard
        integrators up) or without an air estimate."""
        cfg = self.config.trim
        air = est.air
        if cfg.air_tilt_kp_deg <= 0.0 or air is None or not airborne:
            return 0.0, 0.0
        if self._lifting or self.spool.active:
            return 0.0, 0.0
        span = max(1e-6, cfg.air_tilt_wind_full_ms - cfg.air_tilt_wind_from_ms)
        wind = math.hypot(air.wind_x, air.wind_y)
        weight = max(0.0, min(1.0, (wind - cfg.air_tilt_wind_from_ms) / span))
        vx, vy = air.air_x, air.air_y
        if cfg.air_tilt_loading_only and est.motors is not None:
            r = (est.rate_roll_outi or 0.0) + RATE_KP * (est.att_roll_outi or 0.0)
            p = (est.rate_pitch_outi or 0.0) + RATE_KP * (est.att_pitch_outi or 0.0)
            band = cfg.relief_static_band if cfg.air_tilt_static else 0.0
            g = drag_load_direction(est.motors, r, p, band)
            if g is not None:
                yaw = math.radians(est.yaw)
                gx = math.cos(yaw) * g[0] - math.sin(yaw) * g[1]
                gy = math.sin(yaw) * g[0] + math.cos(yaw) * g[1]
                along = max(0.0, vx * gx + vy * gy)
                vx, vy = along * gx, along * gy
        roll, pitch = tilt_against(vx, vy, est.yaw, cfg.air_tilt_kp_deg, cfg.air_tilt_max_deg)
        return weight * roll, weight * pitch

    def _relief_tilt(
        self, est: Estimate, airborne: bool, taking_off: bool, climbing: bool = False
    ) -> tuple[float, float]:
        """The drag-relief lean (``relief``, deg): flying, in a flight where a load was
        caught arriving, or (``relief_when_climbing``, at most ``relief_climb_max_deg``)
        in the climb an up stroke asked for (``climbing``, ``FlightLogic.climbing_to_goal``);
        none otherwise. Why the second: a heavy drone climbing a step with the busiest motor
        full (a gust or a sag at the step's start made it worse) can only climb on what
        rotor drag gives back, and there the climb is what the flight needs; holding a
        height, or ending a take-off, it keeps its station (the heavy-end tilt is judged on
        it: leaning in every climb > 5 cm below its goal cost 0.07 of the in-air tilt
        reduction on seeds 7/43)."""
        cfg = self.config.trim
        # ``climbing`` in a take-off: an up stroke's climb there (``late_takeoff_climb``).
        if not airborne or (taking_off and not climbing) or self._lifting or self.spool.active:
            return 0.0, 0.0
        limit = cfg.relief_max_deg
        if cfg.relief_needs_catch and not self._load_caught:
            if not (cfg.relief_when_climbing and climbing):
                return 0.0, 0.0
            limit = min(limit, cfg.relief_climb_max_deg)  # a step's lean, no load caught
        if cfg.relief_speed_ms <= 0.0:
            return 0.0, 0.0
        r = (est.rate_roll_outi or 0.0) + RATE_KP * (est.att_roll_outi or 0.0)
        p = (est.rate_pitch_outi or 0.0) + RATE_KP * (est.att_pitch_outi or 0.0)
        return relief_tilt(
            est, r, p, cfg.relief_speed_ms, cfg.relief_kp_deg, limit, cfg.relief_static_band
        )

    def yaw_drag_lead(self, est: Estimate, t: float) -> float:
        """The yaw lead against the rotor drag on the load (``yawdrag``), 0 when off."""
        if self.config.trim.yaw_drag_lead_max_deg <= 0.0:
            return 0.0
        r = (est.rate_roll_outi or 0.0) + RATE_KP * (est.att_roll_outi or 0.0)
        p = (est.rate_pitch_outi or 0.0) + RATE_KP * (est.att_pitch_outi or 0.0)
        return self.yaw_lead.lead_deg(est, t, r, p)

    def floor_yaw_offset(self, est: Estimate) -> float:
        """On the floor any yaw the firmware still pushes (read off the motors) is its rate
        integral, wound up resisting the floor spin -- the floor holds the heading -- and
        the mixer adds it to two motors, the busiest among them (measured: ~1,000-1,500
        units after a 45-70 deg spin at 10 g, the whole lift margin of a drone at 98 % of
        its motors). The yaw rate integral is not logged, but the mixer's yaw term is the
        motors' M1 - M2 + M3 - M4. A target that far behind the heading makes the
        firmware's yaw loop pull that command back toward zero (its rate kp against the
        integral) while the floor still holds the frame; once airborne the yaw loop
        settles to what the air needs (the firmware's attitude yaw integral, wound the
        other way meanwhile -- ~-9 deg/s after a 1 s spin -- unwinds in flight)."""
        cfg = self.config.trim
        yaw = motor_yaw(est)
        if cfg.floor_yaw_unload_deg <= 0.0 or yaw is None:
            return self._floor_unload.value if cfg.floor_yaw_unload_lpf_s > 0.0 else 0.0
        limit = cfg.floor_yaw_unload_max_deg
        want = max(-limit, min(limit, cfg.floor_yaw_unload_deg * yaw / 1000.0))
        # Low-passed (``floor_yaw_unload_lpf_s``, off by default: see config): the firmware's
        # yaw kp turns the offset back into 720 units of yaw per deg, so the unload is a
        # loop of gain ~5.8 through the link, the telemetry and the tick (~40 ms); taken at
        # once it rings at the floor target's rate limit (2.4 deg a tick), the motors' yaw
        # term swinging +-1,750 units with an 80 ms period on every take-off (no load).
        return self._floor_unload.update(want, est.t, cfg.floor_yaw_unload_lpf_s)

    def _collective_clipped(self, t: float, taking_off: bool) -> bool:
        """The busiest motor has had no margin for ``relax_after_s`` (off the floor)."""
        cfg = self.config.trim
        margin = self.priority.margin
        # Off (or no load arrived in flight): raises stay allowed, as before.
        off = cfg.ki_relax_per_s <= 0.0 or (cfg.relax_needs_catch and not self._load_caught)
        if off or taking_off or self._lifting or margin is None or margin >= cfg.relax_margin_units:
            self._clipped_since = None
            return False
        if self._clipped_since is None:
            self._clipped_since = t
        return t - self._clipped_since >= cfg.relax_after_s

    def _step_axis(
        self,
        axis: AxisTrim,
        cmd: float,
        angle: float,
        rate_outi: float | None,
        att_outi: float | None,
        est: Estimate,
        t: float,
        dt: float,
    ) -> None:
        cfg: TrimConfig = self.config.trim
        sent = cmd + axis.total_deg
        error = cmd - angle
        axis.error_lpf_deg += (error - axis.error_lpf_deg) * min(1.0, dt / 0.3)
        axis.feedforward_deg *= math.exp(-dt / cfg.takeoff_ff_decay_s)
        if self._lifting and est.z is not None and est.z < cfg.takeoff_ff_z_m:
            # Pivoting on the floor during the thrust ramp: the load is off-centre. More
            # rate-integral authority now (a ki step acts on a wound integral, so it is a
            # torque step, in the direction that levels the frame).
            if abs(angle) > cfg.ground_tilt_deg and cfg.ground_ki > RATE_KI_DEFAULT:
                self.gains.preload(axis.name, cfg.load_ki, t)
        elif est.z is not None:
            self._lifting = False
        load = not self._lifting and abs(axis.error_lpf_deg) > cfg.load_tilt_deg > 0.0
        if load:
            # In flight a sustained tilt error this large is a load that arrived or
            # shifted (the stock integrators take ~1 s to wind up): the same early raise,
            # at once only while the integral holds little (see ``GainAdapter.boost``).
            self.gains.boost(axis.name, cfg.load_ki, rate_outi, t)
        if axis.pending_ff_deg and est.z is not None and est.z > cfg.takeoff_ff_z_m:
            axis.feedforward_deg, axis.pending_ff_deg = axis.pending_ff_deg, 0.0
        if rate_outi is not None:
            torque = rate_outi + RATE_KP * (ATT_KP * (sent - angle) + (att_outi or 0.0))
            axis.torque_units += (torque - axis.torque_units) * min(1.0, dt / cfg.torque_lpf_s)
            self.gains.step(axis.name, rate_outi, att_outi, t)
            gain = self.gains.axes[axis.name]
            fraction = abs(rate_outi) / (gain.ki * RATE_I_LIMIT)
            att_full = abs(att_outi or 0.0) >= 0.9 * ATT_KI * ATT_I_LIMIT
            # The outer trim is a last resort: only when the onboard has no authority left
            # (rate integral clamped at the highest gain we may set, attitude integral
            # clamped too); otherwise it fights the onboard integrators and tilts.
            no_gain_left = gain.ki >= cfg.ki_max - 0.5 or gain.given_up
            near = fraction > cfg.saturation_fraction and no_gain_left and att_full
            roomy = fraction < cfg.saturation_fraction - 0.2
        else:
            near = abs(axis.error_lpf_deg) > cfg.error_deadband_deg
            roomy = not near
        thrust_saturated = est.thrust >= 0.98 * self.config.envelope.max_thrust
        if near and not thrust_saturated:
            axis.integral_deg += cfg.trim_gain_per_s * error * dt
        elif roomy:
            axis.integral_deg *= math.exp(-dt / cfg.trim_leak_s)
        limit = cfg.trim_max_deg
        axis.integral_deg = max(-limit, min(limit, axis.integral_deg))

    def on_takeoff(self, t: float) -> None:
        cfg = self.config.trim
        self.yaw_lead.reset()
        self._floor_unload = LowPass()
        for axis in self.axes.values():
            axis.integral_deg = axis.feedforward_deg = 0.0
            # Fed forward only once off the floor: standing, the frame cannot follow the
            # offset, so both onboard integrators wind up on it, the rate outputs saturate
            # and the mixer's clipping takes the collective thrust below the weight (a
            # heavy load never lifted off). Without altitude telemetry: not at all.
            learnt = cfg.takeoff_ff_scale * axis.torque_units / (RATE_KP * ATT_KP)
            axis.pending_ff_deg = max(-cfg.trim_max_deg, min(cfg.trim_max_deg, learnt))
            # A trim learnt in an earlier flight beyond the stock integral range: raise ki
            # before lift-off, while the integrals are still zero.
            needed = abs(axis.torque_units) / (cfg.ki_target_fraction * RATE_I_LIMIT)
            needed = max(needed, cfg.takeoff_ki)
            if needed > RATE_KI_DEFAULT:
                self.gains.preload(axis.name, needed, t)
        self._last_t, self._lifting = t, True
        self._spool_pending = cfg.spool

    def takeoff_thrust(self, est: Estimate, t: float, hover: float) -> SpoolOutput | None:
        if self._spool_pending:
            self._spool_pending = False
            self.spool.start(est, hover, t)
        if self.spool.state == "idle":
            return None
        return self.spool.step(est, t, self.config.envelope.thrust_slew_per_s)

    @property
    def spool_stall_detail(self) -> str:
        return self.spool.stall_detail

    def on_load_caught(self, t: float) -> None:
        self._load_caught = True

    def on_ground(self, t: float) -> None:
        self.spool.state, self._spool_pending = "idle", False
        self._load_caught = False  # per flight: the next take-off starts without a catch
        self.priority.reset()
        self._clipped_since, self.gains.lowering = None, False
        for axis in self.axes.values():
            axis.integral_deg = axis.feedforward_deg = axis.pending_ff_deg = 0.0
        self.gains.restore(t)
        self._last_t = None

    def on_param_result(self, name: str, ok: bool, applied: float | None) -> None:
        self.gains.on_result(name, ok, applied)

    def take_requests(self) -> list[ParamRequest]:
        return self.gains.take_requests()


def floor_attitude(est: Estimate) -> tuple[float, float]:
    """The (roll, pitch) setpoint (deg, command frame) that cancels the onboard attitude
    integrals' part of the rate demand: the firmware asks for ATT_KP x (setpoint - angle)
    + attitude integral, so with this setpoint it asks for -ATT_KP x angle only (0 when
    the frame sits level; without integrator telemetry: level)."""
    roll = -(est.att_roll_outi or 0.0) / ATT_KP
    pitch = -(est.att_pitch_outi or 0.0) / ATT_KP
    return roll, pitch


def make_correction(config: StabilizerConfig) -> Correction:
    """The correction object of ``config.correction``."""
    if config.correction == "paper":
        return PaperCorrection(config)
    if config.correction == "trim":
        return TrimCorrection(config)
    return Correction(config)
