"""Zenoh wiring of the live service (uses :mod:`fogpilot.core` like every service).

Heartbeat policy: a GestureCommand (change or heartbeat, >= 3 Hz) is only ever
published in answer to a processed frame, never from a timer. When the camera dies or
its frames stop arriving, the commands stop too (within one heartbeat period, 0.2 s),
so the stabilizer sees the gesture stream go stale and holds, then lands if it does not
come back (~2 s). Repeating the last command without frames would hide a dead camera.
The service's own liveliness (``service.heartbeat()``) is separate and keeps going.
"""

from __future__ import annotations

import time

from fogpilot.core.runtime import Service
from fogpilot.schemas import Detection, Frame, GestureCommand
from fogpilot.services.gesture.service import GestureLogic

TAKE_TIMEOUT_S = 0.5  # wake up this often to notice the stop event


def serve(service: Service, logic: GestureLogic) -> None:
    """Newest-wins frame intake -> detection, command and preview publishers."""
    keys, stats = service.keys, service.bus.stats
    frames = service.bus.latest(keys.frame(logic.cam), Frame)
    pub_det = service.bus.publisher(keys.detection(logic.cam), Detection)
    pub_cmd = service.bus.publisher(keys.gesture(logic.uav), GestureCommand)
    pub_prev = service.bus.publisher(keys.preview(logic.cam), Frame) if logic.preview else None
    service.ready()
    while not service.stop.is_set():
        frame = frames.take(TAKE_TIMEOUT_S)
        service.heartbeat()
        if frame is None:
            continue
        started = time.perf_counter()
        before = sum(logic.rejected.values())
        out = logic.handle(frame, time.time_ns())
        if out is None:
            stats.rejected("frame", sum(logic.rejected.values()) - before)
            continue
        detection, command = _stamped_at(out.detection, out.command, time.time_ns())
        pub_det.put(detection)
        if command is not None:
            pub_cmd.put(command)
        if out.preview is not None and pub_prev is not None:
            pub_prev.put(out.preview)
        stats.latency("detect", (time.perf_counter() - started) * 1e3)
        stats.latency("capture_to_detection", detection.latency_ms)


def _stamped_at(
    detection: Detection, command: GestureCommand | None, done_ns: int
) -> tuple[Detection, GestureCommand | None]:
    """Stamp what goes out with the time it goes out, so that capture -> detection
    includes the decoding and the detector (the logic is stamped with its input time)."""
    latency_ms = min(1e6, max(0.0, (done_ns - detection.frame_stamp_ns) / 1e6))
    detection = detection.model_copy(update={"stamp_ns": done_ns, "latency_ms": latency_ms})
    if command is not None:
        command = command.model_copy(update={"stamp_ns": done_ns})
    return detection, command
