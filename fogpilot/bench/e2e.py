"""End-to-end pipeline benchmark: latency per hop, CPU and RSS per service, at two scales.

Runs the real processes (router, per drone: virtual Crazyflie, radio, stabilizer; per
camera: camera playing a generated gesture clip, gesture service), flies every drone, and
measures for ``--seconds`` after a warm-up:

  hops (p50/p99 ms)   capture->detection, detection->command, command->setpoint,
                      setpoint on the bus, setpoint->CRTP (the radio's own measure)
  overhead            the pipeline's cost outside the gesture decision window: per stroke,
                      capture of the confirming frame -> the setpoint reflecting it, plus
                      the bus and CRTP hops after it (p99s added: an upper bound; target
                      p99 < 15 ms with 1 camera + 1 drone); also the sum of every hop's p99
  rates               frames, detections, gestures, setpoints, telemetry per second
  backlog             capture->detection lag in the first vs last third of the window
                      (a growing backlog shows as a rising lag), frames shed by newest-
                      wins, and setpoints published vs received (control is never shed)
  resources           CPU % of one core and RSS (start/end) of every process

examples:
  fogpilot bench e2e --out bench/results/e2e.json
  fogpilot bench e2e --scales 1x1 --seconds 60
  fogpilot bench e2e --scales 1x1 --seconds 600     # the 10-minute memory soak
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from fogpilot.bench.common import machine, summarize_ms, write_report
from fogpilot.bench.fleet import Fleet
from fogpilot.bench.hops import HopProbe
from fogpilot.bench.procstat import sample, usage
from fogpilot.core.bus import AliveWatcher, Bus, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Control, Keys, LinkStatus
from fogpilot.schemas.messages import Action

OVERHEAD_TARGET_MS = 15.0
HOPS = ("capture_to_detection", "detection_to_command", "command_to_setpoint", "setpoint_bus")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=None, help="JSON report path")
    parser.add_argument("--seconds", type=float, default=20.0, help="measured window, s")
    parser.add_argument("--warmup", type=float, default=5.0, help="flight before measuring, s")
    parser.add_argument(
        "--scales", default="1x1,4x8", help="CAMERASxDRONES list (default: 1x1,4x8)"
    )
    parser.add_argument("--log-dir", type=Path, default=None, help="keep children's logs here")


def _clip(workdir: Path) -> Path:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "fogpilot",
            "synth",
            "--out",
            str(workdir),
            "--seed",
            "4242",
            "--clips",
            "1",
            "--conditions",
            "clean",
            "--seconds",
            "12",
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    return next(workdir.glob("*.mp4"))


class _Links:
    def __init__(self, bus: Bus, uavs: list[str]) -> None:
        self.state: dict[str, str] = {}
        for uav in uavs:
            bus.subscribe(bus.keys.link(uav), LinkStatus, self._on_link)

    def _on_link(self, message: LinkStatus) -> None:
        self.state[message.uav] = message.state

    def wait_connected(self, uavs: list[str], timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while any(self.state.get(u) != "connected" for u in uavs):
            if time.monotonic() > deadline:
                raise RuntimeError(f"links not connected: {self.state}")
            time.sleep(0.1)


def _control(bus: Bus, uavs: list[str], *actions: Action) -> None:
    for uav in uavs:
        publisher = bus.publisher(bus.keys.control(uav), Control)
        for seq, action in enumerate(actions, 1):
            publisher.put(
                Control(
                    uav=uav,
                    seq=seq,
                    stamp_ns=time.time_ns(),
                    action=action,
                    height=0.5 if action == "takeoff" else None,
                )
            )


def _backlog(probe: HopProbe) -> dict[str, Any]:
    trend = [lag for _t, lag in probe.lag_trend]
    third = max(1, len(trend) // 3)
    first, last = trend[:third], trend[-third:]
    shed = sum(
        s.dropped.get("frame", 0) for k, s in probe.stats.items() if k.startswith("gesture/")
    )
    published = sum(
        s.published.get("setpoint", 0)
        for k, s in probe.stats.items()
        if k.startswith("stabilizer/")
    )
    received = sum(
        s.received.get("setpoint", 0) for k, s in probe.stats.items() if k.startswith("radio/")
    )
    return {
        "lag_first_third_median_ms": round(statistics.median(first), 3) if first else None,
        "lag_last_third_median_ms": round(statistics.median(last), 3) if last else None,
        "frames_shed_by_gesture_services": shed,
        "setpoints_published_by_stabilizers": published,
        "setpoints_received_by_radios": received,
    }


def _crtp_hop(probe: HopProbe) -> dict[str, Any]:
    radios = [
        s.latency_ms["setpoint_to_crtp"]
        for k, s in probe.stats.items()
        if k.startswith("radio/") and "setpoint_to_crtp" in s.latency_ms
    ]
    if not radios:
        return {"count": 0}
    return {
        "count": sum(r.count for r in radios),
        "p50_ms": round(max(r.p50 for r in radios), 4),
        "p99_ms": round(max(r.p99 for r in radios), 4),
        "note": "worst radio's recent-window summary from its ServiceStats",
    }


def _measure(fleet: Fleet, seconds: float, warmup: float) -> dict[str, Any]:
    stop = threading.Event()
    router = fleet.start_router()
    if not router.wait_for_log("ready as", 30):
        raise RuntimeError("router did not start:\n" + router.log_text())
    session = open_session(BusOptions(connect=(fleet.endpoint,)), stop)
    assert session is not None
    with session:
        bus = Bus(session, Keys(), StatsRecorder("bench", "e2e"))
        alive = AliveWatcher(session, "fogpilot")
        links = _Links(bus, fleet.uavs)
        probe = HopProbe(bus)
        fleet.start_services()
        fleet.wait_alive(alive, 120.0)
        links.wait_connected(fleet.uavs, 120.0)
        _control(bus, fleet.uavs, "arm", "takeoff")
        time.sleep(warmup)
        pids = fleet.pids()
        before = {name: sample(pid) for name, pid in pids.items()}
        started = time.monotonic()
        probe.recording.set()
        time.sleep(seconds)
        probe.recording.clear()
        elapsed = time.monotonic() - started
        after = {name: sample(pid) for name, pid in pids.items()}
        time.sleep(1.2)  # one more ServiceStats period so the counters cover the window
        _control(bus, fleet.uavs, "land")
        result = _report(fleet, probe, usage(before, after, elapsed), elapsed)
        alive.close()
        bus.close()
    return result


def _report(
    fleet: Fleet, probe: HopProbe, resources: dict[str, dict[str, float]], elapsed: float
) -> dict[str, Any]:
    hops: dict[str, Any] = {name: summarize_ms(probe.hops.get(name, [])) for name in HOPS}
    hops["setpoint_to_crtp"] = _crtp_hop(probe)
    p99s = [h.get("p99_ms") for h in hops.values()]
    overhead = sum(p for p in p99s if isinstance(p, float))
    per_stroke = summarize_ms(probe.hops.get("capture_to_setpoint", []))
    # Measured per stroke up to the setpoint's publication, then the two hops after it.
    stroke_overhead = per_stroke["p99_ms"] + sum(
        float(hops[h].get("p99_ms", 0.0)) for h in ("setpoint_bus", "setpoint_to_crtp")
    )
    missing = [n for n, h in hops.items() if not h.get("count")]
    per_uav = len(fleet.uavs)
    rates = {
        "frames_per_s_per_camera": round(
            probe.counts["frame"] / elapsed / max(1, fleet.cameras), 2
        ),
        "detections_per_s_per_camera": round(
            probe.counts["detection"] / elapsed / max(1, fleet.cameras), 2
        ),
        "setpoints_per_s_per_drone": round(probe.counts["setpoint"] / elapsed / per_uav, 2),
        "telemetry_per_s_per_drone": round(probe.counts["telemetry"] / elapsed / per_uav, 2),
    }
    total_cpu = sum(r["cpu_percent"] for r in resources.values())
    return {
        "cameras": fleet.cameras,
        "drones": fleet.drones,
        "window_s": round(elapsed, 2),
        "hops": hops,
        "capture_to_setpoint_per_stroke": per_stroke,
        "overhead_p99_ms": round(stroke_overhead, 3),
        "overhead_p99_sum_of_all_hops_ms": round(overhead, 3),
        "overhead_target_ms": OVERHEAD_TARGET_MS,
        "overhead_meets_target": stroke_overhead < OVERHEAD_TARGET_MS and not missing,
        "hops_without_samples": missing,
        "rates": rates,
        "backlog": _backlog(probe),
        "cpu_percent_total": round(total_cpu, 1),
        "processes": resources,
    }


def run(args: argparse.Namespace) -> int:
    scales = []
    for spec in args.scales.split(","):
        cams, _, drones = spec.partition("x")
        scales.append((int(cams), int(drones)))
    results = []
    with tempfile.TemporaryDirectory(prefix="fogpilot-bench-e2e-") as tmp:
        workdir = Path(tmp)
        clip = _clip(workdir / "clip")
        for cams, drones in scales:
            log_dir = (args.log_dir or workdir) / f"{cams}x{drones}"
            fleet = Fleet(cams, drones, clip, log_dir)
            sys.stderr.write(
                f"bench e2e: {cams} camera(s), {drones} drone(s), {args.seconds:.0f} s ...\n"
            )
            try:
                result = _measure(fleet, args.seconds, args.warmup)
            except RuntimeError as exc:
                result = {"cameras": cams, "drones": drones, "error": str(exc)[-4000:]}
            finally:
                codes = fleet.stop()
            results.append({**result, "exit_codes": codes})
    write_report({"benchmark": "e2e", "machine": machine(), "runs": results}, args.out)
    return 0
