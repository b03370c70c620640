"""End-to-end pipeline benchmark: latency per hop, CPU and RSS per service, at two scales.

Runs the real processes (router; per camera: camera playing a generated gesture clip,
gesture service; the drones' virtual Crazyflies, radios and stabilizers in the --layout
given: ``shared`` = one sim, one radio and one stabilizer process for all drones,
``per-drone`` = the three per drone), flies every drone, and measures for ``--seconds``
after a warm-up:

  hops (p50/p99 ms)   capture->detection, detection->command, command->setpoint,
                      setpoint on the bus, setpoint->CRTP (the radio's own measure)
  overhead            the pipeline's cost outside the gesture decision window, measured
                      directly per stroke (see OVERHEAD_DEFINITION; target p99 < 15 ms
                      with 1 camera + 1 drone); the sum of every hop's p99 for reference
  rates               per key at its consumer, from the consumers' own counters: frames
                      at each gesture service's input (and processed, and shed newest-
                      wins), telemetry at the stabilizers, setpoints at the radios, per
                      camera / per drone; also what this bench's own subscriber saw
  backlog             capture->detection lag, telemetry and setpoint age in the first vs
                      last third of the window (a growing backlog shows as a rising lag);
                      gesture commands published vs received (control is never shed)
  resources           CPU % of one core and RSS (start/end) of every process, summed per
                      role, the processes per role, the bench's own CPU and the load
  scheduling          every process under SCHED_RR at its role's priority (the gesture
                      services one level below the rest, core.processes.REALTIME_PRIORITY),
                      as fogpilot up and the systemd units run them; --no-realtime for the
                      normal scheduler (the gesture services then at --gesture-nice)

examples:
  fogpilot bench e2e --out bench/results/e2e.json
  fogpilot bench e2e --scales 1x1 --seconds 60
  fogpilot bench e2e --scales 1x1 --seconds 60 --no-realtime   # the normal scheduler
  fogpilot bench e2e --scales 1x1 --seconds 600     # the 10-minute memory soak
  fogpilot bench e2e --scales 4x8 --layout per-drone --telemetry float   # the old layout
"""

from __future__ import annotations

import argparse
import itertools
import os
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
from fogpilot.core.processes import realtime_priority, realtime_thread
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Control, Keys, LinkStatus, ServiceStats, StabilizerState
from fogpilot.schemas.messages import Action

