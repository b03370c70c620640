"""CPU time and resident memory of processes from /proc (Linux), by PID."""

from __future__ import annotations

import os
from dataclasses import dataclass

_TICKS = os.sysconf("SC_CLK_TCK")


@dataclass(frozen=True)
class ProcSample:
    cpu_s: float  # user + system CPU time since the process started, s
    rss_mb: float  # resident set size now, MiB


def sample(pid: int) -> ProcSample | None:
    """One reading, or None when the process is gone."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
        with open(f"/proc/{pid}/status", encoding="ascii") as status:
            rss_kb = next(int(line.split()[1]) for line in status if line.startswith("VmRSS:"))
    except (OSError, StopIteration, IndexError, ValueError):
        return None
    utime, stime = int(fields[11]), int(fields[12])
    return ProcSample(cpu_s=(utime + stime) / _TICKS, rss_mb=rss_kb / 1024)


def usage(
    before: dict[str, ProcSample | None], after: dict[str, ProcSample | None], elapsed_s: float
) -> dict[str, dict[str, float]]:
    """CPU % of one core over the window and RSS at both ends, per process name."""
    out: dict[str, dict[str, float]] = {}
    for name, start in before.items():
        end = after.get(name)
        if start is None or end is None:
            continue
        out[name] = {
            "cpu_percent": round(100.0 * (end.cpu_s - start.cpu_s) / elapsed_s, 1),
            "rss_mb_start": round(start.rss_mb, 1),
            "rss_mb_end": round(end.rss_mb, 1),
        }
    return out
