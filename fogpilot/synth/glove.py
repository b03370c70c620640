"""A blue glove that looks like a hand: palm, four fingers and a thumb, fabric shading.

The sprite is drawn once per clip at 4x supersampling (anti-aliased edges) and then
composited per frame at a sub-pixel position, optionally smeared along its velocity to
imitate the motion blur of a real shutter. All sizes are image pixels; ``size`` is the
hand length from wrist to the tip of the middle finger.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

F32 = NDArray[Any]  # float32 image
U8 = NDArray[Any]  # BGR or grey uint8 image (cv2 typing is loose)

_SS = 4  # supersampling factor for anti-aliased sprite edges


@dataclass(frozen=True)
class GloveStyle:
    """Appearance of one glove. ``hue`` is OpenCV hue (0..180), sat/val 0..255."""

    hue: float = 112.0
    sat: float = 200.0
    val: float = 190.0
    spread: float = 1.0  # finger spread, 0.6 (closed) .. 1.4 (open)
    texture: float = 0.05  # relative amplitude of the fabric noise


@dataclass(frozen=True)
class Sprite:
    """Premultiplied colour (float32, HxWx3, 0..255) and alpha (HxW, 0..1) of a glove.

    ``anchor`` is the pixel of the sprite that sits on the hand centre (palm centre).
    """

    color: F32
    alpha: F32
    anchor: tuple[float, float]


def hsv_to_bgr(hue: float, sat: float, val: float) -> tuple[float, float, float]:
    """One OpenCV HSV colour (hue 0..180, sat/val 0..255) as a BGR tuple (0..255)."""
    hsv = np.array([hue, sat, val], np.float64).clip(0, [180, 255, 255]).astype(np.uint8)
    b, g, r = cv2.cvtColor(hsv.reshape(1, 1, 3), cv2.COLOR_HSV2BGR)[0, 0]
    return float(b), float(g), float(r)


def _draw_hand_mask(size: float, spread: float, rng: np.random.Generator) -> U8:
    """Binary hand silhouette at supersampled resolution, fingers pointing up."""
    s = size * _SS
    side = int(np.ceil(s * 1.5)) | 1
    mask = np.zeros((side, side), np.uint8)
    cx, cy = side / 2.0, side * 0.62
    palm_w, palm_h = 0.24 * s, 0.26 * s
    cv2.ellipse(mask, (int(cx), int(cy)), (int(palm_w), int(palm_h)), 0, 0, 360, 255, -1)
    finger_w = max(2, int(0.10 * s))
    lengths = (0.34, 0.40, 0.37, 0.28)  # index .. little finger, fraction of hand length
    for i, length in enumerate(lengths):
        base_x = cx + (i - 1.5) * 0.13 * s
        base_y = cy - 0.18 * s
        ang = np.deg2rad((i - 1.5) * 9.0 * spread + rng.normal(0.0, 2.0))
        tip = (base_x + np.sin(ang) * length * s, base_y - np.cos(ang) * length * s)
        cv2.line(
            mask, (int(base_x), int(base_y)), (int(tip[0]), int(tip[1])), 255, finger_w, cv2.LINE_8
        )
        cv2.circle(mask, (int(tip[0]), int(tip[1])), finger_w // 2, 255, -1)
    thumb_ang = np.deg2rad(-55.0 * spread)
    tb = (cx - 0.20 * s, cy + 0.02 * s)
    tt = (tb[0] + np.sin(thumb_ang) * 0.28 * s, tb[1] - np.cos(thumb_ang) * 0.28 * s)
    cv2.line(
        mask,
        (int(tb[0]), int(tb[1])),
        (int(tt[0]), int(tt[1])),
        255,
        int(finger_w * 1.15),
        cv2.LINE_8,
    )
    cv2.circle(mask, (int(tt[0]), int(tt[1])), int(finger_w * 0.57), 255, -1)
    # cuff of the glove toward the wrist
    cv2.rectangle(
        mask,
        (int(cx - 0.17 * s), int(cy + 0.15 * s)),
        (int(cx + 0.17 * s), int(cy + 0.36 * s)),
        255,
        -1,
    )
    return mask


def make_sprite(size: float, style: GloveStyle, rng: np.random.Generator) -> Sprite:
    """Render a shaded glove sprite of hand length ``size`` px."""
    big = _draw_hand_mask(size, style.spread, rng)
    side = max(3, int(round(big.shape[0] / _SS)))
    alpha = cv2.resize(big, (side, side), interpolation=cv2.INTER_AREA).astype(np.float32) / 255
    # Shading: light from above-left, darker near the silhouette edge (curved surface).
    yy, xx = np.mgrid[0:side, 0:side].astype(np.float32) / max(side - 1, 1)
    light = 1.05 - 0.35 * yy - 0.15 * xx
    soft = cv2.GaussianBlur(alpha, (0, 0), max(0.8, size * 0.04))
    shade = (0.55 + 0.45 * np.clip(soft * 1.6, 0.0, 1.0)) * light
    noise = cv2.GaussianBlur(rng.standard_normal((side, side)).astype(np.float32), (0, 0), 0.8)
    shade = shade * (1.0 + style.texture * noise)
    bgr = np.asarray(hsv_to_bgr(style.hue, style.sat, style.val), np.float32)
    color = np.clip(shade[..., None] * bgr[None, None, :], 0, 255).astype(np.float32)
    color *= alpha[..., None]
    return Sprite(color=color, alpha=alpha, anchor=(side / 2.0, side * 0.62))


def _motion_kernel(vx: float, vy: float) -> F32 | None:
    """Line kernel of the blur an object moving (vx, vy) px per exposure leaves."""
    length = float(np.hypot(vx, vy))
    if length < 1.5:
        return None
    k = int(np.ceil(length)) | 1
    ker = np.zeros((k, k), np.float32)
    c = k // 2
    cv2.line(
        ker,
        (int(round(c - vx / 2)), int(round(c - vy / 2))),
        (int(round(c + vx / 2)), int(round(c + vy / 2))),
        1.0,
        1,
        cv2.LINE_AA,
    )
    total = float(ker.sum())
    return ker / total if total > 0 else None


def composite(
    frame: U8,
    sprite: Sprite,
    x: float,
    y: float,
    angle: float = 0.0,
    blur: tuple[float, float] = (0.0, 0.0),
) -> None:
    """Draw ``sprite`` into ``frame`` (in place) with its anchor at (x, y) px.

    ``angle`` rotates the hand (deg, counter-clockwise); ``blur`` is the displacement
    during the exposure (px), which smears colour and alpha alike.
    """
    h, w = sprite.alpha.shape
    kern = _motion_kernel(*blur)
    pad = (kern.shape[0] // 2 + 2) if kern is not None else 2
    out = w + 2 * pad
    ax, ay = sprite.anchor
    m = cv2.getRotationMatrix2D((ax, ay), angle, 1.0)
    ox, oy = int(np.floor(x)) - int(ax) - pad, int(np.floor(y)) - int(ay) - pad
    m[0, 2] += (x - np.floor(x)) + pad
    m[1, 2] += (y - np.floor(y)) + pad
    col = cv2.warpAffine(sprite.color, m, (out, out), flags=cv2.INTER_LINEAR)
    alp = cv2.warpAffine(sprite.alpha, m, (out, out), flags=cv2.INTER_LINEAR)
    if kern is not None:
        col = cv2.filter2D(col, -1, kern)
        alp = cv2.filter2D(alp, -1, kern)
    fh, fw = frame.shape[:2]
    x0, y0 = max(ox, 0), max(oy, 0)
    x1, y1 = min(ox + out, fw), min(oy + out, fh)
    if x1 <= x0 or y1 <= y0:
        return
    sub_c = col[y0 - oy : y1 - oy, x0 - ox : x1 - ox]
    sub_a = alp[y0 - oy : y1 - oy, x0 - ox : x1 - ox, None]
    region = frame[y0:y1, x0:x1].astype(np.float32)
    frame[y0:y1, x0:x1] = np.clip(region * (1.0 - sub_a) + sub_c, 0, 255).astype(np.uint8)
