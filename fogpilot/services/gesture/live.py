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
        pub_det.put(out.detection)
        if out.command is not None:
            pub_cmd.put(out.command)
        if out.preview is not None and pub_prev is not None:
            pub_prev.put(out.preview)
        stats.latency("detect", (time.perf_counter() - started) * 1e3)
        stats.latency("capture_to_detection", out.detection.latency_ms)
