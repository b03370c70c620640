"""A small, dark, blurred glove on a saturated red wall: the scene's chroma floor cuts its
rim; ``chroma_grow`` keeps the glove-coloured rim around what passed (segment.py)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter


def _red_wall(glove: bool) -> np.ndarray:
    rng = np.random.default_rng(3)
    img = np.clip(rng.normal((60, 80, 230), 4, (240, 320, 3)), 0, 255).astype(np.uint8)
    if glove:  # a far hand: ~8 px across, dark blue, blurred into the wall
        cv2.ellipse(img, (160, 120), (4, 5), 0, 0, 360, (100, 45, 15), -1)
        img = cv2.GaussianBlur(img, (5, 5), 1.5)
    return img


def _glove_px(cfg: SegmentConfig, glove: bool) -> int:
    seg = Segmenter(GloveConfig(), cfg)
    for _ in range(10):
        out = seg.segment(_red_wall(glove))
    return int(cv2.countNonZero(out.mask))


def test_a_small_glove_on_a_red_wall_keeps_its_rim() -> None:
    cut = _glove_px(SegmentConfig(chroma_grow=0), glove=True)
    kept = _glove_px(SegmentConfig(chroma_grow=1), glove=True)
    # the detector's smallest blob is 0.0005 of the image: 38 px at 320x240
    assert cut < 38 <= kept, (cut, kept)
    assert kept >= 1.3 * cut  # a rim, not a speck more


def test_the_red_wall_alone_gains_no_pixel() -> None:
    assert _glove_px(SegmentConfig(chroma_grow=1), glove=False) == 0
