"""Radio service benchmark: telemetry rate, setpoint-to-CRTP latency, CPU of the radio.

Every piece is its own process: router, ``fogpilot sim``, ``fogpilot radio`` and a setpoint
publisher (this module run as ``python -m fogpilot.bench.radio publish``). The bench
process itself only subscribes.

  telemetry_hz        Telemetry messages/s received on the bus over the window
  setpoint_to_crtp    radio-internal: Zenoh setpoint handler entry (after decode) to the
                      return of cflib's send, i.e. the CRTP packet handed to the link (ms,
                      the radio's own ServiceStats series, last 2000 setpoints)
  cpu_percent         radio process CPU over the window, % of one core (/proc)

example:
  fogpilot bench radio --out bench/results/radio.json --seconds 10
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import zenoh

from fogpilot.bench.common import machine, write_report
from fogpilot.core.bus import open_session
from fogpilot.core.config import BusOptions, add_bus_arguments, bus_options
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port
from fogpilot.core.runtime import Service, run_service
from fogpilot.schemas import Keys, ServiceStats, Setpoint, Telemetry, decode

TARGET_P99_MS = 5.0
_READY = re.compile(r"ready: listening on (udp://\S+)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=None, help="JSON report path")
    parser.add_argument("--seconds", type=float, default=10.0, help="measuring window, s")
    parser.add_argument("--rate", type=float, default=50.0, help="setpoints/s published")


def _cpu_seconds(pid: int) -> float:
    """utime + stime of ``pid`` in s (Linux /proc)."""
    with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start_sim(group: ProcessGroup, name: str = "sim", *extra: str) -> tuple[ManagedProcess, str]:
    """``fogpilot sim`` on a free UDP port; returns the process and its URI."""
    sim = group.start(name, ["sim", "--listen", "udp://127.0.0.1:0", *extra])
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and sim.alive():
        match = _READY.search(sim.log_text())
        if match:
            return sim, match.group(1)
        time.sleep(0.05)
    raise RuntimeError("sim did not become ready:\n" + sim.log_text())


def publisher_argv(endpoint: str, instance: str, *args: str) -> list[str]:
    """Command line of the setpoint publisher process."""
    return [
        sys.executable,
        "-m",
        "fogpilot.bench.radio",
        "publish",
        *args,
        "--connect",
        endpoint,
        "--instance",
        instance,
    ]


class _Collector:
    """Counts telemetry and keeps the radio's latest ServiceStats."""

    def __init__(self) -> None:
        self.telemetry = 0
        self.stats: ServiceStats | None = None
        self.lock = threading.Lock()

    def on_telemetry(self, sample: zenoh.Sample) -> None:
        decode(sample.payload.to_bytes(), Telemetry)
        with self.lock:
            self.telemetry += 1

    def on_stats(self, sample: zenoh.Sample) -> None:
        stats = decode(sample.payload.to_bytes(), ServiceStats)
        with self.lock:
            self.stats = stats


def _measure(session: zenoh.Session, radio: ManagedProcess, seconds: float) -> dict[str, Any]:
    collector = _Collector()
    subs = [
        session.declare_subscriber("fogpilot/uav/cf1/telemetry", collector.on_telemetry),
        session.declare_subscriber("fogpilot/stats/radio/bench", collector.on_stats),
    ]
    time.sleep(2.0)  # warm-up: let the stream settle before the window opens
    with collector.lock:
        count0 = collector.telemetry
    wall0, cpu0 = time.monotonic(), _cpu_seconds(radio.pid)
    time.sleep(seconds)
    with collector.lock:
        count1 = collector.telemetry
    wall1, cpu1 = time.monotonic(), _cpu_seconds(radio.pid)
    time.sleep(1.2)  # one more 1 Hz ServiceStats so the latency covers the window
    for sub in subs:
        sub.undeclare()
    stats = collector.stats
    latency = stats.latency_ms.get("setpoint_to_crtp") if stats else None
    return {
        "telemetry_hz": round((count1 - count0) / (wall1 - wall0), 2),
        "setpoint_to_crtp_ms": latency.model_dump() if latency else None,
        "target_p99_ms": TARGET_P99_MS,
        "meets_target": bool(latency and latency.p99 < TARGET_P99_MS),
        "cpu_percent": round(100.0 * (cpu1 - cpu0) / (wall1 - wall0), 1),
        "cpu_percent_self_reported": round(stats.cpu_percent or 0.0, 1) if stats else None,
        "rss_mb": round(stats.rss_mb, 1) if stats and stats.rss_mb else None,
        "rejected": dict(stats.rejected) if stats else {},
    }


