"""A track on a big blue object, with no hand to tell it: the glove beside it is smaller.

With no proven hand remembered, the one track is judged by nothing but its own size
(``seen_area`` is taught by whatever it sits on). A track acquired on a glove resting
on a book before the background was known, on a walker, or on a flag stays on that
object when the glove strokes away as a blob of its own: the challenge rule
(:meth:`RobustDetector._challenged`) asks a challenger to be 0.3-3x the track's area,
and a glove is a fifth or a quarter of a book's or a walker's blob, so nothing ever
takes the track from it (session-11 census: 54 missed strokes of 457 on mixed sets).

``challenge_bulky`` lowers that band's floor for such a track only: not proven (it never
made a stroke), not off the seen size (a speck a fraction of it: its challengers are
judged by the seen size already; with no seen size yet, none is off it) and no proven
hand remembered. Everything else
of the challenge stays: the track must be one the challenge may take (still for a
second, suspect, alien or off the seen size), the smaller challenger must lie outside
it, have most of its pixels moving on three frames in a row and be acquirable (not a
passer, not more than ``size_gate`` times the seen size); the new track teaches the
seen size afresh and the usual onset guards judge its strokes. (Seen in tuning seed
1200 clip 7: the glove rested on a blue book at the start, the track took the merged
blob and stayed on the book as the glove, a quarter of it, stroked away.)
"""

from __future__ import annotations


def challenge_floor(base: float, bulky: float, judged: bool, hand_known: bool) -> float:
    """Smallest challenger / track area that may challenge a track: ``base``, or
    ``bulky`` (when > 0 and below it) for a track not otherwise ``judged`` (it never
    made a stroke and is the seen size) while no proven hand is remembered."""
    if bulky <= 0 or judged or hand_known:
        return base
    return min(base, bulky)
