"""A stroke under way carried through the glove's merge with a passing walker
(:mod:`.carry`, ``look_carry``)."""

from __future__ import annotations

from fogpilot.services.gesture.carry import continues
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Window
from fogpilot.services.gesture.track import Track
from fogtest.glove_scene import WALKER, walker_frame


def test_a_fit_continues_a_stroke_only_along_it_at_speed() -> None:
    last = (100.0, 100.0)
    assert continues("right", last, (110.0, 101.0), 2.0, 1.4)
    assert not continues("right", last, (101.0, 100.0), 2.0, 1.4)  # too slow: it stopped
    assert not continues("right", last, (90.0, 100.0), 2.0, 1.4)  # back the other way
    assert not continues("right", last, (106.0, 108.0), 2.0, 1.4)  # off the stroke's axis
    assert continues("up", last, (99.0, 90.0), 2.0, 1.4)
    assert not continues("down", last, (99.0, 90.0), 2.0, 1.4)
    assert not continues("none", last, (110.0, 100.0), 2.0, 1.4)


def _run(
    cfg: RobustConfig,
    start: float = 240.0,
    step: float = 14.0,
    walker: tuple[int, int, int] = WALKER,
) -> list[tuple[str, str]]:
    """(what the glove does, raw) per frame: a stroke right (proven), a rest while a
    walker comes in from the right at 4 px/frame, a second stroke right (``step`` px a
    frame) whose glove joins the walker's blob at its third frame and goes on in front
    of it."""
    det = RobustDetector(cfg=cfg)
    gx, gy, wx = start, 300.0, 900.0
    rows = []
    for i in range(140):
        what = "rest"
        if 20 <= i < 30:
            gx, what = gx + 12.0, "first"
        elif 100 <= i < 112:
            gx, what = gx + step, "second"
        wx -= 4.0
        frame = walker_frame(wx, (gx, gy), walker_y=300, axes=(40, 70), walker=walker)
        rows.append((what, det.process(frame).raw))
    return rows


def test_a_stroke_into_a_passer_s_blob_goes_on() -> None:
    # (mover_colour off: the walker's colour stays in the mask, so the glove merges)
    cfg = RobustConfig(mover_colour=False, look_carry=True)
    rows = _run(cfg)
    second = [raw for what, raw in rows if what == "second"]
    assert second.count("right") >= 6  # carried on in front of the walker
    assert {raw for _, raw in rows} == {"none", "right"}  # never the walker's "left"
    # without the rule the merge ended the stroke at its second frame: the debouncer
    # (3 frames) never confirmed it
    old = [raw for what, raw in _run(RobustConfig(mover_colour=False, look_carry=False))]
    assert old[100:112].count("right") < 3


def test_a_stroke_into_a_walker_of_the_glove_s_shade_goes_on_a_few_frames() -> None:
    # a walker of nearly the glove's shade: its template fits nowhere distinctly in the
    # merged blob, which is measured by its moving pixels (merged_carry)
    shade = (160, 60, 30)
    cfg = RobustConfig(mover_colour=False, merged_carry=3)
    rows = _run(cfg, 250.0, 16.0, shade)
    assert {raw for _, raw in rows} == {"none", "right"}
    assert [raw for what, raw in rows if what == "second"].count("right") >= 8
    # without it the first moving frame of the merged mass ended the stroke's report
    off = _run(RobustConfig(mover_colour=False, merged_carry=0), 250.0, 16.0, shade)
    assert [raw for what, raw in off if what == "second"].count("right") <= 5


def _stroking(det: RobustDetector) -> Track:
    """A proven track of the remembered hand's size (400 px^2), stroking right."""
    t = Track(100.0, 100.0, 400.0, det.cfg.track)
    t.proven, t.direction = True, "right"
    det.hand_area = 400.0
    return t


def test_a_merged_frame_carries_a_proven_hand_s_stroke_a_few_frames_at_most() -> None:
    det = RobustDetector(cfg=RobustConfig(merged_carry=3))
    t = _stroking(det)
    ahead = _Window(108.0, 100.0, 400.0, 98, 90, 118, 110)  # 8 px on to the right
    assert det._carries_merged(t, (100.0, 100.0), ahead)
    t.carried = 3  # three merged frames carried already
    assert not det._carries_merged(t, (100.0, 100.0), ahead)
    t.carried = 0
    back = _Window(96.0, 100.0, 400.0, 86, 90, 106, 110)
    assert not det._carries_merged(t, (100.0, 100.0), back)  # the window went back
    t.suspect = True  # on an object in through the border or off a walker
    assert not det._carries_merged(t, (100.0, 100.0), ahead)
    t.suspect, t.proven = False, False  # never made a stroke
    assert not det._carries_merged(t, (100.0, 100.0), ahead)
    t.proven = True
    det.hand_area = 4000.0  # not the remembered proven hand's size
    assert not det._carries_merged(t, (100.0, 100.0), ahead)
    det.hand_area, t.direction = 400.0, "none"  # no stroke under way
    assert not det._carries_merged(t, (100.0, 100.0), ahead)
    off = RobustDetector(cfg=RobustConfig(merged_carry=0))
    assert not off._carries_merged(_stroking(off), (100.0, 100.0), ahead)
