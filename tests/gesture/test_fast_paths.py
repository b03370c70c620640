"""The detector's cheaper per-frame forms give the same images as the plain ones they
replaced (random images, thresholds on and between grey levels, at and past the ends)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from fogpilot.services.gesture.background import channel_max, within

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