OVERHEAD_TARGET_MS = 15.0
OVERHEAD_DEFINITION = (
    "Per stroke command: from the capture stamp (Frame.stamp_ns, set by the camera when it "
    "grabs the frame) of the frame whose detection confirmed the stroke (the last frame of "
    "the gesture decision window, GestureCommand.origin_stamp_ns) to the moment the radio's "
    "send of the first CRTP setpoint packet reflecting the moved target returned (on "
    "udp:// that datagram is then in the virtual Crazyflie's socket). The gesture decision "
    "window is the span of frames the debouncer needs before it confirms a stroke (the "
    "captures of the frames before the confirming one, and the waiting for them); it is "
    "excluded by starting at the confirming frame's capture. Everything after that capture "
    "is included: frame transport, JPEG decode, detection, debounce, command transport, "
    "stabilizer, setpoint transport, radio envelope and cflib send. Measured by the radio "
    "(ServiceStats series capture_to_crtp, every stroke since it started, warm-up included)."
)
HOPS = ("capture_to_detection", "detection_to_command", "command_to_setpoint", "setpoint_bus")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=None, help="JSON report path")
    parser.add_argument("--seconds", type=float, default=20.0, help="measured window, s")
    parser.add_argument("--warmup", type=float, default=5.0, help="flight before measuring, s")
    parser.add_argument(
        "--scales", default="1x1,4x8", help="CAMERASxDRONES list (default: 1x1,4x8)"
    )
    parser.add_argument("--log-dir", type=Path, default=None, help="keep children's logs here")
    parser.add_argument(
        "--layout",
        choices=("shared", "per-drone"),
        default="shared",
        help="drone processes: one sim/radio/stabilizer for all drones (shared, default) or "
        "one of each per drone (per-drone, the old layout)",
    )
    parser.add_argument(
        "--drones-per-sim",
        type=int,
        default=4,
        metavar="K",
        help="shared layout: virtual Crazyflies per sim process (default 4)",
    )
    parser.add_argument(
        "--telemetry",
        choices=("dense", "float"),
        default="dense",
        help="the radios' log block layout (default dense; float: the old 4 packets/10 ms)",
    )
    parser.add_argument(
        "--gesture-nice",
        type=int,
        default=5,
        metavar="N",
        help="niceness of the gesture processes (default 5: when the cores are full they shed "
        "frames newest-wins, and the cameras and the control path keep their rates; 0: equal)",
    )
    parser.add_argument(
        "--realtime",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="run every process under SCHED_RR, the gesture services one level below the rest, "
        "as fogpilot up and the systemd units do (default; needs root or CAP_SYS_NICE, else "
        "the normal scheduler, reported in the JSON as realtime.granted)",
    )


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
        self.flight: dict[str, str] = {}  # StabilizerState.flight (and its reason)
        self.relaunched = 0  # take-offs sent again after a drone landed
        for uav in uavs:
            bus.subscribe(bus.keys.link(uav), LinkStatus, self._on_link)
            bus.subscribe(bus.keys.state(uav), StabilizerState, self._on_state)

    def _on_link(self, message: LinkStatus) -> None:
        self.state[message.uav] = message.state

    def _on_state(self, message: StabilizerState) -> None:
        self.flight[message.uav] = f"{message.flight}: {message.reason}"

    def flights(self) -> dict[str, str]:
        return dict(sorted(self.flight.items()))

    def is_flying(self, uav: str) -> bool:
        return self.flight.get(uav, "").startswith("flying")

    def wait_flying(self, uavs: list[str], timeout_s: float) -> bool:
        """Until every drone is flying (a gesture only moves a flying drone's targets)."""
        deadline = time.monotonic() + timeout_s
        while not all(self.is_flying(u) for u in uavs):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.1)
        return True

    def wait_connected(self, uavs: list[str], timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while any(self.state.get(u) != "connected" for u in uavs):
            if time.monotonic() > deadline:
                raise RuntimeError(f"links not connected: {self.state}")
            time.sleep(0.1)


_CONTROL_SEQ = itertools.count(1)


def _control(bus: Bus, uavs: list[str], *actions: Action) -> None:
    for uav in uavs:
        publisher = bus.publisher(bus.keys.control(uav), Control)
        for action in actions:
            publisher.put(
                Control(
                    uav=uav,
                    seq=next(_CONTROL_SEQ),
                    stamp_ns=time.time_ns(),
                    action=action,
                    height=0.5 if action == "takeoff" else None,
                )
            )


def _keep_flying(bus: Bus, links: _Links, uavs: list[str], stop: threading.Event) -> None:
    """Take a drone that has sat on the ground for 5 s off again (not at once: a take-off
    spools up on the floor for a while, and the 1x1 run needs strokes, not take-offs)."""
    grounded_since: dict[str, float] = {}
    while not stop.wait(0.5):
        now = time.monotonic()
        for uav in uavs:
            if not links.flight.get(uav, "").startswith(("armed", "idle")):
                grounded_since.pop(uav, None)
            elif now - grounded_since.setdefault(uav, now) >= 5.0:
                grounded_since.pop(uav)
                links.relaunched += 1
                _control(bus, [uav], "arm", "takeoff")


LAG_BIN_S = 10.0


def _thirds(values: list[float]) -> dict[str, float | None]:
    third = max(1, len(values) // 3)
    first, last = values[:third], values[-third:]
    return {
        "first_third_median_ms": round(statistics.median(first), 3) if first else None,
        "last_third_median_ms": round(statistics.median(last), 3) if last else None,
    }


def _binned_medians(samples: list[tuple[float, float]], bin_s: float) -> list[float]:
    """Median of the values in consecutive ``bin_s`` bins of their arrival times: a
    backlog that grows shows as a rising series, noise as one that wanders."""
    if not samples:
        return []
    start = samples[0][0]
    bins: dict[int, list[float]] = {}
    for t, value in samples:
        bins.setdefault(int((t - start) // bin_s), []).append(value)
    return [round(statistics.median(bins[k]), 2) for k in sorted(bins)]


def _backlog(probe: HopProbe) -> dict[str, Any]:
    trend = [lag for _t, lag in probe.lag_trend]
    lag = _thirds(trend)
    per_bin = _binned_medians(probe.lag_trend, LAG_BIN_S)
    shed = sum(
        s.dropped.get("frame", 0) for k, s in probe.stats.items() if k.startswith("gesture/")
    )

    def count(service: str, kind: str, topic: str) -> int:
        return sum(
            getattr(s, kind).get(topic, 0)
            for k, s in probe.stats.items()
            if k.startswith(f"{service}/")
        )

    return {
        "lag_first_third_median_ms": lag["first_third_median_ms"],
        "lag_last_third_median_ms": lag["last_third_median_ms"],
        f"lag_median_ms_per_{LAG_BIN_S:.0f}s": per_bin,
        "telemetry_age_at_bench": _thirds(probe.age_trend["telemetry"]),
        "setpoint_age_at_bench": _thirds(probe.age_trend["setpoint"]),
        "frames_shed_by_gesture_services": shed,
        "setpoints_published_by_stabilizers": count("stabilizer", "published", "setpoint"),
        "setpoints_received_by_radios": count("radio", "received", "setpoint"),
        "gestures_published_by_gesture_services": count("gesture", "published", "gesture"),
        "gestures_received_by_stabilizers": count("stabilizer", "received", "gesture"),
        "gestures_seen_at_bench": probe.counts["gesture"],
        "gestures_missing_at_bench": probe.counts["gesture_seq_gap"],
        "note": "counts since each process started (each from its last 1 Hz ServiceStats, "
        "so they differ by up to a second of traffic); gesture commands are reliable and "
        "blocking, never shed: gestures_missing_at_bench counts gaps in their seq numbers "
        "in the window as received here",
    }


def _worst_radio(probe: HopProbe, series: str) -> dict[str, Any]:
    """The worst radio's recent-window summary of latency ``series`` (its ServiceStats)."""
    radios = [
        s.latency_ms[series]
        for k, s in probe.stats.items()
        if k.startswith("radio/") and series in s.latency_ms
    ]
    if not radios:
        return {"count": 0}
    return {
        "count": sum(r.count for r in radios),
        "p50_ms": round(max(r.p50 for r in radios), 4),
        "p99_ms": round(max(r.p99 for r in radios), 4),
        "max_ms": round(max(r.max for r in radios), 4),
    }


def _crtp_hop(probe: HopProbe) -> dict[str, Any]:
    hop = _worst_radio(probe, "setpoint_to_crtp")
    if hop["count"]:
        hop["note"] = "worst radio's recent-window summary from its ServiceStats"
    return hop


def _capture_to_crtp(probe: HopProbe) -> dict[str, Any]:
    return _worst_radio(probe, "capture_to_crtp")


def _rate(
    before: dict[str, ServiceStats],
    after: dict[str, ServiceStats],
    service: str,
    kind: str,
    topic: str,
) -> float:
    """Sum over the instances of ``service`` of one counter's rate, per s of their uptime."""
    total = 0.0
    for key, end in after.items():
        start = before.get(key)
        if not key.startswith(f"{service}/") or start is None:
            continue
        span = end.uptime_s - start.uptime_s
        if span > 0:
            count = getattr(end, kind).get(topic, 0) - getattr(start, kind).get(topic, 0)
            total += count / span
    return total


def _consumer_rates(
    fleet: Fleet, before: dict[str, ServiceStats], after: dict[str, ServiceStats]
) -> dict[str, Any]:
    """Per-key rates where each stream is consumed, from the consumers' ServiceStats."""
    cams, drones = max(1, fleet.cameras), max(1, fleet.drones)

    def rate(service: str, kind: str, topic: str, per: int) -> float:
        return round(_rate(before, after, service, kind, topic) / per, 2)

    return {
        "frames_in_per_s_per_camera_at_gesture": rate("gesture", "received", "frame", cams),
        "frames_shed_newest_wins_per_s_per_camera": rate("gesture", "dropped", "frame", cams),
        "detections_out_per_s_per_camera": rate("gesture", "published", "detection", cams),
        "frames_out_per_s_per_camera_at_camera": rate("camera", "published", "frame", cams),
        "telemetry_out_per_s_per_drone_at_radio": rate("radio", "published", "telemetry", drones),
        "telemetry_in_per_s_per_drone_at_stabilizer": rate(
            "stabilizer", "received", "telemetry", drones
        ),
        "setpoints_out_per_s_per_drone_at_stabilizer": rate(
            "stabilizer", "published", "setpoint", drones
        ),
        "setpoints_in_per_s_per_drone_at_radio": rate("radio", "received", "setpoint", drones),
        "setpoint_ticks_missed_per_s_per_drone": rate("stabilizer", "dropped", "setpoint", drones),
        "gestures_out_per_s": rate("gesture", "published", "gesture", 1),
        "gestures_in_per_s_at_stabilizer": rate("stabilizer", "received", "gesture", 1),
        "targets": {
            "frames_per_s_per_camera": 30,
            "telemetry_per_s_per_drone": 100,
            "setpoints_per_s_per_drone": 50,
        },
        "note": "counter deltas over the window / the instances' own uptime deltas (1 Hz "
        "ServiceStats, so each edge is within a second of the window's)",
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
        all_flying = False
        for _attempt in range(3):  # a take-off is refused until altitude telemetry is in
            _control(bus, [u for u in fleet.uavs if not links.is_flying(u)], "arm", "takeoff")
            if links.wait_flying(fleet.uavs, 15.0):
                all_flying = True
                break
        # A drone that lands (the clip's down strokes, a failsafe) takes off again: only a
        # flying drone's targets move, so only it turns strokes into setpoints to measure.
        landed = threading.Event()
        keeper = threading.Thread(target=_keep_flying, args=(bus, links, fleet.uavs, landed))
        keeper.start()
        time.sleep(warmup)
        flight_at_start = links.flights()
        pids = {**fleet.pids(), "bench": os.getpid()}
        before = {name: sample(pid) for name, pid in pids.items()}
        stats_before = probe.snapshot_stats()
        load_before = os.getloadavg()
        started = time.monotonic()
        probe.recording.set()
        time.sleep(seconds)
        probe.recording.clear()
        elapsed = time.monotonic() - started
        after = {name: sample(pid) for name, pid in pids.items()}
        stats_after = probe.snapshot_stats()
        load_after = os.getloadavg()
        flight_at_end = links.flights()  # before the bench's own land command below
        landed.set()
        keeper.join()
        time.sleep(1.2)  # one more ServiceStats period so the counters cover the window
        _control(bus, fleet.uavs, "land")
        result = _report(fleet, probe, usage(before, after, elapsed), elapsed)
        result["rates_at_consumers"] = _consumer_rates(fleet, stats_before, stats_after)
        result["flight"] = {
            "all_flying_at_start": all_flying,
            "at_start": flight_at_start,
            "at_end": flight_at_end,
            "take_offs_again": links.relaunched,
        }
        result["machine_load"] = {
            "load_avg_1m_start": round(load_before[0], 2),
            "load_avg_1m_end": round(load_after[0], 2),
            "load_avg_5m_end": round(load_after[1], 2),
        }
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
    bench = resources.pop("bench", None)
    total_cpu = sum(r["cpu_percent"] for r in resources.values())
    per_role: dict[str, float] = {}
    for name, r in resources.items():
        role = name.split("-", 1)[0]
        per_role[role] = round(per_role.get(role, 0.0) + r["cpu_percent"], 1)
    direct = _capture_to_crtp(probe)
    p99 = direct.get("p99_ms")
    return {
        "cameras": fleet.cameras,
        "drones": fleet.drones,
        "layout": fleet.layout,
        "telemetry_layout": fleet.telemetry,
        "drones_per_sim": fleet.drones_per_sim if fleet.layout == "shared" else 1,
        "gesture_nice": fleet.gesture_nice,
        "realtime": {
            "requested": fleet.realtime,
            "priorities": {
                name: realtime_priority(name.split("-", 1)[0], fleet.realtime)
                for name in fleet.group.processes
            },
            "granted": fleet.realtime_granted(),
        },
        "processes_per_role": fleet.processes_per_role(),
        "window_s": round(elapsed, 2),
        "overhead": {
            "definition": OVERHEAD_DEFINITION,
            "capture_to_crtp_per_stroke": direct,
            "p99_ms": p99,
            "target_p99_ms": OVERHEAD_TARGET_MS,
            "meets_target": isinstance(p99, float) and p99 < OVERHEAD_TARGET_MS,
        },
        "hops": hops,
        "capture_to_setpoint_per_stroke": per_stroke,
        "overhead_p99_ms": p99,  # the direct per-stroke measure (see overhead.definition)
        "overhead_meets_target": isinstance(p99, float) and p99 < OVERHEAD_TARGET_MS,
        "overhead_p99_sum_of_stroke_bus_crtp_ms": round(stroke_overhead, 3),
        "overhead_p99_sum_of_all_hops_ms": round(overhead, 3),
        "hops_without_samples": missing,
        "rates": rates,  # as seen by this bench's own subscriber (see rates_at_consumers)
        "backlog": _backlog(probe),
        "cpu_percent_total": round(total_cpu, 1),
        "cpu_percent_per_role": per_role,
        "cpu_percent_bench_itself": bench["cpu_percent"] if bench else None,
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
            radio_args = ("--telemetry", args.telemetry)
            fleet = Fleet(
                cams,
                drones,
                clip,
                log_dir,
                args.layout,
                args.drones_per_sim,
                radio_args,
                gesture_nice=args.gesture_nice,
                realtime=args.realtime,
            )
            sys.stderr.write(
                f"bench e2e: {cams} camera(s), {drones} drone(s), {args.layout} layout, "
                f"{args.telemetry} telemetry, {args.seconds:.0f} s ...\n"
            )
            # The bench's own subscriber observes the bus like a consumer of the control
            # path (a radio), so under --realtime it is scheduled like one.
            try:
                with realtime_thread(realtime_priority("radio", args.realtime)) as granted:
                    result = _measure(fleet, args.seconds, args.warmup)
                    result.setdefault("realtime", {})["bench_observer_granted"] = granted
            except RuntimeError as exc:
                result = {"cameras": cams, "drones": drones, "error": str(exc)[-4000:]}
            finally:
                codes = fleet.stop()
            results.append({**result, "exit_codes": codes})
    write_report({"benchmark": "e2e", "machine": machine(), "runs": results}, args.out)
    return 0
