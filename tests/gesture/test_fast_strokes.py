"""Fast strokes: the object registry's second association pass (fast_match.py) and a
stroke measured through its motion-blurred frames (blur.py)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.blur import blurred_stroke
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.fast_match import far_pairs
from fogpilot.services.gesture.objects import BlobView, Objects, ObjectsConfig, Thing

BLUE = (170, 60, 20)  # BGR, a saturated blue


def _view(label: int, x: float, y: float = 100.0, area: float = 576.0) -> BlobView:
    r = int(np.sqrt(area) / 2)
    return BlobView(label, x, y, area, False, (int(x) - r, int(y) - r, int(x) + r, int(y) + r))


def _min_jerk(a: float, b: float, n: int) -> list[float]:
    return [a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5) for s in np.linspace(0, 1, n + 1)[1:]]


def _stroke_things(cfg: ObjectsConfig) -> list[int]:
    """A 24 px glove rests, then strokes 150 px in 7 frames (up to ~1.3 sizes a frame):
    the registry's object for it, numbered by first appearance, frame by frame."""
    objs = Objects(cfg)
    xs = [60.0] * 10 + _min_jerk(60.0, 210.0, 7) + [210.0] * 5
    seen: dict[int, int] = {}
    out = []
    for x in xs:
        th = objs.update([_view(1, x)])[1]
        out.append(seen.setdefault(id(th), len(seen)))
    return out


def test_a_glove_stroking_a_hand_size_per_frame_keeps_its_identity() -> None:
    assert set(_stroke_things(ObjectsConfig(fast_reach=1.5))) == {0}
    # the plain gate (one object size plus a lagging filtered speed) loses it
    assert len(set(_stroke_things(ObjectsConfig()))) > 2


def test_the_second_pass_takes_no_blob_the_first_one_matched() -> None:
    objs = Objects(ObjectsConfig(fast_reach=1.5))
    for _ in range(5):
        got = objs.update([_view(1, 100.0), _view(2, 200.0)])
    a, b = got[1], got[2]
    # blob 2 stays put; a new blob 40 px from the first object's place, blob 1 gone
    got = objs.update([_view(3, 130.0), _view(2, 200.0)])
    assert got[2] is b and got[3] is a


def test_far_pairs_nearest_first_similar_areas_only_and_seen_last_frame() -> None:
    objs = Objects()
    t1 = objs.update([_view(1, 100.0)])[1]
    t2 = objs.update([_view(1, 100.0), _view(2, 300.0, area=2000.0)])[2]
    blobs = [_view(5, 150.0), _view(6, 120.0), _view(7, 330.0, area=200.0)]

    def similar(th: Thing, b: BlobView) -> bool:
        return 0.5 <= b.area / th.area <= 2.0

    pairs = far_pairs([t1, t2], blobs, 2.5, similar)  # (reach 60 + 0 px of speed)
    assert pairs == [(0, 1)]  # the nearer blob; blob 7 a tenth of t2's area
    t1.missed = 1
    assert far_pairs([t1], blobs, 2.5, similar) == []
    assert far_pairs([t1, t2], blobs, 0.0, similar) == []
    assert far_pairs([t2], [_view(8, 330.0, area=1500.0)], 2.5, lambda th, b: False) == []


def test_a_stroking_gloves_smeared_blob_keeps_its_identity_not_a_new_suspect() -> None:
    objs = Objects(ObjectsConfig(fast_reach=1.5))
    for _ in range(12):
        objs.update([_view(1, 100.0, area=900.0)])
    for x in (104.0, 112.0, 124.0):  # a stroke from rest, accelerating
        glove = objs.update([_view(1, x, area=900.0)])[1]
    assert glove.rested and glove.moving >= 2
    # the peak: a fifth of the area (its smear), on the glove's box moved on
    got = objs.update([_view(2, 140.0, area=200.0)])
    assert got[2] is glove and not glove.suspect
    plain = Objects()
    for _ in range(12):
        plain.update([_view(1, 100.0, area=900.0)])
    for x in (104.0, 112.0, 124.0):
        plain.update([_view(1, x, area=900.0)])
    assert plain.update([_view(2, 140.0, area=200.0)])[2].suspect  # a piece off a mover


