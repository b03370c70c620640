"""Stabilizer compute latency and setpoint timing, in-process and live through a router.

Cases:
  compute   in-process: one Telemetry through the Kalman filters plus one 50 Hz tick of
            the flight logic, correction and envelope (``on_telemetry`` + ``tick``), per
            sample, while flying with a payload (target p99 < 1 ms)
  live      router + ``fogpilot stabilizer`` as separate processes; this process feeds
            100 Hz telemetry and a take-off, and times the setpoints it receives: period
            jitter |period - 20 ms| at the subscriber (target p99 < 3 ms), and the
            service's own ServiceStats (filter, tick and timer jitter). Scheduled as
            deployed: router and stabilizer under SCHED_RR at their priorities, this
            process (in the radio's place) at the radio's (--no-realtime: the normal
            scheduler; without the privilege it falls back to it and says so in the JSON)

example:
  fogpilot bench stabilizer --out bench/results/stabilizer.json --seconds 10
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from fogpilot.bench.common import machine, summarize_ms, write_report
from fogpilot.core.bus import AliveWatcher, Bus, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.processes import (
    ProcessGroup,
    free_port,
    realtime_priority,
    realtime_thread,
)
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Control, Keys, ServiceStats, Setpoint, Telemetry
from fogpilot.schemas.messages import Action
from fogpilot.services.stabilizer.logic import Stabilizer

TARGETS_P99_MS = {"compute": 1.0, "jitter": 3.0}
UAV = "cf1"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=None, help="JSON report path")
    parser.add_argument("--seconds", type=float, default=10.0, help="live duration (s)")
    parser.add_argument("--samples", type=int, default=5000, help="in-process samples")
    parser.add_argument(
        "--realtime",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="live case under SCHED_RR as fogpilot up and the systemd units run it (default)",
    )


def _telemetry(seq: int, t: float) -> Telemetry:
    return Telemetry(
        uav=UAV,
        seq=seq,
        stamp_ns=time.time_ns(),
        roll=1.0,
        pitch=-0.5,
        yaw=(179.0, 180.0, -179.0)[seq % 3],
        thrust=42000.0,
        drone_ms=int(round(t * 1000)),  # whole ms, as the firmware stamps log packets
        z=0.5,
        vz=0.0,
        vx=0.01,
        vy=0.0,
        x=0.0,
        y=0.0,
        gyro_x=0.1,
        gyro_y=0.1,
        gyro_z=0.0,
        rate_roll_outi=12000.0,
        rate_pitch_outi=-12000.0,
        att_roll_outi=1.0,
        att_pitch_outi=-1.0,
        m1=44000.0,
        m2=41000.0,
        m3=40000.0,
        m4=43000.0,
        # The slow block's accelerometer, a fresh value every sample (the air-speed
        # estimate's costlier path; the radio refreshes it every 10th).
        acc_x=0.01 + 1e-4 * (seq % 7),
        acc_y=-0.005,
        acc_z=1.0,
    )


def bench_compute(samples: int) -> dict[str, Any]:
    logic = Stabilizer()
    actions: tuple[Action, ...] = ("arm", "takeoff")
    for i, action in enumerate(actions):
        logic.on_telemetry(_telemetry(i, 0.01 * i), 0.01 * i)
        logic.on_control(Control(uav=UAV, seq=i, stamp_ns=1, action=action), 0.01 * i)
        logic.tick(0.01 * i)
    times: list[float] = []
    for k in range(samples):
        t = 1.0 + 0.02 * k
        tel = _telemetry(k + 10, t)
        started = time.perf_counter()
        logic.on_telemetry(tel, t)
        logic.tick(t)
        times.append((time.perf_counter() - started) * 1e3)
    result: dict[str, Any] = dict(summarize_ms(times))
    result["target_p99_ms"] = TARGETS_P99_MS["compute"]
    result["flight"] = logic.flight.state
    return result


def bench_live(seconds: float, workdir: Path, realtime: bool = False) -> dict[str, Any]:
    group = ProcessGroup(workdir)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    group.start(
        "router",
        ["router", "--listen", endpoint, "--instance", "router"],
        realtime=realtime_priority("router", realtime),
    )
    stop = threading.Event()
    session = open_session(BusOptions(connect=(endpoint,)), stop)
    assert session is not None
    keys = Keys()
    bus = Bus(session, keys, StatsRecorder("bench", "bench"))
    alive = AliveWatcher(session, keys.prefix)
    arrivals: list[float] = []
    stats: list[ServiceStats] = []
    try:
        group.start(
            "stabilizer",
            ["stabilizer", "--uav", UAV, "--connect", endpoint, "--instance", "bench"],
            realtime=realtime_priority("stabilizer", realtime),
        )
        if not alive.wait_for([keys.alive("stabilizer", "bench")], 20.0):
            raise RuntimeError("stabilizer did not come up")
        bus.subscribe(keys.setpoint(UAV), Setpoint, lambda _m: arrivals.append(time.monotonic()))
        bus.subscribe(keys.stats("stabilizer", "bench"), ServiceStats, stats.append)
        granted = {name: p.realtime_granted for name, p in group.processes.items()}
        _feed(bus, keys, seconds)
    finally:
        alive.close()
        bus.close()
        session.close()
        group.stop_all()
    periods = [(b - a) * 1e3 for a, b in zip(arrivals, arrivals[1:], strict=False)]
    jitter = summarize_ms([abs(p - 20.0) for p in periods])
    jitter["target_p99_ms"] = TARGETS_P99_MS["jitter"]
    service = stats[-1].latency_ms if stats else {}
    return {
        "setpoints": len(arrivals),
        "rate_hz": len(periods) / max(sum(periods) / 1e3, 1e-9),
        "subscriber_jitter": jitter,
        "service": {name: summary.model_dump() for name, summary in service.items()},
        "realtime_granted": granted,
    }


def _feed(bus: Bus, keys: Keys, seconds: float) -> None:
    """100 Hz telemetry on absolute deadlines; arm and take off after a second."""
    telemetry = bus.publisher(keys.telemetry(UAV), Telemetry)
    control = bus.publisher(keys.control(UAV), Control)
    start = deadline = time.monotonic()
    seq = 0
    while deadline - start < seconds:
        seq += 1
        telemetry.put(_telemetry(seq, deadline - start))
        if seq in (100, 110):
            action: Action = "arm" if seq == 100 else "takeoff"
            control.put(Control(uav=UAV, seq=seq, stamp_ns=time.time_ns(), action=action))
        deadline += 0.01
        time.sleep(max(0.0, deadline - time.monotonic()))


def run(args: argparse.Namespace) -> int:
    with tempfile.TemporaryDirectory(prefix="bench-stab-") as tmp:
        # This process plays the radio (telemetry in, setpoints out): scheduled like one.
        with realtime_thread(realtime_priority("radio", args.realtime)) as granted:
            live = bench_live(args.seconds, Path(tmp), args.realtime)
        live["realtime_granted"]["bench"] = granted
    compute = bench_compute(args.samples)
    report = {"bench": "stabilizer", "machine": machine(), "compute": compute, "live": live}
    report["pass"] = (
        compute["p99_ms"] < TARGETS_P99_MS["compute"]
        and live["subscriber_jitter"]["p99_ms"] < TARGETS_P99_MS["jitter"]
    )
    write_report(report, args.out)
    return 0
