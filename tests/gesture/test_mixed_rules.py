"""Rules for clips that combine difficulties (``mixed``): a background count that a lone
miss halves (steady.py), a track stuck on a speck (speck.py), a stroke that ends when its
object turns suspect and no re-entry report for a creeping track (suspects.py), an object
apart from the glove that is no clutter around it (apart.py)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.apart import apart_pixels
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.speck import outgrown
from fogpilot.services.gesture.steady import matched_for
from fogpilot.services.gesture.suspects import ends_on_suspect, moved_along
from fogpilot.services.gesture.track import Track, TrackConfig

BLUE = (170, 60, 20)  # BGR, a saturated blue


def _count(matches: list[bool], leak: bool, free: bool = True) -> list[int]:
    """The count of one pixel over frames where it matched (True) or not."""
    stable = np.zeros((1, 1), np.uint8)
    keep = np.full((1, 1), 255 if free else 0, np.uint8)
    out = []
    for m in matches:
        stable = matched_for(stable, np.full((1, 1), 255 if m else 0, np.uint8), keep, leak)
        out.append(int(stable[0, 0]))
    return out


def test_a_lone_miss_halves_the_count_instead_of_clearing_it() -> None:
    frames = [True] * 15 + [False] + [True] * 12
    assert _count(frames, leak=False)[-1] == 12  # started over
    assert _count(frames, leak=True)[-1] == 7 + 12  # 15 -> 7, then 12 more
    assert max(_count([True] * 15 + [False] + [True] * 13, leak=True)) >= 20


def test_a_covered_pixel_still_drops_to_zero_within_a_few_frames() -> None:
    counts = _count([True] * 20 + [False] * 5, leak=True)
    assert counts[19] == 20 and counts[-1] == 0


def test_the_count_does_not_grow_where_learning_is_frozen() -> None:
    assert _count([True] * 5, leak=True, free=False) == [0] * 5


def test_a_speck_is_outgrown_by_a_moving_blob_several_times_its_area_not_a_suspect() -> None:
    assert outgrown(50.0, 400.0, 200, suspect=False, ratio=3.0)
    assert not outgrown(50.0, 400.0, 200, suspect=True, ratio=3.0)  # a walker in through
    assert not outgrown(50.0, 100.0, 80, suspect=False, ratio=3.0)  # the plain rule's
    assert not outgrown(50.0, 400.0, 50, suspect=False, ratio=3.0)  # hardly moves
    assert not outgrown(50.0, 400.0, 200, suspect=False, ratio=0.0)  # off


def _speck_challenge(cfg: RobustConfig, proven: bool = False) -> tuple[bool, float | None]:
    """A track on a 20 px speck that taught its size as the seen one; a 400 px blob
    moves beside it for three frames. (gave way, seen size after)."""
    det = RobustDetector(cfg=cfg)
    det.seen_before, det.seen_area = None, 20.0
    t = Track(40.0, 40.0, 20.0, TrackConfig())
    t.proven = proven
    motion = np.zeros((240, 320), np.uint8)
    gone = False
    for k in range(3):
        x0 = 200 + 4 * k
        motion[:] = 0
        motion[100:120, x0 : x0 + 20] = 255
        blob = _Blob(1, x0 + 10.0, 110.0, 400.0, x0, 100, 20, 20)
        gone = det._challenged([blob], t, (240, 320), motion)
    return gone, det.seen_area


def test_a_track_on_a_speck_gives_way_to_a_hand_ten_times_its_size() -> None:
    assert _speck_challenge(RobustConfig()) == (True, None)  # and the speck's size is gone
    assert _speck_challenge(RobustConfig(speck_ratio=0.0)) == (False, 20.0)
    # a track that made a stroke is the hand: a bigger mover does not take its place
    assert _speck_challenge(RobustConfig(), proven=True)[0] is False


def test_a_suspect_objects_stroke_ends_but_a_reentry_report_does_not() -> None:
    assert ends_on_suspect(True, replaying=False)
    assert not ends_on_suspect(True, replaying=True)
    assert not ends_on_suspect(False, replaying=False)


def _mover_raws(cfg: RobustConfig) -> list[str]:
    """A hand-sized blue blob appears mid-view already moving right, then rests."""
    rng = np.random.default_rng(0)
    base = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    det = RobustDetector(cfg=cfg)
    raws = []
    for i in range(60):
        img = base.copy()
        if i >= 25:
            x = 150 + 7 * min(i - 25, 20)
            cv2.ellipse(img, (x, 240), (40, 30), 0, 0, 360, BLUE, -1)
        raws.append(det.process(img).raw)
    return raws


def test_a_glove_first_seen_moving_keeps_its_stroke() -> None:
    """Suspect only for moving steadily since it appeared (not in through the border,
    not off a walker), a glove keeps the stroke it began: its object had no chance to
    stand still first."""
    kept = _mover_raws(RobustConfig())
    assert kept == _mover_raws(RobustConfig(suspect_ends=False))
    assert kept.count("right") >= 10


def test_a_track_that_crept_into_its_onset_is_no_reentry() -> None:
    for flag, expect in ((True, None), (False, ("up", 0))):
        det = RobustDetector(cfg=RobustConfig(reentry_drift=flag))
        t = Track(100.0, 200.0, 400.0, TrackConfig())
        t.via_border = True
        det.entry_dirs = {"up"}
        det.drift.run = det.cfg.onset_drift  # crept steadily that many frames
        det._defer(t, "up", (240, 320))
        assert t.deferred == expect


def _labelled(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask, 8, cv2.CV_32S)
    return labels, stats


def test_a_big_object_clear_of_the_glove_is_no_clutter_specks_and_a_touching_one_are() -> None:
    mask = np.zeros((240, 320), np.uint8)
    cv2.circle(mask, (100, 120), 15, 255, -1)  # the glove, ~700 px
    ring, window = (40, 60, 161, 181), (85, 105, 116, 136)
    apart = mask.copy()
    cv2.ellipse(apart, (175, 120), (30, 40), 0, 0, 360, 255, -1)  # a bag beside it
    labels, stats = _labelled(apart)
    assert apart_pixels(labels, stats, ring, window, 700.0) > 500
    specks = mask.copy()
    for k in range(12):  # a cloud of noise fragments around it
        cv2.circle(specks, (50 + 9 * k, 70), 2, 255, -1)
    labels, stats = _labelled(specks)
    assert apart_pixels(labels, stats, ring, window, 700.0) == 0
    touching = mask.copy()
    cv2.ellipse(touching, (140, 120), (30, 40), 0, 0, 360, 255, -1)  # reaches the window
    labels, stats = _labelled(touching)
    assert apart_pixels(labels, stats, ring, window, 700.0) == 0


def test_a_held_back_stroke_is_reported_only_the_way_the_track_went() -> None:
    assert moved_along("up", 2.0, -16.0, 9.0, 1.4)  # rose 16 px, 2 across
    assert not moved_along("up", 146.0, 3.0, 9.0, 1.4)  # went right: no "up"
    assert not moved_along("up", 0.0, -5.0, 9.0, 1.4)  # hardly moved
    assert not moved_along("left", 20.0, 0.0, 9.0, 1.4)  # the other way
