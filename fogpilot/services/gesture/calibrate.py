"""Learn the glove's colour from a frame region or from the moving glove.

With ``--roi x,y,w,h`` (px) the hue/saturation histogram of that region of the first
usable frame is taken as the glove. Without it, the default detector runs over the first
``--frames`` frames and its online-learned model of the tracked (moving) glove is kept.
The hue range written is the 2nd..98th percentile of the glove's hue, widened by a
margin, and never wider than the blue prior.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from fogpilot.services.gesture.colour import ColourModel, GloveConfig
from fogpilot.services.gesture.detector import RobustDetector
from fogpilot.services.gesture.types import Image


def frames_from(source: str) -> Iterator[Image]:
    """Frames of ``file:PATH`` or ``synthetic[:SEED]`` (webcam:N for a live camera)."""
    kind, _, arg = source.partition(":")
    if kind == "synthetic":
        from fogpilot.synth.stream import synthetic_stream

        for frame, _label in synthetic_stream(int(arg or 0)):
            yield frame
        return
    if kind not in ("file", "webcam"):
        raise ValueError(f"unknown source {source!r}: file:PATH | webcam:N | synthetic[:SEED]")
    cap = cv2.VideoCapture(int(arg) if kind == "webcam" else arg)
    if not cap.isOpened():
        raise FileNotFoundError(f"cannot open {source}")
    try:
        while True:
            ok, frame = cap.read()
            if not ok:
                return
            yield frame
    finally:
        cap.release()


def _range_from(hsv: Image, mask: Image, base: GloveConfig) -> GloveConfig:
    hue = hsv[:, :, 0][mask > 0].astype(np.float64)
    sat = hsv[:, :, 1][mask > 0].astype(np.float64)
    if hue.size < 10:
        raise ValueError("too few glove pixels to calibrate")
    lo, hi = np.percentile(hue, [2, 98])
    s_lo = float(np.percentile(sat, 5))
    return GloveConfig(
        hue_lo=float(max(base.hue_lo - 6, lo - 4)),
        hue_hi=float(min(base.hue_hi + 6, hi + 4)),
        sat_min=float(np.clip(s_lo * 0.7, 25, base.sat_min)),
        val_min=base.val_min,
    )


def from_roi(frame: Image, roi: tuple[int, int, int, int]) -> GloveConfig:
    """Calibrate from the blue pixels of one region ``(x, y, w, h)`` px of ``frame``."""
    x, y, w, h = roi
    patch = frame[y : y + h, x : x + w]
    if patch.size == 0:
        raise ValueError(f"empty ROI {roi}")
    hsv = cv2.cvtColor(patch, cv2.COLOR_BGR2HSV)
    # Inside the box keep only blue-ish, saturated pixels: the box also holds background.
    mask = cv2.inRange(hsv, (85, 25, 20), (145, 255, 255))
    cfg = _range_from(hsv, mask, GloveConfig())
    model = ColourModel(cfg, rate=1.0)
    model.learn(hsv, mask)
    return GloveConfig(cfg.hue_lo, cfg.hue_hi, cfg.sat_min, cfg.val_min, model.learned_hist())


def from_motion(frames: Iterator[Image], n_frames: int = 150) -> GloveConfig:
    """Calibrate by tracking the moving glove for ``n_frames`` frames."""
    det = RobustDetector()
    seen = 0
    for frame in itertools.islice(frames, n_frames):
        if det.process(frame).found:
            seen += 1
    if seen < 10 or float(det.colour.learned.max()) <= 0:
        raise ValueError(f"the glove was found in only {seen} frames; move it in view")
    hist = det.colour.learned_hist()
    arr = np.asarray(hist)
    hue_bins = np.nonzero(arr.sum(axis=1) > 0.05 * arr.sum(axis=1).max())[0]
    step = 180 / arr.shape[0]
    base = GloveConfig()
    return GloveConfig(
        hue_lo=float(max(base.hue_lo - 6, hue_bins.min() * step - 4)),
        hue_hi=float(min(base.hue_hi + 6, (hue_bins.max() + 1) * step + 4)),
        sat_min=base.sat_min,
        val_min=base.val_min,
        learned=hist,
    )


def calibrate(
    source: str, roi: tuple[int, int, int, int] | None, out: Path, n_frames: int = 150
) -> dict[str, Any]:
    frames = frames_from(source)
    if roi is not None:
        first = next(frames, None)
        if first is None:
            raise ValueError(f"no frame from {source}")
        cfg = from_roi(first, roi)
    else:
        cfg = from_motion(frames, n_frames)
    cfg.save(out)
    return {"hue_lo": cfg.hue_lo, "hue_hi": cfg.hue_hi, "sat_min": cfg.sat_min}
