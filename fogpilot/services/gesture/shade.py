"""Local shading of the background: drifting cloud shadows (a smooth, moving gain field).

The background (:mod:`.background`) is compared after one gain per channel for the whole
frame (flicker, auto exposure). A cloud shadow drifting across the view changes the
brightness of one region by up to half while the rest stays: a still blue object there
(a book, a picture on the wall) differs from its learned value for as long as the shadow
moves over it, is never learned (learning is only where the image matches) and stays
glove-coloured foreground for seconds. The glove then merges with it (every stroke near
it ambiguous) and the track parks on it (tuning seed 151000 clip 12: a blue book and a
blue galaxy under a field of 0.6 depth differed by 0.64-1.62 times the frame's gain).

:func:`shade_field` estimates that field: per cell of a coarse grid, the brightness of
the frame over that of the (globally corrected) background, from pixels that matched the
background last frame and do not move now (not the glove, a walker or anything else in
front of it: their pixels either differ already or move as they arrive), pooled with the
neighbouring cells and weighted by brightness (a dark pixel carries no gain). Cells
with no such pixels nearby keep the frame's gain. It is smooth on the scale of a few
cells, so an object of a hand's size is no "shade": its own pixels are excluded and its
surroundings set its cell's gain. Only the field's variation across the view is applied
(its median is the frame's gain), and only when it is a shade: off by ``dev`` in a
``share`` of the cells.

Off by default (``RobustConfig.bg_shade``): measured neutral pooled (see its comment).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image


@dataclass(frozen=True)
class ShadeConfig:
    """Grid and bounds of the local gain field."""

    cell: int = 8  # px (analysis image) per side of one grid cell (a multiple of ``step``)
    step: int = 4  # the estimate reads every ``step``-th pixel of every ``step``-th row
    # least pooled brightness (grey levels x sampled pixels, weights 1-2-1 per axis) of
    # the usable pixels around a cell: below it the cell keeps the frame's gain (a dark
    # or wholly covered region carries no gain)
    min_weight: float = 300.0
    wide: int = 9  # cells a side of the neighbourhood that fills a cell with no data near
    lo: float = 0.5  # the field is clipped to [lo, hi] (a cloud's shadow is at most half)
    hi: float = 1.99  # (the field is applied in 1/128 steps of a uint8)
    # a shade is a field off one by ``dev`` in at least ``share`` of the cells; anything
    # less (a clean, flickering or dim scene: the cells' noise, a mover's surroundings
    # off the frame's gain) leaves the reference as it is, at the cost of the estimate
    # on the coarse grid alone (c151000: the 90th percentile of the cells' deviation is
    # 0.01-0.02 in clean, flicker, sun and still-distractor clips, 0.07 in a dim one,
    # 0.17 under clouds)
    dev: float = 0.08
    share: float = 0.2
    # frames between two estimates while none found a shade (a scene's shading comes and
    # goes over seconds; the estimate costs ~2 % of a frame)
    every: int = 4


def _pooled(grid: Image) -> Image:
    """Each cell with its eight neighbours, weights 1-2-1 per axis (border replicated)."""
    k = np.array([1.0, 2.0, 1.0], np.float32)
    out: Image = cv2.sepFilter2D(grid, -1, k, k, borderType=cv2.BORDER_REPLICATE)
    return out


def _sampled(img: Image, step: int) -> Image:
    h, w = img.shape[:2]
    out: Image = cv2.resize(img, (w // step, h // step), interpolation=cv2.INTER_NEAREST)
    return out


def shade_grid(frame: Image, ref: Image, usable: Image, cfg: ShadeConfig) -> Image | None:
    """Per-cell gain (float32, grid shape) of ``frame`` over ``ref`` (both 3-channel
    uint8, ``ref`` already at the frame's global gain) from the pixels ``usable`` (0/255),
    None when the image is smaller than one cell."""
    h, w = frame.shape[:2]
    per = cfg.cell // cfg.step  # sampled px per cell side
    gw, gh = w // cfg.cell, h // cfg.cell
    if gw < 1 or gh < 1 or per < 1:
        return None
    sw, sh = gw * per, gh * per
    use = _sampled(usable, cfg.step)[:sh, :sw]
    cur = cv2.cvtColor(_sampled(frame, cfg.step)[:sh, :sw], cv2.COLOR_BGR2GRAY)
    bg = cv2.cvtColor(_sampled(ref, cfg.step)[:sh, :sw], cv2.COLOR_BGR2GRAY)
    cur = cv2.bitwise_and(cur, use).astype(np.float32)
    bg = cv2.bitwise_and(bg, use).astype(np.float32)
    # cell means pooled with the neighbours; times the sampled px of a cell: the pooled
    # weighted brightness
    cell_num = cv2.resize(cur, (gw, gh), interpolation=cv2.INTER_AREA)
    cell_den = cv2.resize(bg, (gw, gh), interpolation=cv2.INTER_AREA)
    num, den = _pooled(cell_num), _pooled(cell_den)
    ok = den * float(per * per) >= cfg.min_weight
    gain = np.ones((gh, gw), np.float32)
    # a cell deep inside an object that is not usable (a blue book: glove-coloured) takes
    # the gain of a wider neighbourhood, ``wide`` cells a side (its surroundings)
    k = (cfg.wide, cfg.wide)
    wide_num = cv2.blur(cell_num, k, borderType=cv2.BORDER_REPLICATE)
    wide_den = cv2.blur(cell_den, k, borderType=cv2.BORDER_REPLICATE)
    wide_ok = wide_den * float(per * per * cfg.wide * cfg.wide) >= cfg.min_weight
    np.divide(wide_num, wide_den, out=gain, where=wide_ok & ~ok)
    np.divide(num, den, out=gain, where=ok)
    ok = ok | wide_ok
    if np.any(ok):
        # only the field's variation across the view: its typical level is the frame's
        # gain (a blue car covering much of the view lifts that gain everywhere alike; the
        # comparison has always lived with that, and correcting it, like
        # ``bg_gain_matched``, cost strokes on moving-distractor clips)
        gain[ok] /= float(np.median(gain[ok]))
    out: Image = np.clip(gain, cfg.lo, cfg.hi)
    return out


def shade_field(frame: Image, ref: Image, usable: Image, cfg: ShadeConfig) -> Image | None:
    """The local gain field to multiply ``ref`` by (:func:`shaded`): uint8, 3 channels,
    the frame's size, 128 for a gain of one; None when there is no shade (fewer than
    ``cfg.share`` of the cells off one by ``cfg.dev``)."""
    grid = shade_grid(frame, ref, usable, cfg)
    if grid is None or np.count_nonzero(np.abs(grid - 1.0) > cfg.dev) < cfg.share * grid.size:
        return None
    h, w = frame.shape[:2]
    fine = cv2.resize(grid * 128.0, (w, h), interpolation=cv2.INTER_LINEAR)
    out: Image = cv2.cvtColor(cv2.convertScaleAbs(fine), cv2.COLOR_GRAY2BGR)
    return out


def shaded(ref: Image, field: Image) -> Image:
    """``ref`` (uint8, 3 channels) times the field of :func:`shade_field`, saturated."""
    out: Image = cv2.multiply(ref, field, scale=1.0 / 128.0)
    return out
