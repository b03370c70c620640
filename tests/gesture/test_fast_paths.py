"""The detector's cheaper per-frame forms give the same images as the plain ones they
replaced (random images, thresholds on and between grey levels, at and past the ends)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from fogpilot.services.gesture import detector
from fogpilot.services.gesture.background import channel_max, set_where, within
from fogpilot.services.gesture.detector import (
    RobustConfig,
    RobustDetector,
    _Components,
    _components,
    _member,
)
from fogpilot.services.gesture.fragments import labels_in
from fogpilot.services.gesture.segment import sample4

THRESHOLDS = (-3.0, 0.0, 0.5, 17.0, 18.0, 18.7, 54.2, 254.0, 254.9, 255.0, 300.0)


def _diff(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (61, 83, 3), dtype=np.uint8)
    img[:20] //= 8  # many small differences, like a matching background
    return img


def test_channel_max_is_the_largest_channel() -> None:
    img = _diff(1)
    assert np.array_equal(channel_max(img), img.max(axis=2))
    view = img[::4, ::4]  # a strided sample, as the noise estimate takes it
    assert np.array_equal(channel_max(view), view.max(axis=2))


@pytest.mark.parametrize("thr", THRESHOLDS)
def test_within_is_the_complement_of_the_max_channel_threshold(thr: float) -> None:
    img = _diff(2)
    fg = cv2.threshold(img.max(axis=2), thr, 255, cv2.THRESH_BINARY)[1]
    assert np.array_equal(within(img, thr), cv2.bitwise_not(fg))


def _old_colour_motion(
    small: np.ndarray, prev: np.ndarray, grey_diff: np.ndarray, w: float, thr: float
) -> np.ndarray:
    """The colour motion as it was computed before: the weighted largest channel
    difference, at least the grey one's, thresholded."""
    db, dg, dr = cv2.split(cv2.absdiff(small, prev))
    colour = cv2.convertScaleAbs(cv2.max(cv2.max(db, dg), dr), alpha=w)
    return cv2.threshold(cv2.max(colour, grey_diff), thr, 255, cv2.THRESH_BINARY)[1]


@pytest.mark.parametrize("weight", (0.5, 0.37, 1.0, 1.3, -0.5))
@pytest.mark.parametrize("thr", THRESHOLDS + (6.3, 7.0, 7.5))
def test_colour_motion_is_the_weighted_largest_difference_thresholded(
    weight: float, thr: float
) -> None:
    rng = np.random.default_rng(3)
    prev = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    step = rng.integers(-40, 41, prev.shape)
    small = np.clip(prev.astype(int) + step, 0, 255).astype(np.uint8)
    det = RobustDetector(cfg=RobustConfig(motion_colour_weight=weight, flicker_comp=False))
    grey = cv2.absdiff(
        cv2.cvtColor(small, cv2.COLOR_BGR2GRAY), cv2.cvtColor(prev, cv2.COLOR_BGR2GRAY)
    )
    new = cv2.bitwise_or(
        cv2.threshold(grey, thr, 255, cv2.THRESH_BINARY)[1], det._colour_moving(small, prev, thr)
    )
    assert np.array_equal(new, _old_colour_motion(small, prev, grey, weight, thr))


@pytest.mark.parametrize("seed", (4, 5, 6))
def test_set_where_is_a_masked_copy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    dst = (rng.random((40, 50, 3)) * 255).astype(np.float32)
    src = rng.integers(0, 256, dst.shape, dtype=np.uint8)
    where = np.zeros(dst.shape[:2], np.uint8)
    if seed != 6:  # (seed 6: an empty mask)
        where[rng.integers(0, 40, 30), rng.integers(0, 50, 30)] = 255
    expected = dst.copy()
    np.copyto(expected, src.astype(np.float32), where=where[:, :, None] > 0)
    set_where(dst, src, where)
    assert np.array_equal(dst, expected)


def _labelled(seed: int) -> _Components:
    rng = np.random.default_rng(seed)
    mask = (rng.random((60, 80)) > 0.8).astype(np.uint8) * 255
    return _components(mask)


@pytest.mark.parametrize("seed", (7, 8))
def test_labels_in_is_np_unique(seed: int) -> None:
    labels = _labelled(seed).labels
    for region in (labels, labels[10:30, 5:45], labels[0:0, 0:5], labels[::3, ::2]):
        assert np.array_equal(labels_in(region), np.unique(region))


@pytest.mark.parametrize("seed", (9, 10))
def test_member_is_np_isin(seed: int) -> None:
    comps = _labelled(seed)
    ids = labels_in(comps.labels[20:40, 20:50])
    ids = ids[ids > 0]
    box = (15, 12, 61, 47)
    expected = np.isin(comps.labels[12:47, 15:61], ids).astype(np.uint8) * 255
    assert len(ids) > 1 and np.array_equal(_member(comps, ids, box), expected)


def _flickering(n: int, width: int) -> list[np.ndarray]:
    """A textured wall under flickering light with a blue disc sweeping across it."""
    rng = np.random.default_rng(11)
    wall = rng.normal(120, 8, (width * 3 // 4, width, 3))
    out = []
    for i in range(n):
        img = np.clip(wall * (1.0 + 0.25 * np.sin(i * 2.1)), 0, 255).astype(np.uint8)
        x = int(width * (0.3 + 0.3 * np.sin(i / 5.0)))
        cv2.circle(img, (x, width // 3), width // 20, (170, 60, 20), -1)
        out.append(img)
    return out


def _motions(frames: list[np.ndarray], reuse: bool) -> list[bytes]:
    """The motion masks of a detector over analysis-size ``frames``, handed over as they
    are or copied into one buffer the caller reuses (the detector keeps last frame's
    image: a reused buffer is then this frame's too)."""
    det = RobustDetector()
    buf = np.empty_like(frames[0])
    out = []
    for f in frames:
        if reuse:
            np.copyto(buf, f)
        moving = det._motion(buf if reuse else f)
        out.append(b"" if moving is None else moving.tobytes())
    return out


@pytest.mark.parametrize("reuse", [False, True])
def test_last_frames_means_kept_give_the_motion_of_means_taken_again(
    monkeypatch: pytest.MonkeyPatch, reuse: bool
) -> None:
    frames = _flickering(24, 320)
    kept = _motions(frames, reuse)
    monkeypatch.setattr(detector, "_mean_again", lambda img, now, kept: cv2.mean(img))
    assert kept == _motions(frames, reuse)
    assert len(set(kept)) > 10  # (the masks do change)


@pytest.mark.parametrize(
    "shape", [(240, 320, 3), (480, 640, 3), (4, 8, 3), (239, 318, 3), (240, 320)]
)
def test_sample4_is_every_fourth_pixel(shape: tuple[int, ...]) -> None:
    img = np.random.default_rng(12).integers(0, 256, shape, dtype=np.uint8)
    out = sample4(img)
    assert out.flags["C_CONTIGUOUS"] and np.array_equal(out, img[::4, ::4])
