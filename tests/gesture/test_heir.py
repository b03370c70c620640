"""The glove coming out of a merge takes over its object's standing (:mod:`.heir`)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector, _Components
from fogpilot.services.gesture.heir import inherit, is_heir
from fogpilot.services.gesture.objects import BlobView, Objects, Thing
from fogpilot.services.gesture.track import Track, TrackConfig


def _glove_at_rest() -> Thing:
    """An object followed for a while, never at the border, that has stood still."""
    th = Thing(BlobView(1, 50.0, 50.0, 600.0, False, (38, 38, 62, 62)))
    th.age, th.still, th.rested = 40, 5, True
    assert not th.suspect
    return th


def _spawned() -> Thing:
    """A new object that appeared on a moving one: suspect."""
    th = Thing(BlobView(2, 60.0, 50.0, 600.0, False, (48, 38, 72, 62)), spawned=True)
    assert th.suspect
    return th


def test_only_a_new_other_object_is_an_heir() -> None:
    glove = _glove_at_rest()
    assert is_heir(_spawned(), glove)
    assert not is_heir(glove, glove)
    old = _spawned()
    old.age = 5
    assert not is_heir(old, glove)  # the registry has followed it: its own history


def test_inherit_takes_over_the_standing() -> None:
    glove, new = _glove_at_rest(), _spawned()
    inherit(new, glove)
    assert not new.suspect and new.age == glove.age
    walker = _spawned()
    walker.passer = True
    heir = _spawned()
    inherit(heir, walker)
    assert heir.suspect and heir.passer  # a passer's heir is a passer


def _out_of_merge(cfg: RobustConfig, blind: int = 0) -> bool:
    """A proven track followed by its template last frame (``was_looked``; with
    ``blind``: that many ambiguous frames ago, the new object as old as that) is measured
    on a new, suspect object; the object it stood on before was the glove at rest.
    Whether the track is suspect after the frame's judgement."""
    det = RobustDetector(cfg=cfg)
    det.objects = Objects()
    t = Track(60.0, 50.0, 600.0, TrackConfig())
    t.ids = {2}
    det.track_thing = _glove_at_rest()
    det.was_looked = blind == 0
    det.after_look = blind
    new = _spawned()
    new.age = blind
    det.things = {2: new}
    stats = np.zeros((3, 5), np.int32)
    stats[2] = (48, 38, 24, 24, 600)  # the track's blob, label 2 (cv2 stats row)
    comps = _Components(np.zeros((100, 100), np.int32), stats, np.zeros((3, 2)))
    det._on_passer(comps, t)
    return t.suspect


def test_with_the_rule_the_glove_out_of_the_merge_is_not_suspect() -> None:
    assert not _out_of_merge(RobustConfig(look_heir=True))


def test_without_it_the_glove_is_a_suspect_new_object() -> None:
    assert _out_of_merge(RobustConfig(look_heir=False))


def test_after_blind_frames_only_within_look_heir_blind() -> None:
    assert not _out_of_merge(RobustConfig(look_heir=True, look_heir_blind=2), blind=2)
    assert _out_of_merge(RobustConfig(look_heir=True, look_heir_blind=1), blind=2)
