"""The proven glove coming out of a merge is no piece of what it merged with.

A blob that appears on a moving (or suspect) object, or where a passing object's own
colour was taken out of the mask (:mod:`.mover_colour`), is taken for a piece of that
object (:mod:`.objects`: "suspect", no onset until it stands still). When a walker or a
car passes behind the glove, the glove itself is such a blob as it comes apart from the
passer: it appears on the passer's box, or inside the region its colour was taken out
of. It stayed suspect while it stroked away (a hand never stands still between the
merge and its next stroke if that stroke starts at once), and the stroke was lost:
moving tuning seeds 1240 clip 7 ("down" across a car), 2321 clip 2 ("left" as a walker
in blue walked on), 2321 clip 7.

What tells the glove from a piece of the passer is the track that followed it through
the merge by its own image (:mod:`.appearance`: the template taken while the glove
stood on a blob of its own, never updated in shape while merged, trusted only where it
fits distinctly, which a flat-coloured walker or car does not). A blob new this frame
whose centre lies where that track was predicted, and of the proven hand's size, is the
glove coming out: it is not marked as spawned off the passer. Only then: a proven track
(it made a stroke), not alien, measured by a distinct template fit in the frame before.
"""

from __future__ import annotations

from dataclasses import dataclass

from fogpilot.services.gesture.types import in_band


@dataclass(frozen=True)
class Emerging:
    """Where the glove followed through a merge by its template is expected this frame:
    predicted centre (px), its size (px, square root of the area) and the proven hand's
    area (px^2)."""

    x: float
    y: float
    size: float
    hand_area: float


def emerging_glove(
    proven: bool,
    alien: bool,
    looked: bool,
    hand_area: float | None,
    at: tuple[float, float],
    size: float,
) -> Emerging | None:
    """The expectation for this frame, or None when no glove was followed so: a proven,
    not alien track found by its template in the frame before, with a hand remembered."""
    if not (proven and looked) or alien or hand_area is None:
        return None
    return Emerging(at[0], at[1], size, hand_area)


def is_emerged(
    e: Emerging | None,
    x: float,
    y: float,
    area: float,
    reach: float,
    band: tuple[float, float],
) -> bool:
    """Whether a blob at (x, y) of ``area`` is the glove coming out of the merge: within
    ``reach`` glove sizes of the prediction (each axis) and within ``band`` of the proven
    hand's area."""
    if e is None or reach <= 0:
        return False
    r = reach * e.size
    if abs(x - e.x) > r or abs(y - e.y) > r:
        return False
    return in_band(area, e.hand_area, band)
