"""Benchmark the virtual Crazyflie; writes JSON.

1. physics + firmware at the 1 kHz tick, in-process, one core: simulated seconds per CPU
   second (target >= 20x real time): take-off and hover in calm air and with wind + gusts
   + payload, and the floor contact's worst case (standing on four feet, rotors spinning).
2. the UDP server as a separate process, against a real cflib client streaming two log
   blocks at 100 Hz while it sends setpoints at 100 Hz: the server's CPU (utime + stime from
   /proc) as a fraction of one core (target < 10 %), and the rates actually seen.

examples:
  fogpilot bench sim                          # JSON on stdout
  fogpilot bench sim --out bench-sim.json --server-seconds 20
  fogpilot bench sim --skip-server            # physics only
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from fogpilot.sim.params import Payload
from fogpilot.sim.vehicle import VirtualCrazyflie
from fogpilot.sim.wind import WindConfig

PHYSICS_TARGET_X = 20.0
SERVER_TARGET_CORE = 0.10


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="PATH", help="write JSON here (default stdout)")
    parser.add_argument(
        "--physics-seconds",
        type=float,
        default=30.0,
        help="simulated seconds per physics run (default %(default)s)",
    )
    parser.add_argument(
        "--server-seconds",
        type=float,
        default=10.0,
        help="measured seconds of server load (default %(default)s)",
    )
    parser.add_argument("--skip-server", action="store_true", help="physics only")


def bench_physics(seconds: float, windy: bool) -> dict[str, Any]:
    """Take-off and hover via hover setpoints at 100 Hz (as a Monte-Carlo loop drives it)."""
    wind = WindConfig(mean_ms=1.5, sigma_ms=0.5, random_gusts=True) if windy else None
    payload = Payload(0.005, 0.02, -0.02) if windy else None
    v = VirtualCrazyflie(seed=1, wind=wind, payload=payload)
    name = "wind 1.5 m/s sigma 0.5, gusts, 5 g payload" if windy else "calm"
    return _timed(v, seconds, name, lambda: v.send_hover_setpoint(0.0, 0.0, 0.0, 0.5))


def bench_ground(seconds: float) -> dict[str, Any]:
    """Worst case for the floor contact: standing on four feet with the rotors at half the
    hover thrust (every step solves four contacts; a drone at rest with the rotors stopped
    skips the solver)."""
    v = VirtualCrazyflie(seed=1)
    v.send_setpoint(0.0, 0.0, 0.0, 0)
    thrust = int(v.params.hover_command() / 2)
    return _timed(
        v, seconds, "on the floor, rotors at half hover thrust",
        lambda: v.send_setpoint(0.0, 0.0, 0.0, thrust),
    )  # fmt: skip


def _timed(
    v: VirtualCrazyflie, seconds: float, name: str, send: Callable[[], None]
) -> dict[str, Any]:
    cpu0, wall0 = time.process_time(), time.perf_counter()
    while v.time_s < seconds:
        send()
        v.step(0.01)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    return {
        "scenario": name,
        "simulated_s": round(v.time_s, 3),
        "cpu_s": round(cpu, 3),
        "wall_s": round(wall, 3),
        "realtime_factor_cpu": round(v.time_s / cpu, 1),
        "us_per_tick": round(cpu / (v.time_s * 1000.0) * 1e6, 2),
        "final_z_m": round(v.physics.state.z, 3),
    }


def _cpu_s(pid: int) -> float:
    """utime + stime of a process, seconds (Linux /proc)."""
    with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _start_server() -> tuple[subprocess.Popen[str], str]:
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fogpilot",
            "sim",
            "--listen",
            "udp://127.0.0.1:0",
            "--log-level",
            "WARNING",
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stderr is not None
    found: list[str] = []
    ready = threading.Event()

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            match = re.search(r"ready: listening on (udp://\S+)", line)
            if match and not found:
                found.append(match.group(1))
                ready.set()

    threading.Thread(target=read, daemon=True).start()
    if not ready.wait(20.0):
        proc.kill()
        raise RuntimeError("fogpilot sim did not become ready")
    return proc, found[0]


def bench_server(seconds: float) -> dict[str, Any]:
    import cflib.crtp
    from cflib.crazyflie import Crazyflie
    from cflib.crazyflie.log import LogConfig
    from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

    cflib.crtp.init_drivers()
    proc, uri = _start_server()
    counts = [0, 0]
    try:
        scf = SyncCrazyflie(uri, cf=Crazyflie(rw_cache=None))
        opener = threading.Thread(target=scf.open_link, daemon=True)
        opener.start()
        opener.join(10.0)
        if not scf.is_link_open():
            raise RuntimeError("cflib did not connect")
        blocks = (
            (
                "stabilizer.roll",
                "stabilizer.pitch",
                "stabilizer.yaw",
                "stabilizer.thrust",
                "pm.vbat",
                "gyro.z",
            ),
            ("motor.m1", "motor.m2", "motor.m3", "motor.m4", "stateEstimate.z", "stateEstimate.vz"),
        )
        for i, names in enumerate(blocks):
            config = LogConfig(name=f"b{i}", period_in_ms=10)
            for name in names:
                config.add_variable(name)
            config.data_received_cb.add_callback(
                lambda _ts, _d, _c, i=i: counts.__setitem__(i, counts[i] + 1)
            )
            scf.cf.log.add_config(config)
            config.start()
        scf.cf.commander.send_setpoint(0, 0, 0, 0)
        time.sleep(0.5)  # let the stream settle before measuring
        cpu0, t0, logs0, sent = _cpu_s(proc.pid), time.perf_counter(), list(counts), 0
        next_send = t0
        while (now := time.perf_counter()) - t0 < seconds:
            scf.cf.commander.send_setpoint(2.0, 0.0, 0.0, 30000)
            sent += 1
            next_send += 0.01
            time.sleep(max(0.0, next_send - now))
        elapsed, cpu = time.perf_counter() - t0, _cpu_s(proc.pid) - cpu0
        rates = [(counts[i] - logs0[i]) / elapsed for i in range(2)]
        scf.close_link()
    finally:
        proc.terminate()
        code = proc.wait(5.0)
    return {
        "measured_s": round(elapsed, 2),
        "server_cpu_s": round(cpu, 3),
        "server_cpu_fraction_of_one_core": round(cpu / elapsed, 4),
        "log_blocks": 2,
        "log_rate_hz_per_block": [round(r, 1) for r in rates],
        "setpoint_rate_hz": round(sent / elapsed, 1),
        "server_exit_code": code,
        "cpu_clock_resolution_s": round(1.0 / os.sysconf("SC_CLK_TCK"), 3),
    }


def run(args: argparse.Namespace) -> int:
    calm = bench_physics(args.physics_seconds, windy=False)
    windy = bench_physics(args.physics_seconds, windy=True)
    ground = bench_ground(min(args.physics_seconds, 10.0))
    runs = (calm, windy, ground)
    result: dict[str, Any] = {
        "physics": {
            "tick_hz": 1000,
            "calm": calm,
            "windy": windy,
            "ground_contact": ground,
            "target_realtime_factor": PHYSICS_TARGET_X,
            "meets_target": min(r["realtime_factor_cpu"] for r in runs) >= PHYSICS_TARGET_X,
        },
        "python": sys.version.split()[0],
    }
    if not args.skip_server:
        server = bench_server(args.server_seconds)
        server["target_fraction_of_one_core"] = SERVER_TARGET_CORE
        server["meets_target"] = server["server_cpu_fraction_of_one_core"] < SERVER_TARGET_CORE
        result["server"] = server
    text = json.dumps(result, indent=2)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    else:
        print(text)
    return 0
