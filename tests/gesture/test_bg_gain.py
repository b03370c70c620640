"""The comparison's gain from the still scene beside a big blue object (bg_gain.quieter_gain,
``RobustConfig.bg_clear_gain``)."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from fogpilot.services.gesture.background import channel_max
from fogpilot.services.gesture.bg_gain import quieter_gain
from fogpilot.services.gesture.detector import RobustConfig
from fogpilot.services.gesture.segment import sample4
from fogtest.car_scene import CAR, blue, car_foreground, wall

OFF = dataclasses.replace(RobustConfig(), bg_clear_gain=False)


def _frame_gain(frame: np.ndarray, bg: np.ndarray) -> list[float]:
    mf, mb = cv2.mean(frame), cv2.mean(bg)
    return [(mf[i] + 1.0) / (mb[i] + 1.0) for i in range(3)]


def _d1(frame: np.ndarray, bg: np.ndarray, gain: list[float]) -> np.ndarray:
    ref = cv2.transform(bg, np.diag(np.asarray(gain, np.float32)))
    out: np.ndarray = channel_max(sample4(cv2.absdiff(frame, ref)))
    return out


def test_a_big_blue_car_gives_way_to_the_still_scenes_own_gain() -> None:
    bg = wall()
    frame = np.clip(bg.astype(np.float32) * 1.1, 0, 255).astype(np.uint8)  # 10 % brighter
    frame[:, :128] = CAR  # and a blue car over 40 % of the view
    gain = _frame_gain(frame, bg)
    assert gain[0] > 1.2 and gain[2] < 0.8  # the car's bias of the whole frame's means
    clear = cv2.bitwise_not(blue(frame))
    got = quieter_gain(frame, bg, clear, gain, _d1(frame, bg, gain))
    assert got is not None
    robust, diff, d1 = got
    assert all(abs(g - 1.1) < 0.02 for g in robust)
    # the wall beside the car matches again: its difference is back to rounding
    beside = channel_max(diff[:, 140:])
    assert float(np.median(beside)) <= 2.0
    assert float(np.median(d1[:, 35:])) <= 2.0


def test_a_gain_that_hardly_quiets_the_scene_is_not_taken() -> None:
    # a noisy wall, the whole frame's gain 3 % off in every channel: the clear pixels'
    # own gain is right, but leaves them less than half as different (the noise
    # dominates): the whole frame's gain stays. 30 % off: it is taken.
    rng = np.random.default_rng(2)
    bg = wall(sigma=10.0)
    frame = np.clip(bg.astype(np.float32) + rng.normal(0, 9, bg.shape), 0, 255).astype(np.uint8)
    frame[:, :100] = CAR
    clear = cv2.bitwise_not(blue(frame))
    small = [1.03, 1.03, 1.03]
    assert quieter_gain(frame, bg, clear, small, _d1(frame, bg, small)) is None
    big = [1.3, 1.3, 1.3]
    got = quieter_gain(frame, bg, clear, big, _d1(frame, bg, big))
    assert got is not None and all(abs(g - 1.0) < 0.03 for g in got[0])


def test_the_same_gain_or_too_few_clear_pixels_change_nothing() -> None:
    bg = wall()
    frame = np.clip(bg.astype(np.float32) * 0.9, 0, 255).astype(np.uint8)
    gain = _frame_gain(frame, bg)  # no blue object: the frame's gain is the scene's
    clear = np.full(frame.shape[:2], 255, np.uint8)
    assert quieter_gain(frame, bg, clear, gain, _d1(frame, bg, gain)) is None
    none = np.zeros(frame.shape[:2], np.uint8)
    wrong = [1.3, 1.3, 1.3]
    assert quieter_gain(frame, bg, none, wrong, _d1(frame, bg, wrong)) is None


def test_a_blue_car_over_a_big_part_of_the_view_stays_foreground() -> None:
    assert RobustConfig().bg_clear_gain  # on by default
    on_car, beside = car_foreground(RobustConfig(), 128)
    assert on_car > 0.95 and beside < 0.02
    # with the whole frame's gain the wall differs, the noise threshold rises over the
    # car's own difference and the car (a glove on it with it) matches its background
    on_car, _ = car_foreground(OFF, 128)
    assert on_car < 0.5


def test_a_car_over_60_percent_of_the_view_takes_the_noise_from_the_still_scene() -> None:
    assert RobustConfig().bg_clear_gain_noise  # on by default
    on_car, beside = car_foreground(RobustConfig(), 192)
    assert on_car > 0.95 and beside < 0.02
    # the right gain alone: the whole frame's median is then the car's own difference,
    # the threshold three times that, and the car matches its background again
    on_car, _ = car_foreground(dataclasses.replace(RobustConfig(), bg_clear_gain_noise=False), 192)
    assert on_car < 0.05
