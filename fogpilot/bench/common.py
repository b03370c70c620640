"""Helpers shared by the benchmarks: percentiles, machine facts, JSON output."""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

from fogpilot.core.stats import percentile


def summarize_ms(samples_ms: list[float]) -> dict[str, float]:
    """count, p50, p99, max (ms) of a latency series."""
    values = sorted(samples_ms)
    return {
        "count": len(values),
        "p50_ms": round(percentile(values, 0.5), 4),
        "p99_ms": round(percentile(values, 0.99), 4),
        "max_ms": round(values[-1], 4) if values else 0.0,
    }


def machine() -> dict[str, Any]:
    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "load_avg_1m": os.getloadavg()[0],
        "when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def write_report(report: dict[str, Any], out: Path | None) -> None:
    """Write the JSON report to ``out`` (and always to stdout)."""
    text = json.dumps(report, indent=2, sort_keys=False)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text + "\n")
    sys.stdout.write(text + "\n")
