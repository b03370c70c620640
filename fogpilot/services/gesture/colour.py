"""Glove colour model: a hue/saturation histogram, a broad blue prior plus what was learned.

The model is back-projected on the analysis image (OpenCV HSV: hue 0..180, sat 0..255)
to give a per-pixel glove likelihood 0..255. It starts from a blue prior (or from a
calibration file) and adapts online from the pixels of the tracked glove, so a glove
that is washed out by sun or tinted by white balance stays inside the model, while a
distractor of another blue gets a lower likelihood than the glove itself.

Narrowing (``learn(..., trusted=True)``): once the glove has been learned with confidence
from a settled, hand-sized track standing alone, prior bins far in hue/saturation from
that glove get a lower weight, so a grey-purple sleeve or another blue inside the broad
prior falls under the mask threshold while the glove does not. It relaxes back to the
full prior when no trusted view came for a while (glove lost) or the colour correction
jumps (white balance, exposure), so a glove whose colour moved is found again.
"""

from __future__ import annotations

import functools
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

Image = NDArray[Any]

H_BINS, S_BINS = 45, 16  # 4 hue units and 16 saturation units per bin
_H_STEP, _S_STEP = 180 / H_BINS, 256 / S_BINS


@dataclass(frozen=True)
class GloveConfig:
    """Colour range of the glove (OpenCV HSV units) as calibration writes it."""

    hue_lo: float = 96.0
    hue_hi: float = 134.0
    sat_min: float = 45.0
    val_min: float = 30.0
    learned: list[list[float]] | None = None  # optional H_BINS x S_BINS histogram, max 1

    def save(self, path: Path) -> None:
        path.write_text(json.dumps({"glove": asdict(self)}, indent=1) + "\n")

    @staticmethod
    def load(path: Path) -> GloveConfig:
        raw = json.loads(path.read_text())
        fields = raw.get("glove", raw)
        if not isinstance(fields, dict):
            raise ValueError(f"{path}: expected an object with a 'glove' entry")
        return GloveConfig(**fields)


def prior_hist(cfg: GloveConfig) -> NDArray[np.float32]:
    """Histogram (max 1) covering the configured blue box, with soft saturation edge."""
    hc = (np.arange(H_BINS) + 0.5) * _H_STEP
    sc = (np.arange(S_BINS) + 0.5) * _S_STEP
    h_ok = ((hc >= cfg.hue_lo) & (hc <= cfg.hue_hi)).astype(np.float32)
    s_w = np.clip((sc - cfg.sat_min) / 30.0 + 0.5, 0.0, 1.0).astype(np.float32)
    hist = h_ok[:, None] * s_w[None, :]
    if cfg.learned is not None:
        learned = np.asarray(cfg.learned, np.float32)
        if learned.shape == hist.shape:
            hist = np.maximum(hist * 0.7, learned)
    out: NDArray[np.float32] = hist.astype(np.float32)
    return out


@dataclass(frozen=True)
class NarrowConfig:
    """How far the prior narrows toward a confidently learned glove, and when it relaxes."""

    confirm: int = 8  # trusted views (one every learn_every frames) before narrowing starts
    full: int = 16  # ... and at which it is complete
    floor: float = 0.45  # prior weight left to bins with no support from the learned glove
    support: float = 0.2  # blurred trusted mass (of its peak) from which a bin is the glove's
    hue_sigma: float = 1.5  # bins (6 hue units): a glove's hue hardly moves
    sat_sigma: float = 3.0  # bins (48 sat units): shading and edges spread saturation
    relax_after: int = 45  # frames without a trusted view before relaxing (glove lost)
    relax_frames: int = 30  # ... over which the narrowing fades out
    gain_jump: float = 0.12  # relative change of a colour-correction gain that resets it


Luts = tuple[Image, Image]  # hue -> row, (saturation bin, row) index -> level


