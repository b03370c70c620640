"""The ``fogpilot`` command: one sub-command per process or tool.

Each sub-command lives in its own module exposing ``add_arguments(parser)`` and
``run(args) -> int``; this file only knows their names, so packages never edit each other.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType

# name -> (module, one-line help). Order is the order of ``fogpilot --help``.
COMMANDS: dict[str, tuple[str, str]] = {
    "up": ("fogpilot.tools.up", "start every process on one machine and fly (embedded defaults)"),
    "router": ("fogpilot.services.router.main", "Zenoh router for one host"),
    "camera": (
        "fogpilot.services.camera.main",
        "publish frames from a webcam, file or synthetic scene",
    ),
    "gesture": (
        "fogpilot.services.gesture.cli",
        "glove detection -> gesture commands (and offline tools)",
    ),
    "stabilizer": (
        "fogpilot.services.stabilizer.main",
        "fog stabilization and flight logic -> setpoints",
    ),
    "radio": (
        "fogpilot.services.radio.main",
        "cflib bridge to a Crazyflie: setpoints in, telemetry out",
    ),
    "sim": ("fogpilot.sim.cli", "virtual Crazyflie speaking CRTP over UDP"),
    "watch": ("fogpilot.tools.watch", "live decoded view of any key expression"),
    "synth": ("fogpilot.synth.cli", "generate labelled gesture clips (video + CSV)"),
    "record": ("fogpilot.tools.record", "record every message to an MCAP flight log"),
    "plot": ("fogpilot.tools.plot", "plot an MCAP flight log to PNG"),
    "certs": ("fogpilot.tools.certs", "create a CA, certificates and credentials for deployment"),
}

# Groups of sub-sub-commands: ``fogpilot bench bus``, ``fogpilot eval gestures``.
GROUPS: dict[str, tuple[str, dict[str, tuple[str, str]]]] = {
    "bench": (
        "benchmarks that write JSON",
        {
            "bus": ("fogpilot.bench.bus", "frame and small-message latency through a router"),
            "gesture": ("fogpilot.bench.gesture", "detector frames/s against the paper's chain"),
            "sim": ("fogpilot.bench.sim", "physics speed and UDP server CPU"),
            "radio": ("fogpilot.bench.radio", "telemetry rate and setpoint-to-CRTP latency"),
            "stabilizer": ("fogpilot.bench.stabilizer", "compute latency and setpoint jitter"),
            "e2e": ("fogpilot.bench.e2e", "latency per hop, CPU and RSS per service"),
        },
    ),
    "eval": (
        "offline evaluations",
        {
            "gestures": (
                "fogpilot.services.gesture.evaluate",
                "score predictions on labelled clips",
            ),
            "stabilization": (
                "fogpilot.services.stabilizer.evaluate",
                "paired Monte-Carlo: onboard-only vs fog correction",
            ),
        },
    ),
}


def _load(module_name: str) -> ModuleType | None:
    """Import a command module; None while that part of the product does not exist yet."""
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and module_name.startswith(exc.name):
            return None
        raise


def _add(
    sub: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    module_name: str,
    help_text: str,
    *,
    full: bool,
) -> None:
    """Add one command; only the selected one is imported (a broken or slow module of one
    service must never stop another service from starting)."""
    module = _load(module_name) if full else None
    if full and module is None:
        return
    parser = sub.add_parser(
        name,
        help=help_text,
        description=(module.__doc__ if module else None) or help_text,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    if module is not None:
        module.add_arguments(parser)
        parser.set_defaults(_run=module.run, _parser=parser)


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser, with only the command named in ``argv`` (if any) fully loaded."""
    words = [a for a in argv if not a.startswith("-")]
    chosen = words[0] if words else None
    target = words[1] if len(words) > 1 else None
    parser = argparse.ArgumentParser(
        prog="fogpilot",
        description="Fly a Crazyflie from a ground camera with blue-glove gestures and "
        "fog-side stabilization. Every process talks only over Eclipse Zenoh.",
        epilog="Start with `fogpilot up`; `fogpilot COMMAND --help` explains each command.",
    )
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        _add(sub, name, module_name, help_text, full=name == chosen)
    for group, (group_help, members) in GROUPS.items():
        group_parser = sub.add_parser(group, help=group_help, description=group_help)
        group_sub = group_parser.add_subparsers(title=f"{group} targets", metavar="TARGET")
        for name, (module_name, help_text) in members.items():
            _add(group_sub, name, module_name, help_text, full=group == chosen and name == target)
        group_parser.set_defaults(_parser=group_parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    run = getattr(args, "_run", None)
    if run is None:
        getattr(args, "_parser", parser).print_help(sys.stderr)
        return 2
    code: int = run(args)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
