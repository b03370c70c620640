"""Bridge one Crazyflie to the bus: setpoints in, telemetry, link status and params out.

The only process that talks to the drone, and the last line of defence: every setpoint
is clamped to the envelope, the stream is resent at a steady rate, and when it goes
quiet the radio levels the drone, descends and stops on its own.

keys (uav = --uav):
  in   fogpilot/uav/<uav>/setpoint   Setpoint (newest wins)
  in   fogpilot/uav/<uav>/control    Control: stop/disarm latch a stop, arm releases it
  in   fogpilot/uav/<uav>/param      ParamUpdate (allow-listed gains only)
  out  fogpilot/uav/<uav>/telemetry  Telemetry, one per log period (100 Hz)
  out  fogpilot/uav/<uav>/link       LinkStatus, on change and at 1 Hz
  out  fogpilot/uav/<uav>/param_result  ParamResult per ParamUpdate

several drones, one process (as one Crazyradio serves several addresses): each --uav
NAME=URI adds one; --uav A,B,C with --uri udp://HOST:PORT gives A that URI, B PORT+1, C
PORT+2 (the layout of `fogpilot sim --drones N`). Each drone has its own link, failsafe,
setpoint stream and keys; the process has one bus session, one liveliness token and one
ServiceStats (counters summed over its drones).

examples:
  fogpilot radio --uri udp://127.0.0.1:19850 --uav cf1
  fogpilot radio --uri radio://0/80/2M/E7E7E7E7E7 --uav cf1 --max-tilt 20
  fogpilot radio --uav cf1=radio://0/80/2M/E7E7E7E7E7 --uav cf2=radio://0/80/2M/E7E7E7E7E8
  fogpilot radio --uav cf0,cf1,cf2,cf3 --uri udp://127.0.0.1:19850 --telemetry float
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import sys
import threading
from pathlib import Path

from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.runtime import Service, run_service
from fogpilot.services.radio.envelope import Envelope
from fogpilot.services.radio.failsafe import FailsafeConfig
from fogpilot.services.radio.params import DEFAULT_ALLOWED, ParamPolicy, parse_allow
from fogpilot.services.radio.service import Radio, RadioConfig
from fogpilot.services.radio.telemetry import LAYOUTS

DEFAULT_URI = "udp://127.0.0.1:19850"
# A thread waiting for the GIL asks the holder to let go after this long (default 5 ms):
# the setpoint path (zenoh callback -> sender thread -> cflib send) crosses threads, and a
# radio serving several drones runs a few cflib threads per link beside it.
SWITCH_INTERVAL_S = 0.001


def default_toc_cache() -> Path:
    """``$XDG_CACHE_HOME/fogpilot/toc`` (``~/.cache/fogpilot/toc`` without XDG)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "fogpilot" / "toc"


def _link_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("link")
    group.add_argument(
        "--uri",
        default=os.environ.get("FOGPILOT_URI", DEFAULT_URI),
        help=f"Crazyflie URI (default: $FOGPILOT_URI or {DEFAULT_URI})",
    )
    group.add_argument(
        "--uav",
        action="append",
        default=None,
        metavar="NAME[=URI]|A,B,...",
        help="drone id in the keys (default: cf1); repeatable: NAME=URI, or a comma list "
        "on consecutive UDP ports from --uri",
    )
    group.add_argument(
        "--toc-cache",
        default=None,
        metavar="DIR",
        help="TOC cache directory ('' disables; default: $XDG_CACHE_HOME/fogpilot/toc)",
    )
    group.add_argument(
        "--connect-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="give up a connection attempt after this long (default: 10)",
    )
    group.add_argument(
        "--answer-timeout",
        type=float,
        default=1.0,
        metavar="S",
        help="give up early when the drone does not answer at all (default: 1)",
    )
    group.add_argument(
        "--link-timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="report the link lost after this long without a packet (default: 0.5)",
    )
    group.add_argument(
        "--reconnect-after",
        type=float,
        default=3.0,
        metavar="S",
        help="keep a silent link (setpoints still sent) this long before reconnecting "
        "(default: 3; the firmware stops the motors after 2 s without setpoints)",
    )
    group.add_argument(
        "--backoff-max",
        type=float,
        default=5.0,
        metavar="S",
        help="longest wait between reconnection attempts (default: 5)",
    )
    group.add_argument(
        "--log-period",
        type=int,
        default=10,
        metavar="MS",
        help="telemetry log period, 10 ms = 100 Hz (default: 10)",
    )
    group.add_argument(
        "--telemetry",
        choices=LAYOUTS,
        default="dense",
        help="log block layout: dense (2 packets per period, FP16 where 11 bits do, slow "
        "variables every --slow-log-period) or float (everything as stored, 4 packets); "
        "default: dense",
    )
    group.add_argument(
        "--slow-log-period",
        type=int,
        default=100,
        metavar="MS",
        help="period of the dense layout's slow block: x, y, vbat, motors (default: 100)",
    )
    group.add_argument(
        "--rate",
        type=float,
        default=100.0,
        metavar="HZ",
        help="setpoint resend rate, >= 50 (default: 100)",
    )


