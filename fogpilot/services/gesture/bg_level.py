"""The background kept at one brightness (``bg_level``, :mod:`.background`).

The background is compared with a frame after a per-channel gain (frame mean over
background mean: flicker, auto exposure and white balance scale the whole image). It
was learned at the level of the frames it was learned from, but only where they
matched it and never under the tracked glove: under a light that keeps changing
(mains flicker and a white balance swinging by a third), the pixels learned a second
ago and the pixels frozen under a resting glove, or learned before the hand came near
them, then hold the same scene at different levels. One gain cannot bring both to the
frame: a still blue flag beside the glove at the start stayed "different from the
background" for the whole clip, never became background and was the object tracked
instead of the glove (tuning seed 157000 clip_026, mixed: 1 stroke of 8).

Learned divided by the frame's gain, every background pixel holds the scene at the
level of the first frame, whenever it was learned: the comparison's gain is then the
scene's whole brightness change since then, the same for every pixel.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2

from fogpilot.services.gesture.types import Image


def at_reference(bgr: Image, gain: Sequence[float]) -> Image:
    """``bgr`` (uint8) divided, per channel, by ``gain`` (this frame's level over the
    background's): float32, not clipped (a darker reference than the frame)."""
    scale = tuple(1.0 / max(g, 1e-6) for g in gain[:3]) + (0.0,)
    out: Image = cv2.multiply(bgr, scale, dtype=cv2.CV_32F)
    return out