def test_a_blob_born_on_a_walker_is_its_piece_not_a_resting_gloves() -> None:
    objs = Objects(ObjectsConfig(fast_reach=1.5))
    for i in range(8):  # a walker moving right, and a resting glove beside its path
        got = objs.update([_view(1, 100.0 + 4 * i, area=600.0), _view(2, 150.0, y=120.0)])
    glove = got[2]
    # the walker and the glove's blobs gone, a new blob on the walker's box and within
    # the second pass's reach of the glove: the walker's piece, suspect
    got = objs.update([_view(3, 134.0, y=108.0)])
    assert got[3] is not glove and got[3].suspect


def test_a_blob_two_sizes_from_a_resting_glove_is_not_the_glove() -> None:
    objs = Objects(ObjectsConfig(fast_reach=1.5))
    for _ in range(8):
        glove = objs.update([_view(1, 200.0)])[1]
    assert objs.update([_view(2, 150.0)])[2] is not glove


def test_blurred_stroke_needs_a_stroke_enough_mass_and_headway() -> None:
    assert blurred_stroke("right", (100.0, 50.0), (120.0, 52.0), 120.0, 800.0, 0.1)
    assert not blurred_stroke("right", (100.0, 50.0), (95.0, 52.0), 120.0, 800.0, 0.1)
    assert not blurred_stroke("right", (100.0, 50.0), (120.0, 52.0), 60.0, 800.0, 0.1)
    assert not blurred_stroke("none", (100.0, 50.0), (120.0, 52.0), 120.0, 800.0, 0.1)
    assert not blurred_stroke("right", None, (120.0, 52.0), 120.0, 800.0, 0.1)
    assert not blurred_stroke("right", (100.0, 50.0), (120.0, 52.0), 120.0, 800.0, 0.0)
    assert blurred_stroke("up", (100.0, 50.0), (101.0, 30.0), 120.0, 800.0, 0.1)
    # a smear needs speed: 0.3 hand sizes (28 px) per frame is 8.5 px per frame
    assert blurred_stroke("up", (100.0, 50.0), (101.0, 30.0), 120.0, 800.0, 0.1, 9.0, 0.3)
    assert not blurred_stroke("up", (100.0, 50.0), (101.0, 30.0), 120.0, 800.0, 0.1, 8.0, 0.3)


def _frame(x: float, y: float, r: int) -> np.ndarray:
    """A grey scene with a blue disc of radius ``r`` px at (x, y)."""
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(120, 4, (480, 640, 3)), 0, 255).astype(np.uint8)
    cv2.circle(img, (int(x), int(y)), r, BLUE, -1)
    return img


def _fast_stroke(cfg: RobustConfig) -> list[str]:
    """A slow stroke down (the glove acquired and proven), a rest, then a fast stroke
    right: 300 px in 7 frames, up to 80 px a frame, the glove's mask shrunk to its
    saturated core (a fifth of its area: the synth's measured smear) in the frames it
    moves over 40 px. The raw directions of that stroke and after."""
    ys = [150.0] * 5 + _min_jerk(150.0, 240.0, 15) + [240.0 + np.sin(i) for i in range(25)]
    xs = [150.0] * len(ys)
    n = len(xs)
    xs += _min_jerk(150.0, 450.0, 7) + [450.0] * 15
    ys += [240.0] * (len(xs) - n)
    det = RobustDetector(cfg=cfg)
    raws, prev = [], xs[0]
    for x, y in zip(xs, ys, strict=True):
        r = 11 if abs(x - prev) > 40 else 24
        raws.append(det.process(_frame(x, y, r)).raw)
        prev = x
    return raws[n:]


def _longest_run(raws: list[str], d: str) -> int:
    best = run = 0
    for r in raws:
        run = run + 1 if r == d else 0
        best = max(best, run)
    return best


