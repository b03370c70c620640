"""The whole fogpilot chain as real processes, and a probe that watches one drone fly.

``Pipeline`` starts router, virtual Crazyflie, radio, stabilizer, gesture and camera the way
``fogpilot up`` does (each its own ``python -m fogpilot`` process, Zenoh clients of one
router on loopback), and can kill, restart and re-fly any of them. ``FlightProbe`` keeps
a time-stamped history of telemetry, stabilizer state, link status, gestures and setpoints
with waiting helpers that take deadlines. Every wait is on a condition, never a bare sleep;
every failure message carries the tail of the relevant logs.
"""

from __future__ import annotations

import math
import signal
import socket
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, TypeVar

import zenoh

from fogpilot.core.bus import AliveWatcher, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port
from fogpilot.schemas import (
    Control,
    DecodeError,
    GestureCommand,
    LinkStatus,
    Message,
    ServiceStats,
    Setpoint,
    StabilizerState,
    Telemetry,
    decode,
    encode,
)
from fogpilot.schemas.keys import Keys
from fogtest.clients import wait_until

M = TypeVar("M", bound=Message)

UAV = "cf1"
CAM = "cam0"
KEYS = Keys()
READY_TIMEOUT_S = 30.0  # 2 cores, six Python processes importing cv2/cflib/zenoh at once
LEVEL_DEG = 5.0  # |roll| and |pitch| below this count as level
LANDED_Z_M = 0.1  # on the ground: below this height with every motor stopped
SERVICES = ("radio", "stabilizer", "gesture", "camera")


def level(t: Telemetry) -> bool:
    return abs(t.roll) < LEVEL_DEG and abs(t.pitch) < LEVEL_DEG


def motors_off(t: Telemetry) -> bool:
    return all(m is not None and m == 0 for m in (t.m1, t.m2, t.m3, t.m4))


def landed(t: Telemetry) -> bool:
    return t.z is not None and t.z < LANDED_Z_M and motors_off(t)


def yaw_delta(a: float, b: float) -> float:
    """``b - a`` in deg, wrapped to (-180, 180]."""
    d = (b - a) % 360.0
    return d - 360.0 if d > 180.0 else d


class Series(Generic[M]):
    """Every decoded message on one key with its monotonic receipt time (s), bounded."""

    def __init__(self, schema: type[M], maxlen: int = 30000, uav: str | None = None) -> None:
        self.schema = schema
        self.uav = uav  # if set, messages naming another drone are not ours (flood tests)
        self.items: deque[tuple[float, M]] = deque(maxlen=maxlen)
        self.cond = threading.Condition()
        self.undecodable = 0  # the flood test's own garbage on keys we also watch
        self.total = 0  # messages ever appended (the deque forgets the oldest)

    def __call__(self, sample: zenoh.Sample) -> None:
        try:
            message = decode(sample.payload.to_bytes(), self.schema)
        except DecodeError:
            self.undecodable += 1
            return
        if self.uav is not None and getattr(message, "uav", self.uav) != self.uav:
            self.undecodable += 1
            return
        with self.cond:
            self.items.append((time.monotonic(), message))
            self.total += 1
            self.cond.notify_all()

    def latest(self) -> M | None:
        with self.cond:
            return self.items[-1][1] if self.items else None

    def since(self, after: float, until: float = math.inf) -> list[tuple[float, M]]:
        with self.cond:
            return [(at, m) for at, m in self.items if after <= at < until]

    def wait_for(
        self,
        predicate: Callable[[M], bool],
        timeout: float,
        after: float | None = None,
        what: str = "",
        context: Callable[[], str] | None = None,
    ) -> tuple[float, M]:
        """First message received at or after ``after`` (default: now) matching
        ``predicate``; AssertionError with the last message (and ``context()``) otherwise."""
        start = time.monotonic() if after is None else after
        deadline = time.monotonic() + timeout
        checked = 0  # messages (by total count) already looked at: each is tested once
        with self.cond:
            while True:
                first = self.total - len(self.items)
                for index in range(max(checked, first), self.total):
                    at, message = self.items[index - first]
                    if at >= start and predicate(message):
                        return at, message
                checked = self.total
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    last = self.items[-1] if self.items else None
                    extra = "\n" + context() if context else ""
                    raise AssertionError(
                        f"no {self.schema.__name__} {what or 'matching'} within {timeout} s"
                        f" (last: {last}){extra}"
                    )
                self.cond.wait(remaining)


