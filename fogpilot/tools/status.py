"""Live view of one flight for ``fogpilot up``: latest values, per-key rates, a summary."""

from __future__ import annotations

import threading
import time
from collections import Counter
from dataclasses import dataclass, field

import zenoh

from fogpilot.core.bus import Bus, topic_of
from fogpilot.schemas import GestureCommand, LinkStatus, StabilizerState, Telemetry

RATE_TOPICS = ("frame", "detection", "gesture", "setpoint", "telemetry")


@dataclass
class FlightSummary:
    """What the summary at the end of ``fogpilot up`` reports."""

    gestures: Counter[str] = field(default_factory=Counter)
    max_tilt_deg: float = 0.0
    max_z_m: float = 0.0
    link_losses: int = 0
    telemetry_count: int = 0


class StatusMonitor:
    """Subscribes to one drone and one camera and keeps what the status line shows."""

    def __init__(self, bus: Bus, uav: str, cam: str) -> None:
        self._lock = threading.Lock()
        self._counts: Counter[str] = Counter()
        self._window_start = time.monotonic()
        self.rates: dict[str, float] = {}
        self.telemetry: Telemetry | None = None
        self.state: StabilizerState | None = None
        self.link: LinkStatus | None = None
        self.gesture = "none"
        self.summary = FlightSummary()
        self.link_changed = threading.Event()
        keys = bus.keys
        bus.subscribe(keys.telemetry(uav), Telemetry, self._on_telemetry)
        bus.subscribe(keys.state(uav), StabilizerState, self._on_state)
        bus.subscribe(keys.link(uav), LinkStatus, self._on_link)
        bus.subscribe(keys.gesture(uav), GestureCommand, self._on_gesture)
        # Frames, detections and setpoints are only counted: no need to decode 30 JPEGs/s.
        for key in (keys.frame(cam), keys.detection(cam), keys.setpoint(uav)):
            bus.session.declare_subscriber(key, self._count)

    def _count(self, sample: zenoh.Sample) -> None:
        with self._lock:
            self._counts[topic_of(str(sample.key_expr))] += 1

    def _on_telemetry(self, message: Telemetry) -> None:
        with self._lock:
            self._counts["telemetry"] += 1
            self.telemetry = message
            self.summary.telemetry_count += 1
            tilt = max(abs(message.roll), abs(message.pitch))
            self.summary.max_tilt_deg = max(self.summary.max_tilt_deg, tilt)
            if message.z is not None:
                self.summary.max_z_m = max(self.summary.max_z_m, message.z)

    def _on_state(self, message: StabilizerState) -> None:
        with self._lock:
            self.state = message

    def _on_link(self, message: LinkStatus) -> None:
        with self._lock:
            was_connected = self.link is not None and self.link.state == "connected"
            if was_connected and message.state != "connected":
                self.summary.link_losses += 1
            self.link = message
        self.link_changed.set()

    def _on_gesture(self, message: GestureCommand) -> None:
        with self._lock:
            self._counts["gesture"] += 1
            if not message.heartbeat and message.gesture != "none":
                self.summary.gestures[message.gesture] += 1
            self.gesture = message.gesture

    def update_rates(self) -> None:
        now = time.monotonic()
        with self._lock:
            elapsed = max(now - self._window_start, 1e-3)
            self.rates = {t: self._counts[t] / elapsed for t in RATE_TOPICS}
            self._counts.clear()
            self._window_start = now

    def link_state(self) -> str:
        with self._lock:
            return self.link.state if self.link else "unknown"

    def line(self, elapsed_s: float) -> str:
        """One status line: gesture, attitude, altitude, heading, link, per-key rates."""
        with self._lock:
            tel, state, link = self.telemetry, self.state, self.link
            rates = dict(self.rates)
            gesture = self.gesture
        parts = [f"{elapsed_s:6.1f}s", f"gesture {gesture:<5}"]
        if tel is not None:
            parts.append(f"roll {tel.roll:+5.1f} pitch {tel.pitch:+5.1f}")
            parts.append(f"yaw {tel.yaw:+6.1f}" + _target(state.yaw_target if state else None))
            if tel.z is not None:
                parts.append(f"z {tel.z:4.2f}" + _target(state.z_target if state else None, 2))
        if state is not None:
            parts.append(state.flight)
        if link is not None:
            failsafe = f"/{link.failsafe}" if link.failsafe != "none" else ""
            parts.append(f"link {link.state}{failsafe}")
        short = {
            "frame": "frm",
            "detection": "det",
            "gesture": "gst",
            "setpoint": "sp",
            "telemetry": "tel",
        }
        parts.append(" ".join(f"{short[t]} {rates.get(t, 0.0):.0f}/s" for t in RATE_TOPICS))
        return " | ".join(parts)


def _target(value: float | None, digits: int = 1) -> str:
    return "" if value is None else f"->{value:.{digits}f}"
