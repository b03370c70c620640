"""The background kept at the first frame's level (:mod:`fogpilot.services.gesture.bg_level`,
``bg_level``, off by default): a region frozen under the glove while the light changed
still matches the background once uncovered."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.background import Background
from fogpilot.services.gesture.bg_level import at_reference
from fogpilot.services.gesture.detector import RobustConfig

BLOCK = (40, 40, 80, 80)  # x0, y0, x1, y1: frozen (the glove rests on it) for a while


def test_at_reference_divides_each_channel_by_its_gain() -> None:
    img = np.full((2, 3, 3), (100, 200, 50), np.uint8)
    out = at_reference(img, (0.5, 2.0, 1.0))
    assert out.dtype == np.float32
    assert np.allclose(out[0, 0], (200.0, 100.0, 50.0))  # not clipped at 255


def _block_matched(level: bool) -> float:
    """Fraction of the block that matches the background after the light rose by 40 %
    while the block was frozen (the rest of the view learned meanwhile)."""
    bg = Background(RobustConfig(bg_level=level))
    rng = np.random.default_rng(0)
    base = np.clip(rng.normal(110, 20, (120, 160, 3)), 0, 255).astype(np.float32)
    x0, y0, x1, y1 = BLOCK
    for f in range(160):
        gain = 1.0 + 0.4 * min(f / 60.0, 1.0)
        frame = np.clip(base * gain + rng.normal(0, 2, base.shape), 0, 255).astype(np.uint8)
        freeze = BLOCK if f < 120 else None
        bg.foreground(frame, f, freeze)
    assert bg.matched is not None
    return float((bg.matched[y0:y1, x0:x1] > 0).mean())


def test_a_frozen_region_matches_again_only_when_learned_at_one_level() -> None:
    assert _block_matched(level=True) > 0.9
    assert _block_matched(level=False) < 0.5
