"""The detector's cheaper per-frame forms give the same images as the plain ones they
replaced (random images, thresholds on and between grey levels, at and past the ends)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from fogpilot.services.gesture import detector
from fogpilot.services.gesture.background import any_above, channel_max, set_where, within
from fogpilot.services.gesture.colour import (
    H_BINS,
    S_BINS,
    ColourModel,
    GloveConfig,
    backprojection_luts,
    lut_backprojection,
)
from fogpilot.services.gesture.detector import (
    RobustConfig,
    RobustDetector,
    _Components,
    _components,
    _member,
)
from fogpilot.services.gesture.fragments import labels_in
from fogpilot.services.gesture.mover_colour import dominant_colour
from fogpilot.services.gesture.segment import Segmenter, sample4
from fogpilot.services.gesture.steady import ones_where
from fogpilot.services.gesture.track import Track, TrackConfig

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


@pytest.mark.parametrize("seed", range(8))
def test_lut_backprojection_is_calc_back_project(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    table = np.zeros((H_BINS, S_BINS), np.float32)
    rows = rng.choice(H_BINS, int(rng.integers(1, 16)), replace=False)
    table[rows] = rng.uniform(-40.0, 400.0, (len(rows), S_BINS)).astype(np.float32)
    if seed % 2:
        table[rows] = np.round(table[rows]) + 0.5  # ties at every level
    luts = backprojection_luts(table)
    assert luts is not None
    for shape in ((61, 83, 3), (1, 1, 3), (4, 1, 3), (240, 320, 3)):
        hsv = rng.integers(0, 256, shape, dtype=np.uint8)
        hsv[: shape[0] // 2, :, 0] %= 180  # (hue of a real HSV image; the rest beyond it)
        hue, sat = cv2.extractChannel(hsv, 0), cv2.extractChannel(hsv, 1)
        expected = cv2.calcBackProject([hsv], [0, 1], table, [0, 180, 0, 256], 1.0)
        assert np.array_equal(lut_backprojection(hue, sat, luts), expected)


def test_a_model_of_many_hue_rows_keeps_calc_back_project() -> None:
    model = ColourModel(GloveConfig(hue_lo=0.0, hue_hi=179.0))
    hsv = np.random.default_rng(13).integers(0, 180, (30, 40, 3), dtype=np.uint8)
    assert model._luts is None
    expected = cv2.calcBackProject([hsv], [0, 1], model._table, [0, 180, 0, 256], 1.0)
    assert np.array_equal(model.likelihood(hsv), expected)


def test_the_default_model_is_back_projected_by_lookup_tables_as_it_learns() -> None:
    model = ColourModel(GloveConfig())
    rng = np.random.default_rng(14)
    hsv = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    hsv[:, :, 0] %= 180
    for _ in range(20):  # learned and trusted views: narrowing, a wider learned part
        glove = rng.integers((100, 60, 40), (128, 256, 256), (20, 20, 3)).astype(np.uint8)
        model.learn(glove, np.full((20, 20), 255, np.uint8), trusted=True)
        assert model._luts is not None
        expected = cv2.calcBackProject([hsv], [0, 1], model._table, [0, 180, 0, 256], 1.0)
        assert np.array_equal(model.likelihood(hsv), expected)


@pytest.mark.parametrize("level", (0, 1, 17, 128, 254))
def test_any_above_is_the_complement_of_in_range(level: int) -> None:
    for shape in ((61, 83, 3), (1, 1, 3), (4, 1, 3)):
        img = np.random.default_rng(level).integers(0, 256, shape, dtype=np.uint8)
        img[: shape[0] // 2] //= 8
        expected = cv2.bitwise_not(cv2.inRange(img, (0, 0, 0), (level,) * 3))
        assert np.array_equal(any_above(img, level), expected)


def test_ones_where_added_is_a_masked_add_of_one() -> None:
    rng = np.random.default_rng(15)
    for shape in ((61, 83), (1, 1), (4, 1)):
        count = rng.integers(0, 256, shape, dtype=np.uint8)
        count[0, 0] = 255  # (saturates)
        free = (rng.random(shape) > 0.3).astype(np.uint8) * 255
        expected = count.copy()
        expected[free > 0] = np.minimum(count[free > 0].astype(int) + 1, 255)
        assert np.array_equal(cv2.add(count, ones_where(free)), expected)


def test_the_clipped_test_is_the_three_channel_in_range() -> None:
    seg = Segmenter(GloveConfig())
    rng = np.random.default_rng(16)
    for bright in (0, 200, 255):  # no pixel that bright, some, many
        hsv = rng.integers(0, 256, (50, 70, 3), dtype=np.uint8)
        hsv[:, :, 2] = np.minimum(hsv[:, :, 2], bright)
        cfg = seg.cfg
        lo = (cfg.clip_hue_lo, cfg.clip_sat, cfg.clip_val)
        expected = cv2.inRange(hsv, lo, (int(seg.glove.hue_hi), 255, 255))
        planes = [cv2.extractChannel(hsv, i) for i in range(3)]
        assert np.array_equal(seg._clipped(*planes), expected)


@pytest.mark.parametrize("gain", (1.0, 1.0 + 0.39 / 255, 1.0 - 0.39 / 255, 1.0 + 1e-7))
def test_a_grey_gain_that_is_skipped_leaves_every_level_as_it_is(gain: float) -> None:
    levels = np.arange(256, dtype=np.uint8).reshape(16, 16)
    assert abs(gain - 1.0) * 255.0 < 0.4  # (the detector's test for skipping it)
    assert np.array_equal(cv2.convertScaleAbs(levels, alpha=gain), levels)


def test_the_kept_spread_of_a_still_track_is_the_spread_of_its_centres() -> None:
    rng = np.random.default_rng(17)
    t = Track(50.0, 40.0, 400.0, TrackConfig())
    for i in range(80):
        step = 0.3 if i < 50 else 6.0  # at rest, then moving off
        t.update(t.x + rng.normal(0, step), t.y + rng.normal(0, step), 400.0, size_ok=True)
        for _ in range(2):  # (asked more than once a frame)
            pts = np.asarray(t.recent)
            spread = float(np.max(np.abs(pts - pts.mean(axis=0))))
            plain = len(t.recent) == t.recent.maxlen and spread < 0.25 * t.size
            assert t.is_still() == plain


def _plain_dominant_colour(pixels: np.ndarray) -> np.ndarray:
    """The dominant colour as it was computed before: numpy float32 means."""
    q = (pixels >> 3).astype(np.int32)
    idx = (q[:, 0] << 10) | (q[:, 1] << 5) | q[:, 2]
    top = int(np.bincount(idx).argmax())
    values = pixels.astype(np.float32)
    c = values[idx == top].mean(axis=0)
    near = np.abs(values - c).max(axis=1) <= 8.0
    return np.asarray(values[near].mean(axis=0))


@pytest.mark.parametrize("seed", range(6))
def test_dominant_colour_is_the_float32_means(seed: int) -> None:
    rng = np.random.default_rng(200 + seed)
    for k in range(60):
        n = int(rng.integers(1, 5000))
        base = rng.integers(0, 256, 3)
        spread = rng.uniform(0.5, 40.0)
        pixels = np.clip(base + rng.normal(0, spread, (n, 3)), 0, 255).astype(np.uint8)
        if k % 4 == 0:  # two flat colours 8 and 9 levels apart: pixels at the limit
            pixels[: n // 2] = base
            pixels[n // 2 :] = np.clip(base + 8 + k % 8 // 4, 0, 255)
        got, plain = dominant_colour(pixels), _plain_dominant_colour(pixels)
        assert got.dtype == plain.dtype == np.float32 and np.array_equal(got, plain)
