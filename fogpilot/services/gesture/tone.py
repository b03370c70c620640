"""The background brought to the frame by a tone curve per channel, not one gain.

The background is compared with a frame after a per-channel gain (flicker, auto
exposure, white balance scale the whole image). Strong sun with a white balance that
wanders clips the bright channels at 255 before and after the balance: a wall at 255 in
red stays 255 while the darker pixels of the same channel scale by 1.3, and the segmenter
divides both by the same correction. One gain fits either the bright or the dark pixels;
the others differ by tens of grey levels, the median difference (the "noise") rises to
~35, the foreground threshold (three times it) to over 100, and a glove 80-90 levels
from a white wall matched it: the glove left the mask while it rested and stroked
(tuning seed 1200 clip 8, mixed with sun, white balance and jpeg: the glove gone from
the mask for a whole stroke, threshold 66 -> 114).

The curve: for each channel, the median frame level of the sampled pixels in each band
of background levels (16 bands of 16), placed at the band's median background level
and interpolated between the bands, kept monotone; a band with too few pixels takes the
plain gain's value. Glove-coloured pixels do not vote (a blue car or the glove itself is
no lighting). Used only when the plain gain's noise lifts the threshold; the whole
frame's median difference after it is the noise, as before (a car covering most of the
view still lifts it). OFF (see ``RobustConfig.bg_tone``): it made wrong commands.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image

_BANDS = 16  # bands of background level (16 grey levels each)
_MIN_BAND = 12  # sampled pixels a band needs to set its point of the curve


def _sample8(img: Image) -> Image:
    return np.ascontiguousarray(img[::8, ::8])


def tone_lut(bgr: Image, bg8: Image, keep: Image | None, gain: Sequence[float]) -> Image:
    """A 256 x 1 x 3 uint8 lookup table mapping the background's levels (``bg8``, uint8
    BGR) to this frame's (``bgr``), per channel, from every eighth pixel each way where
    ``keep`` (0/255, None: all) is set; bands with fewer than ``_MIN_BAND`` such pixels
    follow ``gain`` (the plain per-channel gain)."""
    back, front = _sample8(bg8), _sample8(bgr)
    mask = None if keep is None else _sample8(keep)
    width = 256 // _BANDS
    centres = (np.arange(_BANDS, dtype=np.float64) + 0.5) * width
    levels = np.arange(256, dtype=np.float64)
    lut = np.empty((256, 1, 3), np.uint8)
    for c in range(3):
        pair = cv2.merge([back[:, :, c], front[:, :, c]])
        hist = cv2.calcHist([pair], [0, 1], mask, [_BANDS, 256], [0, 256, 0, 256])
        counts = hist.sum(axis=1)
        half = 0.5 * counts
        cdf = np.cumsum(hist, axis=1)
        med = np.count_nonzero(cdf < half[:, None], axis=1).astype(np.float64)
        # each band's point at its pixels' median background level (a band's pixels
        # may all sit at one side of it: a flat wall)
        own = cv2.calcHist([back], [c], mask, [256], [0, 256]).reshape(_BANDS, width)
        at = np.cumsum(own, axis=1)
        x = np.count_nonzero(at < half[:, None], axis=1).astype(np.float64)
        full = counts >= _MIN_BAND
        xs = np.where(full, np.arange(_BANDS) * width + x, centres)
        ys = np.where(full, med, np.clip(centres * gain[c], 0.0, 255.0))
        ys = np.maximum.accumulate(ys)  # a brighter background stays brighter
        curve = np.interp(levels, xs, ys)
        # below the first and above the last point: the plain gain's slope from there
        lo, hi = levels < xs[0], levels > xs[-1]
        curve[lo] = ys[0] * levels[lo] / max(xs[0], 1.0)
        curve[hi] = ys[-1] + (levels[hi] - xs[-1]) * gain[c]
        lut[:, 0, c] = np.clip(np.rint(curve), 0, 255).astype(np.uint8)
    return lut


def toned(bg8: Image, lut: Image) -> Image:
    """``bg8`` (uint8 BGR) through the per-channel table of :func:`tone_lut`."""
    out: Image = cv2.LUT(bg8, lut)
    return out
