"""A still textured wall and a saturated blue car driving over it: the scene the
background's clear-pixel statistics tests share (``bg_clear_stats``, ``bg_clear_gain``)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector

CAR = (230, 40, 10)  # BGR, a saturated blue car


def wall(seed: int = 6, sigma: float = 20.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.clip(rng.normal((150, 140, 130), sigma, (240, 320, 3)), 0, 255).astype(np.uint8)


def blue(img: np.ndarray) -> np.ndarray:
    """0/255: the car's pixels (what the glove's colour model would call glove-coloured)."""
    out: np.ndarray = cv2.inRange(img, (200, 0, 0), (255, 80, 40))
    return out


def car_foreground(cfg: RobustConfig, cover_px: int) -> tuple[float, float]:
    """Fractions (car, still wall beside it) the background calls foreground once a blue
    car driving in from the left, 16 px a frame, covers ``cover_px`` of the 320 px view,
    the colour mask handed over."""
    det = RobustDetector(cfg=cfg)
    scene = wall()
    for _ in range(30):  # the background is learned (known after ``bg_static`` frames)
        det.background.foreground(scene.copy(), 0, colour=blue(scene))
    fg = None
    for x in range(16, cover_px + 1, 16):
        car = scene.copy()
        car[:, :x] = CAR
        fg = det.background.foreground(car, 0, colour=blue(car))
    assert fg is not None
    on_car = float(np.count_nonzero(fg[:, :cover_px])) / fg[:, :cover_px].size
    beside = float(np.count_nonzero(fg[:, cover_px + 8 :])) / fg[:, cover_px + 8 :].size
    return on_car, beside
