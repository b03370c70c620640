"""``challenge_speck_suspect``: a suspect track on a speck gives way to a suspect hand."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.track import Track, TrackConfig


def _suspect(label: int, x: float, y: float, area: float) -> Thing:
    """An object that came in through the border and never stood still since."""
    thing = Thing(BlobView(label, x, y, area, True, (0, 0, 1, 1), False))
    assert thing.suspect
    return thing


def _challenge(cfg: RobustConfig, track_area: float) -> bool:
    """A suspect, moving track of ``track_area`` px^2 while a 600 px^2 hand is
    remembered; a suspect blob of the hand's size moves beside it for three frames.
    Whether the track gave way."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = det.seen_area = 600.0
    t = Track(40.0, 40.0, track_area, TrackConfig())
    t.suspect = True  # (and not still: it has not been followed for a second yet)
    motion = np.zeros((240, 320), np.uint8)
    gone = False
    for k in range(3):
        x0 = 200 + 4 * k
        motion[:] = 0
        motion[100:125, x0 : x0 + 24] = 255
        det.things = {1: _suspect(1, x0 + 12.0, 112.0, 600.0)}
        blob = _Blob(1, x0 + 12.0, 112.0, 600.0, x0, 100, 24, 25)
        gone = det._challenged([blob], t, (240, 320), motion)
    return gone


def test_a_suspect_speck_track_gives_way_to_a_suspect_hand() -> None:
    assert _challenge(RobustConfig(), track_area=30.0)


def test_without_the_rule_the_speck_keeps_the_track() -> None:
    """The reason for the rule: "one walker does not give way to another" held for a
    speck a twentieth of the hand, which can give no direction anyway."""
    assert not _challenge(RobustConfig(challenge_speck_suspect=False), track_area=30.0)


def test_a_suspect_track_of_the_hands_size_still_does_not_give_way() -> None:
    assert not _challenge(RobustConfig(), track_area=600.0)
