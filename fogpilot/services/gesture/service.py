"""Live gesture logic, independent of the transport: Frame in -> Detection, command, preview.

:class:`GestureLogic` takes a decoded, schema-valid ``Frame`` and the current time (ns)
and returns the messages to publish. Image-level checks live here (the schema cannot
see inside the bytes): a JPEG that does not decode, a decoded size that differs from the
header, or a size other than the stream's are rejected and counted by reason.

Commands come only out of :meth:`GestureLogic.handle`, i.e. only while frames arrive
(a rejected frame publishes nothing): no frames, no heartbeats (see :mod:`.live`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import cv2
import numpy as np

from fogpilot.schemas.messages import Detection, Frame, GestureCommand
from fogpilot.services.gesture.annotate import annotate
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.pipeline import GesturePipeline, Mode
from fogpilot.services.gesture.types import FrameResult, Image

PREVIEW_MAX_HZ = 10.0


class BadFrame(ValueError):
    """A frame whose image cannot be used; ``reason`` is a short counter name."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def frame_image(
    frame: Frame, expect: tuple[int, int] | None = None, reduce: int = 1
) -> tuple[Image, float]:
    """BGR image of ``frame`` and its scale (frame px per image px); raises
    :class:`BadFrame` for anything unusable.

    ``reduce=2`` decodes a JPEG at half size in the DCT domain (libjpeg's scaled IDCT:
    about 0.5 ms instead of 1.0 ms for a full decode plus 0.1-0.7 ms of resizing). The
    reduced image of a ``w x h`` JPEG is ``ceil(w/2) x ceil(h/2)``; anything else means the
    header lies. Raw ``bgr8`` frames are never reduced here (the detector resizes them).
    """
    if not frame.data:
        raise BadFrame("empty")
    if frame.encoding == "bgr8":
        if len(frame.data) != frame.width * frame.height * 3:
            raise BadFrame("size_mismatch")
        img: Image = np.frombuffer(frame.data, np.uint8).reshape(frame.height, frame.width, 3)
        k = 1
    else:
        k = 2 if reduce == 2 else 1
        buf = np.frombuffer(frame.data, np.uint8)
        decoded = cv2.imdecode(buf, cv2.IMREAD_REDUCED_COLOR_2 if k == 2 else cv2.IMREAD_COLOR)
        if decoded is None:
            raise BadFrame("corrupt_jpeg")
        img = decoded
        want_w, want_h = -(-frame.width // k), -(-frame.height // k)
        if img.shape[1] != want_w or img.shape[0] != want_h:
            raise BadFrame("size_mismatch")  # the header lies about the image
    if expect is not None and (frame.width, frame.height) != expect:
        raise BadFrame("wrong_size")
    return img, frame.width / img.shape[1]


@dataclass
class Outputs:
    detection: Detection
    command: GestureCommand | None = None
    preview: Frame | None = None


@dataclass
class GestureLogic:
    """One camera -> one drone. Times are ns since the Unix epoch."""

    cam: str
    uav: str
    mode: Mode = "robust"
    glove: GloveConfig | None = None
    preview: bool = False
    expect: tuple[int, int] | None = None  # (width, height) px; None: lock to the first
    rejected: Counter[str] = field(default_factory=Counter)

    def __post_init__(self) -> None:
        self.pipeline = GesturePipeline(self.mode, self.glove)
        self.seq_det = self.seq_cmd = self.seq_prev = 0
        self.last_preview_ns: int | None = None
        self.last_command = "none"

    def handle(self, frame: Frame, now_ns: int) -> Outputs | None:
        """Process one frame; None (and a counted reason) when the frame is rejected."""
        try:
            img, scale = frame_image(frame, self.expect, self.pipeline.reduction(frame.width))
        except BadFrame as exc:
            self.rejected[exc.reason] += 1
            return None
        if self.expect is None:
            self.expect = (frame.width, frame.height)
        step = self.pipeline.step(img, frame.stamp_ns / 1e9, scale)
        r = step.result
        self.seq_det += 1
        w, h = frame.width, frame.height
        det = Detection(
            seq=self.seq_det,
            stamp_ns=now_ns,
            cam=self.cam,
            frame_seq=frame.seq,
            frame_stamp_ns=frame.stamp_ns,
            found=r.found,
            x=float(np.clip(r.x, -1.0, w)) if r.found else -1.0,
            y=float(np.clip(r.y, -1.0, h)) if r.found else -1.0,
            area=max(r.area, 0.0),
            raw=r.raw,
            score=float(np.clip(r.score, 0.0, 1.0)),
            latency_ms=float(np.clip((now_ns - frame.stamp_ns) / 1e6, 0.0, 1e6)),
        )
        out = Outputs(det)
        if step.publish is not None:
            self.seq_cmd += 1
            out.command = GestureCommand(
                seq=self.seq_cmd,
                stamp_ns=now_ns,
                uav=self.uav,
                cam=self.cam,
                gesture=step.publish.gesture,
                confidence=step.publish.confidence,
                origin_stamp_ns=frame.stamp_ns,
                heartbeat=step.publish.heartbeat,
            )
            self.last_command = step.publish.gesture
        if self.preview and (
            self.last_preview_ns is None or now_ns - self.last_preview_ns >= 1e9 / PREVIEW_MAX_HZ
        ):
            self.last_preview_ns = now_ns
            out.preview = self._preview(img, step.result, frame)
        return out

    def _preview(self, img: Image, result: FrameResult, frame: Frame) -> Frame | None:
        if img.shape[1] != frame.width or img.shape[0] != frame.height:
            # a reduced decode: the preview is drawn at the frame's own size (<= 10 Hz)
            img = cv2.resize(img, (frame.width, frame.height), interpolation=cv2.INTER_LINEAR)
        ok, buf = cv2.imencode(
            ".jpg", annotate(img, result, self.last_command), [cv2.IMWRITE_JPEG_QUALITY, 70]
        )
        if not ok:
            return None
        self.seq_prev += 1
        return Frame(
            seq=self.seq_prev,
            stamp_ns=frame.stamp_ns,
            cam=self.cam,
            width=img.shape[1],
            height=img.shape[0],
            encoding="jpeg",
            data=buf.tobytes(),
        )
