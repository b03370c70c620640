"""Per-hop latencies of the live pipeline, observed from outside as another subscriber.

capture -> detection   Detection.stamp_ns - Detection.frame_stamp_ns (gesture service)
detection -> command   GestureCommand.stamp_ns - stamp of the Detection of its frame
command -> setpoint    first Setpoint carrying a stroke command's origin_stamp_ns - its stamp
setpoint on the bus    arrival here - Setpoint.stamp_ns (the router hop the radio also pays)
setpoint -> CRTP       the radio's own ``setpoint_to_crtp`` series (ServiceStats)
capture -> setpoint    per stroke: the first Setpoint reflecting it - its frame's capture

All stamps are ``time.time_ns()`` of processes on this one machine.
"""

from __future__ import annotations

import threading
import time
from collections import Counter, defaultdict

import msgpack
import zenoh

from fogpilot.core.bus import Bus
from fogpilot.schemas import Detection, GestureCommand, ServiceStats


class HopProbe:
    """Collects hop latencies (ms) and stream counts while ``recording`` is set."""

    def __init__(self, bus: Bus) -> None:
        self._lock = threading.Lock()
        self.recording = threading.Event()
        self.hops: dict[str, list[float]] = defaultdict(list)
        self.lag_trend: list[tuple[float, float]] = []  # (arrival s, capture->detection ms)
        self.counts: Counter[str] = Counter()
        # arrival here - origin stamp (ms) of telemetry and setpoints, in arrival order
        self.age_trend: dict[str, list[float]] = defaultdict(list)
        self.stats: dict[str, ServiceStats] = {}
        self._detections: dict[tuple[str, int], int] = {}
        self._commands: dict[tuple[str, int], int] = {}
        self._first_setpoint: dict[tuple[str, int], int] = {}
        self._gesture_seq: dict[str, int] = {}
        bus.subscribe("fogpilot/cam/*/detection", Detection, self._on_detection)
        bus.subscribe("fogpilot/uav/*/gesture", GestureCommand, self._on_gesture)
        # The two busiest streams (1,200 messages/s at 8 drones) are read raw: this probe
        # shares the CPU with what it measures, and needs only three fields of them.
        bus.session.declare_subscriber("fogpilot/uav/*/setpoint", self._on_raw_setpoint)
        bus.session.declare_subscriber("fogpilot/uav/*/telemetry", self._on_raw_telemetry)
        bus.subscribe("fogpilot/stats/**", ServiceStats, self._on_stats)
        bus.session.declare_subscriber("fogpilot/cam/*/frame", self._on_frame)

    def _on_frame(self, _sample: object) -> None:
        if self.recording.is_set():
            with self._lock:
                self.counts["frame"] += 1

    def _on_detection(self, d: Detection) -> None:
        with self._lock:
            self._detections[(d.cam, d.frame_stamp_ns)] = d.stamp_ns
            if len(self._detections) > 5000:
                self._detections.pop(next(iter(self._detections)))
            if self.recording.is_set() and d.frame_stamp_ns:
                lag = (d.stamp_ns - d.frame_stamp_ns) / 1e6
                self.hops["capture_to_detection"].append(lag)
                self.lag_trend.append((time.monotonic(), lag))
                self.counts["detection"] += 1

    def _on_gesture(self, g: GestureCommand) -> None:
        with self._lock:
            self.counts["gesture"] += self.recording.is_set()
            last = self._gesture_seq.get(g.uav)
            if self.recording.is_set() and last is not None and g.seq > last + 1:
                self.counts["gesture_seq_gap"] += g.seq - last - 1
            self._gesture_seq[g.uav] = g.seq
            if g.heartbeat or not g.origin_stamp_ns:
                return
            # Only strokes move a target; `none` (a stroke ended) changes no setpoint, so the
            # stabilizer has nothing to send before its next tick.
            if g.gesture != "none":
                self._pair(command=(g.uav, g.origin_stamp_ns, g.stamp_ns))
            detected = self._detections.get((g.cam, g.origin_stamp_ns))
            if self.recording.is_set() and detected is not None:
                self.hops["detection_to_command"].append((g.stamp_ns - detected) / 1e6)

    def _on_raw_setpoint(self, sample: zenoh.Sample) -> None:
        arrival = time.time_ns()
        if not self.recording.is_set():
            return
        fields = _fields(sample)
        if fields is None:
            return
        uav, stamp, origin = (
            fields.get("uav"),
            fields.get("stamp_ns"),
            fields.get("origin_stamp_ns"),
        )
        if not isinstance(uav, str) or not isinstance(stamp, int):
            return
        with self._lock:
            self.counts["setpoint"] += 1
            self.hops["setpoint_bus"].append((arrival - stamp) / 1e6)
            self.age_trend["setpoint"].append((arrival - stamp) / 1e6)
            if isinstance(origin, int) and origin:
                self._pair(setpoint=(uav, origin, stamp))

    def _pair(
        self,
        *,
        command: tuple[str, int, int] | None = None,
        setpoint: tuple[str, int, int] | None = None,
    ) -> None:
        """Match a stroke command with the first setpoint carrying its origin stamp, in
        whichever order the two subscriptions deliver them (caller holds the lock)."""
        if command is not None:
            uav, origin, stamp = command
            first = self._first_setpoint.pop((uav, origin), None)
            if first is None:
                self._commands[(uav, origin)] = stamp
            elif self.recording.is_set():
                self.hops["command_to_setpoint"].append((first - stamp) / 1e6)
                self.hops["capture_to_setpoint"].append((first - origin) / 1e6)
        if setpoint is not None:
            uav, origin, stamp = setpoint
            commanded = self._commands.pop((uav, origin), None)
            if commanded is not None:
                self.hops["command_to_setpoint"].append((stamp - commanded) / 1e6)
                self.hops["capture_to_setpoint"].append((stamp - origin) / 1e6)
            elif (uav, origin) not in self._first_setpoint:
                self._first_setpoint[(uav, origin)] = stamp
                if len(self._first_setpoint) > 1000:
                    self._first_setpoint.pop(next(iter(self._first_setpoint)))

    def _on_raw_telemetry(self, sample: zenoh.Sample) -> None:
        if not self.recording.is_set():
            return
        arrival = time.time_ns()
        fields = _fields(sample)
        stamp = fields.get("stamp_ns") if fields else None
        if isinstance(stamp, int):
            with self._lock:
                self.counts["telemetry"] += 1
                self.age_trend["telemetry"].append((arrival - stamp) / 1e6)

    def snapshot_stats(self) -> dict[str, ServiceStats]:
        """The latest ServiceStats of every instance (a copy)."""
        with self._lock:
            return dict(self.stats)

    def _on_stats(self, s: ServiceStats) -> None:
        with self._lock:
            self.stats[f"{s.service}/{s.instance}"] = s


def _fields(sample: zenoh.Sample) -> dict[str, object] | None:
    """The msgpack map of a sample (the wire format of every message), None if not one."""
    try:
        fields = msgpack.unpackb(sample.payload.to_bytes())
    except (ValueError, msgpack.ExtraData, msgpack.FormatError, msgpack.StackError):
        return None
    return fields if isinstance(fields, dict) else None
