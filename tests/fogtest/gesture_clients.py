"""Test-side clients of the gesture service: typed collectors and raw frame payloads."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Generic, TypeVar

import cv2
import msgpack
import numpy as np
import zenoh

from fogpilot.schemas import decode
from fogpilot.schemas.messages import Message

M = TypeVar("M", bound=Message)


@dataclass
class Collector(Generic[M]):
    """Decodes every sample on a key into ``items`` with its local arrival time (ns)."""

    schema: type[M]
    items: list[tuple[int, M]] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)
    changed: threading.Condition = field(init=False)

    def __post_init__(self) -> None:
        self.changed = threading.Condition(self.lock)

    def __call__(self, sample: zenoh.Sample) -> None:
        message = decode(sample.payload.to_bytes(), self.schema)
        with self.changed:
            self.items.append((time.time_ns(), message))
            self.changed.notify_all()

    def messages(self) -> list[M]:
        with self.lock:
            return [m for _, m in self.items]

    def wait_until(self, predicate: Callable[[list[M]], bool], timeout: float) -> bool:
        """Wait (on the condition, no polling sleeps) until ``predicate(messages)`` holds."""
        deadline = time.monotonic() + timeout
        with self.changed:
            while not predicate([m for _, m in self.items]):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self.changed.wait(remaining)
            return True


def frame_payload(
    seq: int,
    width: int,
    height: int,
    encoding: str,
    data: bytes,
    cam: str = "cam0",
    stamp_ns: int | None = None,
) -> bytes:
    """A Frame as raw msgpack, so a test can send what the schema would refuse to build."""
    return bytes(
        msgpack.packb(
            {
                "v": 1,
                "seq": seq,
                "stamp_ns": time.time_ns() if stamp_ns is None else stamp_ns,
                "cam": cam,
                "width": width,
                "height": height,
                "encoding": encoding,
                "data": data,
            }
        )
    )


def jpeg(width: int, height: int, seed: int = 0) -> bytes:
    """A valid JPEG of a grey image with a blue disc (px)."""
    img = np.full((height, width, 3), 120, np.uint8)
    rng = np.random.default_rng(seed)
    centre = (int(rng.uniform(0.2, 0.8) * width), int(rng.uniform(0.2, 0.8) * height))
    cv2.circle(img, centre, max(4, width // 16), (200, 60, 20), -1)
    ok, buf = cv2.imencode(".jpg", img)
    assert ok
    return bytes(buf.tobytes())
