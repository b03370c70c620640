"""Near clipping, only the camera's own pale cyan is a washed-out glove: a white sleeve
tinted by the colour correction is not."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter
from fogpilot.synth.effects import Sun


def _sunlit_warm_scene() -> np.ndarray:
    """A sunlit, warm (pink) wall, a white sleeve and a washed-out glove whose blue
    channel clipped. The wall passes as near-neutral, so the white balance lifts blue
    and lowers red (grey world on it)."""
    img = np.full((240, 320, 3), (163, 191, 233), np.uint8)
    cv2.rectangle(img, (40, 60), (70, 239), (250, 252, 251), -1)  # a white sleeve
    cv2.circle(img, (200, 120), 25, (252, 238, 190), -1)  # the washed-out glove
    return img


def _masks(cfg: SegmentConfig) -> tuple[float, float, np.ndarray]:
    seg = Segmenter(GloveConfig(), cfg)
    for _ in range(10):  # let the white balance settle
        out = seg.segment(_sunlit_warm_scene())
    sleeve, glove = np.zeros((240, 320), np.uint8), np.zeros((240, 320), np.uint8)
    cv2.rectangle(sleeve, (42, 62), (68, 239), 255, -1)
    cv2.circle(glove, (200, 120), 22, 255, -1)

    def frac(region: np.ndarray) -> float:
        return cv2.countNonZero(cv2.bitwise_and(out.mask, region)) / cv2.countNonZero(region)

    return frac(sleeve), frac(glove), seg.balance


def test_the_white_balance_of_a_warm_scene_lifts_blue() -> None:
    """The premise: the correction turns a clipped white toward cyan-blue."""
    _, _, balance = _masks(SegmentConfig())
    assert balance[0] > 1.1 and balance[2] < 0.92


def test_a_white_sleeve_in_the_sun_is_not_the_glove_and_the_washed_out_glove_is() -> None:
    sleeve, glove = _masks(SegmentConfig())[:2]
    assert sleeve < 0.02
    assert glove > 0.9


def test_without_the_raw_chroma_check_the_sleeve_passes_as_a_clipped_glove() -> None:
    """The reason for ``clip_raw_chroma``: judged on the corrected image alone, the
    sleeve (raw ~(250, 252, 251)) becomes ~(255, 253, 221), a clipped glove's pale cyan."""
    sleeve, _, _ = _masks(SegmentConfig(clip_raw_chroma=0))
    assert sleeve > 0.9


def _sunlit_frame(x: float, rng_seed: int = 0) -> np.ndarray:
    """640x480: a warm wall, the pilot's bright sleeve from the wrist to the bottom border
    and a blue glove at (x, 200), through the synthetic clips' own sun effect (over-
    exposure clips the sleeve to white, the wall turns pale pink)."""
    rng = np.random.default_rng(rng_seed)  # the same texture every frame
    img = np.clip(rng.normal((60, 85, 110), 4, (480, 640, 3)), 0, 255).astype(np.uint8)
    cv2.line(img, (int(x), 230), (int(x) - 60, 479), (153, 139, 181), 24, cv2.LINE_AA)
    cv2.circle(img, (int(x), 200), 34, (170, 80, 50), -1, cv2.LINE_AA)
    return Sun(gain=1.77, offset=42.0, desat=0.37).apply(img, 0)


def _strokes(cfg: SegmentConfig) -> list[str]:
    """Directions reported while the glove rests 2 s, strokes right, rests, strokes left."""
    rest = [3.0 * np.sin(i / 4.0) for i in range(60)]  # a resting hand trembles
    xs = [220.0 + d for d in rest] + [220.0 + 12.0 * i for i in range(1, 13)]
    xs += [364.0 + d for d in rest[:30]] + [364.0 - 12.0 * i for i in range(1, 13)]
    xs += [220.0 + d for d in rest[:20]]
    det = RobustDetector(cfg=RobustConfig(segment=cfg))
    out = [det.process(_sunlit_frame(x)).raw for x in xs]
    return [d for i, d in enumerate(out) if d != "none" and (i == 0 or out[i - 1] != d)]


def test_a_stroke_with_a_sunlit_white_sleeve_is_reported() -> None:
    """The sleeve stays out of the mask, so the glove's blob does not reach the border
    (no onset from a blob the border cuts) and both strokes are reported."""
    assert _strokes(SegmentConfig()) == ["right", "left"]


def test_with_the_sleeve_in_the_mask_the_strokes_are_lost() -> None:
    """The failure it fixes (c151000 clip 19: 1 of 9 strokes): the tinted sleeve joins
    the glove's blob to the bottom border."""
    assert _strokes(SegmentConfig(clip_raw_chroma=0)) == []
