"""``bg_lifted``: glove-coloured pixels that match the background only through a
noise-lifted threshold do not teach it their colour (:mod:`fogpilot.services.gesture.lifted`)."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.background import Background
from fogpilot.services.gesture.detector import RobustConfig
from fogpilot.services.gesture.lifted import learnable

WALL = 110.0
BLUE = np.array([150.0, 95.0, 75.0])  # BGR: a dull blue within a lifted threshold of the wall


def test_only_glove_coloured_pixels_beyond_the_floor_are_dropped() -> None:
    learn = np.full((1, 3), 255, np.uint8)
    diff = np.array([[[5, 5, 5], [40, 5, 5], [40, 5, 5]]], np.uint8)
    colour = np.array([[255, 255, 0]], np.uint8)
    assert learnable(learn, diff, colour, 18.0).tolist() == [[255, 0, 255]]


def _wall_under_a_walker(lifted: bool) -> float:
    """A grey wall whose noise (sigma 14) lifts the threshold to ~60; a blue patch
    (a walker's shirt) stands on part of it for 60 frames. How far (grey levels, blue
    channel) the wall's background moved towards the blue."""
    rng = np.random.default_rng(3)
    bg = Background(RobustConfig(bg_lifted=lifted))
    colour = np.zeros((240, 320), np.uint8)
    for f in range(20):
        frame = np.clip(WALL + rng.normal(0, 14, (240, 320, 3)), 0, 255).astype(np.uint8)
        bg.foreground(frame, f, colour=colour)
    colour[100:160, 100:160] = 255
    for f in range(20, 80):
        frame = np.clip(WALL + rng.normal(0, 14, (240, 320, 3)), 0, 255)
        frame[100:160, 100:160] = BLUE + rng.normal(0, 14, (60, 60, 3))
        bg.foreground(np.clip(frame, 0, 255).astype(np.uint8), f, colour=colour)
    assert bg.bg is not None
    return float(bg.bg[110:150, 110:150, 0].mean() - WALL)


def test_a_walker_does_not_teach_the_wall_its_blue() -> None:
    assert _wall_under_a_walker(True) < 5.0


def test_without_the_rule_the_wall_drifts_towards_the_walker() -> None:
    """The reason for the rule: the wall's background moves most of the way to the blue."""
    assert _wall_under_a_walker(False) > 15.0
