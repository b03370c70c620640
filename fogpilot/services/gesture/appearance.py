"""The glove's own image, to find it inside a blob it merged with (a blue walker or car).

When a blue object passes behind the hand, its pixels and the glove's make one blob of
the glove mask, and the mask alone cannot say where in it the glove is: following the
blob's moving pixels followed the walker's edges (most misses of the moving-distractor
clips). The glove's image can: it is in front, and it looks like the glove did a moment
ago, not like the object behind it. So, while the glove stands alone, its pixels (the
corrected colour image under its own blob) are kept as a template; while it is merged,
the template is searched around the track's prediction (sum of squared differences over
the glove's pixels only) and the best place is trusted only when it is *distinct*: much
better than the best place a quarter of a hand or more away from it. On an object of the
glove's own colour and shading every place fits about as well, and the frame stays
ambiguous as before.

The template's shape is never updated while merged (it would learn the object behind),
only its colours where it fits distinctly, and it is not used once it has neither been
taken nor fitted so for ``max_age`` frames (the hand turns, the light changes).
Search cost: the template is reduced to at most ``max_px`` px across, ~0.2-0.3 ms a
merged frame at 320x240.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)


@dataclass(frozen=True)
class AppearanceConfig:
    """Sizes in hand sizes (square root of the glove's area), counts in frames."""

    pad: float = 0.1  # margin kept around the glove's box in the template
    search: float = 0.4  # search radius around the prediction (plus the track's speed)
    exclude: float = 0.25  # radius around the best place not counted as "elsewhere"
    distinct: float = 0.5  # best SSD must be below this fraction of the best elsewhere
    distinct_follow: float = 0.65  # ... when it was found so in the frame before
    max_rms: float = 40.0  # grey levels: a worse fit (RMS over channels) is no glove
    max_age: int = 90  # frames a template stays usable after it was taken
    # a distinct fit (best / elsewhere below this) refreshes the template's colours (not
    # its shape) at this rate: the camera's (and the segmenter's) white balance and
    # exposure follow a big blue object coming into view, and the glove's colour with them
    refresh_below: float = 0.25
    refresh_rate: float = 0.3
    widen: float = 0.5  # search radius added per frame the track has gone unmeasured
    max_search: float = 2.0  # ... up to this radius
    max_px: int = 24  # template side after reduction (cost), px
    min_px: int = 12  # fewer glove pixels in the (reduced) template: not used


@dataclass(frozen=True)
class Match:
    """Where the glove was found: centre (px), fit (RMS grey levels), best / elsewhere."""

    x: float
    y: float
    rms: float
    ratio: float


class GloveAppearance:
    """``remember`` the glove while it stands alone; ``locate`` it while merged."""

    def __init__(self, cfg: AppearanceConfig | None = None) -> None:
        self.cfg = cfg or AppearanceConfig()
        self.patch: Image | None = None  # reduced BGR template
        self.mask: Image | None = None  # reduced 0/255 glove pixels of it
        self.offset = (0.0, 0.0)  # track centre - template origin, full (analysis) px
        self.shape = (0, 0)  # template (h, w) before reduction, px
        self.k = 1.0  # reduction factor (analysis px per template px)
        self.taken = -(10**9)  # frame it was taken
        self.last: Match | None = None  # the last locate's result (diagnostics)

    def forget(self) -> None:
        self.patch = self.mask = None

    def remember(
        self, bgr: Image, own: Image, box: Box, centre: tuple[float, float], frame: int
    ) -> None:
        """Keep the glove's pixels inside its blob's ``box`` (``own``: 0/255 over that
        box, its own blob's pixels), padded, and where the track's centre lies in it."""
        hh, ww = bgr.shape[:2]
        size = float(np.sqrt(max(cv2.countNonZero(own), 1)))
        m = int(self.cfg.pad * size) + 1
        x0, y0 = max(box[0] - m, 0), max(box[1] - m, 0)
        x1, y1 = min(box[2] + m, ww), min(box[3] + m, hh)
        if x1 - x0 < 4 or y1 - y0 < 4:
            return
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        mask[box[1] - y0 : box[3] - y0, box[0] - x0 : box[2] - x0] = own
        k = max(1.0, max(x1 - x0, y1 - y0) / self.cfg.max_px)
        patch = bgr[y0:y1, x0:x1]
        if k > 1.0:
            dsize = (max(int(round((x1 - x0) / k)), 2), max(int(round((y1 - y0) / k)), 2))
            patch = cv2.resize(patch, dsize, interpolation=cv2.INTER_AREA)
            mask = cv2.resize(mask, dsize, interpolation=cv2.INTER_AREA)
        # only pixels wholly glove: an edge pixel mixes the glove with what is behind it
        mask = cv2.threshold(mask, 250, 255, cv2.THRESH_BINARY)[1]
        if cv2.countNonZero(mask) < self.cfg.min_px:
            return
        self.patch = np.ascontiguousarray(patch)
        self.mask = cv2.merge([mask, mask, mask])
        self.offset = (centre[0] - x0, centre[1] - y0)
        self.shape = (y1 - y0, x1 - x0)
        self.k = k
        self.taken = frame

    def usable(self, frame: int) -> bool:
        return self.patch is not None and frame - self.taken <= self.cfg.max_age

    def locate(
        self,
        bgr: Image,
        px: float,
        py: float,
        size: float,
        speed: float,
        frame: int,
        unmeasured: int = 0,
        following: bool = False,
    ) -> Match | None:
        """The glove's centre near the prediction (px, py), or None when the template
        fits nowhere distinctly (or is missing, too old, or the search leaves the view).
        ``unmeasured``: frames since the track's last measurement (its prediction is that
        much less sure: the search widens)."""
        self.last = None
        if self.patch is None or self.mask is None or not self.usable(frame):
            return None
        cfg, k = self.cfg, self.k
        hh, ww = bgr.shape[:2]
        th, tw = self.shape
        reach = min(cfg.search + cfg.widen * unmeasured, max(cfg.max_search, cfg.search))
        r = reach * size + speed + 2.0
        # template origin at the prediction, +- r
        ox, oy = px - self.offset[0], py - self.offset[1]
        x0, y0 = int(max(ox - r, 0)), int(max(oy - r, 0))
        x1, y1 = int(min(ox + r + tw, ww)), int(min(oy + r + th, hh))
        if x1 - x0 < tw + 2 or y1 - y0 < th + 2:
            return None
        region = bgr[y0:y1, x0:x1]
        if k > 1.0:
            dsize = (int(round((x1 - x0) / k)), int(round((y1 - y0) / k)))
            region = cv2.resize(region, dsize, interpolation=cv2.INTER_AREA)
        ph, pw = self.patch.shape[:2]
        if region.shape[0] < ph + 2 or region.shape[1] < pw + 2:
            return None
        ssd = cv2.matchTemplate(region, self.patch, cv2.TM_SQDIFF, mask=self.mask)
        ssd = np.nan_to_num(ssd, nan=np.inf, posinf=np.inf)
        _, _, (bu, bv), _ = cv2.minMaxLoc(ssd)
        best = float(ssd[bv, bu])
        ex = cfg.exclude * size / k
        vv, uu = np.ogrid[: ssd.shape[0], : ssd.shape[1]]
        away = (uu - bu) ** 2 + (vv - bv) ** 2 > ex * ex
        if not away.any():
            return None
        other = float(ssd[away].min())
        n = float(cv2.countNonZero(self.mask[:, :, 0])) * 3.0
        rms = float(np.sqrt(max(best, 0.0) / n))
        ratio = best / other if other > 0 else 1.0
        du, dv = _subpixel(ssd, bu, bv)
        x = x0 + (bu + du) * k + self.offset[0]
        y = y0 + (bv + dv) * k + self.offset[1]
        self.last = Match(x, y, rms, ratio)
        if ratio > (cfg.distinct_follow if following else cfg.distinct) or rms > cfg.max_rms:
            return None
        if ratio < cfg.refresh_below and cfg.refresh_rate > 0:
            ph, pw = self.patch.shape[:2]
            now = region[bv : bv + ph, bu : bu + pw]
            if now.shape == self.patch.shape:
                mixed = cv2.addWeighted(
                    self.patch, 1.0 - cfg.refresh_rate, now, cfg.refresh_rate, 0
                )
                np.copyto(self.patch, mixed, where=self.mask > 0)
                self.taken = frame  # still the glove's image: as good as taken now
        return self.last


def _subpixel(ssd: Image, u: int, v: int) -> tuple[float, float]:
    """Offset (-0.5..0.5 each) of a parabola's vertex through the minimum and its two
    neighbours along each axis (0 at an edge of the map)."""

    def vertex(a: float, b: float, c: float) -> float:
        den = a - 2.0 * b + c
        return (
            0.0
            if den <= 0 or not np.isfinite(den)
            else float(np.clip(0.5 * (a - c) / den, -0.5, 0.5))
        )

    h, w = ssd.shape[:2]
    du = vertex(ssd[v, u - 1], ssd[v, u], ssd[v, u + 1]) if 0 < u < w - 1 else 0.0
    dv = vertex(ssd[v - 1, u], ssd[v, u], ssd[v + 1, u]) if 0 < v < h - 1 else 0.0
    return du, dv


def moved_alone(
    then: Image,
    mask: Image,
    now: Image,
    start: tuple[float, float],
    end: tuple[float, float],
    ring: tuple[float, float],
    min_px: float,
    rigid: float,
) -> bool:
    """Whether an object that moved from ``start`` to ``end`` (px) between the frames
    ``then`` and ``now`` (BGR) moved on its own, not with what surrounds it: the
    glove-coloured pixels of ``then`` (``mask``) in a square ring (``ring``: inner and
    outer half-sides, px) around ``start``, moved by its shift, must not match ``now``
    better than ``rigid`` times left in place.

    A template caught on a corner of a passing car moves with the car's pixels around
    it; a glove waving in front of a walker does not. A uniform object gives no evidence
    either way (both differences are noise), nor do fewer than ``min_px`` ring pixels:
    True then."""
    (x0, y0), (x1, y1) = start, end
    dx, dy = int(round(x1 - x0)), int(round(y1 - y0))
    hh, ww = mask.shape[:2]
    r_in, r_out = ring
    xa, ya = max(int(x0 - r_out), 0, -dx), max(int(y0 - r_out), 0, -dy)
    xb, yb = min(int(x0 + r_out) + 1, ww, ww - dx), min(int(y0 + r_out) + 1, hh, hh - dy)
    if xb - xa < 2 or yb - ya < 2:
        return True
    around = mask[ya:yb, xa:xb].copy()
    ix0, iy0 = max(int(x0 - r_in) - xa, 0), max(int(y0 - r_in) - ya, 0)
    around[iy0 : max(int(y0 + r_in) + 1 - ya, 0), ix0 : max(int(x0 + r_in) + 1 - xa, 0)] = 0
    if cv2.countNonZero(around) < min_px:
        return True
    still, moved = shift_difference(then, now, around, (xa, ya, xb, yb), dx, dy)
    return bool(moved >= rigid * still)


def shift_difference(
    then: Image, now: Image, where: Image, box: tuple[int, int, int, int], dx: int, dy: int
) -> tuple[float, float]:
    """Mean colour difference (summed over B, G, R) of ``then`` in ``box`` (xa, ya, xb,
    yb; the caller keeps ``box`` shifted by (dx, dy) inside the image) against ``now``,
    over the pixels set in ``where`` (0/255, the box's size): (left in place, ``now``
    shifted by (dx, dy)). Whether pixels moved by a shift: the second is the smaller."""
    xa, ya, xb, yb = box
    past = then[ya:yb, xa:xb]
    still = sum(cv2.mean(cv2.absdiff(now[ya:yb, xa:xb], past), where)[:3])
    shifted = now[ya + dy : yb + dy, xa + dx : xb + dx]
    moved = sum(cv2.mean(cv2.absdiff(shifted, past), where)[:3])
    return still, moved
