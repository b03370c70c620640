"""A second association pass of :mod:`.objects` for blobs that moved too far for it.

The object registry matches a blob to an object within ``gate`` object sizes of its
prediction (plus its filtered speed). A fast stroke (0.25-0.35 s, ``fast``) or a hand
raised back into view at full speed moves about one hand size per frame from rest: the
object's filtered velocity lags that acceleration, the blob falls outside the gate, and
it becomes a new object every frame (measured: tuning seed 179000 clip 25, the glove
re-entering at 21-26 px/frame with a 24 px size, a new object on each of 7 frames). The
detector's ``onset_identity`` then holds back the stroke's onset to the last frame,
taking such a glove for the speckled pieces of a half-learned car.

The smear of such a stroke also shrinks the glove's mask (to a fifth of its area at
the peak: :mod:`.blur`), past the registry's area ratio: a new object again, and one
born on a moving object (the glove of a frame ago), so a suspect one: the stroke under
way was ended there (``suspect_ends``; seed 173000 clip 24, two strokes).

Here the leftovers of the first pass (objects seen last frame and not matched now, blobs
matched to nothing) are paired, nearest first, within a wider reach: ``reach`` object
sizes plus twice the filtered speed, and of a similar area, or, for a blob on the box of
a moving object moved on by its speed, down to ``1 / shrink`` of its area.
A leftover blob is something that moved fast or is new; pairing only leftovers cannot take
a blob from the object that matched it. The registry allows a blob born on a moving
object (its piece: suspect) only the object it lies on, which is that object moved on.

On (``RobustConfig.objects_fast_reach``, measured there) only for objects with a history
(``fast_known``): one that stood still since it appeared (a glove that rested, then
stroked) or came in through the border (a hand raised back in). Paired for any object, the
largest piece of a speckle cloud (a suspect walker broken up), or a blob born in view
already moving that then shrank, kept the identity ``onset_identity`` counts on such
objects losing, and made wrong commands.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar


class Followed(Protocol):
    """What the pass reads of an object (:class:`.objects.Thing`)."""

    x: float
    y: float
    vx: float
    vy: float
    area: float
    size: float
    missed: int


class Seen(Protocol):
    """What the pass reads of a blob (:class:`.objects.BlobView`, frozen)."""

    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def area(self) -> float: ...


F = TypeVar("F", bound=Followed)
S = TypeVar("S", bound=Seen)


def far_pairs(
    things: Sequence[F],
    blobs: Sequence[S],
    reach: float,
    admit: Callable[[F, S], bool],
) -> list[tuple[int, int]]:
    """(object index, blob index) pairs among these leftovers, each used once, nearest
    (in object sizes) first, within ``reach`` object sizes plus twice the object's
    speed of its prediction. An object must have been seen last frame (``missed`` 0) and
    the pair ``admit``-ted (areas, where the blob lies: the registry's rules)."""
    if reach <= 0:
        return []
    pairs: list[tuple[float, int, int]] = []
    for i, th in enumerate(things):
        if th.missed:
            continue
        px, py = th.x + th.vx, th.y + th.vy
        far = reach * th.size + 2.0 * (abs(th.vx) + abs(th.vy))
        near = [(abs(b.x - px) + abs(b.y - py), j) for j, b in enumerate(blobs)]
        near = [(d, j) for d, j in near if d <= far]
        for d, j in near:
            if admit(th, blobs[j]):
                pairs.append((d / max(th.size, 1.0), i, j))
    pairs.sort()
    used_t: set[int] = set()
    used_b: set[int] = set()
    out: list[tuple[int, int]] = []
    for _, i, j in pairs:
        if i in used_t or j in used_b:
            continue
        used_t.add(i)
        used_b.add(j)
        out.append((i, j))
    return out
