"""Blue objects passing by: every blob followed (objects.py), and the robust detector on
hand-made scenes with a walker."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.objects import BlobView, Objects, ObjectsConfig

BLUE = (170, 60, 20)  # BGR, a saturated blue


def _view(label: int, x: float, area: float = 400.0, border: bool = False) -> BlobView:
    r = int(np.sqrt(area) / 2)
    return BlobView(label, x, 100.0, area, border, (int(x) - r, 100 - r, int(x) + r, 100 + r))


def test_an_object_moving_steadily_for_longer_than_a_stroke_is_a_passer() -> None:
    objs = Objects(ObjectsConfig(stroke_max=30))
    things = [objs.update([_view(1, 50.0 + 3.0 * i)])[1] for i in range(40)]
    assert things[0] is things[-1]  # one identity all along
    assert not things[0].passer or any(t.moving > 30 for t in things)
    assert things[-1].passer
    assert not objs.update([_view(1, 50.0 + 3.0 * 40)])[1].entered


def test_a_hand_that_strokes_and_rests_is_never_a_passer() -> None:
    objs = Objects()
    xs: list[float] = []
    x = 100.0
    for _ in range(6):  # 20 frames of stroke, 15 of rest, six times
        for _ in range(20):
            x += 4.0
            xs.append(x)
        xs += [x] * 15
    thing = None
    for x in xs:
        thing = objs.update([_view(1, x)])[1]
    assert thing is not None and not thing.passer and thing.rested


def test_an_object_entering_through_the_border_is_suspect_until_it_stood_still() -> None:
    objs = Objects()
    th = objs.update([_view(1, 5.0, border=True)])[1]
    for i in range(1, 10):
        th = objs.update([_view(1, 5.0 + 3.0 * i)])[1]
    assert th.entered and th.suspect
    for _ in range(12):  # a hand rests half a second or more between strokes
        th = objs.update([_view(1, 32.0)])[1]
    assert th.rested and not th.suspect


def test_a_glove_fragment_filling_out_is_the_same_thing_not_a_new_suspect() -> None:
    objs = Objects()
    for i in range(5):
        objs.update([_view(1, 300.0 + 2.0 * i, area=300.0)])
    grown = objs.update([_view(1, 312.0, area=1000.0)])[1]  # 3x its area: a new object
    assert not grown.suspect


def _scene(walker_x: float | None, glove: tuple[float, float] | None) -> np.ndarray:
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    if walker_x is not None:  # a person in a blue shirt, 2.5x the glove across
        cv2.ellipse(img, (int(walker_x), 200), (55, 90), 0, 0, 360, BLUE, -1)
    if glove is not None:
        cv2.circle(img, (int(glove[0]), int(glove[1])), 25, BLUE, -1)
    return img


def test_a_walker_coming_in_from_the_edge_at_a_steady_speed_gives_no_direction() -> None:
    det = RobustDetector()
    raws = [det.process(_scene(-60.0 + 12.0 * i, None)).raw for i in range(70)]
    assert set(raws) == {"none"}
    # without the suspect, border and drift rules the same walker is a "right" stroke
    # (suspect_ends: its stroke also ends as soon as it is suspect, suspects.py)
    old = RobustDetector(
        cfg=RobustConfig(
            onset_suspect=False,
            onset_border=False,
            passers=False,
            onset_drift=0,
            suspect_ends=False,
        )
    )
    assert "right" in {old.process(_scene(-60.0 + 12.0 * i, None)).raw for i in range(70)}


def test_a_glove_stroking_from_rest_still_gives_its_direction() -> None:
    det = RobustDetector()
    tremble = [320.0 + 3.0 * np.sin(i * 2.1) for i in range(30)]  # a resting hand trembles
    stroke = [320.0 + 90.0 * (1 - np.cos(np.pi * k / 12)) for k in range(13)]
    xs = tremble + stroke + [stroke[-1]] * 10
    raws = [det.process(_scene(None, (x, 360.0))).raw for x in xs]
    assert "right" in raws and not {"left", "up", "down"} & set(raws)


def test_an_object_moving_since_it_appeared_becomes_suspect_one_that_rested_does_not() -> None:
    objs = Objects(ObjectsConfig(restless=8))
    th = objs.update([_view(1, 200.0)])[1]
    for i in range(1, 10):  # appeared mid-view, moving steadily from the start
        th = objs.update([_view(1, 200.0 + 3.0 * i)])[1]
    assert not th.entered and th.suspect
    calm = Objects(ObjectsConfig(restless=8))
    for _ in range(12):  # stood still first (a resting hand), then moves the same way
        hand = calm.update([_view(1, 400.0)])[1]
    for i in range(1, 10):
        hand = calm.update([_view(1, 400.0 + 3.0 * i)])[1]
    assert hand.rested and not hand.suspect


def test_pieces_of_a_walker_that_broke_up_are_suspect() -> None:
    objs = Objects()
    for i in range(5):  # a walker, moving right, 2500 px^2
        objs.update([_view(1, 100.0 + 4.0 * i, area=2500.0)])
    # it breaks up into two pieces, neither of which carries on as the walker
    out = objs.update([_view(1, 105.0, area=1000.0), _view(2, 130.0, area=1000.0)])
    assert out[1].suspect and out[2].suspect


def test_a_blob_left_behind_by_a_walker_that_carries_on_is_not_its_piece() -> None:
    objs = Objects()
    for i in range(5):
        objs.update([_view(1, 100.0 + 4.0 * i, area=2500.0)])
    # the walker goes on at its speed; a hand it had covered stays where it was
    out = objs.update([_view(1, 126.0, area=1800.0), _view(2, 88.0, area=500.0)])
    assert out[1].passer is False and out[1].moving >= 2
    assert not out[2].suspect


def _min_jerk(a: float, b: float, n: int) -> list[float]:
    return [a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5) for s in np.linspace(0, 1, n + 1)[1:]]


def _tremble(p: tuple[float, float], n: int) -> list[tuple[float, float]]:
    return [(p[0] + 2.0 * np.sin(i * 2.1), p[1] + 2.0 * np.cos(i * 1.7)) for i in range(n)]


def _leave_and_come_back(cfg: RobustConfig) -> tuple[list[str], int]:
    """A glove strokes right, drops out of view through the bottom, and is raised back
    in (an "up" stroke from the border) to rest elsewhere. Returns the raw directions
    and the frame the glove is raised back at."""
    path = _tremble((200.0, 240.0), 30)
    path += [(x, 240.0) for x in _min_jerk(200.0, 300.0, 12)] + _tremble((300.0, 240.0), 25)
    path += [(300.0, y) for y in _min_jerk(240.0, 540.0, 12)] + [(300.0, 540.0)] * 20
    back = len(path)
    path += [(420.0, y) for y in _min_jerk(540.0, 300.0, 12)] + _tremble((420.0, 300.0), 25)
    det = RobustDetector(cfg=cfg)
    return [det.process(_scene(None, p)).raw for p in path], back


def test_a_glove_raised_back_into_view_gives_its_up_stroke_once_it_stops() -> None:
    raws, back = _leave_and_come_back(RobustConfig(reentry=True))
    assert "right" in raws[:back] and "down" in raws[:back]
    late = raws[back:]
    assert "up" in late and not {"left", "right", "down"} & set(late)
    # reported within the stroke's 0.5 s grace after it ended
    assert late.index("up") <= 12 + 15 - 3
    # without the re-entry rule the border rules keep it out (a walker's way in)
    old, _ = _leave_and_come_back(RobustConfig(reentry=False))
    assert "up" not in old[back:]


def test_a_hand_sized_object_coming_in_from_the_edge_without_stopping_gives_nothing() -> None:
    """A hand-sized blue thing (a ball, a bag) enters through the border and crosses the
    view at a steady speed after a glove was seen: it never stops, so the inward stroke
    held back at its entry is never let through, with the re-entry rule on or off."""
    for reentry in (True, False):
        assert _crossing_raws(RobustConfig(reentry=reentry)) == {"none"}


def _crossing_raws(cfg: RobustConfig) -> set[str]:
    det = RobustDetector(cfg=cfg)
    for p in _tremble((320.0, 360.0), 30) + [(x, 360.0) for x in _min_jerk(320.0, 420.0, 12)]:
        det.process(_scene(None, p))
    for _ in range(30):  # the glove leaves the view (its size is still remembered)
        det.process(_scene(None, None))
    return {det.process(_scene(None, (-30.0 + 9.0 * i, 200.0))).raw for i in range(70)}


def test_a_new_blob_where_a_passing_object_s_colour_was_taken_out_is_suspect() -> None:
    objs = Objects()
    glove = objs.update([_view(1, 100.0)])[1]
    for _ in range(5):  # the glove rests, one object all along
        glove = objs.update([_view(1, 100.0)])[1]
    # a car's colour taken out around both: the glove goes on as itself, a piece of
    # the car new there is the car's
    carved = BlobView(2, 160.0, 100.0, 300.0, False, (150, 90, 170, 110), carved=True)
    kept = BlobView(1, 100.0, 100.0, 400.0, False, (90, 90, 110, 110), carved=True)
    things = objs.update([kept, carved])
    assert things[1] is glove and not things[1].suspect
    assert things[2].entered and things[2].suspect
    # without the flag the same piece would be a new, unsuspected object
    fresh = Objects().update([BlobView(2, 160.0, 100.0, 300.0, False, (150, 90, 170, 110))])
    assert not fresh[2].suspect
