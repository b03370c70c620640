"""The stabilizer as one object: messages and time (s) in, commands out.

``Stabilizer`` wires the estimator, the flight logic, a correction mode and the envelope.
The live service calls ``on_*`` from its subscriptions and ``tick`` from a 50 Hz timer;
the evaluation calls the same methods with simulated time.
"""

from __future__ import annotations

from dataclasses import dataclass

from fogpilot.schemas import Control, GestureCommand, LinkStatus, ParamResult, Telemetry
from fogpilot.schemas.messages import Gesture
from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.correction import Attitude, ParamRequest, make_correction
from fogpilot.services.stabilizer.envelope import Envelope
from fogpilot.services.stabilizer.estimate import Estimate, Estimator
from fogpilot.services.stabilizer.failsafe import RESUME_MIN_Z_M, BlindDescent, GestureWatch
from fogpilot.services.stabilizer.filters import wrap_deg
from fogpilot.services.stabilizer.flight import YAWRATE_SIGN, Command, FlightLogic
from fogpilot.services.stabilizer.thrustlock import ThrustLockWatch


@dataclass(frozen=True, slots=True)
class TickOutput:
    """What one tick sends: the setpoint, any parameter writes, and the capture time (ns,
    0: none) of the gesture this setpoint is the first to reflect (latency tracing)."""

    command: Command
    params: list[ParamRequest]
    origin_stamp_ns: int = 0


@dataclass(frozen=True, slots=True)
class Snapshot:
    """The fields of StabilizerState (deg, m, ms), without the message envelope. Attitude
    in the telemetry convention (pitch nose up positive); trims as added to the setpoint
    (cflib convention, pitch nose down positive)."""

    flight: str
    correction: str
    roll: float
    pitch: float
    yaw: float  # wrapped
    trim_roll: float
    trim_pitch: float
    z: float | None
    z_target: float | None
    yaw_target: float | None  # wrapped
    gesture: Gesture
    envelope_hits: int
    telemetry_age_ms: float | None
    gesture_age_ms: float | None
    reason: str


