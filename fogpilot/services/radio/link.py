"""Typed adapter around cflib's untyped ``Crazyflie``: connect with a deadline, log, command.

cflib's UDP driver has no timeouts and never reports a dead peer, and its radio driver
reports loss only after many failed packets. So this adapter owns its deadlines: connect
either reaches cflib's ``connected`` callback in time or is abandoned
(``CflibLink.abandon`` on a throw-away thread closes the attempt once cflib's
``open_link`` has returned), and ``CflibLink.silent_for`` lets the caller declare a link
lost when the drone goes quiet.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig

from fogpilot.services.radio.commands import Attitude, Command, Hover, Stop
from fogpilot.services.radio.telemetry import LogVar

log = logging.getLogger("fogpilot.radio.link")

SampleHandler = Callable[[int, int, dict[str, float]], None]  # block, drone ms, values
_drivers_ready = threading.Lock()
_drivers_done = False


class LinkError(RuntimeError):
    """A connection attempt failed or a live link broke."""


def init_drivers() -> None:
    """cflib's driver registry, once per process (calling it twice duplicates drivers)."""
    global _drivers_done
    with _drivers_ready:
        if not _drivers_done:
            cflib.crtp.init_drivers()
            _drivers_done = True


class CflibLink:
    """One connection to one Crazyflie URI. Not reusable: make a new one to reconnect."""

    def __init__(self, uri: str, cache_dir: Path | None) -> None:
        init_drivers()
        self.uri = uri
        cache = str(cache_dir) if cache_dir is not None else None
        self._cf: Any = Crazyflie(ro_cache=None, rw_cache=cache)
        self._connected = threading.Event()
        self._answered = threading.Event()
        self._fully_connected = threading.Event()
        self._lost = threading.Event()
        self.reason = ""
        self.quality: float | None = None  # %, radio links only
        self.last_rx = time.monotonic()
        self._blocks: list[Any] = []
        self._opener: threading.Thread | None = None
        cf = self._cf
        cf.connected.add_callback(lambda _uri: self._connected.set())
        cf.link_established.add_callback(lambda _uri: self._answered.set())
        cf.fully_connected.add_callback(lambda _uri: self._fully_connected.set())
        cf.connection_failed.add_callback(self._on_failure)
        cf.connection_lost.add_callback(self._on_failure)
        cf.packet_received.add_callback(self._on_packet)
        cf.link_statistics.link_quality_updated.add_callback(self._on_quality)

    def _on_failure(self, _uri: str, message: str) -> None:
        self.reason = (message or "link error").splitlines()[0][:200]
        self._lost.set()

    def _on_packet(self, _packet: Any) -> None:
        self.last_rx = time.monotonic()

    def _on_quality(self, quality: float) -> None:
        self.quality = max(0.0, min(100.0, float(quality)))

    def connect(self, timeout_s: float, stop: threading.Event, answer_s: float = 1.0) -> None:
        """Open the link and download the TOCs (cached on disk) within ``timeout_s``.

        A drone that has not answered at all after ``answer_s`` is given up early: cflib
        never resends over UDP, so the attempt would only wait out the full timeout.
        """
        opener = threading.Thread(
            target=self._open, name="cflib-connect", daemon=True
        )  # the radio driver's open can block in USB calls
        self._opener = opener
        opener.start()
        started = time.monotonic()
        deadline = started + timeout_s
        while not self._connected.is_set():
            if self._lost.is_set():
                raise LinkError(self.reason or "connection failed")
            now = time.monotonic()
            if not self._answered.is_set() and now - started > answer_s:
                raise LinkError(f"no answer within {answer_s:.1f} s")
            remaining = deadline - now
            if remaining <= 0:
                raise LinkError(f"TOC download not done within {timeout_s:.1f} s")
            if stop.wait(min(remaining, 0.02)):
                raise LinkError("stopping")
        self.last_rx = time.monotonic()

    def _open(self) -> None:
        try:
            self._cf.open_link(self.uri)
        except Exception as exc:  # cflib raises bare Exception for a link already open
            self._on_failure(self.uri, f"open failed: {exc}")

    @property
    def lost(self) -> bool:
        return self._lost.is_set()

    def silent_for(self, now: float) -> float:
        """Seconds since the last packet from the drone."""
        return max(0.0, now - self.last_rx)

    def log_toc(self) -> dict[str, str]:
        """Every log variable of the connected drone: ``group.name`` -> type name."""
        toc = self._cf.log.toc.toc
        return {
            f"{group}.{name}": element.ctype
            for group, elements in toc.items()
            for name, element in elements.items()
        }

    def start_logging(
        self,
        blocks: list[list[LogVar]],
        period_ms: int,
        on_sample: SampleHandler,
        slow_blocks: list[list[LogVar]] | None = None,
        slow_period_ms: int = 100,
    ) -> None:
        """Create and start one log block per entry of ``blocks``, all at ``period_ms``, then
        the ``slow_blocks`` at ``slow_period_ms`` (numbered on after ``blocks``)."""
        plan = [(variables, period_ms) for variables in blocks]
        plan += [(variables, slow_period_ms) for variables in slow_blocks or []]
        for index, (variables, period) in enumerate(plan):
            config = LogConfig(name=f"fogpilot{index}", period_in_ms=period)
            for var in variables:
                config.add_variable(var.name, var.fetch_as)
            self._cf.log.add_config(config)

            def deliver(timestamp: int, data: dict[str, float], _conf: Any, i: int = index) -> None:
                on_sample(i, timestamp, data)

            config.data_received_cb.add_callback(deliver)
            config.error_cb.add_callback(self._on_block_error)
            config.start()
            self._blocks.append(config)

    def _on_block_error(self, config: Any, message: str) -> None:
        log.warning("log block %s failed: %s", getattr(config, "name", "?"), message)

    def send(self, command: Command) -> None:
        """Hand one commander packet to cflib (returns once the link has it)."""
        commander = self._cf.commander
        if isinstance(command, Attitude):
            commander.send_setpoint(command.roll, command.pitch, command.yawrate, command.thrust)
        elif isinstance(command, Hover):
            commander.send_hover_setpoint(command.vx, command.vy, command.yawrate, command.z)
        elif isinstance(command, Stop):
            commander.send_stop_setpoint()

    def notify_stop(self) -> None:
        self._cf.commander.send_notify_setpoint_stop()

    def set_param(self, name: str, value: float, timeout_s: float) -> float:
        """Write one parameter and return the value the drone echoed."""
        if not self._fully_connected.wait(timeout_s):
            raise LinkError("parameters not downloaded yet")
        group, _, short = name.partition(".")
        echoed: list[str] = []
        done = threading.Event()

        def on_update(_name: str, value_text: str) -> None:
            echoed.append(value_text)
            done.set()

        param = self._cf.param
        param.add_update_callback(group=group, name=short, cb=on_update)
        try:
            param.set_value(name, value)
            if not done.wait(timeout_s):
                raise LinkError(f"no echo for {name} within {timeout_s:.1f} s")
        finally:
            param.remove_update_callback(group=group, name=short, cb=on_update)
        return float(echoed[-1])

    def abandon(self, open_wait_s: float = 10.0) -> None:
        """Close a failed or lost link for good; blocking, so callers run it on a
        throw-away thread.

        Waits first for cflib's ``open_link`` to return: a close that comes while it is
        still setting the link up finds no link to close, and the attempt then comes up
        behind our back with its own socket, pinging the drone beside the next attempt's
        (a slow machine gave a drone two clients resetting each other every 100 ms, and
        no telemetry). An ``open_link`` stuck past ``open_wait_s`` (a USB call) is closed
        anyway."""
        if self._opener is not None:
            self._opener.join(open_wait_s)
        self.close()

    def close(self) -> None:
        """Close the link (cflib sends a last zero-thrust setpoint); safe to call twice."""
        try:
            self._cf.close_link()
        except Exception:  # closing a half-open cflib link can raise anything
            log.debug("close_link failed", exc_info=True)
