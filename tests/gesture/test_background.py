"""The robust detector's background model and track identity on hand-made scenes."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _components, _label
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter
from fogpilot.services.gesture.track import Track, TrackConfig
from fogpilot.services.gesture.types import FrameResult

GLOVE = (170, 60, 20)  # BGR, a saturated blue
BOOK = (160, 70, 30)  # nearly the same blue


def _frame(x: float, y: float = 240.0, book: bool = True) -> np.ndarray:
    """Grey textured wall, a still blue book and a blue disc (the glove) at (x, y)."""
    rng = np.random.default_rng(0)  # the same texture every frame: only the glove moves
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    if book:
        cv2.rectangle(img, (340, 150), (520, 330), BOOK, -1)
    cv2.circle(img, (int(x), int(y)), 30, GLOVE, -1)
    return img


def _run(det: RobustDetector, xs: list[float], book: bool = True) -> list[FrameResult]:
    return [det.process(_frame(x, book=book)) for x in xs]


def _sweep(n: int) -> list[float]:
    """The glove sliding along the book's left edge and back (it touches the book)."""
    return [300.0 + 25.0 * np.sin(i / 6.0) for i in range(n)]


def test_a_still_book_touching_the_glove_becomes_background() -> None:
    """Once the book is known background, the glove's blob is the glove alone: its area is
    the disc's (~2800 px^2), not the disc plus the book (~32000 px^2)."""
    results = _run(RobustDetector(), _sweep(90))
    late = [r for r in results[-30:] if r.found]
    assert len(late) >= 25
    disc = np.pi * 30**2
    assert all(0.4 * disc < r.area < 2.0 * disc for r in late)
    assert not any(r.ambiguous for r in late)


@pytest.mark.xfail(strict=True, reason="known limitation, see the detector's docstring")
def test_a_glove_resting_before_it_was_ever_tracked_is_whole_once_it_moves() -> None:
    """A glove that rests (untracked) for the 20 frames that make pixels background is
    part of the background where it rested; moving off only partly, its overlap with that
    spot stays invisible and the blob is a fragment (seen on a synth 'fast' clip of seed
    2000 whose hand rested at the start). Not solved yet."""
    results = _run(RobustDetector(), [300.0] * 30 + _sweep(60))
    late = [r for r in results[-30:] if r.found]
    disc = np.pi * 30**2
    assert len(late) >= 25 and all(0.4 * disc < r.area < 2.0 * disc for r in late)


def test_without_the_background_model_the_book_merges_with_the_glove() -> None:
    """The same scene with the model off: the mask joins glove and book (the reason for
    the model), so the detector cannot measure the glove on its own."""
    cfg = dataclasses.replace(RobustConfig(), background=False)
    results = _run(RobustDetector(cfg=cfg), _sweep(90))
    late = [r for r in results[-30:] if r.found]
    disc = np.pi * 30**2
    assert not late or any(r.ambiguous or r.area > 2.0 * disc for r in late)


def test_a_resting_tracked_glove_does_not_fade_into_the_background() -> None:
    """The background is not learned under a confirmed track: a glove that moved, then
    rests for 4 s (longer than the 20 frames that make a pixel background), stays found."""
    xs = [150.0 + 4.0 * i for i in range(20)] + [226.0] * 120
    results = _run(RobustDetector(), xs, book=False)
    assert all(r.found for r in results[-100:])
    assert all(abs(r.x - 226.0) < 6 for r in results[-100:])


def test_a_sunlit_glove_whose_blue_clipped_is_segmented() -> None:
    """Strong sun clips the blue channel first while green keeps rising: the glove turns
    pale cyan (hue ~92, saturation ~70). Near the clipping level it is still the glove;
    a pale grey wall and a white sleeve are not."""
    img = np.full((240, 320, 3), (228, 224, 230), np.uint8)  # a pale, sunlit wall
    cv2.rectangle(img, (40, 60), (70, 230), (245, 245, 245), -1)  # a white sleeve
    cv2.circle(img, (160, 120), 25, (250, 238, 180), -1)  # the washed-out glove
    seg = Segmenter(GloveConfig()).segment(img)
    disc, near = np.zeros((240, 320), np.uint8), np.zeros((240, 320), np.uint8)
    cv2.circle(disc, (160, 120), 22, 255, -1)  # inside the glove's edge
    cv2.circle(near, (160, 120), 28, 255, -1)  # the glove and its edge
    assert cv2.countNonZero(cv2.bitwise_and(seg.mask, disc)) > 0.9 * cv2.countNonZero(disc)
    assert cv2.countNonZero(cv2.bitwise_and(seg.mask, cv2.bitwise_not(near))) < 50
    plain = Segmenter(GloveConfig(), SegmentConfig(clip_val=256)).segment(img)
    assert cv2.countNonZero(cv2.bitwise_and(plain.mask, disc)) < 0.1 * cv2.countNonZero(disc)


