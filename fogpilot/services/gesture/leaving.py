"""The proven hand dropping out of view through the bottom border: its "down" stroke.

A pilot lowers the hand out of view (the arm hangs from a shoulder below the frame):
the stroke starts in view and runs into the bottom border, often within its first
frames when the hand rested low. Every onset guard about borders then holds it back:
``onset_border`` (the blob touches a border across the stroke's axis), and
``onset_border_steady`` (it came onto the border within the baseline), and
``onset_translate`` fails too, as the bottom edge of the blob stays pinned at the border
while the hand goes out. Those guards are about a border cutting the blob: its visible
centre moves as parts of it are cut off or come into view, whatever the object does.
But a cut never makes a centre move *out* through the border faster than the object
does: an object standing still at the border keeps its visible part, and one going
out loses its outermost pixels, which moves the visible centre outward more slowly
than the object. What does move a blob's centre outward without the object moving is
a change of the mask, not a cut: the blob fading at its inner edge (its top edge then
moves down alone, as it would for the hand leaving, so the image must agree:
``onset_image``), or a piece of something else (a walker, a car) that is not the hand.

So a "down" onset of a track whose blob touches the bottom border only, and was wholly
in view at the start of the stroke's baseline (it came onto the border: a hand going
out, not a cut-off blob that has sat there), is reported (like a re-entry's held-back
stroke, for ``reentry_frames`` frames: the leaving hand's shrinking blob soon becomes a
new object at the border, suspect, and would end a stroke under way) when
:func:`top_edge_moved` holds (the edge away from the border went down with the centre,
by at least ``edge`` of its shift) and the detector's other checks hold: the remembered
proven hand's size (the identity), not suspect, not merged nor found by the template,
alone, its pixels moved, the image moved with it, no drift or identity block.
"""

from __future__ import annotations

from collections.abc import Sequence

from fogpilot.schemas.messages import Gesture

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)

_BOTTOM: frozenset[Gesture] = frozenset({"up"})  # detector._inward of the bottom border


def came_onto_bottom(raw: Gesture, borders: Sequence[frozenset[Gesture]]) -> bool:
    """Whether ``raw`` is "down" and the blob, over the baseline (per frame: the inward
    directions of the borders it touched), touches the bottom border only now and no
    border at the baseline's start."""
    if raw != "down" or len(borders) < 2:
        return False
    return borders[-1] == _BOTTOM and not borders[0]


def top_edge_moved(
    boxes: Sequence[Box], history: Sequence[tuple[float, float]], edge: float
) -> bool:
    """Whether the blob's top edge moved down over the baseline by at least ``edge``
    times its centre's downward shift (and the centre moved down). False when the boxes
    do not cover the baseline (nothing to judge: no report)."""
    if len(boxes) < 2 or len(boxes) < len(history) or len(history) < 2:
        return False
    centre = history[-1][1] - history[0][1]
    if centre <= 0:
        return False
    top = boxes[-1][1] - boxes[0][1]
    return top >= edge * centre
