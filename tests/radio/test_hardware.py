"""Against a real Crazyflie: ``FOGPILOT_HW_URI=radio://0/80/2M/E7E7E7E7E7 pytest -m hardware``.

Nothing here spins a motor (no setpoint is published): the radio connects through the
Crazyradio and streams telemetry at the log rate.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from fogtest.harness import Harness

pytestmark = [pytest.mark.hardware, pytest.mark.slow]


def test_real_crazyflie_connects_and_streams_telemetry(harness: Harness, tmp_path: Path) -> None:
    uri = os.environ.get("FOGPILOT_HW_URI")
    if not uri:
        pytest.skip("set FOGPILOT_HW_URI to a radio:// URI")
    from fogpilot.schemas import LinkStatus, Telemetry, decode

    seen: list[tuple[float, object]] = []
    states: list[str] = []

    def on_telemetry(sample: object) -> None:
        seen.append((time.monotonic(), decode(sample.payload.to_bytes(), Telemetry)))  # type: ignore[attr-defined]

    def on_link(sample: object) -> None:
        states.append(decode(sample.payload.to_bytes(), LinkStatus).state)  # type: ignore[attr-defined]

    session = harness.session
    subs = [
        session.declare_subscriber("fogpilot/uav/cf1/telemetry", on_telemetry),
        session.declare_subscriber("fogpilot/uav/cf1/link", on_link),
    ]
    harness.start("radio", "radio", "--uri", uri, "--toc-cache", str(tmp_path / "toc"))
    deadline = time.monotonic() + 30
    while "connected" not in states and time.monotonic() < deadline:
        time.sleep(0.05)  # polling with a deadline; the callbacks fill the lists
    assert "connected" in states
    start = time.monotonic()
    while time.monotonic() < start + 3.0:
        time.sleep(0.05)
    rate = sum(1 for at, _ in seen if start <= at < start + 3.0) / 3.0
    for sub in subs:
        sub.undeclare()
    assert rate >= 90.0, f"{rate:.1f} Hz from a real Crazyflie"
