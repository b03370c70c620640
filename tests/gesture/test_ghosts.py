"""Ghosts: a blue object that something covered while the background was learned (the
arm at the start, the hand's own start position) and that is uncovered later. Still and
glove-coloured outside the tracked glove for ``bg_ghost`` frames, where the tracked
glove was a moment ago (``bg_ghost_recent``), it is background."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.ghosts import covered_by

ON = RobustConfig(bg_ghost=10)

BOOK = (160, 70, 30)  # BGR, a blue book
SLEEVE = (60, 90, 130)  # a brown sleeve (not glove-coloured)
BOOK_BOX = (340, 150, 520, 330)  # x0, y0, x1, y1 (px, full frame)


def _scene(sleeve: bool, rng_seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(rng_seed)
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    x0, y0, x1, y1 = BOOK_BOX
    cv2.rectangle(img, (x0, y0), (x1, y1), BOOK, -1)
    if sleeve:  # an arm lying across the book's middle
        cv2.rectangle(img, (300, 210), (560, 270), SLEEVE, -1)
    return img


def _book_mask_px(det: RobustDetector, mask: np.ndarray) -> int:
    """Glove-candidate pixels (analysis image) on the book."""
    k = mask.shape[1] / 640
    x0, y0, x1, y1 = (int(v * k) for v in BOOK_BOX)
    return int(cv2.countNonZero(mask[y0:y1, x0:x1]))


def _uncover(cfg: RobustConfig, covered: int, after: int, covered_first: bool = True) -> int:
    """The sleeve lies on the book for ``covered`` frames (from the first frame, or from
    frame 30 on a book already known), then is gone; glove-candidate pixels on the book
    ``after`` frames later."""
    det = RobustDetector(cfg=cfg)
    frames = [] if covered_first else [_scene(False)] * 30
    frames += [_scene(True)] * covered + [_scene(False)] * after
    mask = None
    for f in frames:
        mask = det.process(f).mask
    assert mask is not None
    return _book_mask_px(det, mask)


def test_a_book_uncovered_by_an_arm_that_rested_at_the_start_soon_becomes_background() -> None:
    """The arm rested for 30 frames from the start: it is the known background there.
    The band of book it uncovers is glove-coloured and differs from that background; it
    was a glove-coloured ghost for ``bg_replace`` (90) frames and merged with the hand.
    (Here a track is acquired on the band as it appears, and shields it until it has
    stood still for a second, ~30 frames: then ``bg_ghost`` frames more.)"""
    on = ON
    n = 30 + on.bg_ghost + 5
    assert _uncover(on, 30, n) == 0
    assert _uncover(RobustConfig(bg_ghost=0), 30, n) > 1000


def test_an_arm_resting_on_a_known_book_is_not_learned_as_background() -> None:
    """Only glove-coloured pixels are learned fast: an arm (any colour but the glove's)
    resting on a book between strokes stays foreground, so the book is background again
    the moment the arm moves off (learned fast, the arm left a ghost of the book)."""
    band = 130 * 30  # the sleeve over the book, analysis px (2880 of them on the mask)
    # at most the sleeve's blurred rim (its blend with the book is glove-coloured)
    assert _uncover(ON, 30, 1, covered_first=False) < 0.1 * band
    # (no track covered the arm here: ``bg_ghost_recent`` alone keeps it too, so it is
    # off for this check of the colour rule)
    off = RobustConfig(bg_ghost=10, bg_ghost_colour=False, bg_ghost_recent=0)
    assert _uncover(off, 30, 1, covered_first=False) > 0.6 * band


def test_sensor_noise_in_a_dim_scene_replaces_no_background() -> None:
    """A dim, noisy, still scene: noise makes pixels differ from the background now and
    then, never still and different for ``bg_ghost`` frames in a row."""
    det = RobustDetector(cfg=ON)
    rng = np.random.default_rng(1)
    base = np.zeros((480, 640, 3), np.float32) + 22.0
    x0, y0, x1, y1 = BOOK_BOX
    base[y0:y1, x0:x1] = (40.0, 18.0, 8.0)  # a dim blue book
    peak = 0
    for _ in range(120):
        frame = np.clip(base + rng.normal(0, 5, base.shape), 0, 255).astype(np.uint8)
        det.process(frame)
        assert det.background.ghost is not None
        peak = max(peak, int(det.background.ghost.max()))
    assert peak < det.cfg.bg_ghost


def _walker_mask_px(cfg: RobustConfig) -> int:
    """A person in a blue shirt walks across at 2 px/frame for 80 frames: its mask area
    (analysis px) then."""
    det = RobustDetector(cfg=cfg)
    rng = np.random.default_rng(0)
    wall = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    mask = None
    x = 150.0
    for i in range(110):
        img = wall.copy()
        if i >= 30:
            x += 2.0
        cv2.ellipse(img, (int(x), 240), (60, 100), 0, 0, 360, BOOK, -1)
        mask = det.process(img).mask
    assert mask is not None
    return int(cv2.countNonZero(mask))


def test_a_walker_in_a_uniform_shirt_is_not_learned_as_background() -> None:
    """Pixel by pixel the inside of a uniformly coloured shirt does not change while
    its wearer walks; learned, the walker broke up into fragments moving at its edges
    (seed 703: wrong commands). Only objects that stood still as a whole are learned:
    the walker's mask is what it is without the ghost rule."""
    px = _walker_mask_px(ON)
    assert px == _walker_mask_px(RobustConfig(bg_ghost=0))
    assert _walker_mask_px(RobustConfig(bg_ghost=10, bg_ghost_objects=False)) < 0.85 * px


def test_covered_by_is_the_union_of_the_boxes() -> None:
    m = covered_by((10, 12), [(1, 2, 4, 5), None, (3, 4, 6, 8)])
    assert m.dtype == np.uint8 and m.shape == (10, 12)
    assert cv2.countNonZero(m) == 3 * 3 + 3 * 4 - 1  # two boxes overlapping in one px
    assert m[2, 1] == 255 and m[7, 5] == 255 and m[0, 0] == 0 and m[4, 5] == 255
