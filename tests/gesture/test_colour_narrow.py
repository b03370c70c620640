"""Colour narrowing: a confidently learned glove pushes other blues of the prior out,
and the model relaxes back to the full prior when the glove is lost or the light jumps."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.colour import ColourModel, GloveConfig, NarrowConfig
from fogpilot.services.gesture.segment import SegmentConfig

GLOVE = (113, 230, 170)  # saturated blue (OpenCV H, S, V), as seen on the tuning clips
SLEEVE = (123, 65, 150)  # grey-purple sleeve: inside the broad blue prior
THR = SegmentConfig().like_thr
GAINS = np.ones(3, np.float32)


def _patch(hsv: tuple[int, int, int], n: int = 20) -> np.ndarray:
    return np.full((n, n, 3), hsv, np.uint8)


def _like(model: ColourModel, hsv: tuple[int, int, int]) -> int:
    return int(model.likelihood(_patch(hsv))[0, 0])


def _teach(model: ColourModel, views: int, trusted: bool, gains: np.ndarray = GAINS) -> None:
    glove = _patch(GLOVE)
    mask = np.full(glove.shape[:2], 255, np.uint8)
    for _ in range(views):
        model.tick(gains)
        model.learn(glove, mask, trusted=trusted, gains=gains)


def test_trusted_glove_pushes_the_sleeve_under_the_threshold() -> None:
    model = ColourModel(GloveConfig())
    assert _like(model, SLEEVE) > THR  # the broad prior alone lets the sleeve in
    _teach(model, NarrowConfig().full, trusted=True)
    assert model.strength == 1.0
    assert _like(model, SLEEVE) < THR
    assert _like(model, GLOVE) > THR
    # narrowed, never erased: a prior bin far from the glove keeps its floor
    assert _like(model, SLEEVE) >= int(0.9 * NarrowConfig().floor * 160)


def test_untrusted_views_do_not_narrow() -> None:
    model = ColourModel(GloveConfig())
    _teach(model, 3 * NarrowConfig().full, trusted=False)
    assert model.strength == 0.0
    assert _like(model, SLEEVE) > THR


def test_relaxes_when_the_glove_is_lost() -> None:
    cfg = NarrowConfig()
    model = ColourModel(GloveConfig(), narrow=cfg)
    _teach(model, cfg.full, trusted=True)
    for _ in range(cfg.relax_after):
        model.tick(GAINS)
    assert _like(model, SLEEVE) < THR  # a short loss keeps the narrowing
    for _ in range(cfg.relax_frames + 1):
        model.tick(GAINS)
    assert model.strength == 0.0
    assert _like(model, SLEEVE) > THR


def test_a_colour_correction_jump_resets_at_once() -> None:
    cfg = NarrowConfig()
    model = ColourModel(GloveConfig(), narrow=cfg)
    _teach(model, cfg.full, trusted=True)
    drift = GAINS * (1.0 + 0.5 * cfg.gain_jump)
    model.tick(drift)  # a small drift of the white balance keeps it
    assert model.strength == 1.0
    model.tick(GAINS * np.asarray([1.0, 1.0, 1.0 + 2 * cfg.gain_jump], np.float32))
    assert model.strength == 0.0
    assert _like(model, SLEEVE) > THR