class FlightProbe:
    """Subscribes to one drone's telemetry, state, link, gesture and setpoint keys."""

    def __init__(self, session: zenoh.Session, uav: str = UAV) -> None:
        self.telemetry: Series[Telemetry] = Series(Telemetry, 30000, uav)
        self.state: Series[StabilizerState] = Series(StabilizerState, 3000, uav)
        self.link: Series[LinkStatus] = Series(LinkStatus, 3000, uav)
        self.gesture: Series[GestureCommand] = Series(GestureCommand, 3000, uav)
        self.setpoint: Series[Setpoint] = Series(Setpoint, 15000, uav)
        self._subscribers = [
            session.declare_subscriber(KEYS.telemetry(uav), self.telemetry),
            session.declare_subscriber(KEYS.state(uav), self.state),
            session.declare_subscriber(KEYS.link(uav), self.link),
            session.declare_subscriber(KEYS.gesture(uav), self.gesture),
            session.declare_subscriber(KEYS.setpoint(uav), self.setpoint),
        ]

    def flight(self) -> str:
        state = self.state.latest()
        return state.flight if state else "unknown"

    def close(self) -> None:
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers.clear()


@dataclass
class Pipeline:
    """Router, sim, radio, stabilizer, gesture and camera as separate processes."""

    log_dir: Path
    camera_source: str = "synthetic"
    camera_args: Sequence[str] = ()
    stabilizer_args: Sequence[str] = ()
    radio_args: Sequence[str] = ()
    sim_args: Sequence[str] = ()
    services: Sequence[str] = SERVICES
    group: ProcessGroup = field(init=False)
    router_port: int = field(default_factory=free_port)
    sim_port: int = field(default_factory=lambda: free_port(socket.SOCK_DGRAM))
    expected: dict[str, set[int]] = field(default_factory=dict)  # name -> allowed exit codes
    sim_started: float = 0.0  # monotonic s when the sim printed its ready line
    _stop: threading.Event = field(default_factory=threading.Event)
    _control_seq: int = 0

    def __post_init__(self) -> None:
        self.group = ProcessGroup(self.log_dir)
        self.session: zenoh.Session | None = None
        self.alive: AliveWatcher | None = None
        self.probe: FlightProbe | None = None
        self._control: zenoh.Publisher | None = None

    # --- addresses and argv ------------------------------------------------------------

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.router_port}"

    @property
    def uri(self) -> str:
        return f"udp://127.0.0.1:{self.sim_port}"

    @property
    def toc_cache(self) -> Path:
        return self.log_dir / "toc"

    def instance(self, name: str) -> str:
        return f"e2e-{name}"

    def alive_key(self, name: str) -> str:
        return KEYS.alive(name, self.instance(name))

    def _argv(self, name: str) -> list[str]:
        own = {
            "radio": ["--uri", self.uri, "--uav", UAV, "--toc-cache", str(self.toc_cache)],
            "stabilizer": ["--uav", UAV],
            "gesture": ["--cam", CAM, "--uav", UAV],
            "camera": ["--cam", CAM, "--source", self.camera_source],
        }[name]
        extra = {
            "radio": self.radio_args,
            "stabilizer": self.stabilizer_args,
            "camera": self.camera_args,
        }.get(name, ())
        return [name, *own, *extra, "--connect", self.endpoint, "--instance", self.instance(name)]

    # --- lifecycle ---------------------------------------------------------------------

    def start(self) -> None:
        """Start everything at once (imports overlap; clients wait for the router), then
        wait for the router, the sim's ready line, every liveliness token and the link."""
        self.start_router()
        sim = self.group.start("sim", ["sim", "--listen", self.uri, "--uav", UAV, *self.sim_args])
        for name in self.services:
            self.group.start(name, self._argv(name))
        timer = threading.Timer(READY_TIMEOUT_S, self._stop.set)
        timer.start()
        self.session = open_session(BusOptions(connect=(self.endpoint,)), self._stop)
        timer.cancel()
        assert self.session is not None, "router did not come up\n" + self.logs("router")
        self.alive = AliveWatcher(self.session, KEYS.prefix)
        self.probe = FlightProbe(self.session)
        self.wait_alive("router")
        assert sim.wait_for_log("ready", READY_TIMEOUT_S), "sim not ready\n" + self.logs("sim")
        self.sim_started = time.monotonic()  # upper bound; the ready line came before
        for name in self.services:
            self.wait_alive(name)
        self.wait_link()

    def start_router(self) -> ManagedProcess:
        argv = ["router", "--listen", self.endpoint, "--instance", self.instance("router")]
        return self.group.start("router", argv)

    def start_service(self, name: str, wait: bool = True) -> ManagedProcess:
        process = self.group.start(name, self._argv(name))
        self.expected.pop(name, None)
        if wait:
            self.wait_alive(name)
        return process

    def wait_alive(self, name: str, timeout: float = READY_TIMEOUT_S) -> None:
        assert self.alive is not None
        if not self.alive.wait_for([self.alive_key(name)], timeout):
            raise AssertionError(f"{self.alive_key(name)} not alive in {timeout} s\n{self.logs()}")

    def wait_link(self, timeout: float = READY_TIMEOUT_S) -> None:
        probe = self.require_probe()
        probe.link.wait_for(lambda s: s.state == "connected", timeout, 0.0, "connected", self.logs)
        probe.telemetry.wait_for(lambda t: True, timeout, 0.0, "at all", self.logs)

    def kill(self, name: str) -> float:
        """SIGKILL one child and wait for it to be gone; returns the monotonic kill time."""
        process = self.group.processes[name]
        assert process.alive(), f"{name} is not running\n{self.logs(name)}"
        process.signal(signal.SIGKILL)
        killed = time.monotonic()
        process.wait(5.0)
        code = process.stop()  # already gone: this only closes its log file
        assert code == -signal.SIGKILL, f"{name} exit {code} after SIGKILL"
        self.expected[name] = {-signal.SIGKILL}
        return killed

    def stop(self) -> dict[str, int | None]:
        """Stop every child (SIGTERM, reverse order); exit codes by name."""
        if self.probe is not None:
            self.probe.close()
        if self.alive is not None:
            self.alive.close()
        if self.session is not None:
            self.session.close()
        return self.group.stop_all()

    def check_exit_codes(self, codes: dict[str, int | None]) -> None:
        """Every child exits 0 on SIGTERM unless a test killed it on purpose."""
        bad = {n: c for n, c in codes.items() if c not in self.expected.get(n, {0})}
        assert not bad, f"unexpected exit codes {bad}\n{self.logs(*bad)}"

    # --- operator ----------------------------------------------------------------------

    def require_probe(self) -> FlightProbe:
        assert self.probe is not None, "pipeline not started"
        return self.probe

    def control(self, action: str, height: float | None = None) -> None:
        """What an operator's ``Control`` does (``Operator`` in ``fogpilot up``)."""
        assert self.session is not None
        if self._control is None:
            key = KEYS.control(UAV)
            self._control = self.session.declare_publisher(
                key,
                congestion_control=zenoh.CongestionControl.BLOCK,
                reliability=zenoh.Reliability.RELIABLE,
            )
        self._control_seq += 1
        message = Control.model_validate(
            {
                "uav": UAV,
                "seq": self._control_seq,
                "stamp_ns": time.time_ns(),
                "action": action,
                "height": height,
                "source": "e2e test",
            }
        )
        self._control.put(encode(message))

    def wait_state(
        self, predicate: Callable[[StabilizerState], bool], timeout: float, what: str
    ) -> tuple[float, StabilizerState]:
        return self.require_probe().state.wait_for(predicate, timeout, what=what, context=self.logs)

    def fly(self, height: float = 0.5, timeout: float = 20.0) -> None:
        """Get the drone hovering at ``height`` from whatever state it is in."""
        probe = self.require_probe()
        self.wait_state(lambda s: True, 5.0, "at all")
        flight = probe.flight()
        if flight == "flying":
            # Believed flying is not enough: after a fault the drone may be on the floor
            # under a flight the stabilizer is about to end (the radio's failsafe landed
            # it). In the air near its target (gestures move it), or whatever state it
            # settles in.
            def airborne(s: StabilizerState) -> bool:
                near = s.z_target is None or (s.z is not None and abs(s.z - s.z_target) < 0.15)
                return s.z is not None and s.z > 0.15 and near

            _, state = self.wait_state(
                lambda s: s.flight != "flying" or airborne(s), timeout, "hovering or landed"
            )
            if state.flight == "flying":
                return
            flight = state.flight
        if flight in ("takeoff", "landing"):
            _, state = self.wait_state(
                lambda s: s.flight in ("flying", "armed", "stopped"), timeout, "settled"
            )
            if state.flight == "flying":
                return
            flight = state.flight
        if flight == "stopped":
            self.control("disarm")
            self.wait_state(lambda s: s.flight == "idle", 5.0, "idle after disarm")
        if probe.flight() == "idle":
            self.control("arm")
            self.wait_state(lambda s: s.flight == "armed", 5.0, "armed")
        for attempt in (1, 2):
            # The stabilizer refuses a take-off until it has altitude telemetry; a stream
            # that has only just started (a radio reconnecting) may still stall.
            self._wait_steady_telemetry()
            self.control("takeoff", height)
            self.wait_state(lambda s: s.flight != "armed", 5.0, "taking off")
            _, state = self.wait_state(
                lambda s: s.flight in ("flying", "armed"), timeout, "flying after take-off"
            )
            if state.flight == "flying":
                return
            # A failsafe ended the take-off (stale telemetry on the floor, say): an
            # operator takes off again once; a second failure is the test's failure.
            print(f"take-off attempt {attempt} ended armed: {state.reason}")
        raise AssertionError(f"no take-off in two attempts (last: {state})\n{self.logs()}")

    def _wait_steady_telemetry(self, states: int = 3) -> None:
        """Fresh altitude telemetry in ``states`` StabilizerStates in a row (10 Hz)."""
        fresh = [0]

        def steady(s: StabilizerState) -> bool:
            ok = s.z is not None and (s.telemetry_age_ms or 1e9) < 100.0
            fresh[0] = fresh[0] + 1 if ok else 0
            return fresh[0] >= states

        self.wait_state(steady, 10.0, "with steady altitude telemetry")

    # --- diagnostics -------------------------------------------------------------------

    def logs(self, *names: str, lines: int = 25) -> str:
        """The last ``lines`` of each named child's log (all children by default)."""
        chosen: Iterable[str] = names or list(self.group.processes)
        parts = []
        for name in chosen:
            process = self.group.processes.get(name)
            text = process.log_text() if process else "(never started)"
            tail = "\n".join(text.splitlines()[-lines:])
            parts.append(f"--- {name} ({self.log_dir / (name + '.log')}) ---\n{tail}")
        return "\n".join(parts)

    def stats(
        self, service: str, predicate: Callable[[ServiceStats], bool], timeout: float = 10.0
    ) -> ServiceStats:
        """The first ServiceStats of ``service`` from now on that satisfies ``predicate``."""
        assert self.session is not None
        series: Series[ServiceStats] = Series(ServiceStats, 100)
        key = KEYS.stats(service, self.instance(service))
        subscriber = self.session.declare_subscriber(key, series)
        try:
            return series.wait_for(predicate, timeout, 0.0, f"of {service}", self.logs)[1]
        finally:
            subscriber.undeclare()


