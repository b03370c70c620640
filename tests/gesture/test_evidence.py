"""Evidence of the hand (:mod:`.evidence`): a followed object that rests, strokes a hand
length and rests again is the hand; the track gives way to it (``evidence``)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Blob, _Components
from fogpilot.services.gesture.evidence import Evidence, EvidenceConfig
from fogpilot.services.gesture.objects import BlobView, Objects, Thing
from fogpilot.services.gesture.track import Track, TrackConfig


def _view(
    label: int, x: float, y: float = 100.0, half: int = 10, at_border: bool = False
) -> BlobView:
    """A square blob of side ``2 * half`` px centred at (x, y)."""
    x0, y0 = int(round(x)) - half, int(round(y)) - half
    return BlobView(
        label, x, y, 4.0 * half * half, at_border, (x0, y0, x0 + 2 * half, y0 + 2 * half)
    )


def _run(xs: list[float], half: int = 10) -> Thing:
    """Follow one blob through the centres ``xs`` (one a frame); its object."""
    objs = Objects()
    thing = None
    for x in xs:
        thing = objs.update([_view(1, x, half=half)])[1]
    assert thing is not None
    return thing


def _stroke(x0: float, amp: float, n: int) -> list[float]:
    """A minimum-jerk stroke of ``amp`` px over ``n`` frames from ``x0``."""
    tau = np.linspace(0.0, 1.0, n + 1)[1:]
    return [x0 + amp * float(10 * t**3 - 15 * t**4 + 6 * t**5) for t in tau]


def test_rest_stroke_rest_counts_one_stroke() -> None:
    xs = [100.0] * 12 + _stroke(100.0, 60.0, 12) + [160.0] * 10
    assert _run(xs).ev.strokes == 1


def test_a_walker_never_rests_and_makes_no_stroke() -> None:
    xs = [20.0 + 3.0 * k for k in range(80)]
    assert _run(xs).ev.strokes == 0


def test_a_still_object_that_trembles_makes_no_stroke() -> None:
    xs = [100.0 + 1.5 * np.sin(k) for k in range(80)]
    assert _run(xs).ev.strokes == 0


def test_too_short_a_travel_is_no_stroke() -> None:
    """A stroke carries the centre ``travel`` of the object's sizes (20 px here)."""
    xs = [100.0] * 12 + _stroke(100.0, 15.0, 12) + [115.0] * 10
    assert _run(xs).ev.strokes == 0


def test_a_run_slower_than_a_stroke_is_none() -> None:
    """From rest to rest in more than ``max_run`` frames: a slow drift, not a stroke."""
    cfg = EvidenceConfig()
    n = cfg.max_run + 10
    xs = [100.0] * 12 + _stroke(100.0, 60.0, n) + [160.0] * 10
    assert _run(xs).ev.strokes == 0


def _evidence_of(boxes: list[tuple[int, int, int, int]], areas: list[float]) -> Evidence:
    """Feed one Evidence still-rest, moving frames, still-rest with these boxes."""
    cfg = EvidenceConfig()
    ev = Evidence()
    frame = 0
    for box, area in zip(boxes, areas, strict=True):
        x, y = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        moving = box != boxes[0] and box != boxes[-1]
        still = 0 if moving else cfg.settle
        ev.step(x, y, area, box, still, frame, cfg)
        frame += 1
    return ev


def test_a_blob_that_only_grows_at_one_edge_makes_no_stroke() -> None:
    """A flag whose far stripe is seen again: the centre moves, one edge stays."""
    first, last = (100, 100, 120, 120), (100, 100, 170, 120)
    mid = (100, 100, 145, 120)
    assert _evidence_of([first, mid, last], [400.0, 400.0, 400.0]).strokes == 0


def test_a_whole_box_carried_along_is_a_stroke() -> None:
    first, last = (100, 100, 120, 120), (150, 100, 170, 120)
    mid = (125, 100, 145, 120)
    assert _evidence_of([first, mid, last], [400.0, 400.0, 400.0]).strokes == 1


