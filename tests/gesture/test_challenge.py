"""Who may take the track from a still glove (:mod:`.challenge`)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.challenge import challenged_for, keeps_track
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.track import Track, TrackConfig

HAND = 600.0  # px^2, the remembered hand


def _still_track(x: float, y: float) -> Track:
    """A proven track that has stood at (x, y) for a second (``is_still``)."""
    t = Track(x, y, HAND, TrackConfig())
    t.recent.extend([(x, y)] * 30)
    t.proven = True
    assert t.is_still()
    return t


def test_the_count_goes_on_only_for_one_challenger() -> None:
    a, b = object(), object()
    assert challenged_for(0, None, a, True, same=True) == (1, a)
    assert challenged_for(1, a, a, True, same=True) == (2, a)
    assert challenged_for(2, a, b, True, same=True) == (1, b)  # another object: again
    assert challenged_for(2, a, None, True, same=True) == (1, None)  # one not followed
    assert challenged_for(2, a, a, False, same=True) == (0, None)  # nobody challenged


def test_without_same_any_challenger_counts() -> None:
    a, b = object(), object()
    assert challenged_for(2, a, b, True, same=False) == (3, b)
    assert challenged_for(2, a, None, True, same=False) == (3, None)


def test_keeps_track_only_on_its_own_measured_blob() -> None:
    assert keeps_track({3, 4}, 4, merged=False, measured=True)
    assert not keeps_track({3, 4}, 5, merged=False, measured=True)  # another blob
    assert not keeps_track({3, 4}, 4, merged=True, measured=True)  # a merged mass
    assert not keeps_track({3, 4}, 4, merged=False, measured=False)  # coasting


def _challenge(cfg: RobustConfig, one_object: bool) -> bool:
    """A still proven track at (40, 40); a hand-sized blob moves elsewhere for three
    frames, one followed object or a new one each frame (the pieces of a car whose
    colour was taken out). Whether the track gave way."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = det.seen_area = HAND
    t = _still_track(40.0, 40.0)
    motion = np.zeros((240, 320), np.uint8)
    same = Thing(BlobView(1, 212.0, 112.0, HAND, False, (200, 100, 224, 125), False))
    gone = False
    for k in range(3):
        x0 = 200 + 4 * k
        motion[:] = 0
        motion[100:125, x0 : x0 + 24] = 255
        box = (x0, 100, x0 + 24, 125)
        thing = same if one_object else Thing(BlobView(1, x0 + 12.0, 112.0, HAND, False, box))
        assert not thing.suspect
        det.things = {1: thing}
        # (an ellipse-like fill: not box-shaped, so it scores as a hand would)
        blob = _Blob(1, x0 + 12.0, 112.0, 450.0, x0, 100, 24, 25)
        gone = det._challenged([blob], t, (240, 320), motion)
    return gone


def test_one_moving_object_takes_a_still_track() -> None:
    assert _challenge(RobustConfig(challenge_same=True), one_object=True)


def test_a_new_object_every_frame_does_not() -> None:
    assert not _challenge(RobustConfig(challenge_same=True), one_object=False)


def test_without_the_rule_a_new_object_every_frame_does() -> None:
    """The reason for the rule: three fresh pieces in a row took the track."""
    assert _challenge(RobustConfig(challenge_same=False), one_object=False)


def _disc(mask: np.ndarray, x: int, y: int) -> None:
    cv2.circle(mask, (x, y), 14, 255, -1)


def _resting_glove_challenged(cfg: RobustConfig) -> tuple[Track, Track | None]:
    """A proven glove resting at (80, 120), trembling (every pixel of it "moving"), and
    a hand-sized blob passing at x 220.. (half of it moving: its edges): after five
    frames, (the track before, the track then)."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = det.seen_area = HAND
    t = _still_track(80.0, 120.0)
    t.age = 10
    t.area = float(np.pi * 14 * 14)
    det.track = t
    for k in range(5):
        mask = np.zeros((240, 320), np.uint8)
        motion = np.zeros((240, 320), np.uint8)
        _disc(mask, 80, 120)
        _disc(motion, 80, 120)
        x = 220 + 3 * k
        _disc(mask, x, 120)
        motion[106:135, x - 14 : x] = 255  # its trailing half changed
        det._step_track(mask, motion)
    return t, det.track


def test_the_challenged_glove_goes_on_when_its_own_blob_is_chosen_again() -> None:
    before, after = _resting_glove_challenged(RobustConfig(challenge_keep=True))
    assert after is before
    assert after.proven


def test_without_keep_it_is_a_fresh_track_that_forgot_its_stroke() -> None:
    before, after = _resting_glove_challenged(RobustConfig(challenge_keep=False))
    assert after is not None and after is not before
    assert abs(after.x - 80.0) < 2.0  # the same glove ...
    assert not after.proven  # ... as a track that never made a stroke
