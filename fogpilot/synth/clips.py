"""Write labelled clips: ``clip_NNN.mp4`` (MPEG-4 Part 2, ``mp4v``) + ``clip_NNN.csv``.

The CSV is ``frame,label`` with one row per frame from 0 (see
:mod:`fogpilot.synth.script` for the labelling rule). A ``manifest.json`` lists each
clip's condition, seed and background so a score can be broken down per condition.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2

from fogpilot.synth.scene import CONDITIONS, Scene, SceneSpec


@dataclass(frozen=True)
class ClipInfo:
    """One written clip. ``frames`` counts frames; ``seconds`` is frames / fps."""

    name: str
    condition: str
    seed: int
    frames: int
    fps: float
    background: str


def clip_seed(base_seed: int, index: int) -> int:
    """Seed of clip ``index`` of a set generated with ``--seed base_seed``."""
    return base_seed * 1000 + index


def write_clip(spec: SceneSpec, n_frames: int, video: Path) -> ClipInfo:
    """Render ``n_frames`` of ``spec`` to ``video``, its labels to the ``.csv`` beside it."""
    scene = Scene(spec)
    fourcc = cv2.VideoWriter.fourcc(*"mp4v")
    writer = cv2.VideoWriter(str(video), fourcc, spec.fps, (spec.width, spec.height))
    if not writer.isOpened():
        raise RuntimeError(f"cannot open a mp4v VideoWriter for {video}")
    labels: list[str] = []
    try:
        for frame, label in scene:
            if len(labels) >= n_frames:
                break
            writer.write(frame)
            labels.append(label)
    finally:
        writer.release()
    with video.with_suffix(".csv").open("w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(["frame", "label"])
        out.writerows(enumerate(labels))
    return ClipInfo(
        video.stem, spec.condition, spec.seed, n_frames, spec.fps, scene.background_name
    )


def write_set(
    out_dir: Path,
    seed: int,
    n_clips: int,
    seconds: float,
    conditions: Sequence[str] = CONDITIONS,
    width: int = 640,
    height: int = 480,
    fps: float = 30.0,
    progress: Callable[[ClipInfo], None] | None = None,
) -> list[ClipInfo]:
    """Write ``n_clips`` clips cycling through ``conditions``; deterministic per ``seed``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    infos = []
    for i in range(n_clips):
        spec = SceneSpec(conditions[i % len(conditions)], clip_seed(seed, i), width, height, fps)
        info = write_clip(spec, int(round(seconds * fps)), out_dir / f"clip_{i:03d}.mp4")
        infos.append(info)
        if progress is not None:
            progress(info)
    manifest = {"seed": seed, "clips": [asdict(c) for c in infos]}
    (out_dir / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return infos