def test_an_area_that_changed_much_makes_no_stroke() -> None:
    first, last = (100, 100, 120, 120), (150, 100, 170, 120)
    mid = (125, 100, 145, 120)
    assert _evidence_of([first, mid, last], [400.0, 400.0, 1000.0]).strokes == 0


def test_a_glove_raised_into_view_counts_its_arrival() -> None:
    """First seen at the border (its fingertips), it comes in and rests: a stroke."""
    objs = Objects()
    thing = objs.update([_view(1, 100.0, 232.0, half=6, at_border=True)])[1]
    ys = [232.0 - 8.0 * k for k in range(1, 10)] + [160.0] * 10
    for y in ys:
        thing = objs.update([_view(1, 100.0, y)])[1]
    assert thing.ev.strokes == 1


def _detector(with_hand: float | None) -> tuple[RobustDetector, Track, list[_Blob], _Components]:
    """A track on a still object (label 1, never stroked) and a blob (label 2) whose
    object stroked one frame ago."""
    det = RobustDetector(cfg=RobustConfig())
    det.hand_area = with_hand
    labels = np.zeros((240, 320), np.int32)
    labels[40:80, 40:90] = 1
    labels[100:120, 200:220] = 2
    stats = np.array([[0, 0, 320, 240, 0], [40, 40, 50, 40, 2000], [200, 100, 20, 20, 400]])
    comps = _Components(labels, stats, np.zeros((3, 2)))
    book = Thing(_view(1, 65.0, 60.0, half=22))
    glove = Thing(_view(2, 210.0, 110.0))
    det.objects.frame = 100
    glove.ev.strokes, glove.ev.last, glove.ev.start = 1, 99, 60  # rested from frame 60
    det.things = {1: book, 2: glove}
    t = Track(65.0, 60.0, 2000.0, TrackConfig())
    t.ids = {1}
    blobs = [
        _Blob(1, 65.0, 60.0, 2000.0, 40, 40, 50, 40),
        _Blob(2, 210.0, 110.0, 400.0, 200, 100, 20, 20),
    ]
    return det, t, blobs, comps


def test_a_track_on_an_object_that_never_stroked_gives_way() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    picked = det._stroked_instead(blobs, t, comps, (240, 320))
    assert picked is not None and picked.label == 2


def test_the_switch_sets_the_seen_size_to_the_strokers() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    det.seen_area = 2000.0  # taught by the still object
    mask = (comps.labels > 0).astype(np.uint8) * 255
    det._acquire(blobs[1], mask, None, comps, (240, 320), evidence=True)
    assert det.track is not None and det.track.ids == {2}
    assert det.seen_area == 400.0


def test_no_switch_off_the_proven_hands_size() -> None:
    """A proven hand's size is the identity: a stroker 5x smaller is not taken."""
    det, t, blobs, comps = _detector(with_hand=2000.0)
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_no_switch_from_a_track_whose_object_strokes() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    det.things[1].ev.strokes = 1
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_no_switch_mid_stroke() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    t.direction = "left"
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_an_old_stroke_is_no_evidence() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    det.things[2].ev.last = det.objects.frame - EvidenceConfig().recent - 1
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_no_evidence_from_a_rest_before_the_background_was_known() -> None:
    """Before ``bg_static`` frames every blue pixel is foreground: blobs come and go."""
    det, t, blobs, comps = _detector(with_hand=None)
    det.things[2].ev.start = det.cfg.bg_static - 1
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_no_evidence_from_a_piece_of_a_moving_object() -> None:
    """A blob that appeared off a moving object (a car's fragment) is a piece of it."""
    det, t, blobs, comps = _detector(with_hand=None)
    det.things[2].entered = True
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None


def test_switched_off() -> None:
    det, t, blobs, comps = _detector(with_hand=None)
    det.cfg = RobustConfig(evidence=False)
    assert det._stroked_instead(blobs, t, comps, (240, 320)) is None
