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
``_moved_alone``, which judges every frame found by the template.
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
