"""`fogpilot record` writes what flows to MCAP; `fogpilot plot` draws it."""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fogpilot.schemas import GestureCommand, LinkStatus, Setpoint, Telemetry, encode
from fogpilot.tools.flightlog import read_flight_log
from fogtest.clients import matched_publisher, wait_for_stats
from fogtest.harness import Harness


def _telemetry(seq: int, t: float) -> Telemetry:
    return Telemetry(
        uav="cf1",
        seq=seq,
        stamp_ns=time.time_ns(),
        roll=5 * math.sin(t),
        pitch=0.0,
        yaw=179.0,
        thrust=36000.0,
        z=0.5 + 0.1 * t,
    )


@pytest.mark.slow
def test_record_then_plot(harness: Harness, tmp_path: Path) -> None:
    log = tmp_path / "flight.mcap"
    recorder = harness.start("record", "record", "--out", str(log))
    telemetry = matched_publisher(harness.session, "fogpilot/uav/cf1/telemetry")
    for seq in range(50):
        telemetry.put(encode(_telemetry(seq, seq * 0.01)))
    now = time.time_ns()
    harness.session.put(
        "fogpilot/uav/cf1/setpoint",
        encode(
            Setpoint(uav="cf1", seq=1, stamp_ns=now, roll=1.0, pitch=0.0, yawrate=0.0, thrust=30000)
        ),
    )
    harness.session.put(
        "fogpilot/uav/cf1/gesture",
        encode(GestureCommand(uav="cf1", cam="cam0", seq=1, stamp_ns=now, gesture="left")),
    )
    harness.session.put(
        "fogpilot/uav/cf1/link",
        encode(LinkStatus(uav="cf1", seq=1, stamp_ns=now, state="connected")),
    )
    telemetry.put(b"garbage")  # not recorded
    stats = wait_for_stats(
        harness.session, "record", "record", lambda s: s.published.get("recorded", 0) >= 53
    )
    assert stats.rejected.get("telemetry") == 1
    assert recorder.stop() == 0
    messages = list(read_flight_log(log))
    keys = [m.key for m in messages]
    assert keys.count("fogpilot/uav/cf1/telemetry") == 50
    assert {"fogpilot/uav/cf1/setpoint", "fogpilot/uav/cf1/gesture"} <= set(keys)
    png = tmp_path / "flight.png"
    subprocess.run(
        [sys.executable, "-m", "fogpilot", "plot", str(log), "--out", str(png)],
        check=True,
        timeout=60,
        capture_output=True,
    )
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
