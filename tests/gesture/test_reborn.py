"""A resting glove's blob re-born as a new object is vouched for by the track's rest (.reborn)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.objects import BlobView, Thing
from fogpilot.services.gesture.reborn import rest_vouches
from fogpilot.services.gesture.track import Track, TrackConfig


def test_rest_vouches_only_for_a_restless_object_born_soon_after_the_rest() -> None:
    assert rest_vouches(True, born=80, rest_at=77, within=12)
    assert not rest_vouches(True, born=95, rest_at=77, within=12)  # too long after
    assert not rest_vouches(True, born=70, rest_at=77, within=12)  # born before the rest
    assert not rest_vouches(False, born=80, rest_at=77, within=12)  # in through the border
    assert not rest_vouches(True, born=80, rest_at=None, within=12)  # never seen at rest
    assert not rest_vouches(True, born=80, rest_at=77, within=0)  # off


class _Comps:
    def __init__(self) -> None:
        self.stats = np.array([[0, 0, 320, 240, 0], [50, 50, 40, 40, 1500]], np.int32)


def _suspect_after_rebirth(cfg: RobustConfig, entered: bool = False, rest: bool = True) -> bool:
    """The track stood on a still glove (object A); its blob is now a new object B that
    appeared 3 frames later and has moved steadily since (restless)."""
    det = RobustDetector(cfg=cfg)
    t = Track(70.0, 70.0, 1500.0, TrackConfig())
    t.ids = {1}
    view = BlobView(1, 70.0, 70.0, 1500.0, False, (50, 50, 90, 90), False)
    a = Thing(view)
    a.still = 10 if rest else 0
    det.objects.frame = 78
    det.things = {1: a}
    det._on_passer(_Comps(), t)  # type: ignore[arg-type]
    b = Thing(view, spawned=entered)
    b.age, b.moving, b.restless = 6, 6, True
    assert b.suspect
    det.objects.frame = 85
    det.things = {1: b}
    det._on_passer(_Comps(), t)  # type: ignore[arg-type]
    return t.suspect


def test_the_track_rest_vouches_for_the_reborn_glove() -> None:
    assert not _suspect_after_rebirth(RobustConfig(reborn_rest=12))


def test_without_the_rule_it_is_suspect() -> None:
    assert _suspect_after_rebirth(RobustConfig(reborn_rest=0))


def test_no_vouching_for_a_piece_off_a_mover_nor_without_a_rest() -> None:
    assert _suspect_after_rebirth(RobustConfig(reborn_rest=12), entered=True)
    assert _suspect_after_rebirth(RobustConfig(reborn_rest=12), rest=False)
