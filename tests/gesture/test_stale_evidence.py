"""Evidence from before the proven hand came back does not take it away (.stale_evidence)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _components
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.stale_evidence import before_return
from fogpilot.services.gesture.track import Track, TrackConfig


def test_before_return() -> None:
    assert before_return(100, 120)
    assert before_return(120, 120)
    assert not before_return(130, 120)  # a stroke made since the hand came back


def _switch(cfg: RobustConfig, last_stroke: int) -> bool:
    """The returning hand tracked at (200, 150), its object 10 frames old at frame 300;
    the spot it left at (60, 60) is an object whose last stroke ended at ``last_stroke``.
    Whether the evidence rule takes the track to that spot."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = 900.0
    mask = np.zeros((240, 320), np.uint8)
    mask[45:75, 45:75] = 255  # the spot left behind
    mask[135:165, 185:215] = 255  # the returning hand
    comps = _components(mask)
    shape = (240, 320)
    blobs = det._blobs(comps, shape)
    lab_spot = int(comps.labels[60, 60])
    lab_hand = int(comps.labels[150, 200])
    spot = Thing(BlobView(lab_spot, 60.0, 60.0, 900.0, False, (45, 45, 75, 75), False))
    hand = Thing(BlobView(lab_hand, 200.0, 150.0, 900.0, True, (185, 135, 215, 165), False))
    det.objects.frame = 300
    spot.ev.strokes, spot.ev.last, spot.ev.start = 1, last_stroke, 200
    hand.age = 10
    det.things = {lab_spot: spot, lab_hand: hand}
    t = Track(200.0, 150.0, 900.0, TrackConfig())
    t.ids = {lab_hand}
    t.returned = True
    got = det._stroked_instead(blobs, t, comps, shape)
    return got is not None and got.label == lab_spot


def test_a_stroke_from_before_the_return_does_not_take_the_hand() -> None:
    assert not _switch(RobustConfig(evidence_fresh=True), last_stroke=285)


def test_without_the_rule_it_does() -> None:
    """The reason for the rule: the track flipped back to the spot left behind."""
    assert _switch(RobustConfig(evidence_fresh=False), last_stroke=285)


def test_a_stroke_since_the_return_still_does() -> None:
    assert _switch(RobustConfig(evidence_fresh=True), last_stroke=295)
