"""Direction logic of the track and the debouncers (property tests where sensible)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fogpilot.schemas.messages import GESTURES, Gesture
from fogpilot.services.gesture.debounce import DebounceConfig, Debouncer, PaperDebouncer
from fogpilot.services.gesture.track import Track, TrackConfig
from fogpilot.services.gesture.types import FrameResult


def _labels(
    points: Sequence[tuple[float, float]], area: float = 400.0, cfg: TrackConfig | None = None
) -> list[Gesture]:
    t = Track(points[0][0], points[0][1], area, cfg or TrackConfig())
    out: list[Gesture] = []
    for x, y in points[1:]:
        t.update(x, y, area, size_ok=True)
        out.append(t.classify(allow_onset=True))
    return out


def test_moving_hand_gives_its_direction_in_image_coordinates() -> None:
    for (dx, dy), want in {(-4, 0): "left", (4, 0): "right", (0, -4): "up", (0, 4): "down"}.items():
        pts = [(100 + dx * i, 100 + dy * i) for i in range(12)]
        assert set(_labels(pts)[4:]) == {want}


def test_trembling_hand_is_none() -> None:
    rng = np.random.default_rng(1)
    pts = [
        (100 + 0.6 * np.sin(i * 1.9) + rng.normal(0, 0.2), 100 + 0.6 * np.cos(i * 2.3))
        for i in range(120)
    ]
    assert set(_labels(pts)) == {"none"}


def test_diagonal_motion_is_none_until_one_axis_dominates() -> None:
    pts = [(100 + 3 * i, 100 + 3 * i) for i in range(12)]
    assert set(_labels(pts)) == {"none"}


def _min_jerk_stroke(n: int, amp: float, x0: float = 100.0) -> list[float]:
    tau = np.linspace(0.0, 1.0, n + 1)
    return [x0 + amp * float(10 * u**3 - 15 * u**4 + 6 * u**5) for u in tau]


def test_a_stroke_ends_when_it_slows_to_a_fraction_of_its_peak() -> None:
    """Released at ``release_frac`` of its peak speed, a decelerating stroke must not
    start again in the same frame (the hand is still faster than the onset speed there):
    without re-arming, the stroke's end lagged its true end by one or two frames."""
    xs = [100.0] * 4 + _min_jerk_stroke(18, 120.0) + [220.0] * 6
    pts = [(x, 100.0) for x in xs]
    labels = _labels(pts, area=400.0)  # hand size 20 px: onset at 1.4 px/frame
    speed = np.abs(np.diff(xs))
    fast = [i for i, v in enumerate(speed) if v >= 0.3 * speed.max()]  # labels' 30 % rule
    right = [i for i, g in enumerate(labels) if g == "right"]
    assert set(labels) == {"none", "right"}
    assert right == list(range(right[0], right[-1] + 1))  # one run, no re-onset
    assert abs(right[-1] - fast[-1]) <= 1  # ends within a frame of the labelled end
    old = _labels(pts, area=400.0, cfg=TrackConfig(rearm=False))
    assert max(i for i, g in enumerate(old) if g == "right") >= right[-1] + 1


def _run(
    deb: Debouncer | PaperDebouncer, raws: list[Gesture], fps: float = 30.0
) -> list[tuple[int, Gesture, bool]]:
    out = []
    for i, r in enumerate(raws):
        p = deb.update(FrameResult(raw=r), i / fps)
        if p is not None:
            out.append((i, p.gesture, p.heartbeat))
    return out


raw_lists = st.lists(st.sampled_from(GESTURES), min_size=1, max_size=300)


@settings(max_examples=200, deadline=None)
@given(raw_lists)
def test_a_command_change_needs_confirm_consecutive_raw_frames(raws: list[Gesture]) -> None:
    cfg = DebounceConfig()
    for i, g, hb in _run(Debouncer(cfg), raws):
        if g != "none" and not hb:
            window = raws[i - cfg.confirm + 1 : i + 1]
            assert len(window) == cfg.confirm and set(window) == {g}


@settings(max_examples=200, deadline=None)
@given(raw_lists)
def test_heartbeat_at_least_3_hz(raws: list[Gesture]) -> None:
    pubs = _run(Debouncer(), raws)
    assert pubs and pubs[0][0] == 0
    frames = [i for i, _, _ in pubs] + [len(raws)]
    assert all(b - a <= 10 for a, b in itertools.pairwise(frames))  # <= 1/3 s at 30 fps


@settings(max_examples=100, deadline=None)
@given(raw_lists)
def test_heartbeat_repeats_the_current_value(raws: list[Gesture]) -> None:
    pubs = _run(Debouncer(), raws)
    for (_, g0, _), (_, g1, hb) in itertools.pairwise(pubs):
        assert (g1 == g0) == hb


def test_one_stray_frame_neither_starts_nor_ends_a_command() -> None:
    none: list[Gesture] = ["none"]
    up: list[Gesture] = ["up"]
    left: list[Gesture] = ["left"]
    raws = none * 5 + up + none * 5 + left * 6 + none + left * 3
    pubs = [(i, g) for i, g, hb in _run(Debouncer(), raws) if not hb]
    assert pubs == [(0, "none"), (13, "left")]


def test_paper_debouncer_publishes_the_mode_of_10_frames() -> None:
    up: list[Gesture] = ["up"]
    none: list[Gesture] = ["none"]
    left: list[Gesture] = ["left"]
    right: list[Gesture] = ["right"]
    raws = up * 6 + none * 4 + left * 5 + right * 5
    assert _run(PaperDebouncer(), raws) == [(9, "up", False), (19, "none", False)]


def _noisy_labels(step: float, sigma: float, cfg: TrackConfig) -> list[Gesture]:
    """Labels of a centre moving ``step`` px/frame to the right, with Gaussian jitter
    (the first second, while the jitter estimate settles, left out)."""
    rng = np.random.default_rng(3)
    pts = [(100 + step * i + rng.normal(0, sigma), 100 + rng.normal(0, sigma)) for i in range(150)]
    return _labels(pts, cfg=cfg)[30:]


def test_a_noisy_still_centre_is_none_because_its_jitter_raises_the_onset_speed() -> None:
    """A dim scene's speckled mask makes the centre jitter (here 2 px on a hand 20 px
    across, more than the plain onset speed of 1.4 px/frame); the measured jitter keeps
    it from making strokes, a real stroke in the same noise still is one."""
    assert set(_noisy_labels(0.0, 2.0, TrackConfig())) == {"none"}
    plain = TrackConfig(jitter_k=0.0)
    assert set(_noisy_labels(0.0, 2.0, plain)) != {"none"}  # what the jitter floor prevents
    stroke = _noisy_labels(8.0, 2.0, TrackConfig())
    assert stroke.count("right") > 0.8 * len(stroke)
    assert set(stroke) <= {"right", "none"}
