"""An onset's border rule along the stroke's axis (``RobustConfig.onset_border_axis``):
a known glove cut off by the top border may start a stroke left or right, not up or
down."""

from __future__ import annotations

import dataclasses

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.track import Track, TrackConfig
from fogtest.disc_scene import disc_frame, proven_at


def _last_stroke(cfg: RobustConfig, dx: float) -> set[str]:
    """A glove in the middle of the view makes a stroke (proven: its size remembered),
    rests, rises to the top border (its top 10 px cut off there), rests, and strokes
    ``dx`` px/frame sideways: the directions of that last stroke's frames."""
    det = RobustDetector(cfg=cfg)
    y = 200.0
    pts, x = proven_at(200.0, y)
    while y > 20.0:  # up to the top border, slowly
        y = max(y - 10.0, 20.0)
        pts.append((x, y))
    pts += [(x, y)] * 30
    for p in pts:
        det.process(disc_frame(*p))
    raws = set()
    for _ in range(8):
        x += dx
        raws.add(det.process(disc_frame(x, y)).raw)
    return raws


def test_a_known_glove_cut_off_by_the_top_strokes_along_it() -> None:
    cfg = RobustConfig()
    assert "right" in _last_stroke(cfg, 10.0)
    assert "left" in _last_stroke(cfg, -10.0)
    # any border holds it back without the rule
    assert _last_stroke(dataclasses.replace(cfg, onset_border_axis=False), 10.0) == {"none"}


def test_only_a_border_across_the_strokes_axis_holds_its_onset_back() -> None:
    det = RobustDetector()
    t = Track(100.0, 10.0, 900.0, TrackConfig())
    assert det._border_across(t, "left")  # no hand remembered: any border
    det.hand_area = 1000.0
    t.border_dirs = {"down"}  # its blob touches the top border
    assert det._border_across(t, "up") and det._border_across(t, "down")
    assert not det._border_across(t, "left") and not det._border_across(t, "right")
    t.border_dirs = {"down", "right"}  # in the top left corner: every axis
    assert all(det._border_across(t, g) for g in ("up", "down", "left", "right"))
    t.border_dirs = {"down"}
    t.area = 5000.0  # five times the hand: a car cut off by the top border
    assert det._border_across(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_border_axis=False))
    off.hand_area, t.area = 1000.0, 900.0
    assert off._border_across(t, "left")