def run(args: argparse.Namespace) -> int:
    with tempfile.TemporaryDirectory(prefix="fogpilot-bench-radio-") as tmp:
        group = ProcessGroup(Path(tmp) / "logs")
        endpoint = f"tcp/127.0.0.1:{free_port()}"
        try:
            router = group.start("router", ["router", "--listen", endpoint, "--instance", "r"])
            if not router.wait_for_log("ready as", 20):
                raise RuntimeError("router did not start:\n" + router.log_text())
            _, uri = start_sim(group)
            radio = group.start(
                "radio",
                [
                    "radio",
                    "--uri",
                    uri,
                    "--uav",
                    "cf1",
                    "--toc-cache",
                    str(Path(tmp) / "toc"),
                    "--connect",
                    endpoint,
                    "--instance",
                    "bench",
                ],
            )
            if not radio.wait_for_log("connected to", 30):
                raise RuntimeError("radio did not connect:\n" + radio.log_text())
            group.start("pub", [], argv=publisher_argv(endpoint, "bench", "--rate", str(args.rate)))
            stop = threading.Event()
            session = open_session(BusOptions(connect=(endpoint,)), stop)
            assert session is not None
            try:
                result = _measure(session, radio, args.seconds)
            finally:
                session.close()
        finally:
            codes = group.stop_all()
    report = {
        "bench": "radio",
        "machine": machine(),
        "seconds": args.seconds,
        "setpoint_rate_hz": args.rate,
        **result,
        "exit_codes": codes,
    }
    write_report(report, args.out)
    return 0


# --- the setpoint publisher process -----------------------------------------------------


def _publish(service: Service, args: argparse.Namespace) -> None:
    publisher = service.bus.publisher(Keys(service.keys.prefix).setpoint(args.uav), Setpoint)
    period, seq = 1.0 / args.rate, 0
    started = next_due = time.monotonic()
    service.ready()
    while not service.stop.is_set():
        idle = time.monotonic() - started < args.zero_first
        seq += 1
        publisher.put(
            Setpoint(
                uav=args.uav,
                seq=seq,
                stamp_ns=time.time_ns(),
                roll=0.0 if idle else args.roll,
                pitch=args.pitch,
                yawrate=0.0,
                thrust=0 if idle else args.thrust,
            )
        )
        next_due += period
        service.stop.wait(max(0.0, next_due - time.monotonic()))


def _publisher_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m fogpilot.bench.radio publish")
    parser.add_argument("--uav", default="cf1")
    parser.add_argument("--rate", type=float, default=50.0, help="Hz")
    parser.add_argument("--roll", type=float, default=0.0, help="deg")
    parser.add_argument("--pitch", type=float, default=0.0, help="deg")
    parser.add_argument("--thrust", type=int, default=0, help="0..65535")
    parser.add_argument("--zero-first", type=float, default=0.2, help="s of zero thrust first")
    add_bus_arguments(parser)
    args = parser.parse_args(argv)
    opts = bus_options(args)
    return run_service(
        "publisher", opts, lambda s: _publish(s, args), instance=opts.instance or "pub"
    )


if __name__ == "__main__":
    if sys.argv[1:2] == ["publish"]:
        raise SystemExit(_publisher_main(sys.argv[2:]))
    sys.stderr.write("usage: python -m fogpilot.bench.radio publish [options]\n")
    raise SystemExit(2)
