"""Which track may give a direction: a blob that moves as a whole, of the hand's size,
and a track off that size gives way to a hand-sized mover (detector.py, track.py)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob
from fogpilot.services.gesture.track import Track, TrackConfig

BLUE = (170, 60, 20)  # BGR, a saturated blue


def _track_with(boxes: list[tuple[int, int, int, int]]) -> Track:
    """A track whose last measurements are the centres of these boxes."""
    x0, y0, x1, y1 = boxes[0]
    t = Track((x0 + x1) / 2, (y0 + y1) / 2, float((x1 - x0) * (y1 - y0)), TrackConfig())
    t.boxes.append(boxes[0])
    for b in boxes[1:]:
        t.update((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, float((b[2] - b[0]) * (b[3] - b[1])), True)
        t.boxes.append(b)
    return t


def test_a_blob_moving_as_a_whole_is_translated_one_growing_on_one_side_is_not() -> None:
    moving = _track_with([(100, 100, 130, 130), (100, 96, 130, 126), (100, 92, 130, 122)])
    assert moving.translated("up", 0.25)
    # the bottom edge stays, the top one rises: its centre moves up as fast as half that
    growing = _track_with([(100, 100, 130, 130), (100, 94, 130, 130), (100, 88, 130, 130)])
    assert not growing.translated("up", 0.25)
    # a blob that shrinks from below (fading into the background) does not go up either
    fading = _track_with([(100, 100, 130, 130), (100, 100, 130, 124), (100, 100, 130, 118)])
    assert not fading.translated("up", 0.25)
    assert moving.translated("left", 0.25)  # no horizontal claim: nothing moved across


def _scene(x: float, y: float, top: float | None = None) -> np.ndarray:
    """A glove (a disc) at (x, y); with ``top``, its blob also reaches up to there (a
    bar grows out of it, the way a resting glove fills out of the background)."""
    img = np.clip(np.random.default_rng(0).normal(120, 6, (480, 640, 3)), 0, 255)
    img = img.astype(np.uint8)
    cv2.circle(img, (int(x), int(y)), 25, BLUE, -1)
    if top is not None:
        cv2.rectangle(img, (int(x) - 20, int(top)), (int(x) + 20, int(y)), BLUE, -1)
    return img


def _growing_raws(cfg: RobustConfig) -> set[str]:
    """Raw directions while the blob of a proven, resting glove grows upward (its lower
    edge stays where it is)."""
    det = RobustDetector(cfg=cfg)
    tremble = [320.0 + 3.0 * np.sin(i * 2.1) for i in range(30)]  # a resting hand trembles
    stroke = [360.0 - 90.0 * (1 - np.cos(np.pi * k / 12)) / 2 for k in range(13)]
    seen = [det.process(_scene(x, 360.0)).raw for x in tremble]
    seen += [det.process(_scene(320.0, y)).raw for y in stroke]
    seen += [det.process(_scene(x, stroke[-1])).raw for x in tremble]
    assert "up" in seen  # the real stroke was seen: the track is the proven hand
    y = stroke[-1]
    return {det.process(_scene(320.0, y, y - 25.0 - 10.0 * k)).raw for k in range(8)}


def test_a_glove_blob_growing_upward_from_rest_is_no_up_stroke() -> None:
    assert "up" not in _growing_raws(RobustConfig())
    # either check alone refuses it: the blob's lower edge stayed, and so did the image
    assert "up" not in _growing_raws(RobustConfig(onset_translate=0.0))
    assert "up" not in _growing_raws(RobustConfig(onset_image=0.0))


def test_without_the_translation_and_image_checks_the_same_growth_is_an_up_stroke() -> None:
    assert "up" in _growing_raws(RobustConfig(onset_translate=0.0, onset_image=0.0))


def test_with_no_proven_hand_a_fragment_of_the_last_settled_size_gives_no_direction() -> None:
    det = RobustDetector()
    det.hand_area, det.seen_area = None, 500.0
    frag = Track(100.0, 100.0, 25.0, TrackConfig())  # a twentieth of what was seen
    assert not det._hand_sized(frag)
    assert det._hand_sized(Track(100.0, 100.0, 450.0, TrackConfig()))
    det.cfg = RobustConfig(size_seen=False)
    assert det._hand_sized(frag)  # the old rule: no hand remembered, any size


def _challenge_frames(cfg: RobustConfig) -> bool:
    """A proven track shrunk to a fifth of the remembered hand; a hand-sized blob moves
    beside it for four frames. Whether the track gives way."""
    det = RobustDetector(cfg=cfg)
    det.hand_area = 900.0
    t = Track(60.0, 60.0, 180.0, TrackConfig())
    t.proven = True
    t.recent.clear()
    t.recent.append((60.0, 60.0))  # not still: it has moved lately
    motion = np.zeros((240, 320), np.uint8)
    gone = False
    for k in range(4):
        x0 = 200 + 4 * k
        motion[:] = 0
        motion[100:130, x0 : x0 + 30] = 255
        blob = _Blob(1, x0 + 15.0, 115.0, 900.0, x0, 100, 30, 30)
        gone = det._challenged([blob], t, (240, 320), motion)
        t.recent.append((60.0 + k, 60.0))
    return gone


def test_a_track_off_the_hands_size_gives_way_to_a_hand_sized_mover() -> None:
    assert _challenge_frames(RobustConfig())
    assert not _challenge_frames(RobustConfig(challenge_unsized=False))


def _frame(x: float) -> tuple[np.ndarray, np.ndarray]:
    """(image, glove mask) of a glove (a disc) at (x, 120) on a textured analysis frame."""
    img = np.clip(np.random.default_rng(3).normal(120, 25, (240, 320, 3)), 0, 255)
    img = img.astype(np.uint8)
    cv2.circle(img, (int(x), 120), 15, BLUE, -1)
    mask = np.zeros((240, 320), np.uint8)
    cv2.circle(mask, (int(x), 120), 15, 255, -1)
    return img, mask


def _image_check(glove_xs: list[float], centre_xs: list[float], cfg: RobustConfig) -> bool:
    """Whether the onset image check passes for a track whose centre went through
    ``centre_xs`` while the glove in the frames went through ``glove_xs``."""
    det = RobustDetector(cfg=cfg)
    t = Track(centre_xs[0], 120.0, 700.0, TrackConfig())
    for x in centre_xs[1:]:
        t.update(x, 120.0, 700.0, True)
    for x in glove_xs:
        det.past.append(_frame(x))
    return det._image_moved(t)


def test_the_onset_image_check_passes_a_glove_that_moved_with_its_centre() -> None:
    assert _image_check([150.0, 154.0, 158.0], [150.0, 154.0, 158.0], RobustConfig())


def test_the_onset_image_check_refuses_a_centre_that_moved_while_the_glove_stayed() -> None:
    # the mask's centre drifted right (a glove fading at one side), the image did not move
    assert not _image_check([150.0] * 3, [150.0, 154.0, 158.0], RobustConfig())
    # a glove that moved further than its centre claims still matches better than unmoved
    assert _image_check([150.0, 155.0, 160.0], [150.0, 154.0, 158.0], RobustConfig())


def _max3_noise(rng: np.random.Generator, shape: tuple[int, int], sigma: float) -> np.ndarray:
    """max over B, G, R of |Gaussian difference|: a matching background pixel's ``d1``."""
    n = np.abs(rng.normal(0.0, sigma, (*shape, 3))).max(axis=2)
    return np.clip(np.round(n), 0, 255).astype(np.uint8)


# The noise from a lower quantile is off by default (measured worse over whole clip
# sets, see ``RobustConfig.bg_noise_q``); these tests keep it working.
CAR_RULES = RobustConfig(bg_noise_q=0.25)


def test_the_background_noise_estimate_is_the_median_on_plain_noise() -> None:
    d1 = _max3_noise(np.random.default_rng(4), (60, 80), 6.0)
    est = RobustDetector(cfg=CAR_RULES).background.noise(d1)
    assert 0.8 * np.median(d1) <= est <= 1.25 * np.median(d1)
    assert RobustDetector(cfg=RobustConfig(bg_noise_q=0.5)).background.noise(d1) == np.median(d1)


def test_a_car_covering_most_of_the_view_does_not_raise_the_background_noise() -> None:
    # 60 % of the sampled pixels are a big blue car, 80 grey levels off the background
    d1 = _max3_noise(np.random.default_rng(5), (60, 80), 3.0)
    d1[:, :48] = 80
    assert RobustDetector(cfg=CAR_RULES).background.noise(d1) < 10.0
    assert RobustDetector(cfg=RobustConfig(bg_noise_q=0.5)).background.noise(d1) == 80.0
