"""Fog stabilizer for one drone: telemetry, gestures and control in; setpoints out.

Subscribes to ``<prefix>/uav/<uav>/{telemetry,gesture,control,param_result,link}``, filters
the telemetry (Kalman: roll, pitch, unwrapped yaw with rates and gyro bias; altitude and
vertical speed with a flow deck), runs the flight logic (arm, take-off, land, stop,
disarm; altitude and heading hold; gestures step the targets) and the safety envelope,
and publishes a Setpoint every 20 ms on absolute deadlines, StabilizerState at 10 Hz and
ParamUpdate when the correction adapts the onboard gains.

correction modes:
  off     onboard stabilization only: the flight logic's attitude passes through
  paper   the paper's delta = (E - F) / E (E: Kalman estimate, F: telemetry), guarded
  trim    (default) outer trim with anti-windup; raises pid_rate.roll_ki/pitch_ki within
          bounds while the onboard rate integral sits near its limit; stock gains are
          restored on the ground

safety: commanded tilt, yaw rate, thrust and slew are clamped; a measured tilt beyond
60 deg stops the motors. Gesture input lost (stream stale, or the gesture service's
liveliness token gone) holds the targets at once and, if it had been present in this
flight and does not return within --gesture-land-after (2 s), lands at 0.4 m/s (from
0.5 m: on the floor ~3.3 s after the loss); a stream that returns during that landing
does not take off again (the operator must). Stale telemetry (> 0.3 s) levels and
descends open-loop at a limited sink rate (0.25 m/s); telemetry back within 3 s while
still airborne resumes the interrupted flight (a radio fade does not end it); otherwise
the motors stop once the drone should be on the floor (at most 5 s). A flight the
radio's own failsafe landed (its LinkStatus says descend/stopped) ends on the floor: it is
not re-lifted without the operator. A take-off whose thrust the drone does not run (its
thrust lock closed again, e.g. it rebooted after the handshake) sends the zero-thrust
handshake again, up to 3 times, then is aborted with that reason. Every flight state
change is logged with its reason.

gestures (image directions): up/down change the altitude target by --altitude-step,
left/right the heading by --heading-step (left = counter-clockwise, --mirror swaps).

several drones, one process: --uav is repeatable and takes comma lists (--uav cf0,cf1
or --uav cf0 --uav cf1); each drone has its own filter, flight logic, keys and setpoint
stream, all ticked by one 50 Hz timer (every drone's setpoint on the same deadline) and
sharing one bus session, one liveliness token and one ServiceStats.

examples:
  fogpilot stabilizer --uav cf1
  fogpilot stabilizer --uav cf1 --correction off --hover-height 0.8
  fogpilot stabilizer --uav cf0,cf1,cf2,cf3,cf4,cf5,cf6,cf7
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import sys
import threading
import time

from fogpilot.core.bus import AliveWatcher
from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.pacing import Pacer
from fogpilot.core.runtime import Service, run_service
from fogpilot.schemas import (
    Control,
    GestureCommand,
    LinkStatus,
    ParamResult,
    ParamUpdate,
    Setpoint,
    StabilizerState,
    Telemetry,
)
from fogpilot.services.stabilizer.config import CORRECTION_MODES, StabilizerConfig
from fogpilot.services.stabilizer.correction import ParamRequest
from fogpilot.services.stabilizer.flight import Command
from fogpilot.services.stabilizer.logic import Stabilizer, TickOutput

SETPOINT_PERIOD_S = 0.02  # 50 Hz
STATE_EVERY = 5  # StabilizerState every 5th scheduled setpoint: 10 Hz
HEARTBEAT_EVERY = 25  # systemd watchdog ping every 0.5 s, not a socket per tick
# A thread waiting for the GIL waits this long before it asks the holder to let go (the
# default is 5 ms, more than the 3 ms jitter budget of the setpoint timer).
SWITCH_INTERVAL_S = 0.0005


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--uav",
        action="append",
        default=None,
        metavar="UAV[,UAV...]",
        help="drone id in the keys (default: cf1); repeatable, comma lists too",
    )
    parser.add_argument(
        "--correction",
        choices=CORRECTION_MODES,
        default="trim",
        help="fog correction mode (default: trim)",
    )
    parser.add_argument(
        "--hover-height",
        type=float,
        default=0.5,
        metavar="M",
        help="take-off height when Control gives none (default: 0.5 m)",
    )
    parser.add_argument(
        "--altitude-step",
        type=float,
        default=0.2,
        metavar="M",
        help="altitude change per up/down gesture (default: 0.2 m)",
    )
    parser.add_argument(
        "--heading-step",
        type=float,
        default=30.0,
        metavar="DEG",
        help="heading change per left/right gesture (default: 30 deg)",
    )
    parser.add_argument(
        "--mirror", action="store_true", help="swap left/right (camera facing the user)"
    )
    parser.add_argument(
        "--gesture-land-after",
        type=float,
        default=2.0,
        metavar="S",
        help="land when gesture input stays lost this long after the hold (default: 2 s)",
    )
    parser.add_argument(
        "--gesture-service",
        default="gesture",
        help="service name whose liveliness tokens gate gestures",
    )
    add_bus_arguments(parser)


def uavs_from_args(args: argparse.Namespace) -> list[str]:
    """Every drone id of ``--uav`` in order (default cf1); ValueError on a repeat."""
    uavs = [u for spec in (args.uav or ["cf1"]) for u in spec.split(",") if u]
    if not uavs or len(set(uavs)) != len(uavs):
        raise ValueError(f"--uav: expected distinct drone ids, got {uavs}")
    return uavs


def config_from_args(args: argparse.Namespace) -> StabilizerConfig:
    base = StabilizerConfig()
    flight = dataclasses.replace(
        base.flight,
        hover_height_m=args.hover_height,
        altitude_step_m=args.altitude_step,
        heading_step_deg=args.heading_step,
        mirror=args.mirror,
    )
    envelope = dataclasses.replace(base.envelope, gesture_land_after_s=args.gesture_land_after)
    return dataclasses.replace(base, correction=args.correction, flight=flight, envelope=envelope)


def to_setpoint(uav: str, cmd: Command, seq: int, stamp_ns: int, origin_ns: int = 0) -> Setpoint:
    """The wire message of one command (roll/pitch clamped into the schema's range);
    ``origin_ns``: capture time of the gesture it is the first to reflect (0: none)."""
    return Setpoint(
        uav=uav,
        seq=seq,
        stamp_ns=stamp_ns,
        kind=cmd.kind,
        roll=max(-90.0, min(90.0, cmd.roll)),
        pitch=max(-90.0, min(90.0, cmd.pitch)),
        yawrate=max(-720.0, min(720.0, cmd.yawrate)),
        thrust=int(round(max(0.0, min(65535.0, cmd.thrust)))),
        origin_stamp_ns=origin_ns,
    )


class StabilizerNode:
    """Bus wiring around one ``Stabilizer``. Every call into the logic holds ``lock``, and
    so does every setpoint put, so seq order is publish order across the timer thread
    and the gesture callback (which publishes at once when a target changes)."""

    def __init__(
        self,
        service: Service,
        uav: str,
        config: StabilizerConfig,
        gesture_service: str,
        alive: AliveWatcher | None = None,
    ) -> None:
        self.service, self.uav = service, uav
        self.logic = Stabilizer(config)
        self.lock = threading.Lock()
        keys, bus = service.keys, service.bus
        self.setpoints = bus.publisher(keys.setpoint(uav), Setpoint)
        self.states = bus.publisher(keys.state(uav), StabilizerState)
        self.params = bus.publisher(keys.param(uav), ParamUpdate)
        self.alive = alive or AliveWatcher(bus.session, keys.prefix)
        self._gesture_alive_prefix = f"{keys.prefix}/alive/{gesture_service}/"
        self.seq = 0
        self.ticks = 0
        self._flight_logged: tuple[str, str] = ("", "")  # (state, reason) last logged
        bus.subscribe(keys.telemetry(uav), Telemetry, self._on_telemetry)
        bus.subscribe(keys.gesture(uav), GestureCommand, self._on_gesture)
        bus.subscribe(keys.control(uav), Control, self._on_control)
        bus.subscribe(keys.param_result(uav), ParamResult, self._on_param_result)
        bus.subscribe(keys.link(uav), LinkStatus, self._on_link)

    @staticmethod
    def now() -> float:
        return time.monotonic()

    def _on_telemetry(self, msg: Telemetry) -> None:
        started = time.perf_counter()
        with self.lock:
            self.logic.on_telemetry(msg, self.now())
        self.service.bus.stats.latency("filter", (time.perf_counter() - started) * 1e3)

    def _on_gesture(self, msg: GestureCommand) -> None:
        alive = self.gesture_alive()
        with self.lock:
            if not self.logic.on_gesture(msg, self.now()):
                return
            # A target moved: send it now rather than up to 20 ms later (the e2e latency).
            out = self._publish(alive, immediate=True)
        self._after_publish(out)

    def _on_control(self, msg: Control) -> None:
        with self.lock:
            accepted = self.logic.on_control(msg, self.now())
            reason = self.logic.flight.reason
        self.service.log.info(
            "control %s from %r: %s", msg.action, msg.source, reason if not accepted else "accepted"
        )

    def _on_link(self, msg: LinkStatus) -> None:
        with self.lock:
            self.logic.on_link(msg)

    def _on_param_result(self, msg: ParamResult) -> None:
        with self.lock:
            self.logic.on_param_result(msg)
        if not msg.ok:
            self.service.log.warning("param %s=%s refused: %s", msg.name, msg.requested, msg.error)

    def gesture_alive(self) -> bool:
        return any(k.startswith(self._gesture_alive_prefix) for k in self.alive.alive())

    def _publish(self, alive: bool, *, immediate: bool) -> TickOutput:
        """Compute one setpoint and put it (caller holds ``lock``)."""
        started = time.perf_counter()
        self.logic.set_gesture_alive(alive)
        out = self.logic.tick(self.now(), immediate=immediate)
        self.seq += 1
        stamp = time.time_ns()
        self.setpoints.put(to_setpoint(self.uav, out.command, self.seq, stamp, out.origin_stamp_ns))
        self.service.bus.stats.latency("tick", (time.perf_counter() - started) * 1e3)
        return out

    def step(self) -> None:
        """One scheduled 50 Hz tick: the setpoint first, then parameters and (10 Hz) state,
        so the bookkeeping never delays the setpoint."""
        alive = self.gesture_alive()
        with self.lock:
            out = self._publish(alive, immediate=False)
            snapshot = self.logic.snapshot(self.now()) if self.ticks % STATE_EVERY == 0 else None
            flight = (self.logic.flight.state, self.logic.flight.reason)
        self.ticks += 1
        self._after_publish(out)
        if flight != self._flight_logged:
            self._flight_logged = flight
            state, reason = flight
            self.service.log.info("flight %s%s", state, f": {reason}" if reason else "")
        if snapshot is not None:
            fields = dataclasses.asdict(snapshot)
            self.states.put(
                StabilizerState(uav=self.uav, seq=self.seq, stamp_ns=time.time_ns(), **fields)
            )

    def _after_publish(self, out: TickOutput) -> None:
        for request in out.params:
            self.put_param(request)

    def put_param(self, request: ParamRequest, reason: str | None = None) -> None:
        self.params.put(
            ParamUpdate(
                uav=self.uav,
                seq=self.seq,
                stamp_ns=time.time_ns(),
                name=request.name,
                value=request.value,
                reason=request.reason if reason is None else reason,
            )
        )

    def restore(self) -> None:
        """On the way out: stock gains back if we changed them."""
        with self.lock:
            self.logic.correction.on_ground(self.now())
            requests = self.logic.correction.take_requests()
        for request in requests:
            self.put_param(request, "stabilizer stopping")


def serve(service: Service, nodes: list[StabilizerNode]) -> None:
    """The 50 Hz loop on absolute deadlines (a late tick never shifts later ones), in its
    own thread so signal handlers and start-up work never run on it."""
    service.ready()
    # Start-up objects (zenoh, pydantic, numpy) are permanent: keep them out of the
    # collector so a GC pass in the loop has little to walk.
    gc.collect()
    gc.freeze()
    timer = threading.Thread(target=_timer_loop, args=(service, nodes), name="setpoint-timer")
    timer.start()
    try:
        while timer.is_alive() and not service.stop.wait(0.5):
            pass
    finally:
        service.stop.set()
        timer.join()


def _timer_loop(service: Service, nodes: list[StabilizerNode]) -> None:
    stats = service.bus.stats
    pacer = Pacer(1.0 / SETPOINT_PERIOD_S, time.monotonic())
    last: float | None = None
    ticks = 0
    while not service.stop.is_set():
        wait = pacer.due_s() - time.monotonic()
        if wait > 0 and service.stop.wait(wait):
            break
        missed = pacer.frames_late(time.monotonic())
        if missed:  # fell behind by a whole tick or more: skip, don't burst
            pacer.advance(missed)
            stats.dropped("setpoint", missed * len(nodes))
            last = None
        pacer.advance()
        for node in nodes:
            node.step()
        now = time.monotonic()
        if last is not None:
            stats.latency("setpoint_jitter", abs(now - last - SETPOINT_PERIOD_S) * 1e3)
        last = now
        ticks += 1
        if ticks % HEARTBEAT_EVERY == 0:
            service.heartbeat()


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    try:
        uavs = uavs_from_args(args)
    except ValueError as exc:
        sys.stderr.write(f"fogpilot stabilizer: {exc}\n")
        return 2
    config = config_from_args(args)
    sys.setswitchinterval(SWITCH_INTERVAL_S)

    def body(service: Service) -> None:
        alive = AliveWatcher(service.bus.session, service.keys.prefix)
        nodes = [StabilizerNode(service, uav, config, args.gesture_service, alive) for uav in uavs]
        service.log.info("stabilizing %s, correction %s", ",".join(uavs), config.correction)
        try:
            serve(service, nodes)
        finally:
            for node in nodes:
                node.restore()
            alive.close()

    name = uavs[0] if len(uavs) == 1 else f"{uavs[0]}-{uavs[-1]}"
    instance = opts.instance or default_instance(name)
    return run_service("stabilizer", opts, body, instance=instance)
