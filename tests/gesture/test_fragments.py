"""Fragments of one glove at acquisition (:mod:`fogpilot.services.gesture.fragments`):
pieces of the glove under the acquisition window are the track's own, so their joining
as the glove moves is no merge with a distractor."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector

GLOVE = (160, 70, 30)  # BGR, glove-coloured blue


def _background() -> np.ndarray:
    rng = np.random.default_rng(0)
    return np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)


def _glove(x: int, split: bool) -> np.ndarray:
    """A 60x80 px glove at ``x`` (full frame), cut by a 6 px background seam when ``split``
    (its middle taken for background: what a learned resting spot does to it)."""
    img = _background()
    cv2.rectangle(img, (x, 200), (x + 60, 280), GLOVE, -1)
    if split:
        img[200:281, x + 27 : x + 33] = _background()[200:281, x + 27 : x + 33]
    return img


def _merged_after_join(cfg: RobustConfig) -> bool:
    det = RobustDetector(cfg=cfg)
    for _ in range(30):  # the background is known
        det.process(_background())
    det.process(_glove(300, split=True))  # appears (moves): acquired on one piece
    assert det.track is not None
    det.process(_glove(304, split=False))  # the pieces join as it moves on
    assert det.track is not None
    return det.track.merged


def test_pieces_of_the_glove_joining_are_no_merge() -> None:
    assert not _merged_after_join(RobustConfig())


def test_without_the_rule_the_joining_pieces_read_as_a_merge() -> None:
    """The failure the rule removes (and a check that the scene does split the glove)."""
    assert _merged_after_join(RobustConfig(acquire_fragments=False))
