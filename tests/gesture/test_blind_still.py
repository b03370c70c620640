"""A blind frame inside a still object does not make the track unsure (blind_still.py)."""

from __future__ import annotations

from fogpilot.services.gesture.blind_still import merged_with_still
from fogpilot.services.gesture.objects import BlobView, Objects


def _view(label: int, x: float, area: float = 2500.0, border: bool = False) -> BlobView:
    r = int(area**0.5 / 2)
    return BlobView(label, x, 100.0, area, border, (int(x) - r, 100 - r, int(x) + r, 100 + r))


def test_a_book_standing_still_counts_a_walker_does_not() -> None:
    objs = Objects()
    for _ in range(6):
        book = objs.update([_view(1, 200.0)])[1]
    assert merged_with_still(book, 3)
    walk = Objects()
    for i in range(6):
        walker = walk.update([_view(1, 200.0 + 4.0 * i)])[1]
    assert not merged_with_still(walker, 3)


def test_a_young_object_counts_only_while_it_has_not_moved() -> None:
    objs = Objects()
    first = objs.update([_view(1, 200.0)])[1]
    assert first.age < 3 and merged_with_still(first, 3)  # the first frame of a clip
    objs.update([_view(1, 206.0)])
    moved = objs.update([_view(1, 212.0)])[1]
    assert moved.age < 3 and not merged_with_still(moved, 3)


def test_a_suspect_object_never_counts_even_at_rest() -> None:
    objs = Objects()
    entered = objs.update([_view(1, 10.0, border=True)])[1]  # in through the border
    assert entered.suspect and not merged_with_still(entered, 3)
    assert not merged_with_still(None, 3)
