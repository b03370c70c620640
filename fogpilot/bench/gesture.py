"""Detector frames/s at 640x480 on one thread, against the paper's bare OpenCV chain.

Renders ``--frames`` synthetic frames (scene seeds 1000+, several conditions;
speed only, so whether they were tuned on does not matter) into
memory first, then times on one thread (``cv2.setNumThreads(1)``) in the same run:

* ``paper_chain``: cvtColor(HSV), inRange, GaussianBlur, opening, Otsu, findContours;
* ``robust``: the default detector's ``process()`` (everything it does per frame);
* ``paper_mode``: the full paper detector incl. the oriented-gradient response.

Then a child process runs the service logic (JPEG decode + pipeline + message building,
with the zenoh and core modules imported) over the frames and reports its peak RSS.

examples:
  fogpilot bench gesture
  fogpilot bench gesture --frames 600 --out bench_gesture.json
"""

from __future__ import annotations

import argparse
import itertools
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import cv2

from fogpilot.services.gesture.detector import RobustDetector
from fogpilot.services.gesture.paper import PaperConfig, PaperDetector
from fogpilot.services.gesture.types import Image
from fogpilot.synth.scene import Scene, SceneSpec

_CONDITIONS = ("clean", "still_distractors", "moving_distractors", "dim", "small")
_KERNEL5 = cv2.getStructuringElement(cv2.MORPH_RECT, (5, 5))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--frames", type=int, default=500, help="frames to time (default 500)")
    parser.add_argument("--repeat", type=int, default=3, help="best of N passes (default 3)")
    parser.add_argument("--out", type=Path, help="also write the JSON here")
    parser.add_argument("--no-rss", action="store_true", help="skip the RSS child process")


def frames(n: int) -> list[Image]:
    per = max(1, n // len(_CONDITIONS))
    out: list[Image] = []
    for i, cond in enumerate(_CONDITIONS):
        out += [f for f, _ in itertools.islice(Scene(SceneSpec(cond, 1000 + i)), per)]
    return out[:n]


def paper_chain(frame: Image) -> int:
    cfg = PaperConfig()
    hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
    mask = cv2.inRange(hsv, cfg.lower, cfg.upper)
    blur = cv2.GaussianBlur(mask, (5, 5), 0)
    opened = cv2.morphologyEx(blur, cv2.MORPH_OPEN, _KERNEL5)
    _, binary = cv2.threshold(opened, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    contours, _ = cv2.findContours(binary, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    return len(contours)


def _time(fn: Any, imgs: list[Image], repeat: int) -> float:
    """Best frames/s over ``repeat`` passes."""
    best = 0.0
    for _ in range(repeat):
        start = time.perf_counter()
        for img in imgs:
            fn(img)
        best = max(best, len(imgs) / (time.perf_counter() - start))
    return best


_RSS_CHILD = """
import pickle, resource, sys, time
import zenoh, fogpilot.core.bus, fogpilot.core.runtime  # what the live service imports
from fogpilot.schemas import Frame
from fogpilot.services.gesture.service import GestureLogic
jpegs = pickle.load(open(sys.argv[1], "rb"))
logic = GestureLogic("cam0", "cf1", preview=True)
for i, data in enumerate(jpegs):
    t = time.time_ns()
    logic.handle(Frame(seq=i + 1, stamp_ns=t, cam="cam0", width=640, height=480,
                       encoding="jpeg", data=data), t)
# VmHWM, not ru_maxrss: Linux carries ru_maxrss over from the forking parent
hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM:")]
print(int(hwm[0].split()[1]) / 1024.0 if hwm else
      resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
"""


def rss_mb(imgs: list[Image]) -> float:
    """Peak RSS (MiB) of a fresh process running the service logic over ``imgs``.

    The frames are handed over as JPEG bytes so the child never imports the generator
    (scikit-image alone is ~100 MB and the live service does not load it).
    """
    import pickle
    import tempfile

    jpegs = [cv2.imencode(".jpg", img)[1].tobytes() for img in imgs]
    with tempfile.NamedTemporaryFile(suffix=".pkl") as fh:
        pickle.dump(jpegs, fh)
        fh.flush()
        out = subprocess.run(
            [sys.executable, "-c", _RSS_CHILD, fh.name],
            capture_output=True,
            text=True,
            check=True,
            timeout=300,
        )
    return float(out.stdout.strip().splitlines()[-1])


def run(args: argparse.Namespace) -> int:
    cv2.setNumThreads(1)
    imgs = frames(args.frames)
    robust = RobustDetector()
    paper = PaperDetector()
    chain_fps = _time(paper_chain, imgs, args.repeat)
    robust_fps = _time(robust.process, imgs, args.repeat)
    paper_fps = _time(paper.process, imgs, max(1, args.repeat - 1))
    result: dict[str, Any] = {
        "frames": len(imgs),
        "resolution": "640x480",
        "threads": 1,
        "paper_chain_fps": round(chain_fps, 1),
        "robust_fps": round(robust_fps, 1),
        "paper_mode_fps": round(paper_fps, 1),
        "robust_cost_vs_chain": round(chain_fps / robust_fps, 2),
        "targets": {"robust_fps_min": 400, "cost_vs_chain_max": 2.0, "rss_mb_max": 150},
    }
    if not args.no_rss:
        result["service_peak_rss_mb"] = round(rss_mb(imgs[:300]), 1)
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0
