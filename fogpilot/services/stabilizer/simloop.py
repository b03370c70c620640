"""Closed loop in-process: the stabilizer logic flying the virtual Crazyflie.

No Zenoh and no clock: simulated time drives both sides. Telemetry is sampled at 100 Hz
from the sim's log variables (what the radio would log), the stabilizer ticks at 50 Hz,
and each setpoint and parameter write reaches the drone one link delay later.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from fogpilot.schemas import Control, GestureCommand, Telemetry
from fogpilot.schemas.messages import Action, Gesture
from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.filters import unwrap_near
from fogpilot.services.stabilizer.flight import Command
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.sim.params import Payload
from fogpilot.sim.sensors import ImuNoise
from fogpilot.sim.vehicle import VirtualCrazyflie
from fogpilot.sim.wind import WindConfig

TELEMETRY_PERIOD_S = 0.01
SETPOINT_PERIOD_S = 0.02
SLOW_EVERY = 10  # the radio's slow log block (acc): one sample per 10 telemetry periods
UAV = "cf1"
_LOGS = {
    "roll": "stabilizer.roll",
    "pitch": "stabilizer.pitch",
    "yaw": "stabilizer.yaw",
    "thrust": "stabilizer.thrust",
    "x": "stateEstimate.x",
    "y": "stateEstimate.y",
    "z": "stateEstimate.z",
    "vx": "stateEstimate.vx",
    "vy": "stateEstimate.vy",
    "vz": "stateEstimate.vz",
    "gyro_x": "gyro.x",
    "gyro_y": "gyro.y",
    "gyro_z": "gyro.z",
    "rate_roll_outi": "pid_rate.roll_outI",
    "rate_pitch_outi": "pid_rate.pitch_outI",
    "att_roll_outi": "pid_attitude.roll_outI",
    "att_pitch_outi": "pid_attitude.pitch_outI",
    "m1": "motor.m1",
    "m2": "motor.m2",
    "m3": "motor.m3",
    "m4": "motor.m4",
}


@dataclass(frozen=True)
class Event:
    """A scripted input at ``t`` (s): an operator action or a gesture stroke."""

    t: float
    action: Action | None = None
    gesture: Gesture | None = None
    height: float | None = None


@dataclass
class Sample:
    """One 100 Hz row of a run (truth from the sim, belief and intent from the fog)."""

    t: float
    roll: float  # deg, true, cflib convention (right down +)
    pitch: float  # deg, true, nose down +
    yaw: float  # deg, true, wrapped
    tilt: float  # deg, true
    x: float  # m, true
    y: float
    z: float
    z_target: float | None
    yaw_target: float | None  # deg, unwrapped
    rate_roll_outi: float
    rate_pitch_outi: float
    ki_roll: float
    ki_pitch: float
    flight: str
    locked: bool
    on_ground: bool = True  # some foot or motor top touches the floor
    yaw_unwrapped: float = 0.0  # deg, true, continuous across +-180
    air_xy: float = 0.0  # m/s, true horizontal speed through the air (drone - wind)
    wind_z: float = 0.0  # m/s, true vertical wind (up +)
    air_vx: float = 0.0  # m/s, true air-relative velocity (drone - wind), world x
    air_vy: float = 0.0  # m/s, ... world y


@dataclass
class Run:
    """Everything a run produced."""

    samples: list[Sample] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)
    params: list[tuple[float, str, float]] = field(default_factory=list)
    lock_reason: str = ""


# The radio's slow block (``radio.telemetry``): fetched as FP16 every 100 ms, carried in
# every Telemetry until the next sample.
_SLOW_LOGS = {"acc_x": "acc.x", "acc_y": "acc.y", "acc_z": "acc.z"}


def read_slow(vehicle: VirtualCrazyflie) -> dict[str, float]:
    """The slow block's values now, rounded as FP16 (what the radio fetches them as)."""
    return {f: float(np.float16(vehicle.log(name))) for f, name in _SLOW_LOGS.items()}