@contextmanager
def running(log_dir: Path, **options: Any) -> Iterator[Pipeline]:
    """A started pipeline; at the end every child is stopped and its exit code checked.

    Test modules share one per module (``scope="module"``) to keep CI short; each test
    first brings the drone back to a known state (``Pipeline.fly``) so it runs alone too.
    """
    pipeline = Pipeline(log_dir, **options)
    try:
        pipeline.start()
        yield pipeline
    finally:
        codes = pipeline.stop()
    pipeline.check_exit_codes(codes)


# --- what a gesture should do to the drone ----------------------------------------------

# DESIGN.md: up/down step the altitude target, left/right the heading. The stabilizer's
# convention is left = counter-clockwise seen from above, and the firmware's yaw (the
# telemetry's) is positive counter-clockwise: left must make the telemetry yaw grow.
AXIS: dict[str, tuple[str, float]] = {
    "left": ("yaw", +1.0),
    "right": ("yaw", -1.0),
    "up": ("z", +1.0),
    "down": ("z", -1.0),
}
HEADING_MOVED_DEG = 10.0  # a third of the default 30 deg step
ALTITUDE_MOVED_M = 0.05  # a quarter of the default 0.2 m step


def moved(baseline: Telemetry, now: Telemetry, gesture: str) -> float:
    """How far the drone moved from ``baseline`` in the direction ``gesture`` asks for
    (deg for left/right, m for up/down; negative: the wrong way)."""
    axis, sign = AXIS[gesture]
    if axis == "yaw":
        return sign * yaw_delta(baseline.yaw, now.yaw)
    return sign * ((now.z or 0.0) - (baseline.z or 0.0))


