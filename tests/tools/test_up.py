"""`fogpilot up`: the whole system on one machine, as a user first meets it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fogpilot.tools.flightlog import read_flight_log


def _up(tmp_path: Path, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "fogpilot", "up", "--log-dir", str(tmp_path / "logs"), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


@pytest.mark.slow
def test_up_flies_follows_gestures_lands_and_records(tmp_path: Path) -> None:
    record = tmp_path / "flight.mcap"
    up = _up(tmp_path, "--seconds", "9", "--record", str(record))
    out, _ = up.communicate(timeout=180)
    assert up.returncode == 0, out
    assert "all up" in out and "landed cleanly: yes" in out, out
    assert "gestures commanded: {" in out, out  # the synthetic pilot's strokes got through
    status = [line for line in out.splitlines() if "link connected" in line]
    assert status and "tel " in status[-1]
    for child in ("record", "camera", "gesture", "stabilizer", "radio", "sim", "router"):
        assert f"{child}=0" in out, out
    telemetry = [m for m in read_flight_log(record) if m.key.endswith("/telemetry")]
    assert max(m.fields["z"] for m in telemetry) > 0.3  # it really took off
    assert telemetry[-1].fields["z"] < 0.1  # and landed
    assert (tmp_path / "flight.png").stat().st_size > 20_000


def _children(pid: int) -> dict[str, int]:
    """Child PIDs of ``fogpilot up`` by sub-command name."""
    found: dict[str, int] = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes().split(b"\0")
            if len(cmdline) > 3 and cmdline[1:3] == [b"-m", b"fogpilot"]:
                found[cmdline[3].decode()] = int(child)
    return found


@pytest.mark.slow
def test_a_dying_child_is_reported_and_the_drone_landed(tmp_path: Path) -> None:
    up = _up(tmp_path)
    assert up.stdout is not None
    deadline = time.monotonic() + 120
    for line in up.stdout:
        if "flying" in line or time.monotonic() > deadline:
            break
    children = _children(up.pid)
    os.kill(children["camera"], signal.SIGKILL)
    out, _ = up.communicate(timeout=60)
    assert up.returncode == 1, out
    assert "camera died" in out and "landed cleanly: yes" in out, out
