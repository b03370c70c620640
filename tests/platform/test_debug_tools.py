"""`fogpilot watch` and the zenoh-cli codec, run as a user runs them."""

from __future__ import annotations

import json
import queue
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fogpilot.core.processes import ManagedProcess
from fogpilot.schemas import Control, decode
from fogpilot.tools.zenoh_codec import decode_to_json, encode_from_json
from fogtest.harness import Harness

ZENOH = shutil.which("zenoh", path=str(Path(sys.executable).parent))
NO_SCOUTING = ["--mode", "client", "--cfg", "scouting/multicast/enabled:false"]


def test_codec_round_trip_fills_convenience_fields() -> None:
    payload = encode_from_json("fogpilot/uav/cf7/control", '{"action": "land"}')
    control = decode(payload, Control)
    assert control.uav == "cf7" and control.action == "land" and control.stamp_ns > 0
    shown = json.loads(decode_to_json("fogpilot/uav/cf7/control", payload))
    assert shown["action"] == "land"
    with pytest.raises(ValueError):
        encode_from_json("fogpilot/uav/cf7/control", '{"action": "explode"}')
    invalid = json.loads(decode_to_json("fogpilot/uav/cf7/setpoint", b"junk"))
    assert "invalid" in invalid


@pytest.mark.slow
def test_watch_prints_decoded_lines_and_rates(harness: Harness) -> None:
    harness.start("camera", "camera", "--source", "synthetic:1")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "fogpilot",
            "watch",
            "fogpilot/cam/cam0/frame",
            "--connect",
            harness.endpoint,
            "--seconds",
            "2.5",
        ],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    frame_lines = [line for line in out.splitlines() if "Frame cam=cam0" in line]
    assert len(frame_lines) > 30
    assert "jpeg" in frame_lines[0] and "kB" in frame_lines[0]
    assert "-- rates  fogpilot/cam/cam0/frame:" in out


@pytest.mark.slow
@pytest.mark.skipif(ZENOH is None, reason="zenoh-cli is not installed")
def test_zenoh_cli_subscribes_and_puts_with_the_fogpilot_codec(
    harness: Harness, tmp_path: Path
) -> None:
    assert ZENOH is not None
    got: queue.Queue[bytes] = queue.Queue()
    harness.session.declare_subscriber(
        "fogpilot/uav/cf1/control", lambda s: got.put(s.payload.to_bytes())
    )
    subscriber = ManagedProcess(
        "zenoh-sub",
        [
            ZENOH,
            "--connect",
            harness.endpoint,
            *NO_SCOUTING,
            "subscribe",
            "-k",
            "fogpilot/uav/**",
            "--decoder",
            "fogpilot",
        ],
        tmp_path / "zenoh-sub.log",
    ).start()
    try:
        # Put until the CLI subscriber has joined and printed one (its start-up is not
        # observable otherwise).
        for _ in range(50):
            subprocess.run(
                [
                    ZENOH,
                    "--connect",
                    harness.endpoint,
                    *NO_SCOUTING,
                    "put",
                    "-k",
                    "fogpilot/uav/cf1/control",
                    "--encoder",
                    "fogpilot",
                    "-v",
                    '{"action": "stop", "source": "zenoh-cli"}',
                ],
                check=True,
                timeout=30,
                capture_output=True,
            )
            if subscriber.wait_for_log('"action": "stop"', 0.5):
                break
        assert '"source": "zenoh-cli"' in subscriber.log_text(), subscriber.log_text()
        control = decode(got.get(timeout=10), Control)
        assert control.action == "stop" and control.uav == "cf1"
    finally:
        assert subscriber.stop() is not None
