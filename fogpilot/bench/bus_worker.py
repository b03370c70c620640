"""Publisher and subscriber processes of ``fogpilot bench bus`` (not a user command).

python -m fogpilot.bench.bus_worker pub ENDPOINT CASE RATE SECONDS
python -m fogpilot.bench.bus_worker sub ENDPOINT CASE RESULT.json
"""

from __future__ import annotations

import json
import struct
import sys
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import zenoh

from fogpilot.bench.common import summarize_ms
from fogpilot.core.bus import Bus, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Frame, Keys, Setpoint, decode

KEY = "fogpilot/cam/bench/frame"
SMALL_KEY = "fogpilot/uav/bench/setpoint"
DONE_KEY = "fogpilot/bench/done"
RAW_SMALL_BYTES = 64


def _jpeg() -> bytes:
    rng = np.random.default_rng(1)
    image = cv2.GaussianBlur(rng.integers(0, 255, (480, 640, 3), dtype=np.uint8), (0, 0), 3)
    ok, buffer = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 85])
    assert ok
    return bytes(buffer.tobytes())


def _key(case: str) -> str:
    return KEY if case.startswith("frame") else SMALL_KEY


def publish(endpoint: str, case: str, rate: float, seconds: float) -> None:
    session = _session(endpoint)
    bus = Bus(session, Keys(), StatsRecorder("bench", "pub"))
    jpeg = _jpeg()
    typed_frame = bus.publisher(KEY, Frame)
    typed_small = bus.publisher(SMALL_KEY, Setpoint)
    raw = session.declare_publisher(_key(case), congestion_control=zenoh.CongestionControl.DROP)
    while not raw.matching_status:
        time.sleep(0.01)
    period = 1.0 / rate
    start = time.monotonic()
    for seq in range(int(rate * seconds)):
        delay = start + seq * period - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        now = time.time_ns()
        if case == "frame":
            typed_frame.put(
                Frame(
                    cam="bench",
                    seq=seq,
                    stamp_ns=now,
                    width=640,
                    height=480,
                    encoding="jpeg",
                    data=jpeg,
                )
            )
        elif case == "small":
            typed_small.put(
                Setpoint(
                    uav="bench",
                    seq=seq,
                    stamp_ns=now,
                    roll=1.0,
                    pitch=2.0,
                    yawrate=3.0,
                    thrust=40000,
                )
            )
        elif case == "frame_raw":
            raw.put(struct.pack("<q", now) + jpeg)
        else:
            raw.put(struct.pack("<q", now) + bytes(RAW_SMALL_BYTES - 8))
    time.sleep(0.2)
    session.put(DONE_KEY, b"done")
    session.close()


def subscribe(endpoint: str, case: str, result_path: Path) -> None:
    session = _session(endpoint)
    latencies: list[float] = []
    sizes: list[int] = []
    done = threading.Event()

    def on_sample(sample: zenoh.Sample) -> None:
        payload = sample.payload.to_bytes()
        if case == "frame":
            stamp = decode(payload, Frame).stamp_ns
        elif case == "small":
            stamp = decode(payload, Setpoint).stamp_ns
        else:
            stamp = struct.unpack_from("<q", payload)[0]
        # Stamped after decode in every case: a subscriber cannot use a message before.
        latencies.append((time.time_ns() - stamp) / 1e6)
        sizes.append(len(payload))

    session.declare_subscriber(_key(case), on_sample)
    session.declare_subscriber(DONE_KEY, lambda _s: done.set())
    sys.stderr.write("subscribed\n")
    sys.stderr.flush()
    done.wait(600)
    session.close()
    summary = {**summarize_ms(latencies[5:]), "payload_bytes": max(sizes, default=0)}
    result_path.write_text(json.dumps(summary))


def _session(endpoint: str) -> zenoh.Session:
    session = open_session(BusOptions(connect=(endpoint,)), threading.Event())
    assert session is not None
    return session


if __name__ == "__main__":
    role, endpoint, case, *rest = sys.argv[1:]
    if role == "pub":
        publish(endpoint, case, float(rest[0]), float(rest[1]))
    else:
        subscribe(endpoint, case, Path(rest[0]))
