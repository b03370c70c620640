"""Calibration from a region and from the moving glove; config round trip."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fogpilot.services.gesture.calibrate import calibrate, from_roi
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.synth.glove import GloveStyle, composite, make_sprite


def test_roi_calibration_brackets_the_glove_hue(tmp_path: Path) -> None:
    frame = np.full((480, 640, 3), (90, 120, 140), np.uint8)
    style = GloveStyle(hue=118.0, sat=200.0, val=180.0)
    composite(frame, make_sprite(100.0, style, np.random.default_rng(0)), 320.0, 240.0)
    cfg = from_roi(frame, (280, 200, 80, 80))
    assert cfg.hue_lo <= style.hue <= cfg.hue_hi
    assert cfg.learned is not None
    cfg.save(tmp_path / "g.json")
    assert GloveConfig.load(tmp_path / "g.json") == cfg


def test_motion_calibration_writes_a_loadable_config(tmp_path: Path) -> None:
    out = tmp_path / "glove.json"
    summary = calibrate("synthetic:1", None, out, n_frames=120)
    cfg = GloveConfig.load(out)
    assert cfg.learned is not None and summary["hue_lo"] < summary["hue_hi"]
    assert 90 <= cfg.hue_lo < cfg.hue_hi <= 145
