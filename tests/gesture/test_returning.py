"""``hand_return``: the proven hand raised back into view takes the track from one that
never made a stroke (:mod:`fogpilot.services.gesture.returning`)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _components
from fogpilot.services.gesture.returning import ReturnConfig, returning, still_the_hand
from fogpilot.services.gesture.track import Track

BLUE = (170, 60, 20)  # BGR, a saturated blue
CFG = ReturnConfig()


def test_a_blob_in_from_below_of_the_proven_hand_size_is_the_hand_returning() -> None:
    assert returning(1000.0, 900.0, True, False, 3, True, CFG)
    assert returning(1000.0, 450.0, True, False, 12, True, CFG)  # fingers first


def test_no_proven_hand_no_border_a_passer_or_an_old_object_is_not() -> None:
    assert not returning(None, 900.0, True, False, 3, True, CFG)
    assert not returning(1000.0, 900.0, False, False, 3, True, CFG)  # appeared in view
    assert not returning(1000.0, 900.0, True, True, 3, True, CFG)  # a passer-by
    assert not returning(1000.0, 900.0, True, False, 13, True, CFG)  # around a while


def test_another_size_or_a_side_border_is_not() -> None:
    assert not returning(1000.0, 300.0, True, False, 3, True, CFG)  # a fragment
    assert not returning(1000.0, 2500.0, True, False, 3, True, CFG)  # a walker
    assert not returning(1000.0, 900.0, True, False, 3, False, CFG)  # in from a side
    sides = ReturnConfig(from_below=False)
    assert returning(1000.0, 900.0, True, False, 3, False, sides)


def test_it_must_rise_not_walk_along_the_border() -> None:
    assert returning(1000.0, 900.0, True, False, 3, True, CFG, (1.0, -4.0))
    assert not returning(1000.0, 900.0, True, False, 3, True, CFG, (4.0, -1.0))  # a walker
    assert not returning(1000.0, 900.0, True, False, 3, True, CFG, (0.0, 0.0))  # just born
    assert returning(1000.0, 900.0, True, False, 3, True, ReturnConfig(upward=False), (4.0, 0.0))


def _hand(img: np.ndarray, x: float, y: float) -> None:
    cv2.ellipse(img, (int(x), int(y)), (40, 34), 0, 0, 360, BLUE, -1)


def _min_jerk(a: float, b: float, n: int) -> list[float]:
    return [a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5) for s in np.linspace(0, 1, n + 1)[1:]]


def _tremble(p: tuple[float, float], n: int) -> list[tuple[float, float]]:
    return [(p[0] + 2.0 * np.sin(i * 2.1), p[1] + 2.0 * np.cos(i * 1.7)) for i in range(n)]


def _return_past_a_book(cfg: RobustConfig, away: int = 20) -> tuple[list[str], int]:
    """Stroke right, drop out through the bottom for ``away`` frames; a blue book is
    uncovered (appears) at the top left while the hand is away and the track takes it
    (it moved: it appeared); the hand comes back up from the bottom at the right.
    Returns the raw directions and the first frame of the return stroke."""
    path: list[tuple[float, float] | None] = list(_tremble((200.0, 240.0), 30))
    path += [(x, 240.0) for x in _min_jerk(200.0, 300.0, 12)] + _tremble((300.0, 240.0), 25)
    path += [(300.0, y) for y in _min_jerk(240.0, 560.0, 12)] + [None] * away
    book_from = len(path) - 12
    back = len(path)
    path += [(460.0, y) for y in _min_jerk(560.0, 300.0, 14)] + _tremble((460.0, 300.0), 30)
    rng = np.random.default_rng(0)
    det = RobustDetector(cfg=cfg)
    raws = []
    for f, p in enumerate(path):
        img = np.clip(rng.normal(120, 4, (480, 640, 3)), 0, 255).astype(np.uint8)
        if f >= book_from:
            cv2.rectangle(img, (60, 60), (135, 125), BLUE, -1)
        if p is not None:
            _hand(img, *p)
        raws.append(det.process(img).raw)
    return raws, back


def test_the_returning_hand_takes_the_track_from_a_book_and_gives_its_up_stroke() -> None:
    raws, back = _return_past_a_book(RobustConfig(hand_return=True))
    assert "right" in raws[:back] and "down" in raws[:back]
    late = raws[back:]
    assert "up" in late and not {"left", "right", "down"} & set(late)


def test_without_the_rule_the_track_stays_on_the_book() -> None:
    """The reason for the rule: the book, acquired as it appeared, is neither still for a
    second nor suspect, so nothing challenges its track while the hand comes back."""
    raws, back = _return_past_a_book(RobustConfig(hand_return=False))
    assert "up" not in raws[back:]


def test_a_restarted_track_reports_no_held_back_stroke_before_it_measured_a_speed() -> None:
    """A track started this frame on the object a dropped one stood on takes over its
    held-back stroke; until it has been measured for ``warmup`` frames its direction is
    "none" for want of a speed, not because the hand slowed: no report counts it."""
    det = RobustDetector()
    mask = np.zeros((240, 320), np.uint8)
    t = Track(100.0, 100.0, 900.0, det.cfg.track)
    t.deferred = ("up", 0)
    det.reentry_slow = 0
    for _ in range(det.cfg.track.warmup + 2):
        assert not det._reentered(mask, t)
    assert det.reentry_slow == 0 and t.deferred == ("up", 0)


def _rising_hand(det: RobustDetector, frames: int) -> np.ndarray:
    """Raise a glove in from the bottom border for ``frames`` frames; the last mask."""
    rng = np.random.default_rng(1)
    mask = np.zeros((240, 320), np.uint8)
    for y in _min_jerk(560.0, 300.0, 14)[:frames]:
        img = np.clip(rng.normal(120, 4, (480, 640, 3)), 0, 255).astype(np.uint8)
        _hand(img, 420.0, y)
        mask = det.process(img).mask
    return mask


def test_a_track_restarted_on_a_dropped_ones_object_keeps_its_held_back_stroke() -> None:
    """``hand_return_keep``: the stroke held back by a track dropped this frame goes on
    with a new track on the same followed object, not on another one."""
    for keep, same in ((True, True), (True, False), (False, True)):
        det = RobustDetector(cfg=RobustConfig(hand_return=True, hand_return_keep=keep))
        mask = _rising_hand(det, 8)
        comps = _components(mask)
        blobs = det._blobs(comps, mask.shape[:2])
        hand = max(blobs, key=lambda b: b.area)
        old = det.track
        assert old is not None
        old.deferred = ("up", det.frames - 2)
        det.dropped = old
        det.track_thing = det.things[hand.label] if same else None
        det._acquire_returned(hand, mask, None, comps, (240, 320))
        new = det.track
        assert new is not None and new is not old and new.returned
        assert (new.deferred == old.deferred) == (keep and same)


def test_a_returned_track_of_the_hand_size_is_still_the_hand() -> None:
    band = (0.4, 2.0)
    assert still_the_hand(True, False, 900.0, 1000.0, band)
    assert not still_the_hand(False, False, 900.0, 1000.0, band)  # not taken as the hand
    assert not still_the_hand(True, True, 900.0, 1000.0, band)  # "not the hand" since
    assert not still_the_hand(True, False, 2500.0, 1000.0, band)  # grown into a bag
    assert not still_the_hand(True, False, 300.0, 1000.0, band)  # shrunk to a fragment
    assert not still_the_hand(True, False, 900.0, None, band)  # no hand remembered


def _memory_after(refresh: bool, returned: bool, area: float) -> float | None:
    """The proven hand's size memory after ``forget_size + 5`` settled frames of an
    unproven track (``returned`` or not) of ``area`` px^2, 1000 px^2 remembered."""
    det = RobustDetector(cfg=RobustConfig(hand_return=True, hand_return_refresh=refresh))
    det.frames = det.cfg.bg_static + 1
    det.hand_area, det.untracked = 1000.0, 0
    t = Track(100.0, 100.0, area, det.cfg.track)
    t.age = det.cfg.track.warmup + 1
    t.returned = returned
    for _ in range(det.cfg.forget_size + 5):
        det._remember_size(t, False)
    return det.hand_area


def test_the_hand_followed_back_in_view_keeps_its_size_remembered() -> None:
    """``hand_return_refresh``: without it the memory of the proven hand lapses after
    ``forget_size`` frames while the returned hand is followed (it made no counted
    stroke), and the tracks after it (a ghost, a car's fragment) are judged with no hand
    size at all."""
    assert _memory_after(True, True, 900.0) == 1000.0
    assert _memory_after(False, True, 900.0) is None
    assert _memory_after(True, False, 900.0) is None  # any other unproven track: lapses
    assert _memory_after(True, True, 3000.0) is None  # a returned track grown into a bag


def test_a_hand_away_longer_than_its_size_is_remembered_is_still_taken_back() -> None:
    """``hand_return_last``: out of view for longer than ``forget_size`` frames, the
    proven hand's size memory lapsed; the last proven size still tells the hand
    rising back in (the glove did not change size while away), and its up stroke comes
    through. Without it nothing takes the track from the book."""
    away = RobustConfig().forget_size + 20
    cfg = RobustConfig(hand_return=True, hand_return_last=True)
    raws, back = _return_past_a_book(cfg, away)
    assert "right" in raws[:back] and "down" in raws[:back]
    late = raws[back:]
    assert "up" in late and not {"left", "right", "down"} & set(late)
    raws, back = _return_past_a_book(RobustConfig(hand_return=True, hand_return_last=False), away)
    assert "up" not in raws[back:]
