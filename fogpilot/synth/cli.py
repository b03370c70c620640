"""Generate labelled gesture clips: 640x480 30 fps MPEG-4 videos + ``frame,label`` CSVs.

Each clip is one condition of the gesture issue (clean, still_distractors,
moving_distractors, flicker, clouds, sun, dim, white_balance, jpeg, small, fast, leave,
mixed, and the stretch case sky), cycled in that order; clip i of ``--seed S`` uses scene
seed S*1000+i, so a set is reproducible byte for byte on the same OpenCV build.
Backgrounds are photographs bundled with scikit-image (no download) or procedural scenes.

Labels: the direction the glove moves in image coordinates between the previous frame
and this one (left = toward x=0, up = toward y=0); a hold, tremble or the glove out of
view is ``none``; the slow start/end of a stroke (speed < 30 % of its peak) is ``none``.

Held-out policy: detector defaults were tuned on seeds below 100000; unseen-footage
figures (README) come from seeds >= 100000, each used for one report and then retired.

examples:
  fogpilot synth --out clips/ --seed 1000 --clips 14
  fogpilot synth --out clips/ --seed 7 --clips 4 --conditions dim,sun --seconds 20
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from fogpilot.synth.clips import ClipInfo, write_set
from fogpilot.synth.scene import CONDITIONS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    parser.add_argument(
        "--clips",
        type=int,
        default=len(CONDITIONS),
        help=f"number of clips (default {len(CONDITIONS)}: one per condition)",
    )
    parser.add_argument("--seconds", type=float, default=12.0, help="clip length, s (default 12)")
    parser.add_argument(
        "--conditions",
        default=",".join(CONDITIONS),
        help="comma-separated conditions to cycle through (default: all)",
    )
    parser.add_argument("--width", type=int, default=640, help="px (default 640)")
    parser.add_argument("--height", type=int, default=480, help="px (default 480)")
    parser.add_argument("--fps", type=float, default=30.0, help="frames/s (default 30)")


def run(args: argparse.Namespace) -> int:
    conditions = [c.strip() for c in str(args.conditions).split(",") if c.strip()]
    unknown = [c for c in conditions if c not in CONDITIONS]
    if unknown or not conditions:
        sys.stderr.write(f"unknown conditions {unknown}; choose from {', '.join(CONDITIONS)}\n")
        return 2
    bar = tqdm(total=args.clips, unit="clip", desc="synth")

    def on_clip(_info: ClipInfo) -> None:
        bar.update(1)

    try:
        infos = write_set(
            args.out,
            args.seed,
            args.clips,
            args.seconds,
            conditions,
            args.width,
            args.height,
            args.fps,
            progress=on_clip,
        )
    finally:
        bar.close()
    for info in infos:
        sys.stdout.write(
            f"{info.name}  {info.condition:<20} seed={info.seed:<8} "
            f"frames={info.frames} background={info.background}\n"
        )
    return 0
