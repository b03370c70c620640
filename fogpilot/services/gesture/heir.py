"""The glove coming out of a merge it was followed through by its own image.

A glove merged with a passing walker or car is followed by its template
(:mod:`.appearance`, ``look``) while the merged blob lasts; the object registry
(:mod:`.objects`) meanwhile sees one big new object, and when the glove comes out of it
(the walker moves on, or its colour is taken out of the mask, :mod:`.mover_colour`) the
glove's blob is a new object that appeared on a moving one: suspect, so no onset on it
until it has stood still, and one frame or two old, so no onset either
(``onset_identity``). A glove waving in front of a walker came out, merged again and
came out, a new suspect object each time, and every stroke made meanwhile was held back
(moving-distractor tuning seeds 1241 clip 6, 1240 clip 0: the template found the glove
distinctly in every merged frame).

The template said where the glove went: the blob the track is measured on as it comes
out of the merge is the object that went in. It takes over that object's standing
(:func:`inherit`): whether it came in through the border or off a mover, has stood still
since, has moved steadily for a while, is a passer-by, and its age. Only from the
object the track stood on, alone, before the merge; only for a new object (a blob the
registry already followed is judged by its own history: new since the template's last
fit, ``look_heir_blind`` ambiguous frames at most).

OFF (see ``RobustConfig.look_heir``): +1 stroke of ~1000 on the tuning sets, no loss.
Seed 1241 clip 6 is still missed with it: the stroke there is also ended by the merge's
start (a stroke under way is disarmed when the template takes over) and held back by the
rigid-motion check (a walker moving the glove's way).
"""

from __future__ import annotations

from fogpilot.services.gesture.objects import Thing


def is_heir(new: Thing, old: Thing, max_age: int = 1) -> bool:
    """Whether ``new`` (the object the track is measured on as it comes out of a merge)
    should take over ``old``'s standing: another, new object (at most ``max_age``
    frames followed)."""
    return new is not old and new.age <= max_age


def inherit(new: Thing, old: Thing) -> None:
    """``new`` takes over ``old``'s standing in the registry (its flags and age)."""
    new.entered, new.via_border = old.entered, old.via_border
    new.rested, new.restless, new.passer = old.rested, old.restless, old.passer
    new.age = max(new.age, old.age)
