"""``fogpilot gesture detect``: run the live pipeline over a video file, write a CSV.

The CSV is ``frame,raw,command``, one row per decoded frame from 0. ``raw`` is the
per-frame detection; ``command`` is the GestureCommand gesture the live service would
publish at that frame: changes *and* heartbeats (every row where the service publishes
carries the value, other rows are empty). Frame times are ``frame / fps`` of the file.
"""

from __future__ import annotations

import csv
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2

from fogpilot.services.gesture.annotate import annotate
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.pipeline import GesturePipeline, Mode


@dataclass(frozen=True)
class Row:
    """One CSV row; ``command`` is "" when nothing is published at this frame."""

    frame: int
    raw: str
    command: str
    heartbeat: bool


def iter_video(path: Path) -> Iterator[tuple[int, cv2.typing.MatLike, float]]:
    """Decoded frames of a video file with their index and the file's fps."""
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise FileNotFoundError(f"cannot open video {path}")
    fps = cap.get(cv2.CAP_PROP_FPS) or 30.0
    try:
        i = 0
        while True:
            ok, frame = cap.read()
            if not ok:
                return
            yield i, frame, fps
            i += 1
    finally:
        cap.release()


def detect_video(
    path: Path,
    mode: Mode = "robust",
    glove: GloveConfig | None = None,
    annotate_to: Path | None = None,
) -> list[Row]:
    """Run the pipeline causally over ``path``; optionally write an annotated video."""
    pipe = GesturePipeline(mode, glove)
    rows: list[Row] = []
    writer: cv2.VideoWriter | None = None
    try:
        for i, frame, fps in iter_video(path):
            step = pipe.step(frame, i / fps)
            pub = step.publish
            rows.append(
                Row(i, step.result.raw, pub.gesture if pub else "", pub.heartbeat if pub else False)
            )
            if annotate_to is not None:
                if writer is None:
                    h, w = frame.shape[:2]
                    writer = cv2.VideoWriter(
                        str(annotate_to), cv2.VideoWriter.fourcc(*"mp4v"), fps, (w, h)
                    )
                writer.write(annotate(frame, step.result, rows[-1].command))
    finally:
        if writer is not None:
            writer.release()
    return rows


def write_csv(rows: list[Row], out: Path) -> None:
    with out.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["frame", "raw", "command"])
        for r in rows:
            w.writerow([r.frame, r.raw, r.command])
