"""Glove colour model: a hue/saturation histogram, a broad blue prior plus what was learned.

The model is back-projected on the analysis image (OpenCV HSV: hue 0..180, sat 0..255)
to give a per-pixel glove likelihood 0..255. It starts from a blue prior (or from a
calibration file) and adapts online from the pixels of the tracked glove, so a glove
that is washed out by sun or tinted by white balance stays inside the model, while a
distractor of another blue gets a lower likelihood than the glove itself.
"""

from __future__ import annotations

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


class ColourModel:
    """Adaptive H-S histogram; ``likelihood(hsv)`` gives a uint8 image (255 = glove-like)."""

    def __init__(self, cfg: GloveConfig, rate: float = 0.1) -> None:
        self.cfg = cfg
        self.prior = prior_hist(cfg)
        self.learned = np.zeros_like(self.prior)
        self.rate = rate  # EMA weight of one observation of the glove
        self._table = self._compose()

    def _compose(self) -> NDArray[np.float32]:
        # The learned part may widen the model (a washed-out glove), never erase the prior:
        # losing the glove for good after one bad update would be worse than a distractor.
        peak = float(self.learned.max())
        learned = self.learned / peak if peak > 0 else self.learned
        spread = cv2.GaussianBlur(learned, (3, 3), 0)
        table = np.maximum(self.prior * 160.0, np.minimum(spread * 1.6, 1.0) * 255.0)
        out: NDArray[np.float32] = table.astype(np.float32)
        return out

    def likelihood(self, hsv: Image) -> Image:
        """Back-projection of the model on an HSV uint8 image (uint8, 0..255)."""
        out: Image = cv2.calcBackProject([hsv], [0, 1], self._table, [0, 180, 0, 256], 1.0)
        return out

    def learn(self, hsv: Image, mask: Image) -> None:
        """Fold the colours of ``mask`` pixels (the tracked glove) into the model."""
        hist = cv2.calcHist([hsv], [0, 1], mask, [H_BINS, S_BINS], [0, 180, 0, 256])
        total = float(hist.sum())
        if total < 4:
            return
        norm: NDArray[np.float32] = (hist / total).astype(np.float32)
        hc = (np.arange(H_BINS) + 0.5) * _H_STEP
        # Refuse colours far outside a plausible blue: a glove is never green or red.
        norm[(hc < self.cfg.hue_lo - 12) | (hc > self.cfg.hue_hi + 12), :] = 0
        self.learned = (1 - self.rate) * self.learned + self.rate * norm
        self._table = self._compose()

    def learned_hist(self) -> list[list[float]]:
        peak = float(self.learned.max())
        norm = self.learned / peak if peak > 0 else self.learned
        return [[round(float(v), 4) for v in row] for row in norm]
