"""The stroke that first proves a hand starts from rest (:mod:`.first_proof`,
``prove_from_rest``): with no proven hand remembered, a blob acquired already moving
(a passing car's piece) makes no stroke; a glove that rested first does."""

from __future__ import annotations

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.first_proof import may_prove, saw_still
from fogpilot.services.gesture.track import Track
from fogtest.disc_scene import disc_frame


def test_saw_still_latches_once_the_blob_stood_still() -> None:
    assert not saw_still(False, 2, 3)
    assert saw_still(False, 3, 3)
    assert saw_still(True, 0, 3)  # seen at rest before: kept


def test_may_prove_only_from_rest_without_a_remembered_hand() -> None:
    assert may_prove(True, False)  # a proven hand remembered judges the track
    assert may_prove(False, True)
    assert not may_prove(False, False)


def test_may_start_refuses_an_unproven_track_never_seen_still() -> None:
    det = RobustDetector()
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    assert not det._may_start(t, "left")
    t.saw_still = True
    assert det._may_start(t, "left")
    t.saw_still = False
    det.hand_area = 400.0
    assert det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(prove_from_rest=False))
    assert off._may_start(Track(100.0, 100.0, 400.0, off.cfg.track), "left")


def _raws(cfg: RobustConfig, path: list[tuple[float | None, float]]) -> list[str]:
    det = RobustDetector(cfg=cfg)
    return [det.process(disc_frame(x, y)).raw for x, y in path]


def test_a_blob_born_moving_makes_no_stroke() -> None:
    # appears mid-view already moving left 6 px a frame (a car's piece), then stops
    path: list[tuple[float | None, float]] = [(None, 0.0)] * 10
    path += [(400.0 - 6.0 * i, 240.0) for i in range(20)] + [(286.0, 240.0)] * 10
    assert "left" not in _raws(RobustConfig(), path)
    assert "left" in _raws(RobustConfig(prove_from_rest=False), path)  # the rule's doing


def test_a_glove_that_rested_first_strokes() -> None:
    path: list[tuple[float | None, float]] = [(None, 0.0)] * 10 + [(400.0, 240.0)] * 20
    path += [(400.0 - 6.0 * i, 240.0) for i in range(1, 15)] + [(316.0, 240.0)] * 10
    assert "left" in _raws(RobustConfig(), path)
