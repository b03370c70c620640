"""Backgrounds: real photographs shipped inside scikit-image, and procedural scenes.

Only ``skimage.data`` images that are bundled with the wheel are used (they load with
no network access); the ones that need a pooch download are left out on purpose.
Every function returns a BGR uint8 image of the requested size (px).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

U8 = NDArray[Any]  # BGR or grey uint8 image (cv2 typing is loose)

# Bundled photographs (checked to load offline with scikit-image 0.22+).
PHOTOS: tuple[str, ...] = (
    "astronaut",
    "coffee",
    "chelsea",
    "camera",
    "immunohistochemistry",
    "hubble_deep_field",
    "motorcycle",
    "coins",
    "clock",
    "retina",
)
TEXTURES: tuple[str, ...] = ("brick", "grass", "gravel")
PROCEDURAL: tuple[str, ...] = ("room", "wall", "shelves", "dusk")


def _to_bgr(img: NDArray[np.generic]) -> U8:
    arr = np.asarray(img)
    if arr.dtype != np.uint8:
        arr = np.clip(arr * (255.0 if arr.max() <= 1.0 else 1.0), 0, 255).astype(np.uint8)
    if arr.ndim == 2:
        return cv2.cvtColor(arr, cv2.COLOR_GRAY2BGR)
    if arr.shape[2] == 4:
        arr = arr[..., :3]
    return cv2.cvtColor(np.ascontiguousarray(arr), cv2.COLOR_RGB2BGR)


@lru_cache(maxsize=16)
def _photo(name: str) -> U8:
    from skimage import data  # local import: only the generator needs scikit-image

    if name == "motorcycle":
        img = data.stereo_motorcycle()[0]  # type: ignore[no-untyped-call]
    else:
        loader: Callable[[], NDArray[np.generic]] = getattr(data, name)
        img = loader()
    return _to_bgr(img)


def _fit(img: U8, width: int, height: int, rng: np.random.Generator) -> U8:
    """Random crop at a random zoom, then resize to width x height."""
    h, w = img.shape[:2]
    target = width / height
    zoom = rng.uniform(0.7, 1.0)
    cw = min(w, int(h * target)) * zoom
    ch = cw / target
    x0 = rng.uniform(0, max(w - cw, 0))
    y0 = rng.uniform(0, max(h - ch, 0))
    crop = img[int(y0) : int(y0 + ch), int(x0) : int(x0 + cw)]
    out = cv2.resize(crop, (width, height), interpolation=cv2.INTER_LINEAR)
    if rng.random() < 0.5:
        out = np.ascontiguousarray(out[:, ::-1])
    return out


def photo(name: str, width: int, height: int, rng: np.random.Generator) -> U8:
    """A bundled photograph, randomly cropped and resized."""
    return _fit(_photo(name), width, height, rng)


def texture(name: str, width: int, height: int, rng: np.random.Generator) -> U8:
    """A bundled grey texture, tinted with a random warm/neutral colour."""
    grey = _fit(_photo(name), width, height, rng).astype(np.float32)
    tint = np.array([rng.uniform(0.6, 0.9), rng.uniform(0.8, 1.0), rng.uniform(0.9, 1.1)])
    out: U8 = np.clip(grey * tint, 0, 255).astype(np.uint8)
    return out


def _gradient(
    width: int, height: int, top: NDArray[np.float64], bottom: NDArray[np.float64]
) -> NDArray[np.float32]:
    t = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None, None]
    img = top[None, None, :] * (1 - t) + bottom[None, None, :] * t
    return np.repeat(img, width, axis=1).astype(np.float32)


def _warm(rng: np.random.Generator, lo: float = 60, hi: float = 230) -> NDArray[np.float64]:
    """A non-blue BGR colour: red >= green >= blue-ish (walls, wood, skin, clothes)."""
    r = rng.uniform(lo, hi)
    return np.array([r * rng.uniform(0.4, 0.9), r * rng.uniform(0.6, 1.0), r])


def procedural(kind: str, width: int, height: int, rng: np.random.Generator) -> U8:
    """Synthetic indoor/outdoor scenes: room, plain wall, shelves, dusk street."""
    if kind == "dusk":
        img = _gradient(width, height, np.array([90.0, 80, 110]), np.array([40.0, 50, 60]))
    else:
        img = _gradient(width, height, _warm(rng), _warm(rng, 40, 180))
    n_boxes = {"room": 6, "wall": 1, "shelves": 14, "dusk": 8}.get(kind, 4)
    for _ in range(n_boxes):
        x0, y0 = rng.uniform(0, width), rng.uniform(0, height)
        bw, bh = rng.uniform(20, width / 3), rng.uniform(20, height / 3)
        color = tuple(float(c) for c in _warm(rng, 30, 240))
        cv2.rectangle(img, (int(x0), int(y0)), (int(x0 + bw), int(y0 + bh)), color, -1)
    noise = rng.standard_normal((height // 8, width // 8)).astype(np.float32)
    field = cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)
    img *= (1.0 + 0.06 * field)[..., None]
    out: U8 = np.clip(img, 0, 255).astype(np.uint8)
    return out


def blue_sky(width: int, height: int, rng: np.random.Generator) -> U8:
    """Outdoor scene with a blue sky over most of the frame (the stretch case)."""
    top = np.array([rng.uniform(190, 240), rng.uniform(120, 160), rng.uniform(40, 90)])
    horizon = np.array([rng.uniform(220, 250), rng.uniform(190, 220), rng.uniform(150, 200)])
    img = _gradient(width, height, top, horizon)
    clouds = rng.standard_normal((height // 32, width // 32)).astype(np.float32)
    cover = np.clip(
        cv2.resize(clouds, (width, height), interpolation=cv2.INTER_CUBIC) - 0.3, 0.0, 1.0
    )[..., None]
    img = img * (1 - cover) + 235.0 * cover
    ground = int(height * rng.uniform(0.75, 0.9))
    img[ground:] = _warm(rng, 50, 120)
    out: U8 = np.clip(img, 0, 255).astype(np.uint8)
    return out


def pick(rng: np.random.Generator, width: int, height: int, sky: bool = False) -> tuple[str, U8]:
    """Choose and render a background; returns (name, image)."""
    if sky:
        return "sky", blue_sky(width, height, rng)
    u = rng.random()
    if u < 0.6:
        name = str(rng.choice(PHOTOS))
        return name, photo(name, width, height, rng)
    if u < 0.75:
        name = str(rng.choice(TEXTURES))
        return name, texture(name, width, height, rng)
    name = str(rng.choice(PROCEDURAL))
    return name, procedural(name, width, height, rng)
