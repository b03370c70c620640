"""`fogpilot bench bus` runs end to end and writes a complete report (speed is not judged)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_bench_bus_writes_json(tmp_path: Path) -> None:
    out = tmp_path / "bus.json"
    subprocess.run(
        [sys.executable, "-m", "fogpilot", "bench", "bus", "--seconds", "1", "--out", str(out)],
        check=True,
        timeout=180,
        capture_output=True,
    )
    report = json.loads(out.read_text())
    for case in ("frame", "frame_raw", "small", "small_raw"):
        summary = report["cases"][case]
        assert summary["count"] >= 10, case
        assert 0 < summary["p50_ms"] <= summary["p99_ms"] <= summary["max_ms"]
    assert report["cases"]["frame"]["payload_bytes"] > 10_000  # a real 640x480 JPEG
    assert set(report["verdict"]) == {"frame", "small"}