def read_telemetry(
    vehicle: VirtualCrazyflie, seq: int, stamp_ns: int, slow: dict[str, float] | None = None
) -> Telemetry:
    """The Telemetry message the radio would publish for the sim's current log values
    (``slow``: the slow block's latest values, carried)."""
    values = {field_: vehicle.log(name) for field_, name in _LOGS.items()}
    if slow:
        values.update(slow)
    values["yaw"] = max(-180.0, min(180.0, values["yaw"]))
    values["roll"] = max(-180.0, min(180.0, values["roll"]))
    values["pitch"] = max(-180.0, min(180.0, values["pitch"]))
    return Telemetry(
        uav=UAV, seq=seq, stamp_ns=stamp_ns, drone_ms=int(round(vehicle.time_s * 1000)), **values
    )


def send(vehicle: VirtualCrazyflie, cmd: Command) -> None:
    """Deliver one setpoint as the radio would (cflib semantics)."""
    if cmd.kind == "stop":
        vehicle.send_stop_setpoint()
    else:
        vehicle.send_setpoint(cmd.roll, cmd.pitch, cmd.yawrate, int(round(cmd.thrust)))


def _event_message(event: Event, seq: int, stamp_ns: int) -> Control | GestureCommand:
    if event.action is not None:
        return Control(
            uav=UAV, seq=seq, stamp_ns=stamp_ns, action=event.action, height=event.height
        )
    return GestureCommand(
        uav=UAV, cam="cam0", seq=seq, stamp_ns=stamp_ns, gesture=event.gesture or "none"
    )


@dataclass(frozen=True)
class Scenario:
    """One closed-loop run: the drone's load and weather, the script, the fog's config."""

    config: StabilizerConfig
    events: tuple[Event, ...]
    duration_s: float
    payload: Payload | None = None
    wind: WindConfig | None = None
    seed: int = 0
    link_delay_s: float = 0.01  # fog -> drone, one telemetry period
    gesture_heartbeat_s: float = 0.3  # the gesture service repeats its command (>= 3 Hz)
    start_z_m: float = 0.0  # > 0: released in the air (hand launch, integrators at zero)
    telemetry_gaps: tuple[tuple[float, float], ...] = ()  # (start s, length s): radio fade
    gesture_dies_s: float | None = None  # gesture service dies (no heartbeat, token gone)
    gesture_returns_s: float | None = None  # ... and comes back (liveliness, heartbeats)
    payload_changes: tuple[tuple[float, Payload | None], ...] = ()  # (t s, payload) mid-run
    imu_noise: ImuNoise | None = None  # the drone's IMU (None: the sim's default)


class _Link:
    """Setpoints and parameter writes in flight to the drone, delivered when due."""

    def __init__(self, vehicle: VirtualCrazyflie, delay_s: float, run: Run) -> None:
        self.vehicle, self.delay_s, self.run = vehicle, delay_s, run
        self.queue: deque[tuple[float, Callable[[], None]]] = deque()

    def post(self, t: float, action: Callable[[], None]) -> None:
        self.queue.append((t + self.delay_s, action))

    def deliver(self, t: float) -> None:
        while self.queue and self.queue[0][0] <= t + 1e-9:
            self.queue.popleft()[1]()