def backprojection_luts(table: NDArray[np.float32]) -> Luts | None:
    """Two 256-entry lookup tables that give ``calcBackProject`` of ``table`` (H_BINS x
    S_BINS over hue 0..180, saturation 0..256) in two ``cv2.LUT`` passes.

    Only the hue rows that are not all 0 are kept (a blue glove's model has about 10 of
    45, a learned one up to 18) and numbered 0..R-1, the rest share one row of zeros, so
    ``saturation bin * 16 + row`` fits in a byte (the bin is the saturation's high
    nibble: one AND); None when 16 or more rows are set or the bins are not 16 of
    saturation (the model then stays with ``calcBackProject``). The levels are taken
    from ``calcBackProject`` itself, run once on one pixel of every bin, so its rounding
    and saturation are kept exactly. A back-projection of the 320x240 analysis image
    cost ~0.19 ms, the largest single operation of a frame after the resize; this ~0.07.
    """
    if table.shape != (H_BINS, S_BINS) or S_BINS != 16:
        return None
    # one HSV pixel at the lower edge of every bin, back-projected by OpenCV
    hh, ss = np.meshgrid(np.arange(H_BINS), np.arange(S_BINS), indexing="ij")
    probe = np.zeros((H_BINS, S_BINS, 3), np.uint8)
    probe[:, :, 0] = (hh * _H_STEP).astype(np.uint8)
    probe[:, :, 1] = (ss * _S_STEP).astype(np.uint8)
    levels = cv2.calcBackProject([probe], [0, 1], table, [0, 180, 0, 256], 1.0)
    rows = np.flatnonzero(levels.max(axis=1) > 0)
    if len(rows) >= 16:
        return None
    zero_row = len(rows)  # every hue bin without a level (and hue >= 180) points here
    row_of_bin = np.full(H_BINS, zero_row, np.int32)
    row_of_bin[rows] = np.arange(len(rows))
    hue = np.arange(256)
    hue_bin = np.minimum(hue * H_BINS // 180, H_BINS - 1)
    hue_lut = np.where(hue < 180, row_of_bin[hue_bin], zero_row)
    level_lut = np.zeros((S_BINS, 16), np.uint8)  # [saturation bin, row]
    level_lut[:, : len(rows)] = levels[rows].T
    return hue_lut.astype(np.uint8).reshape(1, 256), level_lut.reshape(1, 256)


@functools.lru_cache(maxsize=4)
def _high_nibble(shape: tuple[int, ...]) -> Image:
    out: Image = np.full(shape, 0xF0, np.uint8)
    out.flags.writeable = False
    return out


def lut_backprojection(hue: Image, sat: Image, luts: Luts) -> Image:
    """``calcBackProject`` of the table ``luts`` were made from, on the hue and saturation
    planes (uint8) of an HSV image."""
    hue_lut, level_lut = luts
    # (an image of 0xF0, not the scalar: OpenCV reads a number beside a 1- or 4-px
    # column image as a 4x1 array)
    index = cv2.bitwise_or(cv2.bitwise_and(sat, _high_nibble(sat.shape)), cv2.LUT(hue, hue_lut))
    out: Image = cv2.LUT(index, level_lut)
    return out


class ColourModel:
    """Adaptive H-S histogram; ``likelihood(hsv)`` gives a uint8 image (255 = glove-like)."""

    def __init__(
        self, cfg: GloveConfig, rate: float = 0.1, narrow: NarrowConfig | None = None
    ) -> None:
        self.cfg = cfg
        self.prior = prior_hist(cfg)
        self.learned = np.zeros_like(self.prior)
        self.rate = rate  # EMA weight of one observation of the glove
        self.ncfg = narrow or NarrowConfig()
        self.trusted = np.zeros_like(self.prior)  # what trusted views alone taught
        self.trusted_views = 0
        self.strength = 0.0  # 0: the full prior, 1: narrowed to ``floor`` far from the glove
        self.since_trusted = 0  # frames since the last trusted view
        self.ref_gains: NDArray[np.float32] | None = None  # colour correction when learned
        self._set_table(self._compose())

    def _compose(self) -> NDArray[np.float32]:
        # The learned part may widen the model (a washed-out glove), never erase the prior:
        # losing the glove for good after one bad update would be worse than a distractor.
        peak = float(self.learned.max())
        learned = self.learned / peak if peak > 0 else self.learned
        spread = cv2.GaussianBlur(learned, (3, 3), 0)
        prior = self.prior * self._prior_weight() if self.strength > 0 else self.prior
        table = np.maximum(prior * 160.0, np.minimum(spread * 1.6, 1.0) * 255.0)
        out: NDArray[np.float32] = table.astype(np.float32)
        return out

    def _prior_weight(self) -> NDArray[np.float32]:
        """Per-bin prior weight: 1 near the trusted glove, down to ``floor`` far from it."""
        n = self.ncfg
        peak = float(self.trusted.max())
        if peak <= 0:
            return np.ones_like(self.prior)
        # hue wraps at 180 but the blue prior is far from the wrap: a plain border is right
        blur = cv2.GaussianBlur(
            self.trusted / peak,
            (0, 0),
            sigmaX=n.sat_sigma,
            sigmaY=n.hue_sigma,
            borderType=cv2.BORDER_REPLICATE,
        )
        support = np.clip(blur / max(float(blur.max()), 1e-6) / n.support, 0.0, 1.0)
        far = n.floor + (1.0 - n.floor) * support
        out: NDArray[np.float32] = (1.0 - self.strength * (1.0 - far)).astype(np.float32)
        return out

    def tick(self, gains: NDArray[np.float32]) -> None:
        """Once per frame with the current colour-correction gains: relax the narrowing
        when the glove went unseen for a while or the correction jumped (the glove's
        colour may have moved out of the narrowed model)."""
        n = self.ncfg
        self.since_trusted += 1
        before = self.strength
        if self.ref_gains is not None:
            jump = float(np.max(np.abs(gains / self.ref_gains - 1.0)))
            if jump > n.gain_jump:
                self._forget()
        if self.since_trusted > n.relax_after:
            self.strength = max(0.0, self.strength - 1.0 / max(n.relax_frames, 1))
            if self.strength == 0.0:
                self._forget()
        if self.strength != before:
            self._set_table(self._compose())

    def _forget(self) -> None:
        """Start the confirmation over: the trusted glove is no longer known to be right."""
        self.strength = 0.0
        self.trusted_views = 0
        self.trusted[:] = 0
        self.ref_gains = None

    def _set_table(self, table: NDArray[np.float32]) -> None:
        self._table = table
        self._luts = backprojection_luts(table)

    def likelihood(self, hsv: Image, hue: Image | None = None, sat: Image | None = None) -> Image:
        """Back-projection of the model on an HSV uint8 image (uint8, 0..255); ``hue``,
        ``sat``: its first two planes when the caller has them already."""
        if self._luts is not None and hsv.ndim == 3 and hsv.dtype == np.uint8:
            hue = cv2.extractChannel(hsv, 0) if hue is None else hue
            sat = cv2.extractChannel(hsv, 1) if sat is None else sat
            return lut_backprojection(hue, sat, self._luts)
        out: Image = cv2.calcBackProject([hsv], [0, 1], self._table, [0, 180, 0, 256], 1.0)
        return out

    def learn(
        self,
        hsv: Image,
        mask: Image,
        trusted: bool = False,
        gains: NDArray[np.float32] | None = None,
    ) -> None:
        """Fold the colours of ``mask`` pixels (the tracked glove) into the model.

        ``trusted``: the pixels are the glove for sure (a settled, hand-sized track on its
        own); enough such views narrow the prior toward them. ``gains``: the colour
        correction they were seen under (a later jump of it relaxes the narrowing)."""
        hist = cv2.calcHist([hsv], [0, 1], mask, [H_BINS, S_BINS], [0, 180, 0, 256])
        total = float(hist.sum())
        if total < 4:
            return
        norm: NDArray[np.float32] = (hist / total).astype(np.float32)
        hc = (np.arange(H_BINS) + 0.5) * _H_STEP
        # Refuse colours far outside a plausible blue: a glove is never green or red.
        norm[(hc < self.cfg.hue_lo - 12) | (hc > self.cfg.hue_hi + 12), :] = 0
        self.learned = (1 - self.rate) * self.learned + self.rate * norm
        if trusted:
            self._learn_trusted(norm, gains)
        self._set_table(self._compose())

    def _learn_trusted(self, norm: NDArray[np.float32], gains: NDArray[np.float32] | None) -> None:
        n = self.ncfg
        self.trusted = (1 - self.rate) * self.trusted + self.rate * norm
        self.trusted_views += 1
        self.since_trusted = 0
        if gains is not None:
            g = np.asarray(gains, np.float32)
            self.ref_gains = g.copy() if self.ref_gains is None else 0.8 * self.ref_gains + 0.2 * g
        ramp = (self.trusted_views - n.confirm) / max(n.full - n.confirm, 1)
        self.strength = float(np.clip(ramp, 0.0, 1.0))

    def learned_hist(self) -> list[list[float]]:
        peak = float(self.learned.max())
        norm = self.learned / peak if peak > 0 else self.learned
        return [[round(float(v), 4) for v in row] for row in norm]
