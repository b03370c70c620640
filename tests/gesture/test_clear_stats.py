"""The background comparison's gain and noise from the pixels that are not
glove-coloured (background.clear_gain / clear_noise, ``RobustConfig.bg_clear_stats``)."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from fogpilot.services.gesture.background import clear_gain, clear_noise
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogtest.car_scene import CAR, blue, car_foreground, wall

# the rule is off by default (it lost strokes on unseen mixed clips): tested switched on
ON = dataclasses.replace(RobustConfig(), bg_clear_stats=True)
# the whole frame's gain and noise (neither this rule nor bg_clear_gain, .bg_gain)
WHOLE = dataclasses.replace(RobustConfig(), bg_clear_stats=False, bg_clear_gain=False)


def test_the_gain_is_the_clear_pixels_scale_however_much_a_blue_car_covers() -> None:
    bg = wall()
    frame = np.clip(bg.astype(np.float32) * 1.1, 0, 255).astype(np.uint8)  # 10 % brighter
    frame[:, :192] = CAR  # and a blue car over 60 % of the view
    gain = clear_gain(frame, bg, cv2.bitwise_not(blue(frame)))
    assert gain is not None and all(abs(g - 1.1) < 0.02 for g in gain)
    # the whole frame's means: the car lifts blue and drops red far off that
    mf, mb = cv2.mean(frame), cv2.mean(bg)
    assert (mf[0] + 1) / (mb[0] + 1) > 1.2 and (mf[2] + 1) / (mb[2] + 1) < 0.7
    # with hardly anything clear, no estimate (the caller takes the whole frame's)
    assert clear_gain(frame, bg, np.zeros(frame.shape[:2], np.uint8)) is None


def test_the_noise_is_the_median_difference_of_the_clear_pixels() -> None:
    rng = np.random.default_rng(5)
    d1 = np.clip(np.abs(rng.normal(0, 3, (60, 80))), 0, 255).astype(np.uint8)
    d1[:, :48] = 80  # 60 % of the sample: a blue car 80 levels off its background
    clear = np.full(d1.shape, 255, np.uint8)
    clear[:, :48] = 0
    quiet = clear_noise(d1, clear)
    assert quiet is not None and quiet < 6.0
    assert float(np.median(d1)) == 80.0
    assert clear_noise(d1, np.zeros_like(clear)) is None


def test_a_big_blue_car_stays_foreground_with_the_clear_statistics() -> None:
    on_car, beside = car_foreground(ON, 192)
    assert on_car > 0.95 and beside < 0.02
    # from the whole frame (gain from its means, noise from its median) the car lifts
    # the threshold over its own difference: the car, and a glove on it, are gone
    on_car, _ = car_foreground(WHOLE, 192)
    assert on_car < 0.05


def _speckle(cfg: RobustConfig) -> float:
    """Fraction of a dark, noisy wall (its noise clipped at black) the background calls
    foreground beside a noisy blue object over 40 % of the view."""
    rng = np.random.default_rng(3)
    base = np.full((240, 320, 3), 0.0)
    base[:, :128] = CAR
    det = RobustDetector(cfg=cfg)
    fg = None
    for i in range(40):
        noisy = np.clip(base + rng.normal(0, 9, base.shape), 0, 255).astype(np.uint8)
        fg = det.background.foreground(noisy, i, colour=blue(noisy))
    assert fg is not None
    return float(np.count_nonzero(fg[:, 140:])) / fg[:, 140:].size


def test_in_a_dim_noisy_scene_the_noise_stays_the_whole_frames() -> None:
    # the dark wall's noise, clipped at black, reads lower than the blue object's, but
    # not several times lower: the whole frame's figure stays, and the speckle with it
    # (taken from the clear pixels it let more speckle through: seed 600 clip 12)
    plain = _speckle(WHOLE)
    assert _speckle(ON) <= 1.2 * plain


def test_a_small_blue_object_leaves_the_whole_frames_statistics() -> None:
    # under a tenth of the view glove-coloured (a shirt, the hand): nothing is redone
    fgs = []
    for cfg in (ON, WHOLE):
        rng = np.random.default_rng(4)  # the same frames for both
        det = RobustDetector(cfg=cfg)
        fg = None
        for i in range(30):
            noisy = np.clip(rng.normal(60, 9, (240, 320, 3)), 0, 255).astype(np.uint8)
            noisy[100:150, 100:150] = CAR  # 3 % of the view
            fg = det.background.foreground(noisy, i, colour=blue(noisy))
        fgs.append(fg)
    assert fgs[0] is not None and fgs[1] is not None
    assert np.array_equal(fgs[0], fgs[1])
