"""Logging configured once per process, and a rate-limited logger for hot paths."""

from __future__ import annotations

import logging
import sys
import threading
import time

LOG_FORMAT = "%(asctime)s.%(msecs)03d %(levelname)-7s %(name)s: %(message)s"


def setup_logging(level: str = "INFO", service: str = "fogpilot") -> None:
    """Send every logger to stderr with one format; call once, from a process entry point."""
    root = logging.getLogger()
    for handler in list(root.handlers):
        root.removeHandler(handler)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(
        logging.Formatter(
            f"%(asctime)s.%(msecs)03d %(levelname)-7s {service} %(name)s: %(message)s", "%H:%M:%S"
        )
    )
    root.addHandler(handler)
    root.setLevel(level.upper())
    logging.captureWarnings(True)


class RateLimitedLog:
    """Log the first occurrence of each kind, then at most once per ``interval_s``.

    A flood of bad packets must not turn into a flood of log lines; the suppressed count is
    reported with the next line of the same kind.
    """

    def __init__(self, logger: logging.Logger, interval_s: float = 5.0) -> None:
        self._logger = logger
        self._interval_s = interval_s
        self._last: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}
        self._lock = threading.Lock()

    def warning(self, kind: str, msg: str, *args: object, exc_info: bool = False) -> None:
        now = time.monotonic()
        with self._lock:
            last = self._last.get(kind)
            if last is not None and now - last < self._interval_s:
                self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
                return
            self._last[kind] = now
            skipped = self._suppressed.pop(kind, 0)
        suffix = f" ({skipped} more since last report)" if skipped else ""
        self._logger.warning(msg + suffix, *args, exc_info=exc_info)
