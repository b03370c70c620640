"""``seen_may``: only a track that could start a stroke teaches the seen size."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector

SHIRT = (150, 60, 25)  # BGR, a blue shirt (glove-coloured)


def _wall() -> np.ndarray:
    rng = np.random.default_rng(0)
    return np.clip(rng.normal(120, 6, (240, 320, 3)), 0, 255).astype(np.uint8)


def _walker_in(cfg: RobustConfig) -> float | None:
    """A second of empty wall, then a blue walker (60 x 100 px) coming in through the
    right border and walking left at 5 px per frame; the seen size afterwards."""
    det = RobustDetector(cfg=cfg)
    for _ in range(30):
        det.process(_wall())
    for t in range(40):
        img = _wall()
        x0 = 320 - 5 * t
        cv2.rectangle(img, (x0, 70), (x0 + 60, 170), SHIRT, -1)
        det.process(img)
    return det.seen_area


def test_a_walker_coming_in_through_the_border_teaches_no_seen_size() -> None:
    assert _walker_in(RobustConfig(seen_may=True)) is None


def test_without_the_rule_the_walker_teaches_its_size() -> None:
    """The reason for the rule: the walker's area (6000 px^2) became the seen size, and a
    hand a tenth of it then gave no direction (``size_seen``)."""
    seen = _walker_in(RobustConfig(seen_may=False))
    assert seen is not None and seen > 3000
