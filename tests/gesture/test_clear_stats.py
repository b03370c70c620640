"""The gain and noise of the pixels that are not glove-coloured (background.clear_gain /
clear_noise, which ``bg_clear_gain`` and ``bg_clear_gain_noise`` build on: .bg_gain)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.background import clear_gain, clear_noise
from fogtest.car_scene import CAR, blue, wall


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
