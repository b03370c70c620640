"""Publish camera frames on ``<prefix>/cam/<cam>/frame``.

Frames are stamped at capture (``stamp_ns``), JPEG-encoded by default, and paced on
absolute deadlines for files and synthetic scenes so the rate never drifts. When the
process falls behind it sheds whole frames (counted as dropped) instead of slipping.

sources:
  webcam:N           a V4L2 camera (the device paces)
  file:PATH          a video file, paced at its own frame rate (--loop to repeat)
  synthetic[:SEED]   a moving blue glove performing a gesture script (default)

examples:
  fogpilot camera --cam cam0
  fogpilot camera --cam cam0 --source file:clip.mp4 --loop --jpeg-quality 90
  fogpilot camera --cam cam1 --source webcam:0 --encoding bgr8
"""

from __future__ import annotations

import argparse
import time
from typing import Literal, cast

import cv2

from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.pacing import Pacer
from fogpilot.core.runtime import Service, run_service
from fogpilot.schemas import Frame
from fogpilot.services.camera.sources import FrameSource, Image, SourceError, open_source


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--cam", default="cam0", help="camera id in the key (default: cam0)")
    parser.add_argument(
        "--source",
        default="synthetic",
        help="webcam:N | file:PATH | synthetic[:SEED] (default: synthetic)",
    )
    parser.add_argument("--loop", action="store_true", help="restart a file at its end")
    parser.add_argument(
        "--fps",
        type=float,
        default=None,
        help="frame rate for synthetic scenes or to override a file's rate",
    )
    parser.add_argument("--width", type=int, default=640, help="px (synthetic; others resize)")
    parser.add_argument("--height", type=int, default=480, help="px (synthetic; others resize)")
    parser.add_argument("--encoding", choices=("jpeg", "bgr8"), default="jpeg")
    parser.add_argument("--jpeg-quality", type=int, default=85, metavar="0-100")
    parser.add_argument(
        "--frames", type=int, default=0, help="stop after this many frames (0: run until stopped)"
    )
    add_bus_arguments(parser)


class FrameEncoder:
    """Turns captured images into Frame messages for one camera."""

    def __init__(
        self, cam: str, encoding: Literal["jpeg", "bgr8"], quality: int, size: tuple[int, int]
    ) -> None:
        self.cam = cam
        self.encoding = encoding
        self.size = size
        self._params = [cv2.IMWRITE_JPEG_QUALITY, max(0, min(100, quality))]
        self.seq = 0

    def encode(self, image: Image, stamp_ns: int) -> Frame:
        width, height = self.size
        if image.shape[1] != width or image.shape[0] != height:
            image = cast(Image, cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA))
        if self.encoding == "jpeg":
            ok, buffer = cv2.imencode(".jpg", image, self._params)
            if not ok:
                raise SourceError("JPEG encoding failed")
            data = buffer.tobytes()
        else:
            data = image.tobytes()
        self.seq += 1
        return Frame(
            cam=self.cam,
            seq=self.seq,
            stamp_ns=stamp_ns,
            width=width,
            height=height,
            encoding=self.encoding,
            data=data,
        )


def _stream(service: Service, source: FrameSource, encoder: FrameEncoder, limit: int) -> None:
    publisher = service.bus.publisher(service.keys.frame(encoder.cam), Frame)
    stats = service.bus.stats
    service.ready()
    pacer = Pacer(source.fps, time.monotonic()) if source.fps else None
    sent = 0
    while not service.stop.is_set() and (limit <= 0 or sent < limit):
        if pacer is not None:
            wait = pacer.due_s() - time.monotonic()
            if wait > 0 and service.stop.wait(wait):
                break
            late = pacer.frames_late(time.monotonic())
            if late:
                source.skip(late)
                pacer.advance(late)
                stats.dropped("frame", late)
            pacer.advance()
        image = source.read()
        stamp_ns = time.time_ns()
        if image is None:
            service.log.info("end of %s after %d frames", source.description, sent)
            break
        started = time.perf_counter()
        publisher.put(encoder.encode(image, stamp_ns))
        stats.latency("encode_publish", (time.perf_counter() - started) * 1e3)
        sent += 1
        service.heartbeat()


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    try:
        source = open_source(
            args.source, loop=args.loop, fps=args.fps, width=args.width, height=args.height
        )
    except SourceError as exc:
        import sys

        sys.stderr.write(f"fogpilot camera: {exc}\n")
        return 2
    encoder = FrameEncoder(args.cam, args.encoding, args.jpeg_quality, (args.width, args.height))

    def body(service: Service) -> None:
        service.log.info(
            "streaming %s as %s (%s)",
            source.description,
            service.keys.frame(args.cam),
            args.encoding,
        )
        try:
            _stream(service, source, encoder, args.frames)
        finally:
            source.close()

    return run_service("camera", opts, body, instance=opts.instance or default_instance(args.cam))