def response_time(
    probe: FlightProbe, gesture: str, at: float, threshold: float, window: float
) -> float | None:
    """Seconds from ``at`` (monotonic) until the drone had moved ``threshold`` the way
    ``gesture`` asks, measured from the last telemetry before ``at``; None if not within
    ``window`` s."""
    before = probe.telemetry.since(at - 0.5, at)
    assert before, f"no telemetry just before {gesture} at {at:.3f}"
    baseline = before[-1][1]
    remaining = at + window - time.monotonic()
    try:
        reached, _ = probe.telemetry.wait_for(
            lambda t: moved(baseline, t, gesture) >= threshold, max(remaining, 0.0), after=at
        )
    except AssertionError:
        return None
    return reached - at if reached - at <= window else None


# --- a second pair of eyes on the drone when the radio is gone --------------------------

OBSERVED_LOGS = (
    ("stabilizer.roll", "float"),
    ("stabilizer.pitch", "float"),
    ("stateEstimate.z", "float"),
    ("motor.m1", "uint16_t"),
    ("motor.m2", "uint16_t"),
    ("motor.m3", "uint16_t"),
    ("motor.m4", "uint16_t"),
    ("supervisor.info", "uint16_t"),
)  # 22 bytes: one log block
SUPERVISOR_LOCKED = 1 << 6  # cflib supervisor bitfield: motors locked until reboot


