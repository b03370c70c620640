"""A stroke under way carried through the glove's merge with a passing object.

A blue walker, car or bag passing close beside the glove joins its blob for a frame or
a few as the hand strokes past it. The detector then finds the glove by its template
(:mod:`.appearance`) and, at the first such frame, ended the stroke under way and
disarmed the track ("what the glove merged with may be what it was following"): a new
onset then needs the hand to slow below the onset speed first, which a hand in mid
stroke does not do, so the rest of the stroke was lost although the glove was found
every frame (census of the moving-distractor tuning sets: 5 of the 24 misses of mov1240
+ mov2311, two raw frames of the direction, then ``unarmed`` to the end).

The stroke goes on instead when the merge is plainly the glove moving on past the
object: the track made a stroke before (proven), is not on a suspect object, its onset
was measured on its own blob (no template fit over the baseline), and the template's
first fit continues the stroke: from the last measured centre, along the stroke's
direction by at least the release speed and along its axis mostly
(:func:`continues`). A track on a piece of a passer that merges with the rest of it was
never proven there (the guards on suspect objects and passers hold its onset back), and
a template that moves with the object behind it still loses the direction to
``_moved_alone``, which judges every frame found by the template (``look_carry``).

When the template fits nowhere distinctly in the merged blob (an object of the glove's
own shade), the glove is measured by the blob's moving pixels in a hand-sized window from
the prediction, and the frame was ``ambiguous`` whenever the rest of the merged mass
moves (a passer does): no direction, and the debouncer, which confirms after three
unambiguous frames in a row, lost the stroke begun a frame or two before (3 more misses
of mov3732 and mov2321 in the census). Such a frame carries the stroke under way instead
(``merged_carry``) for at most a few frames in a row (enough for the debouncer, not
enough to follow a passer's edge for long), when the track is proven, of the
remembered proven hand's size (``teach_band``), not on a suspect object, and the
window's centre continues the stroke (:func:`continues`); after one refused frame the
merge carries nothing more until the glove stands on a blob of its own again.

Measured (``fogpilot eval gestures --jobs 1``, against main c69f8ff): the six moving
tuning sets 618 -> 630 of 690 strokes with ``look_carry``, 633 with both; 0 wrong
commands there and no new one on any of the 21 shared sets (figures in RobustConfig).
"""

from __future__ import annotations

from fogpilot.schemas.messages import Gesture


def continues(
    direction: Gesture,
    last: tuple[float, float],
    fit: tuple[float, float],
    least: float,
    dominance: float,
) -> bool:
    """Whether ``fit`` lies from ``last`` along ``direction`` by at least ``least`` px,
    that axis's shift ``dominance`` times the other's (a stroke's own axis)."""
    dx, dy = fit[0] - last[0], fit[1] - last[1]
    along = {"left": -dx, "right": dx, "up": -dy, "down": dy}.get(direction)
    if along is None:
        return False
    across = abs(dy) if direction in ("left", "right") else abs(dx)
    return along >= least and along >= dominance * across
