"""One-way latency through a router, camera -> subscriber, each in its own process.

Cases, measured in the same run so the ratios mean something on a noisy machine:
  frame         a 640x480 JPEG Frame through fogpilot's publisher, decode() at the end
  frame_raw     the same number of bytes as a bare zenoh put (reference: no codec)
  small         a Setpoint (about 100 bytes) through fogpilot's publisher and decode()
  small_raw     a 64-byte bare zenoh put (reference)

Latency is receive time minus the send stamp carried in the payload (both processes on
this machine, same clock). Targets: frame p99 < 5 ms, small message p99 < 1 ms.

example:
  fogpilot bench bus --out bench/results/bus.json --seconds 5
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from fogpilot.bench.common import machine, write_report
from fogpilot.core.processes import ProcessGroup, free_port

TARGETS_P99_MS = {"frame": 5.0, "small": 1.0}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=None, help="JSON report path")
    parser.add_argument("--seconds", type=float, default=5.0, help="duration per case")
    parser.add_argument("--frame-rate", type=float, default=30.0, help="frames/s")
    parser.add_argument("--small-rate", type=float, default=100.0, help="small messages/s")


def _run_case(case: str, rate: float, seconds: float, workdir: Path) -> dict[str, object]:
    group = ProcessGroup(workdir / case)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    result_path = workdir / f"{case}.json"
    worker = ["-m", "fogpilot.bench.bus_worker"]
    try:
        router = group.start("router", ["router", "--listen", endpoint, "--instance", "bench"])
        if not router.wait_for_log("ready as", 20):
            raise RuntimeError("router did not start:\n" + router.log_text())
        import sys

        sub = group.start(
            "sub", [], argv=[sys.executable, *worker, "sub", endpoint, case, str(result_path)]
        )
        if not sub.wait_for_log("subscribed", 20):
            raise RuntimeError("subscriber did not start:\n" + sub.log_text())
        pub = group.start(
            "pub",
            [],
            argv=[sys.executable, *worker, "pub", endpoint, case, str(rate), str(seconds)],
        )
        if pub.wait(seconds + 30) != 0:
            raise RuntimeError("publisher failed:\n" + pub.log_text())
        if sub.wait(30) != 0:
            raise RuntimeError("subscriber failed:\n" + sub.log_text())
    finally:
        group.stop_all()
    result: dict[str, object] = json.loads(result_path.read_text())
    return result


def run(args: argparse.Namespace) -> int:
    cases = {
        "frame": args.frame_rate,
        "frame_raw": args.frame_rate,
        "small": args.small_rate,
        "small_raw": args.small_rate,
    }
    results: dict[str, dict[str, object]] = {}
    with tempfile.TemporaryDirectory(prefix="fogpilot-bench-bus-") as tmp:
        for case, rate in cases.items():
            results[case] = _run_case(case, rate, args.seconds, Path(tmp))
    verdict = {}
    for case, target in TARGETS_P99_MS.items():
        p99 = float(results[case]["p99_ms"])  # type: ignore[arg-type]
        reference = float(results[f"{case}_raw"]["p99_ms"])  # type: ignore[arg-type]
        verdict[case] = {
            "target_p99_ms": target,
            "p99_ms": p99,
            "meets_target": p99 < target,
            "p99_ratio_vs_raw_zenoh": round(p99 / reference, 3) if reference > 0 else None,
        }
    write_report(
        {"benchmark": "bus", "machine": machine(), "cases": results, "verdict": verdict}, args.out
    )
    return 0
