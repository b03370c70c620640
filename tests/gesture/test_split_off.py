"""The glove stroking off the object it rested on at the start takes the track (.split_off)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.split_off import splits_off, union_box
from fogpilot.services.gesture.track import Track, TrackConfig

BOX = (40, 40, 120, 120)  # the merged book + glove last frame


def test_union_box() -> None:
    assert union_box([[10, 20, 5, 5, 25], [30, 10, 10, 4, 40]]) == (10, 10, 40, 25)
    assert union_box([]) is None


def test_a_new_moving_piece_on_the_box_splits_off() -> None:
    assert splits_off(125.0, 80.0, 1200.0, 0.9, 0, 5000.0, BOX, (0.1, 0.6), 0.3, 2)


def test_what_does_not_split_off() -> None:
    band = (0.1, 0.6)
    assert not splits_off(125.0, 80.0, 1200.0, 0.1, 0, 5000.0, BOX, band, 0.3, 2)  # still
    assert not splits_off(125.0, 80.0, 1200.0, 0.9, 5, 5000.0, BOX, band, 0.3, 2)  # old object
    assert not splits_off(125.0, 80.0, 200.0, 0.9, 0, 5000.0, BOX, band, 0.3, 2)  # a speck
    assert not splits_off(125.0, 80.0, 4000.0, 0.9, 0, 5000.0, BOX, band, 0.3, 2)  # most of it
    assert not splits_off(250.0, 80.0, 1200.0, 0.9, 0, 5000.0, BOX, band, 0.3, 2)  # far away
    assert not splits_off(125.0, 80.0, 1200.0, 0.9, 0, 5000.0, None, band, 0.3, 2)  # no box


def _split(cfg: RobustConfig, blind: bool = True, proven: bool = False) -> _Blob | None:
    """A track on a book + glove blob (label 1 last frame, box 40..120); this frame the
    glove is a new moving blob (label 2) just right of it."""
    det = RobustDetector(cfg=cfg)
    t = Track(80.0, 80.0, 5000.0, TrackConfig())
    t.blind, t.proven, t.ids = blind, proven, {1}
    det.prev_labels = np.zeros((240, 320), np.int32)
    det.prev_stats = np.array([[0, 0, 320, 240, 0], [40, 40, 80, 80, 5000]], np.int32)
    motion = np.zeros((240, 320), np.uint8)
    motion[65:100, 110:145] = 255
    glove = Thing(BlobView(2, 127.0, 82.0, 1200.0, False, (110, 65, 145, 100), False))
    det.things = {2: glove}
    blob = _Blob(2, 127.0, 82.0, 1200.0, 110, 65, 35, 35)
    comps = type("C", (), {"labels": det.prev_labels})()
    return det._split_piece([blob], t, comps, motion, ({1}, 5000.0))  # type: ignore[arg-type]


def test_the_piece_takes_a_blind_unproven_track() -> None:
    got = _split(RobustConfig(split_off=True))
    assert got is not None and got.label == 2


def test_not_without_the_rule_nor_for_a_proven_or_sighted_track() -> None:
    assert _split(RobustConfig(split_off=False)) is None
    assert _split(RobustConfig(split_off=True), blind=False) is None
    assert _split(RobustConfig(split_off=True), proven=True) is None
