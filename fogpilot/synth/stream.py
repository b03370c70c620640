"""Endless synthetic camera stream for the camera service's ``synthetic[:SEED]`` source.

``synthetic_stream(seed)`` renders a moving blue glove on a background (a photograph
bundled with scikit-image or a procedural scene) performing a looping gesture script:
strokes in all four directions with holds between. Each frame comes with its ground-truth
label (``none|up|down|left|right``, the glove's direction of motion in image coordinates;
see :mod:`fogpilot.synth.script` for the exact labelling rule).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from fogpilot.schemas.messages import Gesture
from fogpilot.synth.scene import Scene, SceneSpec

# The live stream cycles through benign conditions; a seed picks one deterministically.
_STREAM_CONDITIONS = ("clean", "still_distractors", "flicker", "white_balance", "clouds")


def synthetic_stream(
    seed: int = 0, width: int = 640, height: int = 480, fps: float = 30.0
) -> Iterator[tuple[np.ndarray, Gesture]]:
    """Yield ``(frame, label)`` forever: BGR uint8 frames of ``height x width x 3``.

    Deterministic per ``(seed, width, height, fps)``. ``fps`` sets the motion per frame
    (frames/s); the stream itself is not paced, the caller paces it.
    """
    if width < 32 or height < 32:
        raise ValueError("synthetic_stream needs at least 32x32 px")
    condition = _STREAM_CONDITIONS[seed % len(_STREAM_CONDITIONS)]
    yield from Scene(SceneSpec(condition, seed, width, height, fps))
