"""Score the gesture pipeline on every labelled clip of a directory.

Every ``NAME.mp4`` (or .avi/.mkv) with a ``NAME.csv`` of ``frame,label`` beside it is run
through the same pipeline as ``fogpilot gesture detect`` (same defaults, causal) and
scored. The table shows, per clip and pooled: raw accuracy (per frame), command accuracy
(fraction of emitted direction commands that are right; target 100 %), false commands,
stroke recall, median stroke-to-command latency (ms), and a pooled confusion matrix.

Definitions: a stroke is a maximal run of one non-none label; an emission is a frame
whose published command is a direction (changes and heartbeats); it is right when a
stroke of that direction is active or ended at most 0.5 s before; a stroke is recalled
when such an emission falls inside it or within 0.5 s after it, and its latency is the
time from the stroke's first labelled frame to that first emission. Clips whose
``manifest.json`` condition is a stretch case (``sky``) are pooled separately.

examples:
  fogpilot synth --out /tmp/held --seed 1000 --clips 14
  fogpilot eval gestures /tmp/held --out /tmp/held/robust.json
  fogpilot eval gestures /tmp/held --mode paper --out /tmp/held/paper.json
  fogpilot eval gestures /tmp/held --jobs 2        # one worker process per core

Clips are independent, so ``--jobs N`` scores them in N worker processes; the report is
identical to a one-process run (clips are pooled in name order either way).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from tqdm import tqdm

from fogpilot.schemas.messages import GESTURES
from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.detect import detect_video, iter_video
from fogpilot.services.gesture.pipeline import MODES, Mode
from fogpilot.services.gesture.scoring import Score, score_clip
from fogpilot.synth.scene import STRETCH

VIDEO_EXT = (".mp4", ".avi", ".mkv", ".mov")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", type=Path, help="directory of clips with frame,label CSVs")
    parser.add_argument("--mode", choices=MODES, default="robust", help="detector mode")
    parser.add_argument("--glove", type=Path, help="glove colour config from calibrate")
    parser.add_argument("--out", type=Path, help="write the full report as JSON here")
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help=f"worker processes, one clip each at a time (default 1; this machine has "
        f"{os.cpu_count()} cores)",
    )


def read_labels(path: Path) -> list[str]:
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [r["label"] for r in sorted(rows, key=lambda r: int(r["frame"]))]


def _conditions(folder: Path) -> dict[str, str]:
    manifest = folder / "manifest.json"
    if not manifest.exists():
        return {}
    data = json.loads(manifest.read_text())
    return {c["name"]: c["condition"] for c in data.get("clips", [])}


def clips_in(folder: Path) -> list[Path]:
    return sorted(
        p
        for p in folder.iterdir()
        if p.suffix.lower() in VIDEO_EXT and p.with_suffix(".csv").exists()
    )


def _score_video(video: Path, mode: Mode, glove: GloveConfig | None) -> Score:
    labels = read_labels(video.with_suffix(".csv"))
    fps = next(iter_video(video))[2]
    rows = detect_video(video, mode, glove)
    return score_clip(labels, [r.raw for r in rows], [r.command for r in rows], fps)


def _scores(
    videos: list[Path], mode: Mode, glove: GloveConfig | None, jobs: int
) -> Iterator[Score]:
    """Each clip's score, in the order of ``videos``, from ``jobs`` processes."""
    if jobs <= 1:
        for video in videos:
            yield _score_video(video, mode, glove)
        return
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        yield from pool.map(_score_video, videos, [mode] * len(videos), [glove] * len(videos))


def evaluate(
    folder: Path,
    mode: Mode = "robust",
    glove: GloveConfig | None = None,
    progress: bool = True,
    jobs: int = 1,
) -> dict[str, Any]:
    """Run and score every labelled clip in ``folder``; returns the JSON report."""
    conds = _conditions(folder)
    pooled, stretch = Score(), Score()
    clips: list[dict[str, Any]] = []
    videos = clips_in(folder)
    scores = _scores(videos, mode, glove, jobs)
    bar = tqdm(
        zip(videos, scores, strict=True),
        total=len(videos),
        desc=f"eval {mode}",
        unit="clip",
        disable=not progress,
    )
    for video, sc in bar:
        cond = conds.get(video.stem, "unknown")
        (stretch if cond in STRETCH else pooled).add(sc)
        summary = sc.summary()
        summary.pop("confusion")
        clips.append({"clip": video.stem, "condition": cond, **summary})
    return {
        "mode": mode,
        "dir": str(folder),
        "clips": clips,
        "pooled": pooled.summary(),
        "stretch": stretch.summary(),
    }


def _pct(v: float | None) -> str:
    return "   -  " if v is None else f"{100 * v:6.1f}"


def _line(name: str, cond: str, s: dict[str, Any]) -> str:
    lat = s["latency_median_ms"]
    return (
        f"{name:<12} {cond:<20} {_pct(s['raw_accuracy'])} {_pct(s['command_accuracy'])}"
        f" {s['false_commands']:5d} {_pct(s['stroke_recall'])} "
        f"{'   -' if lat is None else f'{lat:5.0f}'}"
    )


def format_report(rep: dict[str, Any]) -> str:
    head = (
        f"{'clip':<12} {'condition':<20} {'raw%':>6} {'cmd%':>6} {'false':>5} "
        f"{'recall%':>6} {'lat ms':>6}"
    )
    lines = [f"mode: {rep['mode']}", head, "-" * len(head)]
    lines += [_line(c["clip"], c["condition"], c) for c in rep["clips"]]
    lines += ["-" * len(head), _line("POOLED", "(all but stretch)", rep["pooled"])]
    if rep["stretch"]["frames"]:
        lines.append(_line("STRETCH", "(sky)", rep["stretch"]))
    conf = rep["pooled"]["confusion"]["rows_label_cols_raw"]
    lines += [
        "",
        "confusion (rows: label, cols: raw), pooled:",
        "        " + " ".join(f"{g:>7}" for g in GESTURES),
    ]
    lines += [f"{a:<7} " + " ".join(f"{conf[a][b]:7d}" for b in GESTURES) for a in GESTURES]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    if not args.dir.is_dir():
        sys.stderr.write(f"not a directory: {args.dir}\n")
        return 2
    if not clips_in(args.dir):
        sys.stderr.write(f"no clip with a labels CSV in {args.dir}\n")
        return 2
    if args.jobs < 1:
        sys.stderr.write(f"--jobs must be at least 1, got {args.jobs}\n")
        return 2
    glove = GloveConfig.load(args.glove) if args.glove else None
    rep = evaluate(args.dir, args.mode, glove, jobs=args.jobs)
    sys.stdout.write(format_report(rep))
    if args.out:
        args.out.write_text(json.dumps(rep, indent=1) + "\n")
    return 0
