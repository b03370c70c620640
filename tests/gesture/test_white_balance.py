"""White balance that moves, and a glove of its background's luminance."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter


def _grey_scene(cast: tuple[float, float, float]) -> np.ndarray:
    """A textured grey wall seen through a camera whose white balance is ``cast`` (B, G,
    R channel gains)."""
    rng = np.random.default_rng(1)
    img = np.clip(rng.normal(120, 8, (240, 320, 3)), 0, 255).astype(np.float32)
    return np.clip(img * np.asarray(cast, np.float32), 0, 255).astype(np.uint8)


def _residual_cast(seg: Segmenter, frame: np.ndarray) -> float:
    """Largest channel deviation (fraction of the mean) of the corrected wall."""
    mean = np.asarray(cv2.mean(seg.segment(frame).bgr)[:3])
    return float(np.abs(mean / mean.mean() - 1.0).max())


def _after_a_jump(cfg: SegmentConfig, frames: int) -> float:
    seg = Segmenter(GloveConfig(), cfg)
    for _ in range(30):
        seg.segment(_grey_scene((1.0, 1.0, 1.0)))
    warm = _grey_scene((0.85, 1.0, 1.15))  # the camera's white balance jumps warm
    for _ in range(frames - 1):
        seg.segment(warm)
    return _residual_cast(seg, warm)


def test_the_white_balance_follows_a_jump_of_the_camera_within_a_few_frames() -> None:
    """Eight frames (a quarter of a second) after the camera's white balance jumped by
    15 % in blue and red, a grey wall is grey again to within 3 %."""
    assert _after_a_jump(SegmentConfig(), 8) < 0.03


def test_a_slow_white_balance_is_still_tinted_after_those_frames() -> None:
    """The former slow correction (EMA weight 0.05 a frame) leaves the wall tinted by
    more than 8 % after the same eight frames: the check above can fail."""
    assert _after_a_jump(SegmentConfig(wb_rate=0.05), 8) > 0.08


def test_the_exposure_gain_still_follows_slowly() -> None:
    """A dark scene that turns bright: the exposure gain comes down over tens of frames
    (flicker must not pump it), whatever the white balance rate."""
    seg = Segmenter(GloveConfig())
    dark = (_grey_scene((1.0, 1.0, 1.0)).astype(np.float32) * 0.3).astype(np.uint8)
    for _ in range(30):
        seg.segment(dark)
    lifted = seg.exposure
    bright = _grey_scene((1.0, 1.0, 1.0))
    for _ in range(5):
        seg.segment(bright)
    assert lifted > 2.0
    assert seg.exposure > 0.6 * lifted  # five frames take off less than a quarter


ORANGE = (40, 110, 200)  # BGR: grey level 0.114*40 + 0.587*110 + 0.299*200 = 129
BLUE = (230, 140, 30)  # grey level 0.114*230 + 0.587*140 + 0.299*30 = 117


def _isoluminant(x: int) -> np.ndarray:
    rng = np.random.default_rng(2)
    img = np.clip(rng.normal(0, 2, (240, 320, 3)) + ORANGE, 0, 255).astype(np.uint8)
    cv2.circle(img, (x, 120), 18, BLUE, -1)
    return img


def _moving_px(cfg: RobustConfig) -> int:
    det = RobustDetector(cfg=cfg)
    det._motion(_isoluminant(150))
    moving = det._motion(_isoluminant(156))
    assert moving is not None
    return int(np.count_nonzero(moving))


def test_a_glove_of_the_backgrounds_luminance_moves_in_colour() -> None:
    """A blue disc over an orange wall of nearly its grey level, moved by 6 px: its
    leading and trailing edges (two crescents, ~2 * 36 * 6 px) change colour strongly and
    count as moving; from the grey difference alone almost nothing moves."""
    crescents = 2 * 36 * 6
    assert _moving_px(RobustConfig()) > 0.6 * crescents
    assert _moving_px(RobustConfig(motion_colour=False)) < 0.1 * crescents


def test_sensor_noise_alone_does_not_move_in_colour() -> None:
    """Two frames of a still scene with independent sensor noise (sigma 3 per channel):
    no pixel counts as moving."""
    det = RobustDetector()
    base = np.full((240, 320, 3), ORANGE, np.float32)
    for seed in (3, 4):
        noisy = base + np.random.default_rng(seed).normal(0, 3, base.shape)
        moving = det._motion(np.clip(noisy, 0, 255).astype(np.uint8))
    assert moving is not None
    assert np.count_nonzero(moving) < 0.001 * moving.size