@dataclass(frozen=True)
class DroneSample:
    """One observer log sample: firmware ms, deg, m, motor units, supervisor bits."""

    drone_ms: int
    roll: float
    pitch: float
    z: float
    motors: tuple[int, int, int, int]
    supervisor: int

    @property
    def level(self) -> bool:
        return abs(self.roll) < LEVEL_DEG and abs(self.pitch) < LEVEL_DEG

    @property
    def locked(self) -> bool:
        return bool(self.supervisor & SUPERVISOR_LOCKED)

    @property
    def landed(self) -> bool:
        return self.z < LANDED_Z_M and not any(self.motors)


class DroneObserver:
    """A plain cflib client of the virtual Crazyflie that only listens (no setpoint ever).

    The radio is the only telemetry source of the bus, so when it is dead this is how a
    test sees the firmware's own failsafe. It uses the radio's TOC cache, so connecting
    is a few round trips. Use it only while no radio is connected: the sim streams to its
    latest client only.
    """

    def __init__(self, uri: str, toc_cache: Path, timeout: float = 10.0) -> None:
        import queue

        import cflib.crtp
        from cflib.crazyflie import Crazyflie
        from cflib.crazyflie.log import LogConfig

        global _CFLIB_DRIVERS
        if not _CFLIB_DRIVERS:
            cflib.crtp.init_drivers()
            _CFLIB_DRIVERS = True
        self.samples: queue.Queue[DroneSample] = queue.Queue()
        self._cf = Crazyflie(ro_cache=None, rw_cache=str(toc_cache))
        connected = threading.Event()
        failed: list[str] = []
        self._cf.connected.add_callback(lambda _uri: connected.set())
        self._cf.connection_failed.add_callback(lambda _uri, msg: failed.append(msg))
        # cflib's UDP open never times out: open on a thread, give up on our deadline.
        threading.Thread(target=self._cf.open_link, args=(uri,), daemon=True).start()
        if not wait_until(lambda: connected.is_set() or bool(failed), timeout):
            self._cf.close_link()
            raise AssertionError(f"cflib observer did not connect to {uri} in {timeout} s")
        assert not failed, f"cflib observer failed: {failed}"
        config = LogConfig(name="observer", period_in_ms=10)
        for name, ctype in OBSERVED_LOGS:
            config.add_variable(name, ctype)
        config.data_received_cb.add_callback(self._on_data)
        self._cf.log.add_config(config)
        config.start()

    def _on_data(self, drone_ms: int, data: dict[str, float], _config: object) -> None:
        motors = tuple(int(data[f"motor.m{i}"]) for i in range(1, 5))
        self.samples.put(
            DroneSample(
                drone_ms,
                float(data["stabilizer.roll"]),
                float(data["stabilizer.pitch"]),
                float(data["stateEstimate.z"]),
                (motors[0], motors[1], motors[2], motors[3]),
                int(data["supervisor.info"]),
            )
        )

    def collect(self, until: Callable[[DroneSample], bool], timeout: float) -> list[DroneSample]:
        """Samples until one satisfies ``until`` (included) or ``timeout`` s pass."""
        import queue

        out: list[DroneSample] = []
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            try:
                sample = self.samples.get(timeout=left)
            except queue.Empty:
                break
            out.append(sample)
            if until(sample):
                break
        return out

    def close(self) -> None:
        self._cf.close_link()


_CFLIB_DRIVERS = False
