"""The track's own drift (drift.py): steady motion below a stroke's speed, and the
robust detector's onset rule on it."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.drift import Drift, DriftConfig

BLUE = (170, 60, 20)  # BGR, a saturated blue


def test_a_steady_creep_drifts_and_a_rest_ends_it() -> None:
    d = Drift()
    for _ in range(8):
        d.update(1.0, 0.1, 20.0, stroking=False, onset=2.0)  # 0.05 hand sizes per frame, one way
    assert d.run == 8 and d.drifting(6) and not d.drifting(9)
    d.update(0.0, 0.0, 20.0, stroking=False, onset=2.0)
    d.update(0.1, 0.0, 20.0, stroking=False, onset=2.0)
    assert d.drifting(6)  # two slow frames are no rest ...
    d.update(0.0, 0.1, 20.0, stroking=False, onset=2.0)
    assert d.run == 0 and not d.drifting(1)  # ... three are


def test_a_hand_starting_from_rest_does_not_drift() -> None:
    d = Drift()
    for _ in range(20):  # resting, trembling
        d.update(0.3, -0.2, 20.0, stroking=False, onset=2.0)
    for v in (1.0, 3.0, 5.0, 8.0, 8.0, 8.0, 8.0):  # accelerating through its onset
        d.update(v, 0.0, 20.0, stroking=False, onset=2.0)
    assert d.run <= 2 and not d.drifting(6)  # (its onset held back by another rule)
    assert not d.drifting(0)  # 0: the rule is off


def test_a_turn_starts_a_new_run_and_a_stroke_is_no_drift() -> None:
    d = Drift()
    for _ in range(5):
        d.update(1.0, 0.0, 20.0, stroking=False, onset=2.0)
    d.update(-1.0, 0.0, 20.0, stroking=False, onset=2.0)  # turned round: trembling, not creeping
    assert d.run == 1
    for _ in range(10):
        d.update(4.0, 0.0, 20.0, stroking=True, onset=2.0)
    assert d.run == 0


# A resting glove's measured velocity (px/frame over the baseline), three frames over
# and over: one about the drift speed (0.5 px/frame for this size), always roughly the
# same way, then two slower ones back (tuning seed 157000 clip 14, before its stroke)
JITTER = [(-0.50, 0.37), (-0.06, -0.46), (0.13, 0.01), (-0.59, 0.39), (-0.18, -0.35), (0.30, -0.12)]


def test_a_resting_glove_jittering_back_and_forth_does_not_drift() -> None:
    d, old = Drift(), Drift(DriftConfig(progress=0.0))
    for vx, vy in JITTER * 4:
        for x in (d, old):
            x.update(vx, vy, 34.8, stroking=False, onset=2.4)
    assert old.drifting(6)  # counted without headway: its next stroke was held back
    assert not d.drifting(3)  # the glove went nowhere
    # the same frames' shifts all one way (a fragment creeping with pauses) still drift
    d = Drift()
    for vx, _ in JITTER * 4:
        d.update(-abs(vx) - 0.3, 0.0, 34.8, stroking=False, onset=2.4)
    assert d.drifting(6)


def test_headway_counts_the_still_frames_of_a_run() -> None:
    d = Drift()
    for _ in range(4):
        d.update(1.0, 0.0, 20.0, stroking=False, onset=2.0)
    assert d.elapsed == 4 and d.headway(0.5)
    d.update(-0.4, 0.0, 20.0, stroking=False, onset=2.0)  # a slow frame back: still in the run
    assert d.run == 4 and d.elapsed == 5 and d.dx == 3.6 and d.headway(0.5)
    assert not d.headway(0.8)  # 3.6 px in 5 frames


def _frame(x: float | None) -> np.ndarray:
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    if x is not None:
        cv2.circle(img, (int(round(x)), 240), 25, BLUE, -1)
    return img


def _path(creep: int) -> list[float | None]:
    """An empty view for 10 frames; the glove in it, still for 20 frames, then ``creep``
    frames at 2 px/frame (under half the onset speed for its size), then 8 frames at
    8 px/frame (a stroke's speed)."""
    xs: list[float | None] = [None] * 10
    x = 200.0
    xs += [x] * 20
    for _ in range(creep):
        x += 2.0
        xs.append(x)
    for _ in range(8):
        x += 8.0
        xs.append(x)
    return xs


def _raws(cfg: RobustConfig, xs: list[float | None]) -> set[str]:
    det = RobustDetector(cfg=cfg)
    return {det.process(_frame(x)).raw for x in xs}


def test_no_onset_from_a_track_that_crept_along_before_it_sped_up() -> None:
    # the object registry's own rules (a blob moving steadily since it appeared is
    # suspect) are off: a car's fragment is a new object every few frames there
    base = RobustConfig(onset_suspect=False, passers=False)
    crept = _path(20)
    assert "right" in _raws(RobustConfig(onset_suspect=False, passers=False, onset_drift=0), crept)
    assert _raws(base, crept) == {"none"}
    # the same speed-up from rest (a stroke) is a stroke
    assert "right" in _raws(base, _path(0))


def test_after_a_blind_frame_a_stroke_needs_a_rest_first() -> None:
    d = Drift()
    d.lost_sight()  # merged with a moving object: no trustworthy measurement
    assert d.blocked(6, after_blind=True) and not d.blocked(6, after_blind=False)
    d.update(1.0, 0.0, 20.0, stroking=False, onset=2.0)  # came out creeping with it
    d.update(0.0, 0.0, 20.0, stroking=False, onset=2.0)
    assert d.blocked(6, after_blind=True)
    for _ in range(2):  # seen standing still: the hand left behind, resting
        d.update(0.0, 0.0, 20.0, stroking=False, onset=2.0)
    assert not d.blocked(6, after_blind=True)


def test_a_jittering_resting_mask_is_at_rest_after_blindness() -> None:
    d = Drift()
    d.lost_sight()
    for i in range(3):  # a resting glove's fading mask: its centre wanders ~1 px a frame
        d.update(0.8 if i % 2 else -0.6, 0.5, 30.0, stroking=False, onset=2.0)
    assert not d.blocked(6, after_blind=True)
    d.lost_sight()
    for _ in range(8):  # out of the merge creeping at 0.6 onset speeds: a car's piece
        d.update(1.2, 0.0, 30.0, stroking=False, onset=2.0)
    assert d.blocked(0, after_blind=True) and d.drifting(6)


def test_a_blind_track_jittering_in_place_is_at_rest_one_moving_on_is_not() -> None:
    rng = np.random.default_rng(1)
    jitter = [(100.0 + rng.uniform(-1.5, 1.5), 100.0 + rng.uniform(-1.5, 1.5)) for _ in range(8)]
    d = Drift(DriftConfig(rest_spread=0.15))  # (off by default, see DriftConfig)
    d.unsure = True
    d.settle_at(jitter, 25.0)  # a px or two each frame, its place the same: at rest
    assert not d.unsure
    creeping = [(100.0 + 1.5 * i, 100.0) for i in range(8)]  # a walker's piece, 1.5 px/frame
    d.unsure = True
    d.settle_at(creeping, 25.0)
    assert d.unsure
    off = Drift(DriftConfig())
    off.unsure = True
    off.settle_at(jitter, 25.0)
    assert off.unsure
