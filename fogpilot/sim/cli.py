"""Virtual Crazyflie 2.1 on UDP: unmodified cflib connects with ``udp://HOST:PORT``.

The model (6-DOF physics, stock PID firmware, IMU, battery, wind) runs in real time; log
blocks, params, setpoints (send_setpoint, hover, stop, notify-stop), link echo and
cflib.crtp.scan_interfaces() (ports 19850-19859) work as on the real drone.

examples:
  fogpilot sim                                   # udp://127.0.0.1:19850, calm air
  fogpilot sim --listen udp://127.0.0.1:0        # any free port (printed in the ready line)
  fogpilot sim --payload-g 5 --payload-at 21,-21 # 5 g, 30 mm front right (x fwd, y left)
  fogpilot sim --wind 1.5,0.5 --gusts --seed 3   # 1.5 m/s mean, 0.5 m/s turbulence, gusts
  fogpilot sim --latency-ms 15 --jitter-ms 5 --loss 0.05 --outage 20:2 --outage 40:0.5
  fogpilot sim --scenario flight.json            # everything from a file; flags override
  fogpilot sim --drones 8 --listen udp://127.0.0.1:19850 --uav cf0,cf1,cf2,cf3,cf4,cf5,cf6,cf7
                                                 # a swarm: 8 Crazyflies on ports 19850-19857

units: grams, millimetres (payload); m/s (wind, direction CCW from +x, where the air goes);
milliseconds (latency, jitter); probability 0..1 (loss, streaming packets only); seconds
since start (outages, START_S:DURATION_S, dropping everything both ways).

swarm: --drones N serves N independent virtual Crazyflies from one process and one thread,
each on its own UDP port (consecutive from the --listen port; with port 0 each gets any
free port), as N separate drones would be; each has the scenario with seed SEED + i.

Readiness: after binding, one line "ready: listening on udp://HOST:PORT" goes to stderr
(with --drones N: the N URIs on that line, space-separated, in drone order).
SIGTERM or SIGINT stops it (exit 0).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import signal
import sys
import threading
from types import FrameType

from fogpilot.sim.link import LinkFaults, Outage
from fogpilot.sim.params import Payload
from fogpilot.sim.scenario import Scenario, load_scenario
from fogpilot.sim.server import SimServer, parse_udp_uri, serve_swarm
from fogpilot.sim.wind import Gust

logger = logging.getLogger("fogpilot.sim")
# Readiness and the final statistics are printed whatever --log-level says: harnesses wait
# on the first, operators read the second.
status = logging.getLogger("fogpilot.sim.status")
status.setLevel(logging.INFO)


def _pair(text: str) -> tuple[float, float]:
    x, sep, y = text.partition(",")
    if not sep:
        raise argparse.ArgumentTypeError(f"{text!r}: expected X_MM,Y_MM")
    return float(x), float(y)


def _wind(text: str) -> tuple[float, float | None]:
    mean, sep, sigma = text.partition(",")
    return float(mean), float(sigma) if sep else None


def _outage(text: str) -> Outage:
    try:
        return Outage.parse(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


def _gust(text: str) -> Gust:
    parts = [float(p) for p in text.split(":")]
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(f"{text!r}: expected START_S:DURATION_S:AMP_MS[:DIR]")
    return Gust(*parts)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--listen",
        default="udp://127.0.0.1:19850",
        metavar="URI",
        help="UDP address to serve (default %(default)s; port 0 = any free)",
    )
    parser.add_argument(
        "--scenario",
        metavar="FILE",
        help="scenario JSON (see fogpilot.sim.scenario); the flags below override its fields",
    )
    parser.add_argument("--payload-g", type=float, metavar="G", help="payload mass, grams")
    parser.add_argument(
        "--payload-at",
        type=_pair,
        metavar="X_MM,Y_MM",
        default=None,
        help="payload position, mm: x forward, y left (front right: +x,-y)",
    )
    parser.add_argument(
        "--wind",
        type=_wind,
        metavar="MEAN_MS[,SIGMA_MS]",
        help="mean wind and turbulence sigma, m/s (sigma default: Dryden)",
    )
    parser.add_argument(
        "--wind-dir",
        type=float,
        metavar="DEG",
        help="direction the wind blows toward, deg CCW from +x (default 0)",
    )
    parser.add_argument(
        "--gusts",
        action="store_true",
        help="random 1-cosine gusts, 1-3 m/s over 0.3-1 s, every ~4 s",
    )
    parser.add_argument(
        "--gust",
        type=_gust,
        action="append",
        default=[],
        metavar="START_S:DURATION_S:AMP_MS[:DIR_DEG]",
        help="one fixed gust",
    )
    parser.add_argument("--seed", type=int, help="random seed of noise, turbulence, link")
    parser.add_argument("--latency-ms", type=float, help="one-way link latency, ms")
    parser.add_argument("--jitter-ms", type=float, help="extra uniform 0..J ms per packet")
    parser.add_argument("--loss", type=float, help="loss probability of streaming packets")
    parser.add_argument(
        "--outage",
        type=_outage,
        action="append",
        default=[],
        metavar="START_S:DURATION_S",
        help="link outage (repeatable)",
    )
    parser.add_argument(
        "--drones",
        type=int,
        default=1,
        metavar="N",
        help="virtual Crazyflies in this process, on consecutive UDP ports (default 1)",
    )
    parser.add_argument(
        "--uav",
        default="cf1",
        help="label for logs, comma-separated with --drones (default %(default)s)",
    )
    parser.add_argument("--log-level", default="INFO", help="logging level (default INFO)")


def build_scenario(args: argparse.Namespace) -> Scenario:
    """The scenario file (if any) with the command-line flags applied on top."""
    sc = load_scenario(args.scenario) if args.scenario else Scenario()
    if args.payload_g is not None or args.payload_at is not None:
        old = sc.payload or Payload()
        x_mm, y_mm = args.payload_at or (old.x_m * 1000.0, old.y_m * 1000.0)
        grams = args.payload_g if args.payload_g is not None else old.mass_kg * 1000.0
        sc = dataclasses.replace(
            sc, payload=dataclasses.replace(Payload.from_grams_mm(grams, x_mm, y_mm), z_m=old.z_m)
        )
    wind = sc.wind
    if args.wind is not None:
        wind = dataclasses.replace(wind, mean_ms=args.wind[0], sigma_ms=args.wind[1])
    if args.wind_dir is not None:
        wind = dataclasses.replace(wind, direction_deg=args.wind_dir)
    if args.gusts:
        wind = dataclasses.replace(wind, random_gusts=True)
    if args.gust:
        wind = dataclasses.replace(wind, gusts=wind.gusts + tuple(args.gust))
    link = sc.link
    changes = {
        k: getattr(args, k)
        for k in ("latency_ms", "jitter_ms", "loss")
        if getattr(args, k) is not None
    }
    link = LinkFaults(
        **{**dataclasses.asdict(link), **changes, "outages": link.outages + tuple(args.outage)}
    )
    seed = sc.seed if args.seed is None else args.seed
    return dataclasses.replace(sc, wind=wind, link=link, seed=seed)


def _setup_logging(level: str) -> None:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)-7s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(level.upper())


def run(args: argparse.Namespace) -> int:
    _setup_logging(args.log_level)
    try:
        scenario = build_scenario(args)
        address = parse_udp_uri(args.listen)
        if not 1 <= args.drones <= 64:
            raise ValueError("--drones must be 1..64")
    except (OSError, ValueError, TypeError) as exc:
        logger.error("bad configuration: %s", exc)
        return 2
    stop = threading.Event()

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        logger.info("signal %d: stopping", signum)
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGTERM, signal.SIGINT)}
    labels = _labels(args.uav, args.drones)
    servers: list[SimServer] = []
    try:
        for i in range(args.drones):
            host, port = address
            seed = scenario.seed + i
            servers.append(
                SimServer(
                    dataclasses.replace(scenario, seed=seed).vehicle(),
                    (host, port + i if port else 0),
                    scenario.link,
                    seed=seed,
                )
            )
    except OSError as exc:
        logger.error("cannot listen on %s (+%d): %s", args.listen, len(servers), exc)
        for server in servers:
            server.close()
        return 1
    try:
        for label, server in zip(labels, servers, strict=True):
            logger.info(
                "uav %s on %s: payload %s, wind %s, link %s",
                label,
                server.uri,
                scenario.payload,
                scenario.wind,
                scenario.link,
            )
        status.info("ready: listening on %s", " ".join(server.uri for server in servers))
        serve_swarm(servers, stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for label, server in zip(labels, servers, strict=True):
            s = server.stats
            status.info(
                "stopped%s: received %d, sent %d, malformed %d, clients %d, lost %d, "
                "outage-dropped %d, paused %.2f s",
                f" {label}" if len(servers) > 1 else "",
                s.received,
                s.sent,
                s.malformed,
                s.clients,
                server.link.counters.lost,
                server.link.counters.outage_dropped,
                server.paused_s,
            )
    return 0


def _labels(text: str, drones: int) -> list[str]:
    """One log label per drone: the comma list, padded with ``<first>-<i>``."""
    given = [label for label in text.split(",") if label]
    base = given[0] if given else "cf"
    return [given[i] if i < len(given) else f"{base}-{i}" for i in range(drones)]
