"""Process lifecycle shared by every service: logging, signals, session, liveliness, stats.

A service is ``body(service)``: it declares its subscriptions and publishers, calls
``service.ready()`` (which declares its liveliness token, the readiness signal that test
harnesses and ``fogpilot up`` wait for) and loops until ``service.stop`` is set. SIGTERM
and SIGINT set that event; the body leaves through its ``finally:`` and the process
exits 0.
"""

from __future__ import annotations

import gc
import logging
import os
import signal
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import zenoh

from fogpilot.core.bus import Bus, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.logs import setup_logging
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Keys, ServiceStats

STATS_PERIOD_S = 1.0


def install_stop_signals() -> threading.Event:
    """SIGTERM (systemd) and SIGINT (Ctrl-C) set the returned event instead of killing us."""
    stop = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        logging.getLogger("fogpilot").info("%s received, stopping", signal.Signals(signum).name)
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    return stop


def sd_notify(state: str) -> None:
    """Tell systemd about readiness or liveness; a no-op when not started by systemd."""
    address = os.environ.get("NOTIFY_SOCKET")
    if not address:
        return
    if address.startswith("@"):
        address = "\0" + address[1:]
    try:
        with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as sock:
            sock.sendto(state.encode(), address)
    except OSError:
        logging.getLogger("fogpilot").debug("sd_notify(%s) failed", state, exc_info=True)


@dataclass
class Service:
    """What a service body gets: its bus, ids, stop event and logger."""

    name: str
    instance: str
    bus: Bus
    stop: threading.Event
    log: logging.Logger
    _token: zenoh.LivelinessToken | None = field(default=None, repr=False)

    @property
    def keys(self) -> Keys:
        return self.bus.keys

    def ready(self) -> None:
        """Declare the liveliness token: everything the service offers is in place."""
        if self._token is None:
            # Everything set up so far (modules, models, buffers) lives for the whole run:
            # moved out of the collector's reach, a full collection in the hot path scans
            # only what the loop allocates (it scanned every import: ms-long pauses).
            gc.collect()
            gc.freeze()
            key = self.keys.alive(self.name, self.instance)
            self._token = self.bus.session.liveliness().declare_token(key)
            self.log.info("ready as %s", key)
            sd_notify("READY=1")

    def heartbeat(self) -> None:
        """Call from the main loop: feeds the systemd watchdog."""
        sd_notify("WATCHDOG=1")

    def close(self) -> None:
        if self._token is not None:
            self._token.undeclare()
            self._token = None


def _publish_stats(service: Service) -> None:
    publisher = service.bus.publisher(
        service.keys.stats(service.name, service.instance), ServiceStats
    )
    while not service.stop.wait(STATS_PERIOD_S):
        try:
            publisher.put(service.bus.stats.snapshot())
        except zenoh.ZError:
            service.log.debug("stats publish failed", exc_info=True)


def run_service(
    name: str,
    opts: BusOptions,
    body: Callable[[Service], None],
    *,
    instance: str,
    retry: bool = True,
) -> int:
    """Run ``body`` as service ``name``; returns the process exit code."""
    setup_logging(opts.log_level, f"{name}[{instance}]")
    zenoh.init_log_from_env_or("error")
    log = logging.getLogger(f"fogpilot.{name}")
    stop = install_stop_signals()
    try:
        session = open_session(opts, stop, retry=retry)
    except (zenoh.ZError, OSError, ValueError) as exc:
        # OSError/ValueError: an unreadable or malformed --config or --auth-file.
        log.error("cannot open the zenoh session: %s", exc)
        return 1
    if session is None:
        log.info("stopped before the router answered")
        return 0
    stats = StatsRecorder(name, instance)
    bus = Bus(session, Keys(opts.prefix), stats)
    service = Service(name, instance, bus, stop, log)
    stats_thread = threading.Thread(
        target=_publish_stats, args=(service,), daemon=True, name="stats"
    )
    stats_thread.start()
    code = 0
    try:
        body(service)
    except Exception:
        log.exception("%s failed", name)
        code = 1
    finally:
        stop.set()
        stats_thread.join(timeout=STATS_PERIOD_S + 0.5)
        service.close()
        bus.close()
        session.close()
        log.info("stopped (exit %d)", code)
    return code
