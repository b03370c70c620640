"""Glove detection -> gesture commands, and the offline tools that share its code path.

Without a sub-command, runs the live service: subscribes to frames of one camera
(newest wins, never a backlog), publishes a Detection per frame on
``<prefix>/cam/<cam>/detection`` and the debounced GestureCommand on
``<prefix>/uav/<uav>/gesture`` on every change and as a 5 Hz heartbeat; with
``--preview`` an annotated JPEG (mask, track, direction, command) on
``<prefix>/cam/<cam>/preview`` at <= 10 Hz. Bad frames (corrupt JPEG, wrong size, a
header that lies) are rejected, counted in ServiceStats and skipped.

Modes (``--detector`` on the live service, whose ``--mode`` is the zenoh mode; ``--mode``
on detect): ``robust`` (default: adaptive colour model, white balance, tracking with gating,
motion cue, direction relative to hand size, confirm-3/release-3 debouncer) and
``paper`` (the paper's chain and its mode of 10 frames at 3 Hz).

examples:
  fogpilot gesture --cam cam0 --uav cf1 --preview
  fogpilot gesture --cam cam0 --uav cf1 --detector paper
  fogpilot gesture detect --video clip.mp4 --out pred.csv --annotate annotated.mp4
  fogpilot gesture calibrate --source file:glove.mp4 --roi 300,200,80,80 --out glove.json
  fogpilot gesture calibrate --source synthetic:3 --out glove.json
  fogpilot gesture --cam cam0 --uav cf1 --glove glove.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.runtime import Service, run_service
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.pipeline import MODES


def _common(p: argparse.ArgumentParser, flag: str = "--mode") -> None:
    p.add_argument(
        flag,
        dest="detector",
        choices=MODES,
        default="robust",
        help="detector mode (default robust)",
    )
    p.add_argument("--glove", type=Path, help="glove colour config written by calibrate")


def _roi(text: str) -> tuple[int, int, int, int]:
    parts = [int(v) for v in text.split(",")]
    if len(parts) != 4 or parts[2] <= 0 or parts[3] <= 0:
        raise argparse.ArgumentTypeError("ROI is x,y,w,h in px with w, h > 0")
    return parts[0], parts[1], parts[2], parts[3]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--cam", default="cam0", help="camera id (default cam0)")
    parser.add_argument("--uav", default="cf1", help="drone id the commands go to (default cf1)")
    parser.add_argument("--preview", action="store_true", help="publish an annotated preview")
    # --mode is taken by the shared zenoh flags (client|peer|router) on the live service
    _common(parser, "--detector")
    add_bus_arguments(parser)
    sub = parser.add_subparsers(dest="tool", required=False, metavar="TOOL")
    det = sub.add_parser("detect", help="run the pipeline over a video, write frame,raw,command")
    det.add_argument("--video", type=Path, required=True)
    det.add_argument("--out", type=Path, required=True, help="PRED.csv")
    det.add_argument("--annotate", type=Path, help="write an annotated video here")
    _common(det)
    cal = sub.add_parser("calibrate", help="learn the glove colour, write CONFIG.json")
    cal.add_argument("--source", required=True, help="file:PATH | webcam:N | synthetic[:SEED]")
    cal.add_argument("--roi", type=_roi, help="x,y,w,h px of the glove in the first frame")
    cal.add_argument("--frames", type=int, default=150, help="frames to track (no --roi)")
    cal.add_argument("--out", type=Path, required=True, help="CONFIG.json")


def _glove(args: argparse.Namespace) -> GloveConfig | None:
    return GloveConfig.load(args.glove) if getattr(args, "glove", None) else None


def _detect(args: argparse.Namespace) -> int:
    from fogpilot.services.gesture.detect import detect_video, write_csv

    rows = detect_video(args.video, args.detector, _glove(args), args.annotate)
    write_csv(rows, args.out)
    sys.stdout.write(f"{len(rows)} frames -> {args.out}\n")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from fogpilot.services.gesture.calibrate import calibrate

    try:
        summary = calibrate(args.source, args.roi, args.out, args.frames)
    except (ValueError, FileNotFoundError) as exc:
        sys.stderr.write(f"fogpilot gesture calibrate: {exc}\n")
        return 1
    sys.stdout.write(json.dumps(summary) + f" -> {args.out}\n")
    return 0


def run(args: argparse.Namespace) -> int:
    try:
        if args.tool == "detect":
            return _detect(args)
        if args.tool == "calibrate":
            return _calibrate(args)
        glove = _glove(args)
    except (OSError, ValueError, TypeError) as exc:
        sys.stderr.write(f"fogpilot gesture: {exc}\n")
        return 2
    from fogpilot.services.gesture.live import serve
    from fogpilot.services.gesture.service import GestureLogic

    logic = GestureLogic(args.cam, args.uav, args.detector, glove, args.preview)

    def body(service: Service) -> None:
        service.log.info(
            "%s -> %s (%s mode)",
            service.keys.frame(args.cam),
            service.keys.gesture(args.uav),
            args.detector,
        )
        serve(service, logic)

    opts = bus_options(args)
    return run_service(
        "gesture", opts, body, instance=opts.instance or default_instance(args.cam, args.uav)
    )