def test_a_glove_in_a_cloud_of_glove_coloured_fragments_makes_no_onset() -> None:
    """Noise fragments of a large dim mover (or an arm's ghost on a blue shirt) come in
    clouds whose centres wander with the cloud; a glove stands alone."""
    det = RobustDetector()
    t = Track(160.0, 120.0, np.pi * 15**2, TrackConfig())
    alone = np.zeros((240, 320), np.uint8)
    cv2.circle(alone, (160, 120), 15, 255, -1)
    assert det._isolated(alone, t)
    cloud = alone.copy()
    rng = np.random.default_rng(0)
    for x, y in rng.uniform((110, 70), (210, 170), (60, 2)).astype(int):
        cv2.circle(cloud, (int(x), int(y)), 3, 255, -1)
    cv2.circle(cloud, (160, 120), 15, 255, -1)
    assert not det._isolated(cloud, t)


def test_only_a_track_that_made_a_stroke_teaches_the_hand_size() -> None:
    """A still flag acquired before the background was known (or a resting hand's
    fragment) never defines the hand, which would gate the real hand out; it still
    keeps a much bigger blob from being acquired."""
    det = RobustDetector()
    det.frames = det.cfg.bg_static
    flag = Track(100.0, 100.0, 1300.0, TrackConfig())
    flag.age = 10
    for _ in range(5):
        det._remember_size(flag, ambiguous=False)
    assert det.hand_area is None and det.seen_area == pytest.approx(1300.0)
    flag.proven = True  # the same blob, once it made a stroke
    det._remember_size(flag, ambiguous=False)
    assert det.hand_area == pytest.approx(1300.0)


def _grow(blind: bool) -> tuple[bool, Track]:
    """A settled 400 px^2 track, nothing proven yet, whose blob grows into empty pixels
    (no merge) to 3000 px^2; returns whether it is still followed, and the track."""
    det = RobustDetector()
    det.seen_area = 400.0
    edge = np.zeros((240, 320), np.uint8)
    cv2.rectangle(edge, (0, 100), (19, 119), 255, -1)  # 400 px^2 at the border
    grown = edge.copy()
    cv2.rectangle(grown, (0, 80), (49, 139), 255, -1)  # 3000 px^2
    det.prev_labels = cv2.connectedComponents(edge, connectivity=8)[1]
    t = Track(10.0, 110.0, 400.0, TrackConfig())
    t.age, t.ids, t.blind = 10, {1}, blind
    win, _ = det._follow(grown, _components(grown), t)
    return win is not None, t


def test_a_track_acquired_before_the_background_was_known_does_not_grow_with_a_walker() -> None:
    """Before the background is known every blue pixel may be glove, and the track may sit
    on the leading edge of a blue walker (synth seed 301, a mixed clip: it grew with the
    walker, made its "stroke", taught the walker's size as the hand's and sent 6 wrong
    commands). With no hand proven, its own settled size bounds its growth; a track
    acquired later is a hand filling out of the background it rested into, and grows."""
    followed, t = _grow(blind=True)
    assert not followed and t.missed > t.cfg.max_missed  # dropped, not coasting
    followed, t = _grow(blind=False)
    assert followed and t.area > 400.0


