"""A track stuck on a speck: an unproven track far smaller than a moving blob.

With no proven hand in memory the challenge rule (:meth:`RobustDetector._challenged`)
compares a challenger with the track's own size (0.3 to 3 times it), so a track that
settles on a speck (a fleck of dim-scene noise, a corner of a blue book) is never
challenged by the hand, ten times its area, moving beside it; the speck coasts between
its appearances and is re-found for seconds. Meanwhile it teaches its size as the
"seen" hand size (``seen_area``), and the size gate (no blob over ``size_gate`` times
it is acquired) then keeps the hand itself from being acquired once the speck is lost
(tuning seeds 960/961, ``mixed``: dim, clouds and sun clips whose every stroke was
missed this way).

So such a track (never made a stroke, no proven hand remembered) also gives way to a
moving blob at least ``speck_ratio`` times its area that is not suspect (not a walker
in through the border), acquirable under the size memory from before the track was
acquired; and the size it taught is taken back when it gives way.
"""

from __future__ import annotations


def outgrown(
    track_area: float,
    blob_area: float,
    moving_px: int,
    suspect: bool,
    ratio: float,
    min_moving: float = 0.3,
) -> bool:
    """Whether a blob is a speck track's challenger: ``ratio`` times its area or more,
    with ``min_moving`` of its area in motion, and not a suspect object."""
    if ratio <= 0 or suspect:
        return False
    return blob_area >= ratio * track_area and moving_px > min_moving * blob_area
