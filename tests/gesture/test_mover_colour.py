"""A passing object's own flat colour taken out of the glove mask (mover_colour.py): the
glove in front of it comes out as a blob of its own; a blob of the glove's colour, or
one of many colours, is left as it is."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.mover_colour import (
    MoverColourConfig,
    dominant_colour,
    take_out,
)

GLOVE = np.array([150, 40, 10], np.float32)  # BGR, a dark saturated blue
CAR = (200, 110, 60)  # a lighter blue car


def _scene(car: tuple[int, int, int] = CAR) -> tuple[np.ndarray, np.ndarray]:
    """A car 120 x 60 px with a shaded glove (~24 px) in front of it, and the mask of
    both (one blob)."""
    rng = np.random.default_rng(3)
    img = np.clip(rng.normal(120, 3, (240, 320, 3)), 0, 255).astype(np.uint8)
    cv2.rectangle(img, (100, 100), (220, 160), car, -1, cv2.LINE_AA)
    yy, xx = np.mgrid[0:240, 0:320]
    glove = (xx - 150) ** 2 / 12.0**2 + (yy - 110) ** 2 / 14.0**2 <= 1.0
    shade = 1.05 - 0.4 * (yy - 96) / 28.0  # brighter at the top, darker below
    img[glove] = np.clip(GLOVE[None, :] * shade[glove][:, None], 0, 255).astype(np.uint8)
    mask = np.zeros((240, 320), np.uint8)
    mask[100:161, 100:221] = 255
    mask[glove] = 255
    return img, mask


def _glove_colours(img: np.ndarray) -> np.ndarray:
    yy, xx = np.mgrid[0:240, 0:320]
    inner = (xx - 150) ** 2 / 10.0**2 + (yy - 110) ** 2 / 12.0**2 <= 1.0
    return np.asarray(img[inner])


def test_the_dominant_colour_is_the_flat_object_s() -> None:
    img, mask = _scene()
    c = dominant_colour(img[mask > 0])
    assert np.abs(c - np.array(CAR, np.float32)).max() <= 3.0


def test_the_glove_in_front_of_a_car_of_another_shade_comes_out_alone() -> None:
    img, mask = _scene()
    out = take_out(mask, img, 600.0, _glove_colours(img), MoverColourConfig())
    n, _, stats, cents = cv2.connectedComponentsWithStats(out, 8, cv2.CV_32S)
    big = [i for i in range(1, n) if stats[i, 4] >= 100]
    assert len(big) == 1  # the car is gone, the glove is left
    (i,) = big
    assert abs(cents[i, 0] - 150) <= 2 and abs(cents[i, 1] - 110) <= 3
    assert 350 <= stats[i, 4] <= 560  # the glove's own area (~530 px), one px rim lost
    assert cv2.countNonZero(out) - stats[i, 4] < 60  # hardly anything of the car left


def test_a_car_of_the_glove_s_own_colour_is_left_as_it_is() -> None:
    car = tuple(int(v) for v in GLOVE * 0.9)
    img, mask = _scene(car)  # type: ignore[arg-type]
    out = take_out(mask, img, 600.0, _glove_colours(img), MoverColourConfig())
    assert out is mask


def test_nothing_is_taken_out_without_the_glove_s_colours_or_below_the_size() -> None:
    img, mask = _scene()
    assert take_out(mask, img, 600.0, None, MoverColourConfig()) is mask
    # the blob (~7,300 px) is under 3 x a hand of 3,000 px: it could be a hand
    assert take_out(mask, img, 3000.0, _glove_colours(img), MoverColourConfig()) is mask


def test_a_blob_of_many_colours_is_left_as_it_is() -> None:
    img, mask = _scene()
    rng = np.random.default_rng(5)
    noisy = np.clip(rng.normal(150, 40, (61, 121, 3)), 0, 255).astype(np.uint8)
    img[100:161, 100:221] = noisy  # no colour shared by much of the blob
    out = take_out(mask, img, 600.0, _glove_colours(img), MoverColourConfig())
    assert out is mask


def _car_scene(car_x: float, glove: tuple[float, float]) -> np.ndarray:
    """640x480: a long flat blue car (lighter than the glove) passing slowly behind a
    shaded glove (drawn last), as in a moving-distractor clip."""
    rng = np.random.default_rng(7)
    img = np.clip(rng.normal(120, 3, (480, 640, 3)), 0, 255).astype(np.uint8)
    x = int(car_x)
    cv2.rectangle(img, (x, 200), (x + 560, 380), CAR, -1, cv2.LINE_AA)
    gx, gy = glove
    yy, xx = np.mgrid[0:480, 0:640]
    inside = (xx - gx) ** 2 / 24.0**2 + (yy - gy) ** 2 / 30.0**2 <= 1.0
    shade = 1.05 - 0.4 * (yy - (gy - 30.0)) / 60.0
    img[inside] = np.clip(GLOVE[None, :] * shade[inside][:, None], 0, 255).astype(np.uint8)
    return img


def _car_script() -> list[tuple[float, tuple[float, float], str]]:
    """(car x, glove centre, what the glove does): a stroke right to be known as the hand,
    a rest while the car arrives behind it (from frame ~45, at 2 px/frame), then strokes
    up and down in front of it, over 100 frames later (longer than a template is kept
    without the glove standing alone)."""
    out: list[tuple[float, tuple[float, float], str]] = []
    gx, gy = 200.0, 300.0
    for i in range(210):
        cx = 400.0 - 2.0 * i
        what = "rest"
        if 10 <= i < 20:
            gx += 10.0
            what = "right"
        elif 150 <= i < 160:
            gy -= 8.0
            what = "up"
        elif 185 <= i < 195:
            gy += 8.0
            what = "down"
        out.append((cx, (gx, gy), what))
    return out


def _car_run(cfg: RobustConfig) -> list[tuple[str, str]]:
    det = RobustDetector(cfg=cfg)
    return [(what, det.process(_car_scene(cx, g)).raw) for cx, g, what in _car_script()]


def test_strokes_in_front_of_a_passing_car_of_another_shade_are_seen() -> None:
    # With the car's colour taken out the glove stays a blob of its own in front of it.
    # (This scene is easy enough that the detector without it sees the strokes too, by
    # the background learning the car's flat inside and by the glove's template: the
    # check is that taking the colour out costs neither stroke nor adds a direction.)
    rows = _car_run(RobustConfig())
    for stroke in ("up", "down"):
        assert stroke in [raw for what, raw in rows if what == stroke]
    # never the car's "left", nor a direction the glove did not make
    assert {raw for _, raw in rows[25:]} <= {"none", "up", "down"}


def test_no_onset_from_a_blob_that_is_a_new_object_every_frame() -> None:
    from fogpilot.services.gesture.track import Track

    det = RobustDetector(cfg=RobustConfig(onset_identity=3, prove_from_rest=False))
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    det.thing_age = 1  # the blob under the track became another object a frame ago
    assert not det._may_start(t, "right")
    det.thing_age = 3  # one object over the baseline of the stroke's speed
    assert det._may_start(t, "right")
    det.thing_age = None  # not judged (merged, or no blob of its own)
    assert det._may_start(t, "right")
    off = RobustDetector(cfg=RobustConfig(onset_identity=0, prove_from_rest=False))
    off.thing_age = 1
    assert off._may_start(t, "right")