def _safety_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("envelope and failsafe")
    group.add_argument("--max-tilt", type=float, default=30.0, metavar="DEG")
    group.add_argument("--max-yawrate", type=float, default=200.0, metavar="DEG/S")
    group.add_argument("--max-thrust", type=int, default=60000, metavar="0-65535")
    group.add_argument(
        "--max-speed",
        type=float,
        default=1.0,
        metavar="M/S",
        help="hover setpoints: |vx|, |vy| (default: 1)",
    )
    group.add_argument(
        "--max-z",
        type=float,
        default=2.5,
        metavar="M",
        help="hover setpoints: height (default: 2.5)",
    )
    group.add_argument(
        "--stale",
        type=float,
        default=0.2,
        metavar="S",
        help="level after this long without a setpoint (default: 0.2)",
    )
    group.add_argument(
        "--level-time",
        type=float,
        default=1.5,
        metavar="S",
        help="level hold before descending (default: 1.5)",
    )
    group.add_argument(
        "--descent-time",
        type=float,
        default=2.0,
        metavar="S",
        help="thrust ramp to zero (default: 2)",
    )
    group.add_argument(
        "--descent-rate",
        type=float,
        default=0.3,
        metavar="M/S",
        help="hover descent speed (default: 0.3)",
    )
    group.add_argument(
        "--failsafe-height",
        choices=("auto", "attitude", "hover"),
        default="auto",
        help="auto: hover at the reported height if any",
    )
    group.add_argument(
        "--param-allow",
        action="append",
        default=[],
        metavar="G.N=LO:HI",
        help="allow another parameter (or change bounds), repeatable",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    _link_arguments(parser)
    _safety_arguments(parser)
    add_bus_arguments(parser)


def _udp_host_port(uri: str) -> tuple[str, int]:
    host, sep, port = uri.removeprefix("udp://").rpartition(":")
    if not uri.startswith("udp://") or not sep or not host or not port.isdigit():
        raise ValueError(uri)
    return host, int(port)


def drones(args: argparse.Namespace) -> list[tuple[str, str]]:
    """(uav, uri) of every drone the arguments name, in order; ValueError if malformed."""
    out: list[tuple[str, str]] = []
    for spec in args.uav or ["cf1"]:
        name, sep, uri = spec.partition("=")
        if sep:
            if not name or not uri or "," in name:
                raise ValueError(f"--uav {spec!r}: expected NAME=URI")
            out.append((name, uri))
            continue
        names = [n for n in spec.split(",") if n]
        if not names:
            raise ValueError(f"--uav {spec!r}: no drone id")
        if len(names) == 1:
            out.append((names[0], args.uri))
            continue
        try:
            host, port = _udp_host_port(args.uri)
        except ValueError:
            raise ValueError(
                f"--uav {spec!r}: a list needs a udp:// --uri (else use NAME=URI)"
            ) from None
        out.extend((n, f"udp://{host}:{port + i}") for i, n in enumerate(names))
    seen = [uav for uav, _ in out]
    if len(set(seen)) != len(seen):
        raise ValueError(f"--uav: a drone id given twice: {seen}")
    return out


def build_configs(args: argparse.Namespace) -> list[RadioConfig]:
    """One RadioConfig per drone; ValueError for inconsistent values."""
    base = build_config(args)
    return [dataclasses.replace(base, uav=uav, uri=uri) for uav, uri in drones(args)]


def build_config(args: argparse.Namespace) -> RadioConfig:
    """RadioConfig of the first drone from parsed arguments; ValueError for inconsistent
    values."""
    if args.rate < 50:
        raise ValueError("--rate must be at least 50 Hz (the firmware levels after 500 ms)")
    if not 10 <= args.log_period <= 2550:
        raise ValueError("--log-period must be 10..2550 ms")
    if not 10 <= args.slow_log_period <= 2550:
        raise ValueError("--slow-log-period must be 10..2550 ms")
    uav, uri = drones(args)[0]
    allowed = dict(DEFAULT_ALLOWED)
    allowed.update(parse_allow(spec) for spec in args.param_allow)
    cache = (
        default_toc_cache()
        if args.toc_cache is None
        else (Path(args.toc_cache) if args.toc_cache else None)
    )
    return RadioConfig(
        uri=uri,
        uav=uav,
        toc_cache=cache,
        connect_timeout_s=args.connect_timeout,
        answer_timeout_s=args.answer_timeout,
        link_timeout_s=args.link_timeout,
        reconnect_after_s=args.reconnect_after,
        backoff_max_s=args.backoff_max,
        log_period_ms=args.log_period,
        slow_log_period_ms=args.slow_log_period,
        telemetry_layout=args.telemetry,
        setpoint_rate_hz=args.rate,
        envelope=Envelope(
            args.max_tilt, args.max_yawrate, args.max_thrust, args.max_speed, args.max_z
        ),
        failsafe=FailsafeConfig(
            stale_s=args.stale,
            level_s=args.level_time,
            descent_s=args.descent_time,
            descent_rate_mps=args.descent_rate,
            height_mode=args.failsafe_height,
        ),
        params=ParamPolicy(allowed),
    )


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    try:
        configs = build_configs(args)
    except ValueError as exc:
        sys.stderr.write(f"fogpilot radio: {exc}\n")
        return 2
    for config in configs:
        if config.toc_cache is not None:
            config.toc_cache.mkdir(parents=True, exist_ok=True)
    sys.setswitchinterval(SWITCH_INTERVAL_S)

    def body(service: Service) -> None:
        # cflib narrates every block start at INFO; keep its warnings, or all of it on DEBUG.
        if opts.log_level != "DEBUG":
            logging.getLogger("cflib").setLevel(logging.WARNING)
        # Every drone's subscriptions are declared before any of them declares readiness.
        radios = [Radio(service, config) for config in configs]
        for config in configs:
            service.log.info("radio for %s on %s", config.uav, config.uri)
        if len(radios) == 1:
            radios[0].run()
            return
        threads = [
            threading.Thread(target=radio.run, name=f"radio-{radio.config.uav}") for radio in radios
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()

    uavs = [config.uav for config in configs]
    name = uavs[0] if len(uavs) == 1 else f"{uavs[0]}-{uavs[-1]}"
    return run_service("radio", opts, body, instance=opts.instance or default_instance(name))
