"""The proven hand raised back into view takes the track from one that never stroked.

A pilot's hand that dropped out of view comes back through the border, usually the
bottom one, with a stroke inward. The detector's re-entry path (``reentry``) holds that
stroke back and reports it as the hand slows, but only for a track that is on the hand
while it comes in. In ``mixed`` clips (still and passing blue objects, two lighting
effects) the one track is almost never there: once the hand left, the track was acquired
on something else (a fading ghost, a speck of a still object, a walker's fragment), and
that track holds on. A hand-sized blob coming in is suspect (in through the border, not
rested since), so it is acquired only when nothing else moves, and a non-suspect,
not-still track gives way to nothing. The hand was picked up, if at all, at the end of
its stroke or later (session-10 census of mix1200 + mix1201: 42 of 47 re-entry "up"
strokes missed, 14 with the track on another object throughout the stroke and 17 with
it reaching the hand too late or its report failing; at the stroke's start the track
was never on a proven object, and in 25 of the 42 a proven hand's size was still
remembered).

What tells the returning hand from what the track sits on: the track never made a stroke
(``proven``: it is no evidence of a hand), the blob came in through the border a moment
ago (``max_age`` frames: the hand rising into view, not an object that has been around),
it is not a passer-by (``objects.py``), it moves, and it is the size of the proven hand
remembered from before it left (the identity; a walker or car coming in is several times
that once more than its edge is in view). Its stroke is then judged as any re-entry's:
held back, reported only when it slows within a stroke's time, wholly in view, alone,
of the remembered size and having gone that way (``reentry``), so a blob that does not
stop (a walker) makes no command. Such a track is suspect (in through the border) and
so challenged by any moving blob; when the acquisition then picks its own blob again it
goes on (``hand_return_keep``, as ``challenge_keep`` does for a resting hand), and a
track restarted on the very object a dropped track stood on takes over the stroke that
one held back: a fresh track forgot it, and the hand's up stroke with it (mix1200
clip 1, mix1201 clip 8). A restarted track reports nothing before it measured a speed.

While such a track stays the remembered size it keeps that memory from lapsing
(``hand_return_refresh``, :func:`still_the_hand`): its held-back stroke, when the report
fails, is never counted, so the hand followed back in view was forgotten 3 s after its
last counted stroke, and the tracks after it (once a passer carried this one off) were
judged with no hand size: a fading ghost made a wrong command that way (session 11, mixed
seed 2102 clip 2; 2100 clip 11's, a car fragment, went too, as a knock-on). A hand
away for longer than that memory lasts is still told by the last proven size, which
taking it restores (``hand_return_last``): the glove does not change size out of view.
"""

from __future__ import annotations

from dataclasses import dataclass

from fogpilot.services.gesture.types import in_band


@dataclass(frozen=True)
class ReturnConfig:
    max_age: int = 12  # frames since the blob appeared at the border, at most
    # ... and only through the bottom border: the arm hangs from the shoulder below the
    # view, so a dropped hand is raised back in from below, while walkers, cars and bags
    # cross from the sides (a car's front edge coming in from the left was hand-sized
    # for a few frames, was taken and made a wrong "right": mix1200 clip 10)
    from_below: bool = True
    # ... and only while it rises: its velocity points up more than sideways (a walker
    # cut off by the bottom border walks in from a side along it; mixed seed 2101 clip
    # 0: a person's head and shoulders in from the bottom corner took the track from
    # the hand itself, still in view and unproven)
    upward: bool = True
    band: tuple[float, float] = (0.4, 2.0)  # its area / the proven hand's remembered area


def returning(
    hand_area: float | None,
    area: float,
    via_border: bool,
    passer: bool,
    age: int,
    below: bool,
    cfg: ReturnConfig,
    velocity: tuple[float, float] = (0.0, -1.0),
) -> bool:
    """Whether a blob of ``area`` (px^2) whose object came in through the border
    (``via_border``, ``age`` frames ago; ``below``: its box touched the bottom one as it
    appeared; ``velocity``: its object's, px/frame) may be the proven hand (``hand_area``
    px^2 remembered; None: no proven hand, never) coming back into view."""
    if hand_area is None or not via_border or passer or age > cfg.max_age:
        return False
    if cfg.from_below and not below:
        return False
    vx, vy = velocity
    if cfg.upward and not -vy > abs(vx):
        return False
    return in_band(area, hand_area, cfg.band)


def still_the_hand(
    returned: bool, alien: bool, area: float, hand_area: float | None, band: tuple[float, float]
) -> bool:
    """Whether a settled track keeps the proven hand's size memory from lapsing
    (``hand_return_refresh``): it was taken as that hand coming back (``returned``), is
    not "not the hand" (``alien``) and is still of its size (``band``, fractions of
    ``hand_area`` px^2). Such a track is the proven hand followed back in view; a hand
    back in view is not a hand gone, even before it makes a stroke the detector counts
    (its inward stroke is held back, and a report that fails proves nothing)."""
    if not returned or alien or hand_area is None:
        return False
    return in_band(area, hand_area, band)
