"""``freeze_idle``: an unproven track that went nowhere does not keep its object from
being learned into the background (:mod:`fogpilot.services.gesture.idle`)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.idle import went_nowhere

BLUE = (170, 60, 20)  # BGR, a saturated blue (glove-coloured)


def test_centres_within_the_reach_went_nowhere() -> None:
    jitter = [(100.0 + 8 * (i % 2), 50.0 - 8 * (i % 3 == 0)) for i in range(30)]
    assert went_nowhere(jitter, 30, 32.0, 0.6)  # +-4..6 px of a 32 px track
    assert not went_nowhere(jitter, 30, 32.0, 0.1)


def test_a_stroke_goes_somewhere() -> None:
    stroke = [(100.0 + 3 * i, 50.0) for i in range(30)]  # 87 px: nearly 3 sizes
    assert not went_nowhere(stroke, 30, 32.0, 0.6)


def test_too_few_centres_or_the_rule_off_are_never_idle() -> None:
    still = [(10.0, 10.0)] * 30
    assert not went_nowhere(still[:29], 30, 32.0, 0.6)
    assert not went_nowhere(still, 30, 32.0, 0.0)


def _flag_known(reach: float, frames: int = 80) -> float:
    """A blue flag on a grey wall, a 30 px wide part of it shown on its left or its right
    side every other 6 frames (the pieces a noisy mask shows of it): the centre of its
    blob jumps by a third of its size, so its track is never still. The fraction of
    the flag's always-blue part that is known background at the end."""
    rng = np.random.default_rng(0)
    det = RobustDetector(cfg=RobustConfig(freeze_idle=reach))
    for f in range(frames):
        img = np.clip(rng.normal(120, 4, (240, 320, 3)), 0, 255).astype(np.uint8)
        cv2.rectangle(img, (140, 100), (179, 129), BLUE, -1)
        if (f // 6) % 2:
            cv2.rectangle(img, (180, 100), (209, 129), BLUE, -1)
        else:
            cv2.rectangle(img, (110, 100), (139, 129), BLUE, -1)
        det.process(img)
    assert det.track is not None and not det.track.proven
    known = det.background.known
    assert known is not None
    return float((known[100:130, 140:180] > 0).mean())


def test_a_jittering_unproven_track_lets_its_object_be_learned() -> None:
    assert _flag_known(0.6) > 0.9


def test_without_the_rule_its_freeze_box_keeps_the_object_unlearned() -> None:
    """The reason for the rule: the track, never still, froze the flag for good."""
    assert _flag_known(0.0) == 0.0
