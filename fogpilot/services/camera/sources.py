"""Frame sources behind one small protocol: webcam, video file, synthetic scene.

A source yields BGR uint8 images (H x W x 3). ``fps`` is the rate the caller must pace
at, or None when the device paces itself (a webcam blocks until its next frame).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Protocol, cast

import cv2
import numpy as np
import numpy.typing as npt

Image = npt.NDArray[np.uint8]


class SourceError(RuntimeError):
    """A source that cannot be opened or read."""


class FrameSource(Protocol):
    fps: float | None
    description: str

    def read(self) -> Image | None:
        """The next frame, or None at the end of the stream."""

    def skip(self, count: int) -> None:
        """Advance ``count`` frames without producing them (catching up a late schedule)."""

    def close(self) -> None: ...


class CaptureSource:
    """An OpenCV VideoCapture: a webcam index or a video file."""

    def __init__(
        self,
        capture: cv2.VideoCapture,
        description: str,
        *,
        paced: bool,
        loop: bool = False,
        fps: float | None = None,
    ) -> None:
        if not capture.isOpened():
            raise SourceError(f"cannot open {description}")
        self._capture = capture
        self._loop = loop
        self.description = description
        file_fps = capture.get(cv2.CAP_PROP_FPS)
        self.fps = (fps or (file_fps if 0 < file_fps < 1000 else 30.0)) if paced else None

    def read(self) -> Image | None:
        ok, frame = self._capture.read()
        if not ok and self._loop:
            self._capture.set(cv2.CAP_PROP_POS_FRAMES, 0)
            ok, frame = self._capture.read()
        return cast(Image, frame) if ok else None

    def skip(self, count: int) -> None:
        for _ in range(count):
            if not self._capture.grab() and self._loop:
                self._capture.set(cv2.CAP_PROP_POS_FRAMES, 0)

    def close(self) -> None:
        self._capture.release()


class SyntheticSource:
    """The synthetic gesture scene of :mod:`fogpilot.synth`, endless, paced by the caller."""

    def __init__(self, seed: int, width: int, height: int, fps: float) -> None:
        from fogpilot.synth.stream import synthetic_stream

        self._frames: Iterator[tuple[Image, str]] = synthetic_stream(
            seed=seed, width=width, height=height, fps=fps
        )
        self.fps: float | None = fps
        self.description = f"synthetic:{seed}"

    def read(self) -> Image | None:
        frame, _label = next(self._frames)
        return frame

    def skip(self, count: int) -> None:
        for _ in range(count):
            next(self._frames)

    def close(self) -> None:
        pass


def open_source(
    spec: str, *, loop: bool = False, fps: float | None = None, width: int = 640, height: int = 480
) -> FrameSource:
    """Open ``webcam:N``, ``file:PATH`` or ``synthetic[:SEED]``."""
    kind, _, arg = spec.partition(":")
    if kind == "webcam":
        index = int(arg or "0")
        capture = cv2.VideoCapture(index)
        if fps:
            capture.set(cv2.CAP_PROP_FPS, fps)
        return CaptureSource(capture, f"webcam:{index}", paced=False)
    if kind == "file":
        path = Path(arg)
        if not path.is_file():
            raise SourceError(f"no such video file: {path}")
        return CaptureSource(
            cv2.VideoCapture(str(path)), f"file:{path}", paced=True, loop=loop, fps=fps
        )
    if kind == "synthetic":
        try:
            seed = int(arg or "0")
        except ValueError:
            raise SourceError(f"synthetic seed must be an integer, got {arg!r}") from None
        return SyntheticSource(seed, width, height, fps or 30.0)
    raise SourceError(f"unknown source {spec!r}: use webcam:N, file:PATH or synthetic[:SEED]")
