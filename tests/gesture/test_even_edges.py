"""An onset's blob moved as a whole (:mod:`fogpilot.services.gesture.even_edges`): a blob
that grows at one edge while the other jitters is no stroke."""

from __future__ import annotations

from fogpilot.services.gesture.even_edges import moved_evenly


def test_a_translated_blob_moved_evenly() -> None:
    boxes = [(100, 50, 130, 80), (100, 40, 130, 70)]  # 10 px up, both edges
    assert moved_evenly(boxes, "up", 0.25)
    blurred = [(100, 50, 130, 80), (100, 36, 130, 72)]  # leading edge 14, trailing 8
    assert moved_evenly(blurred, "up", 0.25)
    assert moved_evenly([(10, 0, 40, 30), (22, 0, 52, 30)], "right", 0.25)


def test_a_blob_filling_out_at_one_edge_did_not() -> None:
    # seed 600 clip_002: the top edge 17 px up (fingers back in the mask), bottom 1 px
    boxes = [(208, 117, 223, 132), (208, 100, 224, 131)]
    assert not moved_evenly(boxes, "up", 0.25)
    assert moved_evenly(boxes, "up", 0.0)  # off
    assert not moved_evenly([(10, 0, 40, 30), (10, 0, 60, 30)], "right", 0.25)  # grew


def test_nothing_to_judge_is_no_objection() -> None:
    assert moved_evenly([(0, 0, 10, 10)], "up", 0.25)
    assert moved_evenly([(0, 0, 10, 10), (0, 5, 10, 15)], "none", 0.25)
    assert moved_evenly([(0, 0, 10, 10), (0, 0, 10, 10)], "up", 0.25)  # no edge moved up
