"""The flags every process accepts and the Zenoh configuration built from them.

``--connect/--listen/--mode/--config`` follow the zenoh-python examples. Defaults come
from the environment (``FOGPILOT_CONNECT``, ``FOGPILOT_PREFIX`` ...) so one systemd
environment file per host role configures every service on it.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
from dataclasses import dataclass
from pathlib import Path

import zenoh

from fogpilot.schemas.keys import DEFAULT_PREFIX

DEFAULT_ROUTER = "tcp/127.0.0.1:7447"


def _env_list(name: str) -> list[str]:
    return [item for item in os.environ.get(name, "").split(",") if item]


@dataclass(frozen=True)
class BusOptions:
    """How one process joins the Zenoh network."""

    mode: str = "client"  # client | peer | router
    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    config_file: Path | None = None
    prefix: str = DEFAULT_PREFIX
    multicast_scouting: bool = False
    instance: str = ""
    log_level: str = "INFO"
    auth_file: Path | None = None


def add_bus_arguments(parser: argparse.ArgumentParser, *, mode: str = "client") -> None:
    """Add the shared ``--connect/--listen/--mode/--config`` flags (and a few more)."""
    group = parser.add_argument_group("zenoh network (shared by every fogpilot process)")
    group.add_argument(
        "--connect",
        "-e",
        action="append",
        metavar="ENDPOINT",
        default=None,
        help="endpoint to connect to, repeatable (default: $FOGPILOT_CONNECT or "
        f"{DEFAULT_ROUTER} for clients)",
    )
    group.add_argument(
        "--listen",
        "-l",
        action="append",
        metavar="ENDPOINT",
        default=None,
        help="endpoint to listen on, repeatable (default: $FOGPILOT_LISTEN)",
    )
    group.add_argument(
        "--mode",
        "-m",
        choices=("client", "peer", "router"),
        default=os.environ.get("FOGPILOT_MODE", mode),
        help=f"zenoh session mode (default: {mode})",
    )
    group.add_argument(
        "--config",
        "-c",
        type=Path,
        default=os.environ.get("FOGPILOT_ZENOH_CONFIG") or None,
        metavar="FILE",
        help="zenoh JSON5 configuration file; flags override it",
    )
    group.add_argument(
        "--prefix",
        default=os.environ.get("FOGPILOT_PREFIX", DEFAULT_PREFIX),
        help=f"root of the key space (default: {DEFAULT_PREFIX})",
    )
    group.add_argument(
        "--multicast-scouting",
        action="store_true",
        default=os.environ.get("FOGPILOT_SCOUTING") == "1",
        help="enable multicast scouting (off by default: endpoints are explicit)",
    )
    group.add_argument(
        "--instance",
        default=os.environ.get("FOGPILOT_INSTANCE", ""),
        help="instance name in alive/ and stats/ keys (default: derived from ids and host)",
    )
    group.add_argument(
        "--auth-file",
        type=Path,
        default=os.environ.get("FOGPILOT_AUTH_FILE") or None,
        metavar="FILE",
        help="file holding this process's zenoh credentials as one line USER:PASSWORD "
        "(default: $FOGPILOT_AUTH_FILE); kept out of argv and the config file",
    )
    group.add_argument(
        "--log-level",
        default=os.environ.get("FOGPILOT_LOG_LEVEL", "INFO"),
        choices=("DEBUG", "INFO", "WARNING", "ERROR"),
        type=str.upper,
    )


def bus_options(args: argparse.Namespace) -> BusOptions:
    """Read the shared flags back from parsed arguments."""
    connect = args.connect if args.connect is not None else _env_list("FOGPILOT_CONNECT")
    listen = args.listen if args.listen is not None else _env_list("FOGPILOT_LISTEN")
    return BusOptions(
        mode=args.mode,
        connect=tuple(connect),
        listen=tuple(listen),
        config_file=args.config,
        prefix=args.prefix,
        multicast_scouting=args.multicast_scouting,
        instance=args.instance,
        log_level=args.log_level,
        auth_file=args.auth_file,
    )


def default_instance(*parts: str) -> str:
    """``cam0-myhost``: ids first so two services on one host stay distinct."""
    host = "".join(c if c.isalnum() or c in "-_" else "-" for c in socket.gethostname())
    name = "-".join(p for p in (*parts, host) if p)
    return name[:32] or "main"


def read_auth_file(path: Path) -> tuple[str, str]:
    """``USER:PASSWORD`` from the first non-empty line of ``path`` (the zenoh dictionary format)."""
    for line in path.read_text().splitlines():
        user, sep, password = line.strip().partition(":")
        if user:
            if not sep or not password:
                raise ValueError(f"{path}: expected USER:PASSWORD")
            return user, password
    raise ValueError(f"{path}: no USER:PASSWORD line")


REALTIME_QUEUE_BATCHES = 16  # zenoh's maximum
CONNECT_RETRY = {"period_init_ms": 250, "period_max_ms": 1000, "period_increase_factor": 1.5}


def zenoh_config(opts: BusOptions) -> zenoh.Config:
    """Build the session configuration: file first, then the flags on top."""
    if opts.config_file is not None:
        config = zenoh.Config.from_file(str(opts.config_file))
    else:
        config = zenoh.Config()
    config.insert_json5("mode", json.dumps(opts.mode))
    connect = list(opts.connect)
    if not connect and opts.config_file is None and opts.mode == "client":
        connect = [DEFAULT_ROUTER]
    if connect:
        config.insert_json5("connect/endpoints", json.dumps(connect))
    if opts.listen:
        config.insert_json5("listen/endpoints", json.dumps(list(opts.listen)))
    if opts.config_file is None or opts.multicast_scouting:
        config.insert_json5("scouting/multicast/enabled", json.dumps(opts.multicast_scouting))
    if opts.config_file is None:
        # One process may put a real-time message per drone in the same instant (a fleet
        # stabilizer's 50 Hz tick; a router forwarding them): with zenoh's default of 2
        # express batches per priority, a burst waiting > 1 ms on a busy core is dropped.
        config.insert_json5("transport/link/tx/queue/size/real_time", str(REALTIME_QUEUE_BATCHES))
        config.insert_json5("transport/link/tx/queue/size/interactive_high", "8")
        # A lost router is retried every 0.25 s growing to 1 s (zenoh: 1 s growing to 4 s).
        # Why: the radio levels the drone 0.2 s after its setpoints stop and lands it after
        # 1.7 s; with zenoh's schedule a router restart of ~1 s cost the services 1-1.4 s
        # more to come back (measured on loopback), and 2-4 s on a loaded machine.
        config.insert_json5("connect/retry", json.dumps(CONNECT_RETRY))
    if opts.mode == "router" and opts.config_file is None:
        # Routers here connect explicitly; gossip would announce loopback peers to others.
        config.insert_json5("scouting/gossip/enabled", "false")
    if opts.auth_file is not None:
        user, password = read_auth_file(opts.auth_file)
        config.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
        config.insert_json5("transport/auth/usrpwd/password", json.dumps(password))
    return config
