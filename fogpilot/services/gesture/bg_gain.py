"""The comparison's gain from the still scene beside a big blue object (``bg_clear_gain``).

The background (:mod:`.background`) is compared with a frame after one gain per
channel, the frame's mean over the background's. A big blue object in view (a car, a
walker, a bag swung across, a third to half of the view) is not background, yet it
enters those means: it lifts the blue gain and drops the red one (tuning seed 1240
clip 10, moving_distractors: gains 1.33 / 0.91 / 0.74 with nothing but sensor noise
on the clip). Every still pixel then differs from its background by its level times
that error (median 30 grey levels), the noise threshold (3 x the median difference)
rises to ~110 and the glove, 30-80 levels off its background, matches it: it drops
out of the mask for whole strokes.

The gain of the pixels that are not glove-coloured (:func:`.background.clear_gain`, the
median of their ratios) is the scene's own. It is taken only when it is plainly the
better model of the still scene, both judged on the same pixels and in the grey levels
the threshold compares: the clear pixels' median difference after it must be at most
half of what the whole frame's gain leaves (``_BIAS_GAP``). A smaller improvement is
not a big object's bias but the spread of the estimate itself (a median ratio counts
every pixel alike, a difference weighs the bright ones more; dim speckle, clouds), and
there the noise sets the threshold rightly. Only the gain is replaced: the noise is
estimated from the whole frame, as before, on the difference the better gain leaves
(the clear pixels' noise in its place, tried as ``bg_clear_stats``, lost strokes on unseen
mixed clips; docs/gesture-experiments.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from fogpilot.services.gesture.background import channel_max, clear_gain, clear_noise
from fogpilot.services.gesture.segment import sample4
from fogpilot.services.gesture.types import Image

# a gain within this of the whole frame's in every channel is not redone
_GAIN_SAME = 0.01
# The clear pixels' gain is taken only when the whole frame's leaves them this many
# times its difference: a big blue object's bias leaves the still scene several times
# noisier (31 -> 2, 41 -> 2 grey levels, seed 1240 clip 10). A smaller gap is the
# estimate's own spread, where noise sets the threshold anyway: in a dim, cloudy mixed
# clip (seed 151000 clip 26, every accepted frame 0.5-1 times the difference) the
# lower threshold let more of the scene into the mask, the glove's colour was carved out
# of the bigger blob (mover_colour) and the track left it: 4 -> 1 of 8 strokes.
_BIAS_GAP = 2.0


def quieter_gain(
    bgr: Image, bg8: Image, clear: Image, gain: Sequence[float], d1: Image
) -> tuple[list[float], Image, Image] | None:
    """``(gain, diff, d1)`` of the clear pixels' gain when it leaves them quieter.

    ``bgr``/``bg8``: the frame and the background (uint8 BGR); ``clear`` (0/255, full
    size): pixels that are not glove-coloured; ``gain``: the whole frame's per-channel
    gain and ``d1`` the largest channel difference it leaves on the 1/16 sample
    (:func:`.segment.sample4`). None when the clear pixels give no gain (too few), it
    is the whole frame's within ``_GAIN_SAME``, or it does not lower their median
    difference to ``1 / _BIAS_GAP`` of what the whole frame's gain leaves. ``diff`` is
    the full-size difference after the new gain, ``d1`` its sample's channel maximum.
    """
    robust = clear_gain(bgr, bg8, clear)
    if robust is None or max(abs(a - b) for a, b in zip(robust, gain, strict=True)) <= _GAIN_SAME:
        return None
    ref = cv2.transform(bg8, np.diag(np.asarray(robust, np.float32)))
    diff = cv2.absdiff(bgr, ref)
    d2 = channel_max(sample4(diff))
    few = sample4(clear)
    before, after = clear_noise(d1, few), clear_noise(d2, few)
    if before is None or after is None or _BIAS_GAP * after > before:
        return None
    return robust, diff, d2
