"""Print every message on a key expression, decoded, one line each, with rates per key.

Frames are summarised (size, encoding), never dumped. Samples that fail validation are
shown as such, so ``watch`` is also the quickest way to see what a service rejects.

examples:
  fogpilot watch 'fogpilot/**'
  fogpilot watch 'fogpilot/uav/cf1/telemetry' --json
  fogpilot watch 'fogpilot/cam/*/frame' --rates-only --seconds 5
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from collections import Counter

import zenoh

from fogpilot.core.bus import open_session
from fogpilot.core.config import add_bus_arguments, bus_options
from fogpilot.core.logs import setup_logging
from fogpilot.core.runtime import install_stop_signals
from fogpilot.schemas import DecodeError
from fogpilot.tools.render import decode_for_key, one_line, to_json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "keyexpr",
        nargs="?",
        default="fogpilot/**",
        help="key expression to watch (default: fogpilot/**)",
    )
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--rates-only", action="store_true", help="print only rates per key")
    parser.add_argument("--seconds", type=float, default=0.0, help="stop after S seconds")
    parser.add_argument("--count", type=int, default=0, help="stop after N messages")
    add_bus_arguments(parser)


class Watcher:
    def __init__(self, args: argparse.Namespace, prefix: str) -> None:
        self.args = args
        self.prefix = prefix
        self.lock = threading.Lock()
        self.window: Counter[str] = Counter()
        self.total = 0
        self.done = threading.Event()

    def on_sample(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        payload = sample.payload.to_bytes()
        with self.lock:
            self.window[key] += 1
            self.total += 1
            if self.args.count and self.total >= self.args.count:
                self.done.set()
        if self.args.rates_only:
            return
        if self.args.json:
            line = f'{{"key": "{key}", "message": {to_json(key, payload, prefix=self.prefix)}}}'
        else:
            try:
                message = decode_for_key(key, payload, self.prefix)
                text = one_line(message) if message else f"<{len(payload)} bytes>"
            except DecodeError as exc:
                text = f"INVALID ({exc.reason})"
            line = f"{time.strftime('%H:%M:%S')} {key} {text}"
        sys.stdout.write(line + "\n")
        sys.stdout.flush()

    def print_rates(self, elapsed_s: float) -> None:
        with self.lock:
            window, self.window = self.window, Counter()
        if not window:
            return
        rates = "  ".join(f"{k}: {n / elapsed_s:.1f}/s" for k, n in sorted(window.items()))
        sys.stdout.write(f"-- rates  {rates}\n")
        sys.stdout.flush()


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    setup_logging(opts.log_level, "watch")
    zenoh.init_log_from_env_or("error")
    stop = install_stop_signals()
    session = open_session(opts, stop)
    if session is None:
        return 0
    watcher = Watcher(args, opts.prefix)
    deadline = time.monotonic() + args.seconds if args.seconds > 0 else None
    with session:
        subscriber = session.declare_subscriber(args.keyexpr, watcher.on_sample)
        last = time.monotonic()
        while not stop.is_set() and not watcher.done.is_set():
            stop.wait(0.1)
            now = time.monotonic()
            if now - last >= 1.0:
                watcher.print_rates(now - last)
                last = now
            if deadline is not None and now >= deadline:
                break
        watcher.print_rates(max(time.monotonic() - last, 1e-3))
        subscriber.undeclare()
    return 0