class _Inputs:
    """The scripted world around the stabilizer: events, gesture heartbeats (and the
    gesture service's death), telemetry fades and payload changes."""

    def __init__(self, scenario: Scenario, vehicle: VirtualCrazyflie, stab: Stabilizer) -> None:
        self.scenario, self.vehicle, self.stab = scenario, vehicle, stab
        self.events = sorted(scenario.events, key=lambda e: e.t)
        self.payloads = sorted(scenario.payload_changes, key=lambda c: c[0])
        self.next_event = self.next_payload = self.seq = 0
        self.next_beat = 0.0
        self.last_gesture: Gesture = "none"
        self.slow: dict[str, float] | None = None
        self.periods = 0  # telemetry periods so far (the slow block's clock)

    def gesture_alive(self, t: float) -> bool:
        died, back = self.scenario.gesture_dies_s, self.scenario.gesture_returns_s
        return died is None or t < died or (back is not None and t >= back)

    def telemetry_fading(self, t: float) -> bool:
        return any(start <= t < start + length for start, length in self.scenario.telemetry_gaps)

    def step(self, t: float) -> None:
        stab, stamp = self.stab, int(t * 1e9)
        while self.next_payload < len(self.payloads) and self.payloads[self.next_payload][0] <= t:
            self.vehicle.set_payload(self.payloads[self.next_payload][1])
            self.next_payload += 1
        self.seq += 1
        if self.periods % SLOW_EVERY == 0:
            self.slow = read_slow(self.vehicle)
        self.periods += 1
        if not self.telemetry_fading(t):
            stab.on_telemetry(read_telemetry(self.vehicle, self.seq, stamp, self.slow), t)
        alive = self.gesture_alive(t)
        stab.set_gesture_alive(alive)
        while self.next_event < len(self.events) and self.events[self.next_event].t <= t:
            message = _event_message(self.events[self.next_event], self.seq, stamp)
            if isinstance(message, Control):
                stab.on_control(message, t)
            elif alive:
                stab.on_gesture(message, t)
                self.last_gesture = message.gesture
            self.next_event += 1
            self.seq += 1
        if t >= self.next_beat and alive:
            beat = GestureCommand(
                uav=UAV, cam="cam0", seq=self.seq, stamp_ns=stamp, gesture=self.last_gesture,
                heartbeat=True,
            )  # fmt: skip
            stab.on_gesture(beat, t)
            self.next_beat = t + self.scenario.gesture_heartbeat_s


def simulate(
    scenario: Scenario, observer: Callable[[float, Stabilizer], None] | None = None
) -> Run:
    """Fly ``scenario``; returns the 100 Hz trace. Deterministic for a given seed."""
    vehicle = VirtualCrazyflie(
        payload=scenario.payload,
        wind=scenario.wind,
        seed=scenario.seed,
        start_z_m=scenario.start_z_m,
        imu_noise=scenario.imu_noise,
    )
    stab = Stabilizer(scenario.config)
    run = Run()
    link = _Link(vehicle, scenario.link_delay_s, run)
    inputs = _Inputs(scenario, vehicle, stab)
    steps = int(round(scenario.duration_s / TELEMETRY_PERIOD_S))
    for k in range(steps + 1):
        t = k * TELEMETRY_PERIOD_S
        vehicle.advance(t)
        link.deliver(t)
        inputs.step(t)
        if k % 2 == 0:
            _tick(stab, vehicle, link, run, t)
        if observer is not None:
            observer(t, stab)
        sample = _sample(vehicle, stab, t)
        previous = run.samples[-1].yaw_unwrapped if run.samples else sample.yaw
        sample.yaw_unwrapped = unwrap_near(sample.yaw, previous)
        run.samples.append(sample)
    run.lock_reason = vehicle.firmware.lock_reason
    return run


def _tick(stab: Stabilizer, vehicle: VirtualCrazyflie, link: _Link, run: Run, t: float) -> None:
    out = stab.tick(t)
    run.commands.append(out.command)
    command = out.command
    link.post(t, functools.partial(send, vehicle, command))
    for request in out.params:
        run.params.append((t, request.name, request.value))
        link.post(t, functools.partial(vehicle.set_param, request.name, request.value))


def _sample(vehicle: VirtualCrazyflie, stab: Stabilizer, t: float) -> Sample:
    s = vehicle.physics.state
    roll, pitch_legacy, yaw = vehicle.true_attitude_deg
    wind_x, wind_y, wind_z = vehicle.wind.last
    return Sample(
        t=t,
        roll=roll,
        pitch=-pitch_legacy,
        yaw=yaw,
        tilt=vehicle.tilt_deg,
        x=s.x,
        y=s.y,
        z=s.z,
        z_target=stab.flight.z_target,
        yaw_target=stab.flight.yaw_target,
        rate_roll_outi=vehicle.log("pid_rate.roll_outI"),
        rate_pitch_outi=vehicle.log("pid_rate.pitch_outI"),
        ki_roll=vehicle.param("pid_rate.roll_ki"),
        ki_pitch=vehicle.param("pid_rate.pitch_ki"),
        flight=stab.flight.state,
        locked=vehicle.locked,
        on_ground=s.on_ground,
        air_xy=math.hypot(s.vx - wind_x, s.vy - wind_y),
        wind_z=wind_z,
        air_vx=s.vx - wind_x,
        air_vy=s.vy - wind_y,
    )
