"""The proven glove coming out of a merge is no piece of the passer (emerged.py)."""

from __future__ import annotations

import dataclasses

from fogpilot.services.gesture.emerged import emerging_glove, is_emerged
from fogpilot.services.gesture.objects import BlobView, Objects


def _view(label: int, x: float, area: float, glove: bool = False, carved: bool = False) -> BlobView:
    r = int(area**0.5 / 2)
    return BlobView(
        label, x, 100.0, area, False, (int(x) - r, 100 - r, int(x) + r, 100 + r), carved, glove
    )


def test_only_a_proven_track_followed_by_its_template_is_expected() -> None:
    assert emerging_glove(True, False, True, 900.0, (50.0, 60.0), 30.0) is not None
    assert emerging_glove(False, False, True, 900.0, (50.0, 60.0), 30.0) is None  # unproven
    assert emerging_glove(True, False, False, 900.0, (50.0, 60.0), 30.0) is None  # no fit
    assert emerging_glove(True, True, True, 900.0, (50.0, 60.0), 30.0) is None  # alien
    assert emerging_glove(True, False, True, None, (50.0, 60.0), 30.0) is None  # no hand


def test_a_blob_is_the_glove_only_at_the_prediction_and_the_hands_size() -> None:
    e = emerging_glove(True, False, True, 900.0, (50.0, 60.0), 30.0)
    band = (0.4, 2.0)
    assert is_emerged(e, 55.0, 64.0, 1000.0, 0.5, band)
    assert not is_emerged(e, 70.0, 60.0, 1000.0, 0.5, band)  # 20 px off: beyond 0.5 x 30
    assert not is_emerged(e, 55.0, 60.0, 3000.0, 0.5, band)  # a walker's mass
    assert not is_emerged(e, 55.0, 60.0, 200.0, 0.5, band)  # a fragment
    assert not is_emerged(e, 55.0, 64.0, 1000.0, 0.0, band)  # off


def test_the_emerged_glove_is_not_spawned_where_a_piece_would_be_suspect() -> None:
    def run(glove: bool) -> bool:
        objs = Objects()
        for i in range(5):  # a walker moving right, the glove merged into it
            objs.update([_view(1, 100.0 + 4.0 * i, area=3000.0)])
        # the glove comes apart on the walker's box, in its carved-out colour region
        out = objs.update(
            [_view(1, 121.0, area=5000.0), _view(2, 112.0, area=800.0, glove=glove, carved=True)]
        )
        return out[2].suspect

    assert run(glove=False)  # without the rule: a piece of the walker
    assert not run(glove=True)


def test_blobview_default_keeps_the_old_reading() -> None:
    b = BlobView(1, 0.0, 0.0, 1.0, False, (0, 0, 1, 1))
    assert dataclasses.replace(b).glove is False
