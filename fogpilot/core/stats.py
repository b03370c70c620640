"""Counters and latency series of one process, summarised into ServiceStats at 1 Hz."""

from __future__ import annotations

import os
import resource
import threading
import time
from collections import deque

from fogpilot.schemas import LatencySummary, ServiceStats

_LATENCY_WINDOW = 2000  # samples kept per series for the percentiles


def percentile(sorted_values: list[float], fraction: float) -> float:
    """Nearest-rank percentile of an already sorted list (``fraction`` in 0..1)."""
    if not sorted_values:
        return 0.0
    rank = min(len(sorted_values) - 1, max(0, round(fraction * (len(sorted_values) - 1))))
    return sorted_values[rank]


def current_rss_mb() -> float:
    """Resident set size of this process now, in MiB (Linux /proc; falls back to peak)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            pages = int(statm.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


class StatsRecorder:
    """Thread-safe counters per topic plus latency series in ms."""

    def __init__(self, service: str, instance: str) -> None:
        self.service = service
        self.instance = instance
        self._lock = threading.Lock()
        self._received: dict[str, int] = {}
        self._rejected: dict[str, int] = {}
        self._dropped: dict[str, int] = {}
        self._published: dict[str, int] = {}
        self._latency: dict[str, deque[float]] = {}
        self._started = time.monotonic()
        self._cpu_mark = (time.monotonic(), time.process_time())
        self._seq = 0

    @staticmethod
    def _bump(table: dict[str, int], topic: str, n: int) -> None:
        table[topic] = table.get(topic, 0) + n

    def received(self, topic: str, n: int = 1) -> None:
        with self._lock:
            self._bump(self._received, topic, n)

    def rejected(self, topic: str, n: int = 1) -> None:
        with self._lock:
            self._bump(self._rejected, topic, n)

    def dropped(self, topic: str, n: int = 1) -> None:
        with self._lock:
            self._bump(self._dropped, topic, n)

    def published(self, topic: str, n: int = 1) -> None:
        with self._lock:
            self._bump(self._published, topic, n)

    def latency(self, name: str, ms: float) -> None:
        with self._lock:
            series = self._latency.get(name)
            if series is None:
                series = self._latency[name] = deque(maxlen=_LATENCY_WINDOW)
            series.append(ms)

    def count(self, kind: str, topic: str) -> int:
        """Current value of one counter (``kind`` is received/rejected/dropped/published)."""
        tables = {
            "received": self._received,
            "rejected": self._rejected,
            "dropped": self._dropped,
            "published": self._published,
        }
        with self._lock:
            return tables[kind].get(topic, 0)

    def _cpu_percent(self) -> float:
        wall, cpu = time.monotonic(), time.process_time()
        last_wall, last_cpu = self._cpu_mark
        self._cpu_mark = (wall, cpu)
        return max(0.0, 100.0 * (cpu - last_cpu) / max(wall - last_wall, 1e-6))

    def snapshot(self) -> ServiceStats:
        """A ServiceStats message of the counters so far and the recent latencies."""
        with self._lock:
            latency = {}
            for name, series in self._latency.items():
                values = sorted(series)
                latency[name] = LatencySummary(
                    count=len(values),
                    p50=percentile(values, 0.5),
                    p99=percentile(values, 0.99),
                    max=values[-1] if values else 0.0,
                )
            self._seq += 1
            return ServiceStats(
                service=self.service,
                instance=self.instance,
                seq=self._seq,
                stamp_ns=time.time_ns(),
                uptime_s=time.monotonic() - self._started,
                received=dict(self._received),
                rejected=dict(self._rejected),
                dropped=dict(self._dropped),
                published=dict(self._published),
                latency_ms=latency,
                rss_mb=current_rss_mb(),
                cpu_percent=self._cpu_percent(),
            )
