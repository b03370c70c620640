"""Start every fogpilot process on this machine and fly: the one command to try it all.

Starts, each as its own process: a router, the virtual Crazyflie (unless --uri names a
real drone), the radio, the stabilizer, the gesture service and the camera (a synthetic
pilot performing a gesture script by default). It waits until every process is alive and
the radio link is up, arms and takes off, and shows one live status line. After --seconds
(or on Ctrl-C) it lands, stops every child and prints a summary. If a child dies, that is
reported and the drone is landed (the radio's failsafe and the firmware watchdog cover the
rest).

examples:
  fogpilot up --seconds 30
  fogpilot up --source file:clip.mp4 --loop --record flight.mcap
  fogpilot up --payload-g 10 --payload-at 30,-30 --wind 1.0,0.5 --gusts
  fogpilot up --uri radio://0/80/2M/E7E7E7E7E7 --source webcam:0
  fogpilot up --listen tcp/127.0.0.1:7447      # so `fogpilot watch` can attach
"""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from fogpilot.core.bus import AliveWatcher, Bus, TypedPublisher, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.logs import setup_logging
from fogpilot.core.processes import ProcessGroup, free_port, realtime_priority
from fogpilot.core.runtime import install_stop_signals
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Control, Keys
from fogpilot.schemas.messages import Action
from fogpilot.tools.status import StatusMonitor

READY_TIMEOUT_S = 30.0
LAND_TIMEOUT_S = 10.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--source",
        default="synthetic",
        help="camera source: synthetic[:SEED] | file:PATH | webcam:N",
    )
    parser.add_argument("--loop", action="store_true", help="loop a file source")
    parser.add_argument(
        "--uri", default=None, help="a real drone's cflib URI (default: start the virtual one)"
    )
    parser.add_argument(
        "--listen",
        action="append",
        default=None,
        metavar="ENDPOINT",
        help="extra router endpoint for outside tools (default: a free loopback port)",
    )
    parser.add_argument(
        "--seconds",
        type=float,
        default=0.0,
        help="fly for S seconds, then land (default: until Ctrl-C)",
    )
    parser.add_argument(
        "--record",
        type=Path,
        default=None,
        metavar="FILE.mcap",
        help="record every message and plot it to FILE.png at the end",
    )
    parser.add_argument("--uav", default="cf1")
    parser.add_argument("--cam", default="cam0")
    parser.add_argument("--height", type=float, default=0.5, help="take-off height, m")
    parser.add_argument(
        "--correction",
        choices=("off", "paper", "trim"),
        default=None,
        help="stabilizer correction mode (default: the stabilizer's)",
    )
    parser.add_argument(
        "--log-dir", type=Path, default=Path("runs/up"), help="children's logs (default: runs/up)"
    )
    parser.add_argument(
        "--realtime",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="run the children under SCHED_RR, ahead of everything else on the machine, the "
        "gesture service one level below the rest (default; needs root or CAP_SYS_NICE, else "
        "they run under the normal scheduler and a line says so)",
    )
    sim = parser.add_argument_group("virtual Crazyflie (ignored with --uri)")
    sim.add_argument("--payload-g", type=float, default=None, metavar="G")
    sim.add_argument("--payload-at", default=None, metavar="X_MM,Y_MM")
    sim.add_argument("--wind", default=None, metavar="MEAN_MS[,SIGMA_MS]")
    sim.add_argument("--gusts", action="store_true")
    sim.add_argument("--seed", type=int, default=None)
    parser.add_argument(
        "--log-level",
        default="WARNING",
        type=str.upper,
        choices=("DEBUG", "INFO", "WARNING", "ERROR"),
    )


