"""The proven hand dropping out of view through the bottom border (:mod:`.leaving`):
its "down" onset is reported past the border guards (``leave_report``)."""

from __future__ import annotations

import dataclasses

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.leaving import came_onto_bottom, top_edge_moved
from fogtest.disc_scene import disc_frame, proven_at

NONE: frozenset[str] = frozenset()
BOTTOM = frozenset({"up"})


def test_came_onto_bottom_only_for_down_onto_the_bottom_from_in_view() -> None:
    assert came_onto_bottom("down", [NONE, NONE, BOTTOM])
    assert came_onto_bottom("down", [NONE, BOTTOM, BOTTOM])
    assert not came_onto_bottom("down", [BOTTOM, BOTTOM, BOTTOM])  # sat at the border
    assert not came_onto_bottom("up", [NONE, NONE, BOTTOM])  # not outward
    assert not came_onto_bottom("down", [NONE, NONE, frozenset({"up", "left"})])  # corner
    assert not came_onto_bottom("down", [NONE, NONE, NONE])  # wholly in view
    assert not came_onto_bottom("down", [BOTTOM])


def test_top_edge_must_go_down_with_the_centre() -> None:
    hist = [(100.0, 200.0), (100.0, 210.0), (100.0, 220.0)]  # centre 20 px down
    going = [(90, 185, 110, 215), (90, 195, 110, 225), (90, 206, 110, 240)]
    assert top_edge_moved(going, hist, 0.5)  # top edge 21 px down: going out
    fading = [(90, 185, 110, 240), (90, 186, 110, 240), (90, 188, 110, 240)]
    assert not top_edge_moved(fading, hist, 0.5)  # only the centre moved
    assert not top_edge_moved(going[1:], hist, 0.5)  # the boxes do not cover it
    up = [(x, 250.0 - y) for x, y in hist]
    assert not top_edge_moved(going, up, 0.5)  # the centre went up


def _leave_low(cfg: RobustConfig) -> list[str]:
    """A glove strokes right (proven: its size remembered), rests low in the view and
    drops out through the bottom border, touching it from the stroke's second frame:
    the directions of that stroke's frames."""
    det = RobustDetector(cfg=cfg)
    y = 440.0
    pts, x = proven_at(200.0, y)
    for p in pts:
        det.process(disc_frame(*p))
    raws = []
    for dy in (6.0, 14.0, 12.0, 12.0, 12.0, 12.0):  # down and out
        y += dy
        raws.append(det.process(disc_frame(x, y)).raw)
    return raws


def test_a_hand_dropping_out_of_view_low_makes_its_down() -> None:
    cfg = RobustConfig(leave_report=True)
    assert _leave_low(cfg).count("down") >= 3  # the debouncer confirms after 3
    # without the rule the border guards hold every onset back
    assert "down" not in _leave_low(dataclasses.replace(cfg, leave_report=False))
