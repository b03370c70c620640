"""A track on a big blue object with no hand known gives way to a smaller glove (.bulky)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.bulky import challenge_floor
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.track import Track, TrackConfig

BOOK = 5000.0  # px^2: the still object the track sits on (and the seen size it taught)
GLOVE = 1200.0  # px^2: the glove moving beside it, a quarter of it


def test_floor_is_lowered_only_for_an_unjudged_track_with_no_hand() -> None:
    assert challenge_floor(0.3, 0.1, judged=False, hand_known=False) == 0.1
    assert challenge_floor(0.3, 0.1, judged=True, hand_known=False) == 0.3  # proven / speck
    assert challenge_floor(0.3, 0.1, judged=False, hand_known=True) == 0.3  # identity known
    assert challenge_floor(0.3, 0.0, judged=False, hand_known=False) == 0.3  # off
    assert challenge_floor(0.3, 0.5, judged=False, hand_known=False) == 0.3  # never raised


def _book_challenged(cfg: RobustConfig, proven: bool = False) -> bool:
    """A still track on a book at (60, 60), the seen size its own, no hand remembered; a
    glove a quarter of its area moves at x 200.. for three frames (one object)."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = None
    det.seen_area = BOOK
    t = Track(60.0, 60.0, BOOK, TrackConfig())
    t.recent.extend([(60.0, 60.0)] * 30)
    t.proven = proven
    assert t.is_still()
    motion = np.zeros((240, 320), np.uint8)
    glove = Thing(BlobView(1, 217.0, 157.0, GLOVE, False, (200, 140, 234, 175), False))
    assert not glove.suspect
    gone = False
    for k in range(3):
        x0 = 200 + 4 * k
        motion[:] = 0
        motion[140:175, x0 : x0 + 34] = 255
        det.things = {1: glove}
        blob = _Blob(1, x0 + 17.0, 157.0, 0.75 * 34 * 35, x0, 140, 34, 35)  # not box-shaped
        gone = det._challenged([blob], t, (240, 320), motion)
    return gone


def test_the_glove_takes_the_track_from_the_book() -> None:
    assert _book_challenged(RobustConfig(challenge_bulky=0.1))


def test_without_the_rule_it_cannot() -> None:
    """The reason for the rule: a challenger must be 0.3-3x the track's area."""
    assert not _book_challenged(RobustConfig(challenge_bulky=0.0))


def test_a_proven_track_keeps_the_band() -> None:
    assert not _book_challenged(RobustConfig(challenge_bulky=0.1), proven=True)