@dataclass
class Flight:
    """The children of one ``fogpilot up`` and how to reach them."""

    args: argparse.Namespace
    group: ProcessGroup
    endpoint: str
    uri: str
    services: dict[str, str] = field(default_factory=dict)  # child name -> alive key

    def _start(self, name: str, args: list[str]) -> None:
        self.group.start(name, args, realtime=realtime_priority(name, self.args.realtime))

    def _service(self, name: str, *args: str) -> None:
        instance = f"up-{name}"
        self._start(name, [name, *args, "--connect", self.endpoint, "--instance", instance])
        self.services[name] = Keys().alive(name, instance)

    def realtime_refused(self) -> list[str]:
        """Children that asked for SCHED_RR and did not get it."""
        return [
            name
            for name, p in self.group.processes.items()
            if p.realtime and p.alive() and not p.realtime_granted
        ]

    def start(self, stop: threading.Event) -> None:
        a = self.args
        listen = [self.endpoint, *(a.listen or [])]
        self._start(
            "router",
            ["router", *sum((["--listen", e] for e in listen), []), "--instance", "up-router"],
        )
        self.services["router"] = Keys().alive("router", "up-router")
        if a.uri is None:
            self._start("sim", ["sim", "--listen", self.uri, "--uav", a.uav, *_sim_flags(a)])
            if not self.group.processes["sim"].wait_for_log("ready", READY_TIMEOUT_S):
                raise RuntimeError("the virtual Crazyflie did not start")
        self._service("radio", "--uri", self.uri, "--uav", a.uav)
        correction = ["--correction", a.correction] if a.correction else []
        self._service("stabilizer", "--uav", a.uav, *correction)
        self._service("gesture", "--cam", a.cam, "--uav", a.uav)
        self._service(
            "camera", "--cam", a.cam, "--source", a.source, *(["--loop"] if a.loop else [])
        )
        if a.record is not None:
            self._service("record", "--out", str(a.record))


def _sim_flags(a: argparse.Namespace) -> list[str]:
    flags: list[str] = []
    for name in ("payload_g", "payload_at", "wind", "seed"):
        value = getattr(a, name)
        if value is not None:
            flags += [f"--{name.replace('_', '-')}", str(value)]
    return flags + (["--gusts"] if a.gusts else [])


class Operator:
    """Sends Control messages to the drone, as a person at the CLI would."""

    def __init__(self, bus: Bus, uav: str) -> None:
        self.uav = uav
        self.seq = 0
        self._publisher: TypedPublisher[Control] = bus.publisher(bus.keys.control(uav), Control)

    def send(self, action: Action, height: float | None = None) -> None:
        self.seq += 1
        self._publisher.put(
            Control(
                uav=self.uav,
                seq=self.seq,
                stamp_ns=time.time_ns(),
                action=action,
                height=height,
                source="fogpilot up",
            )
        )


def _wait_ready(
    flight: Flight, alive: AliveWatcher, monitor: StatusMonitor, stop: threading.Event
) -> bool:
    deadline = time.monotonic() + READY_TIMEOUT_S
    keys = list(flight.services.values())
    while not stop.is_set() and time.monotonic() < deadline:
        if flight.group.dead():
            return False
        if alive.wait_for(keys, 0.2) and monitor.link_state() == "connected":
            return True
    missing = sorted(set(keys) - alive.alive())
    _say(f"not ready after {READY_TIMEOUT_S:.0f} s: waiting for {missing or 'the radio link'}")
    return False


def _say(text: str) -> None:
    sys.stderr.write(f"fogpilot up: {text}\n")
    sys.stderr.flush()


def _fly(flight: Flight, monitor: StatusMonitor, stop: threading.Event) -> str | None:
    """Show the status line until time is up, Ctrl-C, or a child dies (its name)."""
    started = time.monotonic()
    tty = sys.stdout.isatty()
    last_line = 0.0
    while not stop.wait(0.25):
        now = time.monotonic()
        dead = [name for name in flight.group.dead() if name != "record"]
        if dead:
            return dead[0]
        if now - last_line >= 1.0:
            monitor.update_rates()
            line = monitor.line(now - started)
            sys.stdout.write(f"\r{line[:200]:<200}" if tty else line + "\n")
            sys.stdout.flush()
            last_line = now
        if flight.args.seconds and now - started >= flight.args.seconds:
            break
    if tty:
        sys.stdout.write("\n")
    return None


