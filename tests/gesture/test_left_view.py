"""Onset guards of :mod:`fogpilot.services.gesture.left_view`: no onset from an object
that never stood still since it appeared (``onset_rested``), nor from a track whose last
stroke ran into a border it still touches (``onset_after_leave``)."""

from __future__ import annotations

import dataclasses

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.drift import Drift, DriftConfig
from fogpilot.services.gesture.left_view import (
    born_moving,
    one_fit,
    running_out,
    same_borders,
    still_crept,
    still_out,
)
from fogpilot.services.gesture.track import Track
from fogtest.disc_scene import disc_frame


def test_running_out_only_through_a_touched_border_at_a_strokes_speed() -> None:
    assert running_out(0.0, 10.0, 2.0, {"up"}, 4.0)  # down into the bottom border
    assert running_out(-9.0, 0.0, 2.0, {"right"}, 4.0)  # left into the left border
    assert not running_out(0.0, 10.0, 2.0, {"down"}, 4.0)  # touching the top: away
    assert not running_out(0.0, 6.0, 2.0, {"up"}, 4.0)  # slowed down: ends in view
    assert not running_out(10.0, 0.0, 2.0, {"up"}, 4.0)  # along the bottom border
    assert not running_out(0.0, 10.0, 2.0, set(), 4.0)


def test_left_view_is_kept_at_the_border_and_cleared_in_view() -> None:
    out = still_out(False, True, {"up"})
    assert out
    assert still_out(out, False, {"up", "left"})  # still at a border: kept
    assert not still_out(out, False, set())  # wholly in view again
    assert not still_out(False, False, {"up"})  # it did not run out there


def test_born_moving_only_when_judged_and_never_seen_at_rest() -> None:
    assert born_moving(False, False)
    assert not born_moving(True, False)
    assert not born_moving(None, False)
    assert not born_moving(False, True)  # the track saw one of its objects at rest


def test_may_start_refuses_an_object_never_at_rest_and_a_track_that_left() -> None:
    det = RobustDetector(cfg=RobustConfig(onset_rested=True, onset_after_leave=True))
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    det.thing_age, det.thing_rested = 5, False  # born in view already moving
    assert not det._may_start(t, "left")
    det.thing_rested = True
    assert det._may_start(t, "left")
    det.thing_rested, t.saw_rest = False, True  # a proven hand's blob, new after a merge
    assert det._may_start(t, "left")
    t.saw_rest = False
    det.thing_rested = None  # not judged (merged, or no blob of its own)
    assert det._may_start(t, "left")
    t.left_view = True
    assert not det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_after_leave=False))
    off.thing_age, off.thing_rested = 5, False
    assert off._may_start(t, "left")


def _after_leaving(cfg: RobustConfig) -> set[str]:
    """A glove in the middle of the view strokes right (proven: its size remembered),
    rests, strokes down into the bottom border (its lower part cut off), rests there and
    moves left along the border: the directions of that last motion's frames."""
    det = RobustDetector(cfg=cfg)
    pts: list[tuple[float | None, float]] = [(None, 0.0)] * 10
    x, y = 200.0, 300.0
    pts += [(x, y)] * 30
    for _ in range(8):  # a stroke to the right, wholly in view
        x += 10.0
        pts.append((x, y))
    pts += [(x, y)] * 30
    for _ in range(8):  # a down stroke into the bottom border
        y = min(y + 22.0, 470.0)
        pts.append((x, y))
    pts += [(x, y)] * 30
    for p in pts:
        det.process(disc_frame(*p))
    raws = set()
    for _ in range(8):
        x -= 10.0
        raws.add(det.process(disc_frame(x, y)).raw)
    return raws


