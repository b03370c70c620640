"""`fogpilot bench e2e` flies the real pipeline and reports every hop (speed is not judged)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_bench_e2e_reports_hops_rates_and_resources(tmp_path: Path) -> None:
    out = tmp_path / "e2e.json"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "fogpilot",
            "bench",
            "e2e",
            "--scales",
            "1x1",
            "--seconds",
            "4",
            "--warmup",
            "3",
            "--out",
            str(out),
            "--log-dir",
            str(tmp_path / "logs"),
        ],
        check=True,
        timeout=240,
        capture_output=True,
    )
    run = json.loads(out.read_text())["runs"][0]
    assert "error" not in run, run.get("error")
    assert run["hops"]["capture_to_detection"]["count"] > 60
    assert run["hops"]["setpoint_bus"]["count"] > 100
    assert run["hops"]["setpoint_to_crtp"]["count"] > 0
    assert run["rates"]["telemetry_per_s_per_drone"] > 50
    assert {
        "router",
        "sim-cf0",
        "radio-cf0",
        "stabilizer-cf0",
        "gesture-cam0",
        "camera-cam0",
    } <= set(run["processes"])
    assert all(code == 0 for code in run["exit_codes"].values()), run["exit_codes"]