def _dim_frame(x: float, t: int) -> np.ndarray:
    """A dark room (grey 8, a little lighter above) with sensor noise, and a dark blue
    glove whose grey level differs from the wall by ~12: less than the lit-scene motion
    threshold (14)."""
    rng = np.random.default_rng(t)
    img = np.full((480, 640, 3), 8, np.uint8)
    cv2.rectangle(img, (0, 0), (640, 200), (30, 34, 36), -1)
    cv2.circle(img, (int(x), 300), 35, (62, 18, 8), -1)
    return np.clip(img + rng.normal(0, 5, img.shape), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("exposure", [True, False])
def test_a_dim_glove_moves_once_the_motion_threshold_follows_the_exposure(
    exposure: bool,
) -> None:
    """The segmenter lifts the dim scene ~4x; the motion threshold is divided by that gain
    (above the noise), so the moving glove is acquired and its stroke seen. With the
    lit-scene threshold the glove never "moves" and is never acquired. (On the grey
    difference alone: the colour one, ``motion_colour``, sees this dark blue glove on
    its grey wall move at any threshold.)"""
    cfg = dataclasses.replace(RobustConfig(), motion_exposure=exposure, motion_colour=False)
    det = RobustDetector(cfg=cfg)
    # A stroke of 24 frames (0.8 s) between two rests: a hand's, not a passer's (a blob
    # moving steadily for longer than a stroke lasts is taken for a walker, objects.py).
    xs = [150.0] * 10 + [150.0 + 6.0 * i for i in range(1, 25)] + [294.0] * 10
    results = [det.process(_dim_frame(x, i)) for i, x in enumerate(xs)]
    assert float(det.seg.gains.mean()) > 3.0
    stroke = [r.raw for r in results[10:34]]
    if exposure:
        assert stroke.count("right") >= 18 and {r.raw for r in results} <= {"right", "none"}
    else:
        assert not any(r.found for r in results)


def test_a_track_once_ambiguous_does_not_teach_the_seen_size() -> None:
    """A fragment or a ghost (a blue band the arm uncovered) merges with what surrounds
    it and is followed between ambiguous frames; with ``seen_clean`` it never teaches
    ``seen_area`` (a tenth of the hand's, which gated the real hand out for 3 s),
    while a track never ambiguous still does."""
    for clean in (True, False):
        det = RobustDetector(cfg=RobustConfig(seen_clean=clean))
        det.frames = det.cfg.bg_static
        ghost = Track(100.0, 100.0, 120.0, TrackConfig())
        ghost.age = 10
        det._remember_size(ghost, ambiguous=True)
        for _ in range(5):
            det._remember_size(ghost, ambiguous=False)
        assert (det.seen_area is None) == clean
    det = RobustDetector(cfg=RobustConfig(seen_clean=True))
    det.frames = det.cfg.bg_static
    hand = Track(100.0, 100.0, 1000.0, TrackConfig())
    hand.age = 10
    det._remember_size(hand, ambiguous=False)
    assert det.seen_area == pytest.approx(1000.0)


def _uncovered_book_foreground(cfg: RobustConfig, frames: int) -> int:
    """Foreground pixels (of 90x90) on a blue book that an arm covered in the first
    frame the detector saw, ``frames`` frames after the arm moved off it."""
    rng = np.random.default_rng(0)
    wall = np.clip(rng.normal(120, 6, (240, 320, 3)), 0, 255).astype(np.uint8)
    scene = wall.copy()
    cv2.rectangle(scene, (170, 75), (259, 164), BOOK, -1)
    covered = scene.copy()
    cv2.rectangle(covered, (150, 60), (280, 180), (90, 110, 150), -1)  # a sleeve
    det = RobustDetector(cfg=cfg)
    det._foreground(covered)
    fg = None
    for _ in range(frames):
        fg = det._foreground(scene)
    assert fg is not None
    return int(cv2.countNonZero(fg[75:165, 170:260]))


def test_a_blue_book_the_arm_uncovered_soon_becomes_background() -> None:
    """The first frame is only a guess at the background: where the arm covered a blue
    book then, the book differed from the guess and stayed a glove-coloured band for
    ``bg_replace`` (90) frames. Not known yet, it is replaced after
    ``bg_replace_unknown`` frames and known background ``bg_static`` frames later."""
    quick = RobustConfig(bg_replace_unknown=15)
    slow = RobustConfig(bg_replace_unknown=0)
    n = 15 + quick.bg_static + 2
    assert _uncovered_book_foreground(quick, n) == 0
    assert _uncovered_book_foreground(slow, n) == 90 * 90


def test_fast_labelling_gives_opencvs_default_labels() -> None:
    """The detector's BBDT labelling is a drop-in for OpenCV's default: same labels in
    the same order, stats and centroids, on masks of blobs, specks and touching shapes."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        mask = np.zeros((240, 320), np.uint8)
        for _ in range(int(rng.integers(1, 12))):
            centre = (int(rng.integers(0, 320)), int(rng.integers(0, 240)))
            axes = (int(rng.integers(1, 40)), int(rng.integers(1, 40)))
            cv2.ellipse(mask, centre, axes, float(rng.uniform(0, 180)), 0, 360, 255, -1)
        mask[rng.random(mask.shape) < 0.01] = 255  # noise specks
        want = cv2.connectedComponentsWithStats(mask, connectivity=8)
        got = _label(mask)
        assert got[0] == want[0]
        assert np.array_equal(got[1], want[1]) and np.array_equal(got[2], want[2])
        assert np.allclose(got[3], want[3])
