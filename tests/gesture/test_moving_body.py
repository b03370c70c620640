"""No onset from a piece of a moving blue body (:mod:`.moving_body`, ``onset_body``): the
glove-coloured components under the track's window may not move much outside it (a car
or walker the background half learned), while a lone glove strokes as before."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.moving_body import body_moving, on_moving_body
from fogpilot.services.gesture.track import Track
from fogtest.disc_scene import disc_frame, proven_at

BOX = (100, 100, 120, 120)  # the track's window (x0, y0, x1, y1)


def _masks(body: bool, moving: bool) -> tuple[np.ndarray, np.ndarray]:
    colour = np.zeros((240, 320), np.uint8)
    motion = np.zeros_like(colour)
    colour[102:118, 102:118] = 255  # the patch the track measures
    motion[102:118, 102:108] = 255  # its own pixels moved
    if body:
        colour[90:160, 60:220] = 255  # the blue body it belongs to
    if moving:
        motion[90:160, 60:100] = 255  # ... moving outside the window
        motion[200:230, 10:60] = 255  # (motion elsewhere, on no blue: not counted)
    return colour, motion


def test_body_moving_counts_the_moving_rest_of_the_blue_body_only() -> None:
    assert body_moving(*_masks(body=False, moving=False), BOX) == 0  # a glove alone
    assert body_moving(*_masks(body=True, moving=False), BOX) == 0  # on a still book
    assert body_moving(*_masks(body=True, moving=True), BOX) == 70 * 40
    colour, motion = _masks(body=True, moving=True)
    colour[100:120, 100:120] = 0
    assert body_moving(colour, motion, BOX) == 0  # nothing blue under the window


def test_on_moving_body_against_the_track_area() -> None:
    assert on_moving_body(1300, 400.0, 3.0)
    assert not on_moving_body(1200, 400.0, 3.0)
    assert not on_moving_body(10**6, 400.0, 0.0)  # off


def _on_body(cfg: RobustConfig, moving: bool) -> bool:
    det = RobustDetector(cfg=cfg)
    det.colour_now, det.motion_now = _masks(body=True, moving=moving)
    t = Track(110.0, 110.0, 256.0, det.cfg.track)  # size 16: its window about BOX
    return det._on_moving_body(t)


def test_the_detector_judges_the_window_it_measures() -> None:
    assert _on_body(RobustConfig(), moving=True)  # ~2700 px > 3 x 256
    assert not _on_body(RobustConfig(), moving=False)
    assert not _on_body(RobustConfig(onset_body=0.0), moving=True)
    det = RobustDetector()
    assert not det._on_moving_body(Track(110.0, 110.0, 256.0, det.cfg.track))  # no frame


def test_a_lone_glove_still_strokes() -> None:
    path, _ = proven_at(200.0, 300.0)
    det = RobustDetector()
    raws = [det.process(disc_frame(x, y)).raw for x, y in path]
    assert "right" in raws
