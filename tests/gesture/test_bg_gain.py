"""The comparison's gain from the still scene beside a big blue object (bg_gain.quieter_gain,
``RobustConfig.bg_clear_gain``)."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from fogpilot.services.gesture.background import channel_max
from fogpilot.services.gesture.bg_gain import quieter_gain
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.segment import sample4

CAR = (230, 40, 10)  # BGR, a saturated blue car
OFF = dataclasses.replace(RobustConfig(), bg_clear_gain=False)


def _wall(seed: int = 6, sigma: float = 20.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.clip(rng.normal((150, 140, 130), sigma, (240, 320, 3)), 0, 255).astype(np.uint8)


def _blue(img: np.ndarray) -> np.ndarray:
    """0/255: the car's pixels (what the glove's colour model would call glove-coloured)."""
    out: np.ndarray = cv2.inRange(img, (200, 0, 0), (255, 80, 40))
    return out


def _frame_gain(frame: np.ndarray, bg: np.ndarray) -> list[float]:
    mf, mb = cv2.mean(frame), cv2.mean(bg)
    return [(mf[i] + 1.0) / (mb[i] + 1.0) for i in range(3)]


def _d1(frame: np.ndarray, bg: np.ndarray, gain: list[float]) -> np.ndarray:
    ref = cv2.transform(bg, np.diag(np.asarray(gain, np.float32)))
    out: np.ndarray = channel_max(sample4(cv2.absdiff(frame, ref)))
    return out


def test_a_big_blue_car_gives_way_to_the_still_scenes_own_gain() -> None:
    bg = _wall()
    frame = np.clip(bg.astype(np.float32) * 1.1, 0, 255).astype(np.uint8)  # 10 % brighter
    frame[:, :128] = CAR  # and a blue car over 40 % of the view
    gain = _frame_gain(frame, bg)
    assert gain[0] > 1.2 and gain[2] < 0.8  # the car's bias of the whole frame's means
    clear = cv2.bitwise_not(_blue(frame))
    got = quieter_gain(frame, bg, clear, gain, _d1(frame, bg, gain))
    assert got is not None
    robust, diff, d1 = got
    assert all(abs(g - 1.1) < 0.02 for g in robust)
    # the wall beside the car matches again: its difference is back to rounding
    wall = channel_max(diff[:, 140:])
    assert float(np.median(wall)) <= 2.0
    assert float(np.median(d1[:, 35:])) <= 2.0


def test_a_gain_that_hardly_quiets_the_scene_is_not_taken() -> None:
    # a noisy wall, the whole frame's gain 3 % off in every channel: the clear pixels'
    # own gain is right, but leaves them less than half as different (the noise
    # dominates): the whole frame's gain stays. 30 % off: it is taken.
    rng = np.random.default_rng(2)
    bg = _wall(sigma=10.0)
    frame = np.clip(bg.astype(np.float32) + rng.normal(0, 9, bg.shape), 0, 255).astype(np.uint8)
    frame[:, :100] = CAR
    clear = cv2.bitwise_not(_blue(frame))
    small = [1.03, 1.03, 1.03]
    assert quieter_gain(frame, bg, clear, small, _d1(frame, bg, small)) is None
    big = [1.3, 1.3, 1.3]
    got = quieter_gain(frame, bg, clear, big, _d1(frame, bg, big))
    assert got is not None and all(abs(g - 1.0) < 0.03 for g in got[0])


def test_the_same_gain_or_too_few_clear_pixels_change_nothing() -> None:
    bg = _wall()
    frame = np.clip(bg.astype(np.float32) * 0.9, 0, 255).astype(np.uint8)
    gain = _frame_gain(frame, bg)  # no blue object: the frame's gain is the scene's
    clear = np.full(frame.shape[:2], 255, np.uint8)
    assert quieter_gain(frame, bg, clear, gain, _d1(frame, bg, gain)) is None
    none = np.zeros(frame.shape[:2], np.uint8)
    wrong = [1.3, 1.3, 1.3]
    assert quieter_gain(frame, bg, none, wrong, _d1(frame, bg, wrong)) is None


def _car_foreground(cfg: RobustConfig) -> tuple[float, float]:
    """Fractions (car, still wall beside it) the background calls foreground once a blue
    car driving in from the left covers 40 % of the view, the colour mask handed over."""
    det = RobustDetector(cfg=cfg)
    scene = _wall()
    for _ in range(30):  # the background is learned (known after ``bg_static`` frames)
        det.background.foreground(scene.copy(), 0, colour=_blue(scene))
    fg = None
    for x in range(16, 129, 16):  # 16 px further in each frame
        car = scene.copy()
        car[:, :x] = CAR
        fg = det.background.foreground(car, 0, colour=_blue(car))
    assert fg is not None
    on_car = float(np.count_nonzero(fg[:, :128])) / fg[:, :128].size
    beside = float(np.count_nonzero(fg[:, 136:])) / fg[:, 136:].size
    return on_car, beside


def test_a_blue_car_over_a_big_part_of_the_view_stays_foreground() -> None:
    assert RobustConfig().bg_clear_gain  # on by default
    on_car, beside = _car_foreground(RobustConfig())
    assert on_car > 0.95 and beside < 0.02
    # with the whole frame's gain the wall differs, the noise threshold rises over the
    # car's own difference and the car (a glove on it with it) matches its background
    on_car, _ = _car_foreground(OFF)
    assert on_car < 0.5


def _wide_car(cfg: RobustConfig) -> tuple[float, float]:
    """As :func:`_car_foreground`, the car over 60 % of the view."""
    det = RobustDetector(cfg=cfg)
    scene = _wall()
    for _ in range(30):
        det.background.foreground(scene.copy(), 0, colour=_blue(scene))
    fg = None
    for x in range(16, 193, 16):
        car = scene.copy()
        car[:, :x] = CAR
        fg = det.background.foreground(car, 0, colour=_blue(car))
    assert fg is not None
    on_car = float(np.count_nonzero(fg[:, :192])) / fg[:, :192].size
    beside = float(np.count_nonzero(fg[:, 200:])) / fg[:, 200:].size
    return on_car, beside


def test_a_car_over_most_of_the_view_takes_the_noise_from_the_still_scene() -> None:
    assert RobustConfig().bg_clear_gain_noise  # on by default
    on_car, beside = _wide_car(RobustConfig())
    assert on_car > 0.95 and beside < 0.02
    # the right gain alone: the whole frame's median is then the car's own difference,
    # the threshold three times that, and the car matches its background again
    on_car, _ = _wide_car(dataclasses.replace(RobustConfig(), bg_clear_gain_noise=False))
    assert on_car < 0.05