def _take_off(
    operator: Operator, monitor: StatusMonitor, height: float, stop: threading.Event
) -> bool:
    """Arm and take off, repeating until the stabilizer's state shows it.

    A Control published before a new subscriber's declaration has reached the router is
    not delivered to it, so the operator confirms through StabilizerState instead of
    trusting one message.
    """
    deadline = time.monotonic() + READY_TIMEOUT_S
    while not stop.is_set() and time.monotonic() < deadline:
        operator.send("arm")
        operator.send("takeoff", height=height)
        if stop.wait(1.0):
            return False
        state = monitor.state
        if state is not None and state.flight in ("takeoff", "flying"):
            return True
    return False


def _land(operator: Operator, monitor: StatusMonitor) -> bool:
    """Land and wait until the stabilizer reports it is down (or time runs out)."""
    operator.send("land")
    deadline = time.monotonic() + LAND_TIMEOUT_S
    while time.monotonic() < deadline:
        state = monitor.state
        if state is not None and state.flight in ("idle", "armed", "stopped"):
            operator.send("disarm")
            return True
        time.sleep(0.1)
    operator.send("stop")
    return False


def _summary(
    flight: Flight,
    monitor: StatusMonitor,
    codes: dict[str, int | None],
    landed: bool,
    died: str | None,
) -> str:
    s = monitor.summary
    lines = [
        "fogpilot up: summary",
        f"  gestures commanded: {dict(s.gestures) or 'none'}",
        f"  telemetry samples: {s.telemetry_count}, max tilt {s.max_tilt_deg:.1f} deg, "
        f"max altitude {s.max_z_m:.2f} m, link losses {s.link_losses}",
        f"  landed cleanly: {'yes' if landed else 'NO (stop sent)'}",
        "  exit codes: " + ", ".join(f"{n}={c}" for n, c in codes.items()),
        f"  logs: {flight.group.log_dir}",
    ]
    if died:
        lines.insert(1, f"  !! {died} died during the flight; see {died}.log")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    setup_logging(args.log_level, "up")
    zenoh.init_log_from_env_or("error")
    stop = install_stop_signals()
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    uri = args.uri or f"udp://127.0.0.1:{free_port(socket.SOCK_DGRAM)}"
    group = ProcessGroup(args.log_dir)
    flight = Flight(args, group, endpoint, uri)
    died: str | None = None
    landed = False
    try:
        flight.start(stop)
        session = open_session(BusOptions(connect=(endpoint,)), stop)
        if session is None:
            return 130
        with session:
            bus = Bus(session, Keys(), StatsRecorder("up", "up"))
            alive = AliveWatcher(session, "fogpilot")
            monitor = StatusMonitor(bus, args.uav, args.cam)
            operator = Operator(bus, args.uav)
            _say(f"starting {', '.join(group.processes)} (logs in {args.log_dir})")
            refused = flight.realtime_refused()
            if refused:
                _say(
                    "real-time scheduling not permitted (needs root or CAP_SYS_NICE): "
                    f"{', '.join(refused)} run under the normal scheduler (--no-realtime "
                    "silences this)"
                )
            if not _wait_ready(flight, alive, monitor, stop):
                died = next(iter(group.dead()), None)
                return 1
            _say(f"all up, router at {endpoint}; arming and taking off to {args.height} m")
            if not _take_off(operator, monitor, args.height, stop):
                _say("the stabilizer did not acknowledge arm/takeoff")
                return 1
            died = _fly(flight, monitor, stop)
            if died:
                _say(f"{died} died (exit {group.processes[died].returncode}); landing")
            landed = _land(operator, monitor)
            alive.close()
            bus.close()
    except RuntimeError as exc:
        _say(str(exc))
        return 1
    finally:
        codes = group.stop_all()
        if "monitor" in locals():
            sys.stdout.write(_summary(flight, monitor, codes, landed, died) + "\n")
        if args.record is not None and args.record.exists():
            _plot(args.record)
    return 0 if died is None and landed else 1


def _plot(record: Path) -> None:
    from fogpilot.tools.flightlog import read_flight_log
    from fogpilot.tools.plot import collect, draw

    png = record.with_suffix(".png")
    try:
        draw(collect(list(read_flight_log(record)), None), png)
        _say(f"flight log {record}, plot {png}")
    except (ValueError, OSError) as exc:
        _say(f"could not plot {record}: {exc}")
