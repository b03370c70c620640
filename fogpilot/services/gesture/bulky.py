"""A track on a big blue object, with no hand to tell it: the glove beside it is smaller.

With no proven hand remembered, the one track is judged by nothing but its own size
(``seen_area`` is taught by whatever it sits on). A track acquired on a glove resting
on a book before the background was known, on a walker, or on a flag stays on that
object when the glove strokes away as a blob of its own: the challenge rule
(:meth:`RobustDetector._challenged`) asks a challenger to be 0.3-3x the track's area,
and a glove is a fifth or a quarter of a book's or a walker's blob, so nothing ever
takes the track from it (session-11 census: 54 missed strokes of 457 on mixed sets).

``challenge_bulky`` lowers that band's floor for such a track only: not proven (it never
made a stroke), of the seen size it taught (not a speck off it: a speck's challengers
are judged by the seen size already) and no proven hand remembered. The smaller
challenger must still move for several frames in a row, be one followed object and be
acquirable (not a passer, not more than ``size_gate`` times the seen size); the usual
guards judge its strokes.

A track younger than a second is never "still" (``Track.is_still`` asks for a full
second of centres), so an object acquired at the start, or just before the glove
strokes off it, is challenged by nobody while the glove makes its first stroke beside
it. ``challenge_young`` (frames): a track that has stood still since it was acquired,
for at least that many frames, counts as still for the challenge.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def challenge_floor(base: float, bulky: float, judged: bool, hand_known: bool) -> float:
    """Smallest challenger / track area that may challenge a track: ``base``, or
    ``bulky`` (when > 0 and below it) for a track not otherwise ``judged`` (it never
    made a stroke and is the seen size) while no proven hand is remembered."""
    if bulky <= 0 or judged or hand_known:
        return base
    return min(base, bulky)


def still_so_far(recent: Sequence[tuple[float, float]], size: float, least: int) -> bool:
    """Whether a track younger than its second of centres (``is_still`` asks for a full
    one) has stood still since it was acquired: at least ``least`` centres (0: never),
    all within a quarter of its size of their mean, as ``is_still`` measures."""
    if least <= 0 or len(recent) < least:
        return False
    pts = np.asarray(recent, dtype=np.float64)
    return float(np.max(np.abs(pts - pts.mean(axis=0)))) < 0.25 * size