def test_a_fast_stroke_is_followed_through_its_smear() -> None:
    on = _fast_stroke(RobustConfig())  # (blur_fill on by default)
    assert _longest_run(on, "right") >= 3  # the debouncer's three frames
    assert not {"left", "up", "down"} & set(on)
    # without it the track coasts at the first shrunk frame: no direction across a gap
    assert _longest_run(_fast_stroke(RobustConfig(blur_fill=0.0)), "right") < 3


def _entering(cfg: ObjectsConfig) -> list[object]:
    """A hand raised into view through the bottom border (y = 240): fingertips first,
    then the hand, up at ~1 size a frame (seed 179000 clip 25's measured blobs): its
    object frame by frame."""
    objs = Objects(cfg)
    out: list[object] = []
    path = ((54, 232, 290), (57, 221, 577), (61, 199, 581), (62, 176, 575), (62, 150, 588))
    for k, (x, y, area) in enumerate(path):
        r = 12
        box = (x - r, y - r, x + r, min(y + r, 240))
        view = BlobView(1, float(x), float(y), float(area), k < 2, box)
        out.append(objs.update([view])[1])
    return out


def test_a_hand_raised_back_in_fast_stays_the_object_that_came_through_the_border() -> None:
    things = _entering(ObjectsConfig(fast_reach=1.5))
    first = things[0]
    assert all(th is first for th in things)
    assert isinstance(first, Thing) and first.via_border and first.suspect
    assert first.entry_box is not None and first.entry_box[3] == 240
    # the plain registry: new objects, none of them known to have come in there
    plain = _entering(ObjectsConfig())
    assert len({id(th) for th in plain}) >= 2
    last = plain[-1]
    assert isinstance(last, Thing) and not last.via_border


def _fading(cfg: ObjectsConfig) -> tuple[Thing, Thing]:
    """A blob born in view already moving (seed 1201 clip 7: a 900 px^2 object from
    nowhere, 3-4 px a frame), then its mask shrinks to 0.4 of it on its moved box: the
    object and what the shrunk blob is."""
    objs = Objects(cfg)
    for i in range(5):
        th = objs.update([_view(1, 100.0 + 4 * i, area=900.0)])[1]
    assert not th.rested and not th.via_border and th.moving >= 2
    return th, objs.update([_view(2, 120.0, area=360.0)])[2]


def test_an_object_with_no_history_keeps_no_identity_through_the_second_pass() -> None:
    th, got = _fading(ObjectsConfig(fast_reach=1.5, fast_known=True))
    assert got is not th and got.suspect  # a piece off a mover, as without the pass
    th, got = _fading(ObjectsConfig(fast_reach=1.5))
    assert got is th
    # a glove that rested, then stroked, still does (its smear on its moved box)
    objs = Objects(ObjectsConfig(fast_reach=1.5, fast_known=True))
    for _ in range(12):
        objs.update([_view(1, 100.0, area=900.0)])
    for x in (104.0, 112.0, 124.0):
        glove = objs.update([_view(1, x, area=900.0)])[1]
    assert objs.update([_view(2, 140.0, area=200.0)])[2] is glove
    # and a hand raised back in through the border (fingertips first) stays one object
    things = _entering(ObjectsConfig(fast_reach=1.5, fast_known=True))
    assert all(th is things[0] for th in things)


def _passing(cfg: ObjectsConfig) -> tuple[Thing, Thing]:
    """An object rests, then walks on steadily for longer than a stroke (a passer-by),
    and its mask shrinks to 0.4 of it on its moved box: the object and the shrunk blob's."""
    objs = Objects(cfg)
    for _ in range(5):
        objs.update([_view(1, 100.0, area=900.0)])
    for i in range(40):
        th = objs.update([_view(1, 104.0 + 4 * i, area=900.0)])[1]
    assert th.rested and th.passer
    return th, objs.update([_view(2, 268.0, area=360.0)])[2]


def test_a_passer_keeps_no_identity_through_the_second_pass() -> None:
    th, got = _passing(ObjectsConfig(fast_reach=1.5, fast_known=True))
    assert got is not th
    th, got = _passing(ObjectsConfig(fast_reach=1.5))
    assert got is th
