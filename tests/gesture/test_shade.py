"""Cloud shadows (shade.py): the background compared after a local gain field."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.shade import ShadeConfig, shade_field, shade_grid, shaded

BOOK = (160, 70, 30)  # BGR, a saturated blue (glove-coloured)


def _wall(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.clip(rng.normal(120, 6, (240, 320, 3)), 0, 255).astype(np.uint8)


def _shadow(t: int, w: int = 320, h: int = 240, depth: float = 0.5) -> np.ndarray:
    """A smooth gain field (1 - depth at the shadow's core) whose core swings to and fro
    across the middle of the view (over the book of ``_scene``), up to 4 px per frame."""
    cx = 215.0 + 60.0 * np.sin(t / 15.0)
    xs = np.arange(w, dtype=np.float32)[None, :]
    ys = np.arange(h, dtype=np.float32)[:, None]
    core = np.exp(-((xs - cx) ** 2) / (2 * 60.0**2) - (ys - 120) ** 2 / 8e3)
    return (1.0 - depth * core).astype(np.float32)


def _apply(img: np.ndarray, gain: np.ndarray) -> np.ndarray:
    out: np.ndarray = cv2.multiply(img, cv2.merge([gain, gain, gain]), dtype=cv2.CV_8U)
    return out


def test_the_grid_recovers_a_smooth_gain_field() -> None:
    ref = _wall()
    gain = _shadow(0)
    frame = _apply(ref, gain)
    usable = np.full(ref.shape[:2], 255, np.uint8)
    grid = shade_grid(frame, ref, usable, ShadeConfig())
    assert grid is not None and grid.shape == (30, 40)
    truth = cv2.resize(gain, (40, 30), interpolation=cv2.INTER_AREA)
    truth /= float(np.median(truth))  # the field's variation: its level is the frame's gain
    assert float(np.max(np.abs(grid - truth))) < 0.08
    assert float(grid.min()) < 0.6  # the shadow's core is found, not smoothed away


def test_pixels_not_usable_do_not_set_the_gain() -> None:
    """A bright object in front (not matched last frame: excluded) leaves its cell at the
    gain of its surroundings, here none."""
    ref = _wall()
    frame = ref.copy()
    cv2.rectangle(frame, (60, 40), (200, 160), (250, 250, 250), -1)
    usable = np.full(ref.shape[:2], 255, np.uint8)
    usable[40:161, 60:201] = 0
    assert shade_field(frame, ref, usable, ShadeConfig()) is None  # no shade at all
    usable[:] = 255  # counted, the object would have been read as light
    assert shade_field(frame, ref, usable, ShadeConfig()) is not None


def test_the_shaded_reference_matches_the_shadowed_frame() -> None:
    frame = _apply(_wall(), _shadow(0))
    # the reference at the frame's gain (what the background compares with)
    ref = cv2.convertScaleAbs(_wall(), alpha=float(frame.mean() / _wall().mean()))
    usable = np.full(ref.shape[:2], 255, np.uint8)
    field = shade_field(frame, ref, usable, ShadeConfig())
    assert field is not None
    before = cv2.absdiff(frame, ref).max(axis=2)
    after = cv2.absdiff(frame, shaded(ref, field)).max(axis=2)
    assert np.percentile(before, 95) > 30
    assert np.percentile(after, 95) < 12


def _scene(t: int) -> np.ndarray:
    img = _wall()
    cv2.rectangle(img, (180, 70), (250, 160), BOOK, -1)
    return _apply(img, _shadow(t))


def _book_in_mask(cfg: RobustConfig) -> float:
    """Mean fraction of the book's pixels left in the glove mask over the last second of
    four seconds of a shadow drifting over it (nothing else moves)."""
    det = RobustDetector(cfg=cfg)
    left = []
    for t in range(120):
        res = det.process(_scene(t))
        if t >= 90:
            left.append(float(np.mean(res.mask[75:155, 185:245] > 0)))
    return float(np.mean(left))


def test_a_still_book_under_a_drifting_shadow_is_mostly_learned() -> None:
    """With the field the shadowed book drops out of the mask for the most part: at
    most half the share of its pixels left without it (the reason for the mechanism:
    with only the frame's gain it differs from its background while the shadow moves
    over it and is never learned)."""
    on = _book_in_mask(dataclasses.replace(RobustConfig(), bg_shade=True))
    off = _book_in_mask(RobustConfig(bg_shade=False))
    assert off > 0.2
    assert on < 0.5 * off


def test_a_glove_moving_under_the_drifting_shadow_is_whole() -> None:
    """The glove's own pixels set no gain (they differ or move): under the same shadow a
    blue disc sliding to and fro is found at its full size, frame after frame."""
    det = RobustDetector(cfg=RobustConfig(bg_shade=True))
    glove = (170, 60, 20)
    results = []
    for t in range(120):
        img = _wall()
        x = 110 + 40 * np.sin(t / 8.0)
        cv2.circle(img, (int(x), 150), 18, glove, -1)
        results.append(det.process(_apply(img, _shadow(t))))
    late = [r for r in results[-40:] if r.found]
    disc = np.pi * 18**2
    assert len(late) >= 36
    assert all(0.5 * disc < r.area < 1.6 * disc for r in late)