class Stabilizer:
    """One drone's fog stabilizer."""

    def __init__(self, config: StabilizerConfig | None = None) -> None:
        self.config = config or StabilizerConfig()
        self.estimator = Estimator()
        self.flight = FlightLogic(self.config.flight)
        self.correction = make_correction(self.config)
        self.flight.floor_yaw_offset = self.correction.floor_yaw_offset
        self.flight.yaw_lead = self.correction.yaw_drag_lead
        self.envelope = Envelope(self.config.envelope)
        self.gesture: Gesture = "none"
        self.gesture_t: float | None = None  # s, arrival of the last gesture message
        self.gesture_alive = True
        self._gesture_seq: int | None = None
        self._holding = False
        self._blind: BlindDescent | None = None  # flying without telemetry
        self._gestures = GestureWatch()
        self._last_tick: float | None = None
        self._was_airborne = False
        self._origin_ns = 0  # gesture capture time not yet reflected by a scheduled tick
        self._catches_seen = 0  # the hover observer's load catches passed on
        self._thrust_lock = ThrustLockWatch(self.config.thrust_lock)
        self.radio_failsafe = "none"  # the radio's failsafe state, from its LinkStatus
        self._sent_thrust = 0.0  # units, of the last setpoint

    @property
    def estimate(self) -> Estimate | None:
        return self.estimator.estimate

    def on_telemetry(self, tel: Telemetry, t: float) -> None:
        self.estimator.resting = self.flight.state in ("idle", "armed")
        self.estimator.update(tel, t)

    def on_gesture(self, msg: GestureCommand, t: float) -> bool:
        """A gesture stroke steps a target once; heartbeats only keep it fresh. True when
        a target changed: the caller should send a setpoint now, not at the next tick."""
        fresh = not msg.heartbeat or msg.gesture != self.gesture
        self.gesture, self.gesture_t = msg.gesture, t
        changed = False
        if fresh and msg.seq != self._gesture_seq and not self._gesture_stale(t):
            changed = self.flight.gesture(msg.gesture)
            # The origin marks the setpoint that first reflects the stroke; a stroke that
            # moves no target (an altitude limit, not flying) is reflected by none.
            if changed and msg.origin_stamp_ns and not msg.heartbeat:
                self._origin_ns = msg.origin_stamp_ns
        self._gesture_seq = msg.seq
        return changed

    def on_control(self, msg: Control, t: float) -> bool:
        accepted = self.flight.control(msg.action, self.estimate, msg.height)
        if accepted and msg.action == "takeoff":
            self._thrust_lock.new_takeoff()
        self._after_transition(t)
        return accepted

    def on_link(self, msg: LinkStatus) -> None:
        """The radio's link status (on change and at 1 Hz): its failsafe state."""
        self.radio_failsafe = msg.failsafe

    def on_param_result(self, msg: ParamResult) -> None:
        self.correction.on_param_result(msg.name, msg.ok, msg.applied)

    def set_gesture_alive(self, alive: bool) -> None:
        """The gesture service's liveliness token (gone -> hold)."""
        self.gesture_alive = alive

    def _gesture_stale(self, t: float) -> bool:
        if not self.gesture_alive or self.gesture_t is None:
            return True
        return t - self.gesture_t > self.config.envelope.gesture_stale_s

    def telemetry_age(self, t: float) -> float | None:
        """s since the last telemetry arrived, None before the first."""
        received = self.estimator.received_t
        return None if received is None else max(0.0, t - received)

    def _after_transition(self, t: float) -> None:
        airborne = self.flight.airborne
        if self._was_airborne and not airborne:
            self.correction.on_ground(t)
            self._blind = None
        self._was_airborne = airborne

    def _supervise(self, est: Estimate | None, t: float) -> None:
        """Tumble, stale telemetry and lost gestures, before the flight logic runs."""
        flight = self.flight
        if est is not None and flight.airborne and self.envelope.tumbled(est):
            flight.control("stop", est, None)
            flight.reason = "tilt beyond the stop angle"
        self._supervise_telemetry(est, t)
        self._supervise_radio(est)
        holding = self._gesture_stale(t)
        if holding and not self._holding:
            flight.hold()
        self._holding = holding
        self._gestures.update(flight.state, holding, t)
        if self._gestures.land_due(self.config.envelope, flight.state, t):
            flight.land("gesture input lost: landing", self.config.envelope.failsafe_land_rate_ms)

    def _supervise_radio(self, est: Estimate | None) -> None:
        """The radio's failsafe landed the drone under a flight we believe goes on (the bus
        was gone long enough for it to commit to landing, and our telemetry came back while
        it was still descending): the flight is over. Why: the radio ignores the stream until
        a zero-thrust setpoint, so "flying" on the floor would wind the altitude loop up,
        and a touchdown's re-lift would send exactly that setpoint and take off again on
        its own -- the latch exists so that only the operator restarts the motors. Only
        once on the floor: a take-off passes a stale "stopped" on its way up, and in the
        air the radio's own descent is under way."""
        if self.flight.state != "flying" or self.radio_failsafe not in ("descend", "stopped"):
            return
        if est is not None and est.z is not None and est.z < RESUME_MIN_Z_M:
            self.flight.land(f"the radio's failsafe landed the drone ({self.radio_failsafe})")

    def _supervise_telemetry(self, est: Estimate | None, t: float) -> None:
        """Stale: level and descend blind; back soon while airborne: resume the flight."""
        flight, cfg = self.flight, self.config.envelope
        age = self.telemetry_age(t)
        stale = age is None or age > cfg.telemetry_stale_s
        blind = self._blind
        if flight.airborne and stale:
            if blind is None:
                z0 = est.z if est else None
                self._blind = BlindDescent(
                    cfg, t, z0, flight.hover_thrust, flight.state, flight.z_goal
                )
                flight.state, flight.reason = "landing", "telemetry stale: level and descend"
            elif blind.cut_due(t):
                flight.control("stop", est, None)
                flight.reason = "telemetry stale too long: motors stopped"
        elif not stale and blind is not None:
            self._blind = None
            back = blind.resume_state in ("takeoff", "flying")
            if est is None or not flight.airborne:
                return
            if back and blind.may_resume(t, est.z):
                flight.resume(blind.resume_state, blind.resume_z_goal, est, "telemetry back")
            else:  # keep landing, from where the drone is now (not where it went blind)
                flight.resume("landing", 0.0, est, "telemetry back: landing")

    def _watch_thrust_lock(self, est: Estimate, t: float) -> None:
        """A take-off whose thrust the drone does not run: handshake again (see thrustlock)."""
        watch = self._thrust_lock
        if not watch.update(t, self._sent_thrust, est.thrust, self.telemetry_age(t)):
            return
        if watch.exhausted:
            self.flight.abort_takeoff(
                "take-off aborted: the drone does not run the thrust it is sent"
                " (thrust lock closed, or the radio's failsafe latched)"
            )
        else:
            self.flight.retry_takeoff(
                f"take-off: the motors stay off, thrust-lock handshake {watch.handshakes}"
            )
        self._after_transition(t)

    def tick(self, t: float, *, immediate: bool = False) -> TickOutput:
        """Compute the setpoint due at ``t`` (s). ``immediate``: an extra setpoint between
        scheduled ticks (a gesture changed a target); the gesture's origin stamp then
        also rides on the next scheduled setpoint, in case the extra one is dropped."""
        dt = 0.0 if self._last_tick is None else max(0.0, min(0.1, t - self._last_tick))
        self._last_tick = t
        est = self.estimate
        self._supervise(est, t)
        if est is not None and self.flight.state == "takeoff":
            self._watch_thrust_lock(est, t)
        restart = False
        if est is not None and self.flight.begin_takeoff_if_ready(est):
            self.correction.on_takeoff(t)
        elif est is not None and self.correction.respools and self.flight.touched_down(est, t):
            self.correction.on_takeoff(t)
            restart = True
        if self._blind is not None and self.flight.airborne:
            cmd = Command("attitude", thrust=self._blind.thrust(t))
        elif restart:
            # One zero-thrust setpoint: the firmware resets its wound-up integrators (as
            # before any take-off) and the spool-up starts from rest on the next tick.
            cmd = Command("attitude")
        else:
            cmd = self._flight_command(est, t)
        self._after_transition(t)
        out = self.envelope.apply(cmd, dt)
        self.flight.track_setpoint(out, dt, est)
        if out.kind == "attitude" and out.thrust == 0.0:
            self.flight.zero_thrust_sent += 1
        self._sent_thrust = out.thrust if out.kind == "attitude" else 0.0
        origin = self._origin_ns
        if not immediate:
            self._origin_ns = 0
        return TickOutput(out, self.correction.take_requests(), origin)

    def _flight_command(self, est: Estimate | None, t: float) -> Command:
        cmd = self.flight.command(est, t)
        catches = self.flight.hover_observer.catches
        if catches != self._catches_seen:
            self._catches_seen = catches
            self.correction.on_load_caught(t)
        if est is None or not self.flight.airborne or cmd.kind != "attitude":
            return cmd
        thrust = cmd.thrust
        if self.flight.state == "takeoff":
            spool = self.correction.takeoff_thrust(est, t, self.flight.hover_thrust)
            if spool is not None:
                thrust = spool.thrust if spool.override else thrust
                if spool.liftoff is not None:
                    self.flight.lifted_off(spool.liftoff, est)
                elif spool.state == "spooling":
                    self.flight.back_on_floor()  # (also before the first lift-off: no-op)
                elif spool.state == "stalled":
                    detail = self.correction.spool_stall_detail
                    self.flight.abort_takeoff(
                        f"take-off aborted: the motors cannot level the load ({detail})"
                    )
                    return Command("attitude")
        target = self.flight.yaw_target if self.flight.yaw_target is not None else est.yaw
        taking_off = self.flight.state == "takeoff"
        att = self.correction.correct(
            Attitude(cmd.roll, cmd.pitch, target),
            est,
            t,
            True,
            taking_off=taking_off,
            hover_thrust=self.flight.hover_thrust,
            climbing=self.flight.climbing_to_goal(est),
        )
        yaw_extra = YAWRATE_SIGN * self.config.flight.yaw_kp * (att.yaw_target - target)
        return Command("attitude", att.roll, att.pitch, cmd.yawrate + yaw_extra, thrust)

    def snapshot(self, t: float) -> Snapshot:
        est, flight = self.estimate, self.flight
        trim_roll, trim_pitch = self.correction.trim
        tel_age = self.telemetry_age(t)
        return Snapshot(
            flight=flight.state,
            correction=self.correction.mode,
            roll=wrap_deg(est.roll) if est else 0.0,
            pitch=-wrap_deg(est.pitch) if est else 0.0,  # telemetry (legacy) convention
            yaw=wrap_deg(est.yaw) if est else 0.0,
            trim_roll=max(-90.0, min(90.0, trim_roll)),
            trim_pitch=max(-90.0, min(90.0, trim_pitch)),
            z=est.z if est else None,
            z_target=flight.z_target,
            yaw_target=wrap_deg(flight.yaw_target) if flight.yaw_target is not None else None,
            gesture="none" if self._gesture_stale(t) else self.gesture,
            envelope_hits=self.envelope.hits,
            telemetry_age_ms=None if tel_age is None else tel_age * 1e3,
            gesture_age_ms=None if self.gesture_t is None else max(0.0, t - self.gesture_t) * 1e3,
            reason=flight.reason,
        )
