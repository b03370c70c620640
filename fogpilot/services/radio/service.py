"""The radio service proper: bus subscriptions, the link supervisor and LinkStatus.

Threads: the service body supervises the link (connect, watch, reconnect with backoff,
LinkStatus); the sender thread streams setpoints; the param thread applies parameters;
cflib's own threads deliver log samples, which are merged and published right there.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from fogpilot.core.runtime import Service
from fogpilot.schemas import Control, LinkStatus, ParamResult, ParamUpdate, Setpoint, Telemetry
from fogpilot.services.radio.commands import Stop
from fogpilot.services.radio.envelope import Envelope
from fogpilot.services.radio.failsafe import Failsafe, FailsafeConfig
from fogpilot.services.radio.link import CflibLink, LinkError
from fogpilot.services.radio.params import ParamPolicy, ParamTarget, ParamWorker
from fogpilot.services.radio.sender import SenderLoop, SetpointSender
from fogpilot.services.radio.telemetry import TelemetryMerger, TelemetryPlanError, plan_telemetry

STATUS_PERIOD_S = 1.0
# Connection attempts in flight at once in one process (a radio serving several drones):
# eight cflib handshakes at once starve each other of the GIL past the answer timeout, and
# every abandoned attempt makes the drone see a new client. One at a time is ~0.1 s each
# with a cached TOC.
_CONNECTS = threading.BoundedSemaphore(2)
WATCH_PERIOD_S = 0.05  # how often the supervisor looks at the link and the failsafe


@dataclass(frozen=True)
class RadioConfig:
    """Everything the radio needs besides the bus. Times in s, rates in Hz."""

    uri: str
    uav: str
    toc_cache: Path | None
    connect_timeout_s: float = 10.0  # whole connect incl. an uncached TOC download
    answer_timeout_s: float = 1.0  # the drone must answer at all within this
    link_timeout_s: float = 0.5  # no packet from the drone for this long -> lost
    # A silent link is kept (setpoints still go out) this long before a full reconnect:
    # a reconnect costs ~0.5 s and the firmware stops the motors after 2 s without a
    # setpoint, so a short radio fade must not turn into a dropped drone.
    reconnect_after_s: float = 3.0
    backoff_min_s: float = 0.2
    backoff_max_s: float = 5.0
    log_period_ms: int = 10
    slow_log_period_ms: int = 100  # the dense layout's slow block
    telemetry_layout: str = "dense"  # dense | float (see services/radio/telemetry.py)
    setpoint_rate_hz: float = 100.0
    envelope: Envelope = field(default_factory=Envelope)
    failsafe: FailsafeConfig = field(default_factory=FailsafeConfig)
    params: ParamPolicy = field(default_factory=ParamPolicy)


class Radio:
    """One drone's bridge between the bus and cflib."""

    def __init__(self, service: Service, config: RadioConfig) -> None:
        self.service = service
        self.config = config
        self.stats = service.bus.stats
        keys, uav = service.keys, config.uav
        bus = service.bus
        self.sender = SenderLoop(
            SetpointSender(
                config.envelope, Failsafe(config.failsafe), 1.0 / config.setpoint_rate_hz
            ),
            self.stats,
            log=service.log,
        )
        self._telemetry = bus.publisher(keys.telemetry(uav), Telemetry)
        self._status = bus.publisher(keys.link(uav), LinkStatus)
        self._results = bus.publisher(keys.param_result(uav), ParamResult)
        self._link: CflibLink | None = None
        self._merger: TelemetryMerger | None = None
        self._merge_lock = threading.Lock()
        self._telemetry_times: deque[float] = deque(maxlen=512)
        self._status_seq = 0
        self._last_status: tuple[object, ...] | None = None
        self._last_status_at = float("-inf")
        self.params = ParamWorker(
            config.params, self._param_target, self._results.put, self._reject_param
        )
        bus.subscribe(keys.setpoint(uav), Setpoint, self._on_setpoint)
        bus.subscribe(keys.control(uav), Control, self._on_control)
        bus.subscribe(keys.param(uav), ParamUpdate, self.params.submit)

    # --- bus handlers (Zenoh threads) ---------------------------------------------------

    def _on_setpoint(self, setpoint: Setpoint) -> None:
        receipt = time.monotonic()
        outcome = self.sender.offer(setpoint, receipt)
        if not outcome.accepted:
            self.stats.rejected("setpoint_refused")
        elif outcome.clamped:
            self.stats.rejected("setpoint_clamped")

    def _on_control(self, control: Control) -> None:
        self.service.log.info("control %s from %s", control.action, control.source or "?")
        self.sender.control(control.action)

    def _reject_param(self, reason: str) -> None:
        self.stats.rejected("param_refused")
        self.service.log.warning("parameter refused: %s", reason)

    def _param_target(self) -> ParamTarget | None:
        return self._link

    # --- telemetry (cflib thread) ----------------------------------------------------------

    def _on_sample(self, block: int, drone_ms: int, values: dict[str, float]) -> None:
        stamp_ns = time.time_ns()
        with self._merge_lock:
            merger = self._merger
            messages = merger.add(block, drone_ms, values, stamp_ns) if merger else []
        for message in messages:
            self._telemetry.put(message)
            self._telemetry_times.append(time.monotonic())
            self.sender.height(message.z)

    # --- link supervision (service thread) -----------------------------------------------

    def run(self) -> None:
        """Connect, stream, reconnect after any loss, until the service stops."""
        stop = self.service.stop
        sender_thread = threading.Thread(
            target=self.sender.run, args=(stop,), name="sender", daemon=True
        )
        sender_thread.start()
        self.params.start()
        self.service.ready()
        backoff = self.config.backoff_min_s
        try:
            while not stop.is_set():
                if self._session():
                    backoff = self.config.backoff_min_s
                    continue
                self._publish_status("connecting", self._reason, force=True)
                if stop.wait(backoff):
                    break
                backoff = min(backoff * 2, self.config.backoff_max_s)
        finally:
            stop.set()
            sender_thread.join(2.0)
            self._shutdown()

    _reason = ""

    def _session(self) -> bool:
        """One connection from attempt to loss; True if it got connected."""
        cfg, stop = self.config, self.service.stop
        self._publish_status("connecting", self._reason, force=True)
        link = CflibLink(cfg.uri, cfg.toc_cache)
        try:
            with _CONNECTS:
                link.connect(cfg.connect_timeout_s, stop, cfg.answer_timeout_s)
                self._start_telemetry(link)
        except (LinkError, TelemetryPlanError, KeyError, AttributeError) as exc:
            self._reason = f"connect: {exc}"
            self.service.log.warning("%s: %s", cfg.uri, self._reason)
            threading.Thread(target=link.abandon, name="abandon-link", daemon=True).start()
            return False
        self._link = link
        self.sender.attach(link)
        self.service.log.info("connected to %s", cfg.uri)
        self._reason = ""
        self._watch(link)
        if not stop.is_set():
            self.sender.detach()
            self._link = None
            self.service.log.warning("link to %s lost: %s", cfg.uri, self._reason)
            self._publish_status("lost", self._reason, force=True)
            # Close on a throw-away thread, as for a failed connect: when the drone's port
            # refuses packets (sim restarted, ICMP unreachable), cflib can deadlock inside
            # close_link (a send error on one thread joins the ping thread, which waits for
            # the send lock), and the supervisor would never reconnect nor obey SIGTERM.
            threading.Thread(target=link.abandon, name="abandon-link", daemon=True).start()
        return True

    def _start_telemetry(self, link: CflibLink) -> None:
        cfg = self.config
        plan = plan_telemetry(link.log_toc(), cfg.telemetry_layout)
        with self._merge_lock:
            self._merger = TelemetryMerger(cfg.uav, len(plan.fast), len(plan.slow))
        link.start_logging(
            plan.fast, cfg.log_period_ms, self._on_sample, plan.slow, cfg.slow_log_period_ms
        )
        self.service.log.info(
            "telemetry (%s): %d log blocks every %d ms, %d every %d ms, %d variables",
            cfg.telemetry_layout,
            len(plan.fast),
            cfg.log_period_ms,
            len(plan.slow),
            cfg.slow_log_period_ms,
            sum(len(b) for b in plan.fast + plan.slow),
        )

    def _watch(self, link: CflibLink) -> None:
        """Return when the link is gone (reason in ``self._reason``) or the service stops.

        Silence longer than ``link_timeout_s`` is reported as ``lost`` while the link
        stays attached, so setpoints keep flowing if only the downlink fades; silence
        beyond ``reconnect_after_s`` or a cflib link error ends the session.
        """
        stop = self.service.stop
        while not stop.wait(WATCH_PERIOD_S):
            self.service.heartbeat()
            silent = link.silent_for(time.monotonic())
            if link.lost:
                self._reason = link.reason or "link error"
                return
            if silent > self.config.reconnect_after_s:
                self._reason = f"no packet from the drone for {silent * 1e3:.0f} ms"
                return
            if silent > self.config.link_timeout_s:
                quiet = f"no packet from the drone for > {self.config.link_timeout_s:.1f} s"
                self._publish_status("lost", quiet)
            else:
                self._publish_status("connected", "", quality=self._quality(link))

    def _quality(self, link: CflibLink) -> float:
        """cflib's radio link quality, else the share of expected telemetry that arrived."""
        if link.quality is not None:
            return link.quality
        now = time.monotonic()
        # A copy first: the cflib thread appends while we count.
        recent = sum(1 for t in tuple(self._telemetry_times) if now - t <= 1.0)
        expected = 1000.0 / self.config.log_period_ms
        return min(100.0, 100.0 * recent / expected)

    def _publish_status(
        self, state: str, reason: str, *, quality: float | None = None, force: bool = False
    ) -> None:
        """LinkStatus on change (state, reason, failsafe) and at least every second."""
        failsafe, age, fs_reason = self.sender.snapshot()
        key = (state, reason, failsafe)
        now = time.monotonic()
        if not force and key == self._last_status and now - self._last_status_at < STATUS_PERIOD_S:
            return
        self._last_status, self._last_status_at = key, now
        self._status_seq += 1
        text = reason or (fs_reason if failsafe != "none" else "")
        self._status.put(
            LinkStatus.model_validate(
                {
                    "uav": self.config.uav,
                    "seq": self._status_seq,
                    "stamp_ns": time.time_ns(),
                    "state": state,
                    "uri": self.config.uri[:200],
                    "reason": text[:200],
                    "quality": quality,
                    "failsafe": failsafe,
                    "setpoint_age_ms": None if age is None else age * 1e3,
                }
            )
        )

    def _shutdown(self) -> None:
        """SIGTERM path: stop setpoint, notify stop, close the link, LinkStatus closed."""
        link, self._link = self._link, None
        self.sender.detach()
        if link is not None:
            try:
                link.send(Stop())
                link.notify_stop()
            except Exception:  # the link may already be gone; closing still matters
                self.service.log.warning("final stop setpoint failed", exc_info=True)
            link.close()
            self.service.log.info("sent stop setpoint and closed %s", self.config.uri)
        self.params.close()
        self._publish_status("closed", "service stopped", force=True)
