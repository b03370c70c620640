"""Onset guards of :mod:`fogpilot.services.gesture.left_view`: no onset right after a
drift run (``onset_crept``), from a centre measured two ways over the baseline
(``onset_one_fit``), nor from a blob that came off or onto a border (``onset_border_steady``)."""

from __future__ import annotations

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.drift import Drift, DriftConfig
from fogpilot.services.gesture.left_view import one_fit, same_borders, still_crept
from fogpilot.services.gesture.track import Track


def test_one_fit_needs_one_kind_of_measurement_over_the_baseline() -> None:
    assert one_fit([False, False, False])
    assert one_fit([True, True, True])
    assert not one_fit([False, False, True])  # the template's first fit: a jump
    assert not one_fit([True, False, False])  # back on its blob
    assert one_fit([])


def test_crept_holds_after_a_turn_until_a_rest() -> None:
    d = Drift(DriftConfig())
    for _ in range(7):  # creeping left, 1 px a frame, hand size 20 px
        d.update(-1.0, 0.0, 20.0, False, 2.0)
    left = still_crept(0, d, 6)
    assert left == 6
    d.update(0.0, -1.0, 20.0, False, 2.0)  # a turn: the run starts again ...
    assert not d.drifting(6)
    left = still_crept(left, d, 6)
    assert left == 5  # ... but it did not stand still: the block holds
    for _ in range(3):
        d.update(0.0, 0.0, 20.0, False, 2.0)
    assert still_crept(left, d, 6) == 0  # at rest: a stroke may start
    assert still_crept(0, Drift(DriftConfig()), 0) == 0  # off


def test_may_start_refuses_a_track_that_crept() -> None:
    det = RobustDetector(cfg=RobustConfig(onset_crept=True, prove_from_rest=False))
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    t.crept = 3
    assert not det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_crept=False, prove_from_rest=False))
    assert off._may_start(t, "left")


def test_same_borders_over_the_baseline() -> None:
    bottom = frozenset({"up"})
    assert same_borders([bottom, bottom, bottom])
    assert same_borders([frozenset(), frozenset(), frozenset()])
    assert not same_borders([bottom, bottom, frozenset()])  # came off the bottom
    assert not same_borders([frozenset(), bottom, bottom])  # onto it


def test_may_start_refuses_a_blob_that_came_off_the_border() -> None:
    det = RobustDetector(cfg=RobustConfig(prove_from_rest=False))  # (first_proof.py's own)
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    t.borders.extend([frozenset({"up"}), frozenset({"up"}), frozenset()])
    assert not det._may_start(t, "left")
    t.borders.extend([frozenset(), frozenset(), frozenset()])
    assert det._may_start(t, "left")
    off = RobustDetector(cfg=RobustConfig(onset_border_steady=False, prove_from_rest=False))
    t.borders.extend([frozenset({"up"}), frozenset()])
    assert off._may_start(t, "left")
