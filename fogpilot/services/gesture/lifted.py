"""No glove colour learned through a lifted threshold (``bg_lifted``, :mod:`.background`).

The background follows the scene (``bg_rate`` per frame) wherever the frame matches it:
every channel within the threshold, which is three times the median difference when
that is more than the fixed floor. In a noisy or badly lit ``mixed`` scene that lifted
threshold is 60-110 grey levels, and a blue walker or car passing over a grey wall
"matches" it: frame after frame the wall's background moves a few per cent towards the
walker's blue, and once the walker has gone the spot holds a glove-like colour that the
glove, passing there later, matches in turn (it leaves the mask at the background stage).

Glove-coloured pixels that match only through the lifted threshold (some channel beyond
the floor) are not learned: a still blue object already learned differs from its
background by its noise alone and keeps being followed, a walker over a wall does not
teach the wall its colour. Whether a pixel is known background (its count of matching
frames) is decided as before. OFF (see ``RobustConfig.bg_lifted``): it cost strokes.
"""

from __future__ import annotations

import cv2

from fogpilot.services.gesture.types import Image


def learnable(learn: Image, diff: Image, colour: Image, floor: float) -> Image:
    """``learn`` (0/255: the pixels the background follows this frame) without the
    ``colour`` (0/255: glove-coloured) pixels whose ``diff`` (uint8, 3 channels, frame
    minus background) is above ``floor`` in any channel."""
    lim = max(min(int(floor), 255), 0)
    near = cv2.inRange(diff, (0, 0, 0), (lim, lim, lim))  # every channel within the floor
    lifted = cv2.bitwise_and(colour, cv2.bitwise_not(near))
    out: Image = cv2.bitwise_and(learn, cv2.bitwise_not(lifted))
    return out
