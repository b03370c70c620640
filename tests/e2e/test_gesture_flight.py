"""Glove to rotor: strokes in a labelled clip turn and lift the virtual drone.

The clip comes from ``fogpilot synth`` (fixed seed, clean condition) and is played by the
camera service from file once the drone hovers. Its labels CSV says which frame is part
of which stroke; the camera stamps every frame at capture and paces them on absolute
deadlines, so frame ``k`` is captured ``k / fps`` s after frame 0 (whatever it sheds).
Every gesture command must name the stroke it came from, and the drone must move the
commanded way within 1.5 s of that stroke's first labelled frame.
"""

from __future__ import annotations

import csv
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import msgpack
import pytest
import zenoh

from fogpilot.core.processes import ProcessGroup
from fogpilot.schemas import GestureCommand
from fogtest.pipeline import (
    ALTITUDE_MOVED_M,
    AXIS,
    CAM,
    HEADING_MOVED_DEG,
    KEYS,
    Pipeline,
    response_time,
    running,
)

pytestmark = pytest.mark.slow

SEED = 3  # clean, 10 s: right, up, left, down, up, right (checked below from the CSV)
FPS = 30.0
TAKEOFF_M = 1.0  # room for altitude steps both ways (0.2..2.0 m envelope)
RESPONSE_S = 1.5  # issue 7: a gesture moves the drone within 1.5 s
CONFIRM_SLACK_FRAMES = 15  # a command may be confirmed up to 0.5 s after the fast part


@dataclass(frozen=True)
class Stroke:
    label: str
    first: int  # first labelled frame
    last: int


def strokes_of(labels: Path) -> list[Stroke]:
    with labels.open() as f:
        rows = [(int(r["frame"]), r["label"]) for r in csv.DictReader(f)]
    out: list[Stroke] = []
    for frame, label in rows:
        if label == "none":
            continue
        if out and out[-1].label == label and out[-1].last == frame - 1:
            out[-1] = Stroke(label, out[-1].first, frame)
        else:
            out.append(Stroke(label, frame, frame))
    return out


@pytest.fixture(scope="module")
def clip(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Stroke]]:
    out = tmp_path_factory.mktemp("clip")
    group = ProcessGroup(out / "logs")
    argv = ["synth", "--out", str(out), "--seed", str(SEED), "--clips", "1"]
    synth = group.start("synth", [*argv, "--conditions", "clean", "--seconds", "10"])
    code = synth.wait(60.0)
    group.stop_all()
    assert code == 0, synth.log_text()
    (video,) = out.glob("*.mp4")
    return video, strokes_of(video.with_suffix(".csv"))


class FrameClock:
    """Capture stamps of the camera's frames: maps a clip frame index to monotonic time."""

    def __init__(self, session: zenoh.Session) -> None:
        self.first: tuple[float, int, int] | None = None  # (receipt s, seq, stamp ns)
        self.ready = threading.Event()
        self._sub = session.declare_subscriber(KEYS.frame(CAM), self._on_frame)

    def _on_frame(self, sample: zenoh.Sample) -> None:
        if self.first is None:
            fields = msgpack.unpackb(sample.payload.to_bytes())
            self.first = (time.monotonic(), int(fields["seq"]), int(fields["stamp_ns"]))
            self.ready.set()

    def index(self, stamp_ns: int) -> int:
        """Clip frame index captured at ``stamp_ns``."""
        assert self.first is not None
        _, seq, stamp0 = self.first
        return seq - 1 + round((stamp_ns - stamp0) / 1e9 * FPS)

    def at(self, index: int) -> float:
        """Monotonic time at which clip frame ``index`` was captured."""
        assert self.first is not None
        receipt, seq, _ = self.first
        return receipt + (index - (seq - 1)) / FPS

    def close(self) -> None:
        self._sub.undeclare()


@pytest.fixture(scope="module")
def flight(
    tmp_path_factory: pytest.TempPathFactory, clip: tuple[Path, list[Stroke]]
) -> Iterator[tuple[Pipeline, FrameClock, float]]:
    video, _ = clip
    log_dir = tmp_path_factory.mktemp("gesture-flight")
    services = ("radio", "stabilizer", "gesture")  # the camera starts once airborne
    with running(log_dir, camera_source=f"file:{video}", services=services) as pipeline:
        pipeline.fly(TAKEOFF_M)
        assert pipeline.session is not None
        clock = FrameClock(pipeline.session)
        pipeline.start_service("camera")
        assert clock.ready.wait(10.0), "no frame from the camera\n" + pipeline.logs("camera")
        started = time.monotonic()
        # The clip plays once (10 s) and the camera exits 0 at its end.
        assert pipeline.group.processes["camera"].wait(30.0) == 0, pipeline.logs("camera")
        yield pipeline, clock, started
        clock.close()


def test_clip_has_strokes_on_both_axes(clip: tuple[Path, list[Stroke]]) -> None:
    _, strokes = clip
    assert {s.label for s in strokes} == {"up", "down", "left", "right"}, strokes


def test_every_command_names_its_stroke_and_moves_the_drone_within_1_5_s(
    flight: tuple[Pipeline, FrameClock, float], clip: tuple[Path, list[Stroke]]
) -> None:
    pipeline, clock, started = flight
    probe = pipeline.require_probe()
    _, strokes = clip
    commands = [
        (at, g) for at, g in probe.gesture.since(started) if not g.heartbeat and g.gesture != "none"
    ]
    report: list[str] = []
    matched: dict[Stroke, tuple[float, GestureCommand]] = {}
    for at, command in commands:
        index = clock.index(command.origin_stamp_ns)
        stroke = next(
            (s for s in strokes if s.first <= index <= s.last + CONFIRM_SLACK_FRAMES), None
        )
        assert stroke is not None, (
            f"{command.gesture} confirmed at clip frame {index} matches no stroke {strokes}"
        )
        assert command.gesture == stroke.label, (
            f"stroke {stroke} was commanded as {command.gesture}"
        )
        matched.setdefault(stroke, (at, command))
    for stroke, (at, _command) in matched.items():
        axis, _ = AXIS[stroke.label]
        threshold = HEADING_MOVED_DEG if axis == "yaw" else ALTITUDE_MOVED_M
        stroke_at = clock.at(stroke.first)
        took = response_time(probe, stroke.label, stroke_at, threshold, RESPONSE_S)
        from_command = response_time(probe, stroke.label, at, threshold, RESPONSE_S)
        report.append(
            f"{stroke.label:>5} stroke frame {stroke.first}: command after "
            f"{at - stroke_at:.3f} s, moved {threshold} after "
            f"{'-' if took is None else f'{took:.3f}'} s from the stroke, "
            f"{'-' if from_command is None else f'{from_command:.3f}'} s from the command"
        )
        assert took is not None, (
            f"{stroke} did not move the drone {threshold} ({axis}) the commanded way within "
            f"{RESPONSE_S} s of the stroke\n" + "\n".join(report) + "\n" + pipeline.logs()
        )
    print("\n".join(report))  # shown with -s and on failure
    axes = {AXIS[s.label][0] for s in matched}
    assert axes == {"yaw", "z"}, f"strokes commanded: {report}"
    # A clean clip: the live service must catch most strokes (each one it caught was right).
    assert len(matched) >= len(strokes) - 1, f"caught {len(matched)} of {len(strokes)}: {report}"
