"""Zenoh router of one host, as a Python process (no zenohd binary is needed).

Services on the host connect to it in client mode, so its access control applies to them;
routers of other hosts are reached with ``--connect``.

examples:
  fogpilot router                                   # tcp/127.0.0.1:7447
  fogpilot router --listen tcp/0.0.0.0:7447 --connect tcp/fog-server:7447
  fogpilot router --config deploy/zenoh/fog-server.json5
"""

from __future__ import annotations

import argparse
import dataclasses

from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.runtime import Service, run_service

DEFAULT_LISTEN = "tcp/127.0.0.1:7447"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_bus_arguments(parser, mode="router")


def _serve(service: Service) -> None:
    service.ready()
    while not service.stop.wait(1.0):
        service.heartbeat()


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    if not opts.listen and opts.config_file is None:
        opts = dataclasses.replace(opts, listen=(DEFAULT_LISTEN,))
    instance = opts.instance or default_instance()
    return run_service("router", opts, _serve, instance=instance, retry=False)
