"""``bg_tone``: the background brought to the frame by a per-channel tone curve
(:mod:`fogpilot.services.gesture.tone`) when one gain does not fit a clipped channel."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.background import Background
from fogpilot.services.gesture.detector import RobustConfig
from fogpilot.services.gesture.tone import tone_lut, toned

WB = np.array([0.7, 1.0, 1.5])  # B, G, R gains of a white balance that wandered


def _wall() -> np.ndarray:
    """A wall lit from one side: every channel ramps from 60 to 255 across the view."""
    ramp = np.tile(np.linspace(60, 255, 320), (240, 1))
    return np.stack([ramp, ramp, ramp], -1)


def test_the_curve_follows_a_channel_that_clips() -> None:
    bg = _wall().astype(np.uint8)
    frame = np.clip(_wall() * WB, 0, 255).astype(np.uint8)
    lut = tone_lut(frame, bg, None, [0.7, 1.0, 1.3])
    assert abs(int(lut[100, 0, 2]) - 150) <= 4  # red: x1.5 below the clipping
    assert int(lut[240, 0, 2]) >= 250  # ... and 255 above it, not 1.3 x 240 = 312 -> 255
    assert abs(int(lut[200, 0, 0]) - 140) <= 4  # blue: x0.7
    assert np.abs(toned(bg, lut).astype(int) - frame.astype(int)).max() <= 6


def test_a_band_without_pixels_follows_the_plain_gain() -> None:
    bg = np.full((240, 320, 3), 100, np.uint8)
    frame = np.full((240, 320, 3), 120, np.uint8)
    lut = tone_lut(frame, bg, None, [1.2, 1.2, 1.2])
    assert abs(int(lut[100, 0, 1]) - 120) <= 1  # the band that has pixels
    assert abs(int(lut[200, 0, 1]) - 240) <= 2  # an empty band: 1.2 x 200
    assert np.all(np.diff(lut[:, 0, 1].astype(int)) >= 0)  # monotone


def test_glove_coloured_pixels_do_not_set_the_curve() -> None:
    bg = np.full((240, 320, 3), 100, np.uint8)
    frame = bg.copy()
    frame[:, :200] = (200, 60, 20)  # a blue car over most of the view
    keep = np.full((240, 320), 255, np.uint8)
    keep[:, :200] = 0
    lut = tone_lut(frame, bg, keep, [1.0, 1.0, 1.0])
    assert abs(int(lut[100, 0, 0]) - 100) <= 1


def _glove_kept(tone: bool) -> float:
    """A background learned of the wall; then the white balance wanders (red x1.5
    clipping on the bright side) and a glove 40 grey levels from the wall (in blue and
    green) stands on it. The fraction of the glove that is foreground."""
    rng = np.random.default_rng(1)
    bg = Background(RobustConfig(bg_tone=tone))
    for f in range(30):
        bg.foreground(
            np.clip(_wall() + rng.normal(0, 2, (240, 320, 3)), 0, 255).astype(np.uint8), f
        )
    frame = np.clip(_wall() * WB + rng.normal(0, 2, (240, 320, 3)), 0, 255)
    glove = np.zeros((240, 320), np.uint8)
    glove[100:140, 150:190] = 255
    frame[glove > 0] = np.clip(frame[glove > 0] + np.array([40, -40, 0]), 0, 255)
    fg = bg.foreground(frame.astype(np.uint8), 30, colour=glove)
    assert fg is not None
    return float((fg[glove > 0] > 0).mean())


def test_the_glove_stays_foreground_under_the_curve() -> None:
    assert _glove_kept(True) > 0.95


def test_with_one_gain_the_misfit_lifts_the_threshold_over_the_glove() -> None:
    """The reason for the rule: one gain per channel leaves tens of grey levels of
    difference on the wall, three times their median is over the glove's 40."""
    assert _glove_kept(False) < 0.1
