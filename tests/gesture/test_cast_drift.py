"""The white balance checked against the cast change the whole scene shows."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.cast_drift import CastDrift, CastDriftConfig, channel_medians
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter

COLD = (1.3, 1.0, 0.7)  # B, G, R gains of a camera whose white balance went cold
REDDISH = (85.0, 110.0, 209.0)  # a warm surface; under COLD about (110, 110, 146), "grey"
GREY = (120.0, 120.0, 120.0)


def _scene(cast: tuple[float, float, float]) -> np.ndarray:
    """A reddish wall (three quarters) beside a grey board (the bottom quarter), textured,
    seen through a camera of white balance ``cast``."""
    rng = np.random.default_rng(5)
    img = np.empty((240, 320, 3), np.float32)
    img[:180] = REDDISH
    img[180:] = GREY
    img += rng.normal(0, 4, img.shape)
    return np.clip(img * np.asarray(cast, np.float32), 0, 255).astype(np.uint8)


def _cast_at(w: float) -> tuple[float, float, float]:
    b, g, r = (1.0 + w * (c - 1.0) for c in COLD)
    return (b, g, r)


def _balance_after_the_cast_went_cold(cfg: SegmentConfig) -> np.ndarray:
    seg = Segmenter(GloveConfig(), cfg)
    for _ in range(30):  # neutral light: the grey board is the neutral estimate
        seg.segment(_scene((1.0, 1.0, 1.0)))
    for i in range(40):  # the camera's white balance drifts cold over 1.3 s
        seg.segment(_scene(_cast_at((i + 1) / 40)))
    for _ in range(20):  # and stays there: the board is blue, the wall "grey"
        seg.segment(_scene(COLD))
    return seg.balance.copy()


def test_a_warm_wall_the_cold_cast_made_grey_does_not_turn_the_correction_warm() -> None:
    """The camera went cold (blue up 30 %, red down 30 %); the grey board left the
    near-neutral range and the reddish wall entered it. The correction must lower blue
    against red (the wall's grey world says the opposite): with the check it does, to at
    least 0.7 of red's gain; the neutral estimate alone lifts blue above red."""
    b, _, r = _balance_after_the_cast_went_cold(SegmentConfig())
    assert b < 0.7 * r
    b_off, _, r_off = _balance_after_the_cast_went_cold(SegmentConfig(cast_drift=False))
    assert b_off > r_off


def _grey_under(cast: tuple[float, float, float]) -> np.ndarray:
    rng = np.random.default_rng(6)
    img = np.clip(rng.normal(120, 8, (60, 80, 3)), 0, 255).astype(np.float32)
    return np.clip(img * np.asarray(cast, np.float32), 0, 255).astype(np.uint8)


def _estimate(cast: tuple[float, float, float]) -> np.ndarray:
    """The ideal correction of ``cast`` (mean about 1)."""
    inv = 1.0 / np.asarray(cast, np.float32)
    out: np.ndarray = (inv / inv.mean()).astype(np.float32)
    return out


def test_a_grey_scene_under_a_changing_cast_keeps_its_neutral_estimate() -> None:
    """A grey wall whose cast drifts cold: the estimate moves with the scene's medians
    and is used as it is, frame after frame."""
    drift = CastDrift(CastDriftConfig())
    current = np.ones(3, np.float32)
    for i in range(41):
        cast = _cast_at(i / 40)
        measured = _estimate(cast)
        current = drift.balance(_grey_under(cast), measured, current)
        assert np.allclose(current, measured)
    assert drift.rejected == 0


def test_an_estimate_against_the_scenes_change_is_replaced_by_that_change() -> None:
    """Anchored on a neutral scene, the medians then show the cold cast while the estimate
    says warm: the balance follows the medians (blue down, red up), and keeps following
    them when the estimate is gone; a scene back at the anchor's look is back at its
    balance."""
    drift = CastDrift(CastDriftConfig())
    one = np.ones(3, np.float32)
    drift.balance(_grey_under((1.0, 1.0, 1.0)), one, one)
    warm_estimate = np.asarray((1.11, 1.11, 0.84), np.float32)
    cold = _grey_under(COLD)
    out = drift.balance(cold, warm_estimate, warm_estimate)
    assert drift.rejected == 1
    assert out[0] < 0.8 and out[2] > 1.25
    again = drift.balance(cold, None, out)
    assert np.allclose(again, out)
    back = drift.balance(_grey_under((1.0, 1.0, 1.0)), None, out)
    assert np.allclose(back, one, atol=0.03)


def test_without_a_rejection_a_frame_without_estimate_keeps_the_balance() -> None:
    drift = CastDrift(CastDriftConfig())
    one = np.ones(3, np.float32)
    drift.balance(_grey_under((1.0, 1.0, 1.0)), one, one)
    held = np.asarray((1.1, 1.0, 0.9), np.float32)
    assert np.allclose(drift.balance(_grey_under(COLD), None, held), held)


def test_an_estimate_that_hardly_moves_is_not_overturned() -> None:
    """The medians move (one channel's median jumps in a dim, flickering scene) while the
    estimate moves 1 % the other way: below ``min_against``, it is used."""
    drift = CastDrift(CastDriftConfig())
    one = np.ones(3, np.float32)
    drift.balance(_grey_under((1.0, 1.0, 1.0)), one, one)
    nudged = np.asarray((1.01, 1.0, 0.99), np.float32)
    out = drift.balance(_grey_under(COLD), nudged, one)
    assert np.allclose(out, nudged)
    assert drift.rejected == 0


def test_channel_medians_are_each_channels_middle_value() -> None:
    """Each channel's median (plus 1), whatever the other channels hold: the part of a
    frame a cast scales as a whole."""
    img = np.zeros((60, 80, 3), np.uint8)
    img[:, :50] = (10, 200, 90)
    img[:, 50:] = (250, 20, 30)
    assert np.allclose(channel_medians(img), (11.0, 201.0, 91.0))
