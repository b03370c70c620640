"""A passing object's own colour, taken out of the glove mask so the glove stays a blob.

A blue walker, car or bag passing behind the hand merges with the glove into one blob
of the mask. The detector then cannot say where in it the glove is: it holds the track,
drops it after ``max_hold`` frames, and a glove resting in front of the object is never
acquired again while the object is there (no blob of its own, none that moves like a
hand). On the moving-distractor tuning clips most misses were that: a big car crossing
the view in 5-10 s, the glove in front of it for stroke after stroke.

Such an object is mostly one colour (a shirt, a car's paint), while the glove is shaded
(brighter at the top, darker at its rim and between the fingers): over a blob several
times the hand's area, the most common colour is the object's. So, per such blob: the
colour that most of its pixels share (``share``), when the glove's own pixels (its
template, :mod:`.appearance`) mostly do not (``glove_share``: a walker of the glove's own
shade cannot be told from it by colour, and such a blob is left as it is); its pixels
within ``tol`` of it, and one px around them (the object's anti-aliased rim), leave the
mask. What is left of it, every piece from ``piece`` hand areas, is searched again the
same way (a car's roof is a second shade): the glove is left as the piece of the
glove's own colour. The glove comes out as a blob of its own, keeps its identity in the
object registry and is followed, acquired and judged as anywhere else. Any other piece
left there (the object's rim, a shade of it the test did not take, a motion-blurred
edge) is a piece of the passing object: a blob that is new in that box is "off a moving
object" for the registry (suspect until it stands still, :mod:`.objects`).

The work is done only on frames with a blob that big, in its bounding box.
Units: analysis px; colours are the corrected BGR image's levels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from fogpilot.services.gesture.background import within
from fogpilot.services.gesture.types import Image

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))


@dataclass(frozen=True)
class MoverColourConfig:
    big: float = 3.0  # blob area / hand area from which a blob may hold a passing object
    tol: float = 16.0  # levels (max over B, G, R) from the object's colour that are its pixels
    share: float = 0.4  # fraction of the blob the colour must cover (one flat object)
    glove_share: float = 0.15  # fraction of the glove's pixels within ``tol`` above which no split
    passes: int = 3  # colours taken out of one blob at most
    # after the first, every piece left in the blob's box from this many hand areas is
    # searched too (a car's roof, a walker's other shade: pieces of it that move with it)
    piece: float = 0.25
    sample: int = 2  # every this many px (each axis) estimate the colour (cost)


_HALF_ULP_8 = 2.0**-21  # half a float32 step above 8: a difference below it rounds to 8.0


def _mean_f32(pix: Image, mask: Image) -> np.ndarray | None:
    """The float32 mean B, G, R of the ``mask`` pixels of ``pix`` (N x 1 x 3 uint8) as
    numpy's float32 ``mean(axis=0)`` gives it (a sum of integers below 2**24 is exact
    in float32, and its quotient is the correctly rounded one either way), from
    ``cv2.mean`` (its sum recovered exactly: a mean times the count, rounded)."""
    n = cv2.countNonZero(mask)
    if n == 0:
        return None
    sums = np.round(np.asarray(cv2.mean(pix, mask)[:3], np.float64) * n)
    out: np.ndarray = (sums / n).astype(np.float32)
    return out


def dominant_colour(pixels: Image) -> np.ndarray:
    """The colour (float B, G, R) most of these pixels (N x 3 uint8) share: the mean of
    the fullest 8-level bin, refined once over the pixels within 8 levels of it."""
    q = (pixels >> 3).astype(np.int32)
    idx = (q[:, 0] << 10) | (q[:, 1] << 5) | q[:, 2]
    top = int(np.bincount(idx).argmax())
    if len(pixels) * 255 < 2**24:
        # The same two float32 means from two inRange passes and cv2.mean (~0.12 ->
        # ~0.05 ms a call): the bin's pixels, then those whose float32 difference to
        # its mean rounds to at most 8 (an integer range per channel: the exact
        # difference, a double, at most 8 plus half a float32 step there).
        pix = pixels.reshape(-1, 1, 3)
        lo = ((top >> 10) * 8, ((top >> 5) & 31) * 8, (top & 31) * 8)
        c = _mean_f32(pix, cv2.inRange(pix, lo, (lo[0] + 7, lo[1] + 7, lo[2] + 7)))
        if c is not None:
            near = [
                (
                    max(math.ceil(v - 8.0 - _HALF_ULP_8), 0),
                    min(math.floor(v + 8.0 + _HALF_ULP_8), 255),
                )
                for v in c.astype(np.float64).tolist()
            ]
            lo2, hi2 = tuple(a for a, _ in near), tuple(b for _, b in near)
            refined = _mean_f32(pix, cv2.inRange(pix, lo2, hi2))
            if refined is not None:
                return refined
    values = pixels.astype(np.float32)
    c = values[idx == top].mean(axis=0)
    near = np.abs(values - c).max(axis=1) <= 8.0
    return np.asarray(values[near].mean(axis=0))


def _within(bgr: Image, colour: np.ndarray, tol: float) -> Image:
    """0/255: pixels of ``bgr`` whose largest channel difference to ``colour`` is <= tol
    (:func:`.background.within`: every channel at most ``floor(tol)``)."""
    ref = np.empty_like(bgr)
    ref[:] = np.clip(np.round(colour), 0, 255).astype(np.uint8)
    return within(cv2.absdiff(bgr, ref), tol)


def take_out(
    mask: Image,
    bgr: Image,
    hand_area: float,
    glove: Image | None,
    cfg: MoverColourConfig,
    carved: list[tuple[int, int, int, int]] | None = None,
) -> Image:
    """``mask`` (0/255) without the own-coloured pixels of every blob ``big`` times
    ``hand_area`` or more (see the module); ``glove``: the glove's pixel colours (N x 3
    uint8, its template), None: nothing is taken out. Returns ``mask`` itself when
    nothing changed. ``carved``, when given, receives the bounding box (x0, y0, x1, y1)
    of every blob that lost its colour: what is left there is the glove or a piece of
    the object."""
    big = cfg.big * hand_area
    if glove is None or len(glove) == 0 or cv2.countNonZero(mask) < big:
        return mask
    out = mask
    glove_f = glove.astype(np.float32)
    todo = [(0, 0, mask.shape[1], mask.shape[0])]
    for k in range(cfg.passes):
        least = big if k == 0 else cfg.piece * hand_area
        nxt: list[tuple[int, int, int, int]] = []
        for rx0, ry0, rx1, ry1 in todo:
            sub = out[ry0:ry1, rx0:rx1]
            # (BBDT: the labels OpenCV's default gives, at a third of its cost here)
            n, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
                sub, 8, cv2.CV_32S, cv2.CCL_BBDT
            )
            # (the big ones picked at once: a mixed scene's mask has dozens of specks)
            for i in (np.flatnonzero(stats[1:n, cv2.CC_STAT_AREA] >= least) + 1).tolist():
                x, y, w, h, area = stats[i, :5].tolist()
                x0, y0 = rx0 + x, ry0 + y
                blob = (labels[y : y + h, x : x + w] == i).view(np.uint8) * np.uint8(255)
                box_bgr = bgr[y0 : y0 + h, x0 : x0 + w]
                s = cfg.sample
                pick = blob[::s, ::s] > 0
                pixels = box_bgr[::s, ::s][pick]
                if len(pixels) < 16:  # a small piece: every pixel
                    pixels = box_bgr[blob > 0]
                colour = dominant_colour(pixels)
                g = np.abs(glove_f - colour).max(axis=1) <= cfg.tol
                if float(g.mean()) > cfg.glove_share:
                    continue  # the glove's own colour: cannot be told apart
                own = cv2.bitwise_and(_within(box_bgr, colour, cfg.tol), blob)
                if cv2.countNonZero(own) < cfg.share * area:
                    continue  # no flat object: several colours, textured
                if out is mask:
                    out = mask.copy()
                gone = cv2.bitwise_and(cv2.dilate(own, _KERNEL3), blob)
                left = cv2.subtract(blob, gone)
                # what is left of the object's pixels: its rim, thin strands
                left = cv2.morphologyEx(left, cv2.MORPH_OPEN, _KERNEL3)
                region = out[y0 : y0 + h, x0 : x0 + w]
                region[:] = cv2.bitwise_or(cv2.subtract(region, blob), left)
                if k == 0:
                    nxt.append((x0, y0, x0 + w, y0 + h))
                    if carved is not None:
                        carved.append((x0, y0, x0 + w, y0 + h))
        if k == 0 and not nxt:
            break
        if k == 0:
            todo = nxt
    return out