def test_no_onset_along_the_border_a_stroke_went_out_through() -> None:
    cfg = RobustConfig(onset_after_leave=True)  # (off by default)
    assert _after_leaving(cfg) == {"none"}
    # without the rule the blob left at the border starts a "left" (the border is not
    # across that stroke's axis: ``onset_border_axis``)
    assert "left" in _after_leaving(dataclasses.replace(cfg, onset_after_leave=False))


def test_one_fit_needs_one_kind_of_measurement_over_the_baseline() -> None:
    assert one_fit([False, False, False])
    assert one_fit([True, True, True])
    assert not one_fit([False, False, True])  # the template's first fit: a jump
    assert not one_fit([True, False, False])  # back on its blob
    assert one_fit([])


def test_crept_holds_after_a_turn_until_a_rest() -> None:
    d = Drift(DriftConfig())
    for _ in range(7):  # creeping left, 1 px a frame, hand size 20 px
        d.update(-1.0, 0.0, 20.0, False, 2.0)
    left = still_crept(0, d, 6)
    assert left == 6
    d.update(0.0, -1.0, 20.0, False, 2.0)  # a turn: the run starts again ...
    assert not d.drifting(6)
    left = still_crept(left, d, 6)
    assert left == 5  # ... but it did not stand still: the block holds
    for _ in range(3):
        d.update(0.0, 0.0, 20.0, False, 2.0)
    assert still_crept(left, d, 6) == 0  # at rest: a stroke may start
    assert still_crept(0, Drift(DriftConfig()), 0) == 0  # off


def test_may_start_refuses_a_track_that_crept() -> None:
    det = RobustDetector(cfg=RobustConfig(onset_crept=True))  # (off by default)
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    t.crept = 3
    assert not det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_crept=False))
    assert off._may_start(t, "left")


def test_same_borders_over_the_baseline() -> None:
    bottom = frozenset({"up"})
    assert same_borders([bottom, bottom, bottom])
    assert same_borders([frozenset(), frozenset(), frozenset()])
    assert not same_borders([bottom, bottom, frozenset()])  # came off the bottom
    assert not same_borders([frozenset(), bottom, bottom])  # onto it


def test_may_start_refuses_a_blob_that_came_off_the_border() -> None:
    det = RobustDetector()
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    t.borders.extend([frozenset({"up"}), frozenset({"up"}), frozenset()])
    assert not det._may_start(t, "left")
    t.borders.extend([frozenset(), frozenset(), frozenset()])
    assert det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_border_steady=False))
    t.borders.extend([frozenset({"up"}), frozenset()])
    assert off._may_start(t, "left")


def test_seen_size_is_taught_only_within_its_band() -> None:
    """A track acquired with no proven hand (``ref`` None) at 3.5 times the seen size
    does not teach it with ``seen_band``; without it, it does."""
    det = RobustDetector(cfg=RobustConfig(seen_band=True))  # (off by default)
    t = Track(100.0, 100.0, 350.0, det.cfg.track)
    assert t.ref is None
    mem, idle = det._remembered(100.0, 0, t, True, own=True)
    assert mem == 100.0 and idle == 1
    mem, idle = det._remembered(100.0, 0, t, True, own=False)
    assert mem is not None and mem > 100.0 and idle == 0
    t.area = 150.0  # within the band: taught
    mem, _ = det._remembered(100.0, 0, t, True, own=True)
    assert mem is not None and mem > 100.0
    mem, _ = det._remembered(None, 0, t, True, own=True)  # nothing seen yet: defines it
    assert mem == 150.0


def test_size_seen_before_judges_a_track_by_the_size_seen_before_it() -> None:
    det = RobustDetector(cfg=RobustConfig(size_seen_before=True))  # (off by default)
    t = Track(100.0, 100.0, 350.0, det.cfg.track)
    det.seen_before, det.seen_area = 100.0, 230.0  # the track taught it up as it grew
    assert not det._hand_sized(t)
    plain = RobustDetector()
    plain.seen_before, plain.seen_area = 100.0, 230.0
    assert plain._hand_sized(t)
