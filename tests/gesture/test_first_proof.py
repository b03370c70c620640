"""The stroke that proves the first hand starts from rest (:mod:`.first_proof`,
``prove_from_rest``): with nothing known of the hand, a blob acquired already moving
(a passing car's piece) makes no stroke; a glove that rested first does."""

from __future__ import annotations

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.first_proof import Known, may_prove, may_start_out, rested, saw_still
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.track import Track
from fogtest.disc_scene import disc_frame, proven_at


def test_saw_still_latches_once_the_blob_stood_still() -> None:
    assert not saw_still(False, 2, 3)
    assert saw_still(False, 3, 3)
    assert saw_still(True, 0, 3)  # seen at rest before: kept


def test_rested_since_acquired_or_lately() -> None:
    assert rested(True, None, 12)  # the track saw its blob at rest
    assert rested(False, 12, 12)
    assert not rested(False, 13, 12)  # its object stood still too long ago
    assert not rested(False, None, 12)


def test_may_prove_only_from_rest_when_nothing_is_known_of_the_hand() -> None:
    nothing = Known(False, False, False)
    assert not may_prove(nothing, False)
    assert may_prove(nothing, True)
    for known in (Known(True, True, True), Known(False, True, False), Known(False, False, True)):
        assert may_prove(known, False)  # a size judges the track


def test_may_start_out_only_through_the_border_or_from_rest() -> None:
    assert may_start_out(False, False, False)  # the hand is not out of view
    assert not may_start_out(True, False, False)  # born inside on the move
    assert may_start_out(True, True, False)  # came in through the border
    assert may_start_out(True, False, True)


def test_may_start_refuses_a_track_never_seen_still_with_nothing_known() -> None:
    det = RobustDetector()
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    assert not det._may_start(t, "left")
    t.saw_still = True
    assert det._may_start(t, "left")
    t.saw_still = False
    det.seen_before = 400.0  # a settled size seen when it was acquired
    assert det._may_start(t, "left")
    det.seen_before, det.last_hand = None, 400.0  # a hand proven once
    assert det._may_start(t, "left")
    det.last_hand, det.hand_area = None, 400.0
    assert det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(prove_from_rest=False))
    assert off._may_start(Track(100.0, 100.0, 400.0, off.cfg.track), "left")


def _raws(cfg: RobustConfig, path: list[tuple[float | None, float]]) -> list[str]:
    det = RobustDetector(cfg=cfg)
    return [det.process(disc_frame(x, y)).raw for x, y in path]


def _thing(age: int, last_rest: int) -> Thing:
    th = Thing(BlobView(1, 100.0, 100.0, 400.0, False, (90, 90, 110, 110)))
    th.age, th.last_rest = age, last_rest
    return th


def test_may_start_refuses_an_object_moving_long_since_its_rest_or_birth() -> None:
    # a car's piece: around for 38 frames, last still 16 frames ago, acquired moving
    det = RobustDetector(cfg=RobustConfig(out_born=False))
    det.objects.frame = 200
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    det.track_thing, det.thing_age = _thing(38, 184), 38
    assert not det._may_start(t, "left")
    det.track_thing = _thing(38, 190)  # still 10 frames ago: a stroke from rest
    assert det._may_start(t, "left")
    det.track_thing, det.thing_age = _thing(4, -(10**9)), 4  # appeared 5 frames ago
    assert det._may_start(t, "left")
    det.track_thing, det.thing_age = _thing(38, 184), 38
    det.thing_age = None  # its object not judged this frame: no evidence of a rest
    assert not det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(prove_from_rest=False, out_born=False))
    off.objects.frame, off.track_thing, off.thing_age = 200, _thing(38, 184), 38
    assert off._may_start(Track(100.0, 100.0, 400.0, off.cfg.track), "left")


def test_a_glove_that_rested_first_strokes() -> None:
    path: list[tuple[float | None, float]] = [(None, 0.0)] * 10 + [(400.0, 240.0)] * 20
    path += [(400.0 - 6.0 * i, 240.0) for i in range(1, 15)] + [(316.0, 240.0)] * 10
    assert "left" in _raws(RobustConfig(), path)


def test_a_blob_born_inside_while_the_proven_hand_is_out_makes_no_stroke() -> None:
    path, x = proven_at(200.0, 300.0)
    path += [(x, 300.0 + 12.0 * k) for k in range(1, 21)]  # down, out through the bottom
    path += [(None, 0.0)] * 10
    path += [(420.0 - 6.0 * i, 200.0) for i in range(20)] + [(306.0, 200.0)] * 10
    on = _raws(RobustConfig(out_born=True), path)
    assert "right" in on and "down" in on  # the hand's own strokes
    assert "left" not in on
    assert "left" in _raws(RobustConfig(out_born=False), path)  # the rule's doing


def test_a_blob_born_inside_stroking_in_from_the_hands_exit_border_strokes() -> None:
    # the hand went out through the bottom; its blob comes back broken off inside the
    # view, moving up (into the view from that border): the hand raised back in
    path, x = proven_at(200.0, 300.0)
    path += [(x, 300.0 + 12.0 * k) for k in range(1, 21)]  # down, out through the bottom
    path += [(None, 0.0)] * 10
    path += [(300.0, 380.0 - 6.0 * i) for i in range(20)] + [(300.0, 266.0)] * 10
    assert "up" in _raws(RobustConfig(), path)
    assert "up" not in _raws(RobustConfig(out_born_inward=False), path)


def test_born_since_out_compares_the_objects_age_with_the_hands_absence() -> None:
    det = RobustDetector()
    det.frames, det.out_at = 100, 80
    assert det._born_since_out(5)  # appeared 5 frames ago, the hand left 20 ago
    assert not det._born_since_out(40)  # in view before the hand left
    assert det._born_since_out(None)  # not judged this frame: as born since
    off = RobustDetector(cfg=RobustConfig(out_born_since=False))
    off.frames, off.out_at = 100, 80
    assert off._born_since_out(40)


def test_back_inward_only_into_the_view_from_the_exit_border() -> None:
    det = RobustDetector()
    det.out_dirs = {"up"}  # the hand went out through the bottom
    assert det._back_inward("up")
    assert not det._back_inward("left")
    assert not det._back_inward(None)
    assert not RobustDetector(cfg=RobustConfig(out_born_inward=False))._back_inward("up")


def test_went_out_only_moving_out_through_a_touched_border() -> None:
    from fogpilot.services.gesture.first_proof import went_out

    assert went_out({"up"}, 0.0, 5.0, 1.0)  # down, out through the bottom
    assert not went_out({"up"}, 0.0, 0.2, 1.0)  # resting on the bottom border
    assert not went_out({"right"}, 0.0, 9.0, 1.0)  # stroking down along the left border
    assert went_out({"right"}, -3.0, 0.0, 1.0)  # out through the left border


def test_came_back_needs_the_exit_border_a_rise_and_the_hands_size() -> None:
    from fogpilot.services.gesture.first_proof import came_back

    band = (0.5, 2.0)
    assert came_back({"up"}, {"up"}, (0.0, -3.0), 500.0, 500.0, band)  # rising in
    assert not came_back({"up"}, {"right"}, (0.0, -3.0), 500.0, 500.0, band)  # other border
    assert not came_back({"up"}, {"up"}, (4.0, -1.0), 500.0, 500.0, band)  # walking along
    assert not came_back({"up"}, {"up"}, (0.0, -3.0), 2000.0, 500.0, band)  # a walker
    assert not came_back({"up"}, {"up"}, (0.0, -3.0), 500.0, None, band)  # no hand known
