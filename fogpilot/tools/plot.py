"""Plot an MCAP flight log: attitude against setpoints, heading, altitude, gestures, link.

examples:
  fogpilot plot flight.mcap --out flight.png
  fogpilot plot flight.mcap --out cf2.png --uav cf2
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

from fogpilot.tools.flightlog import LoggedMessage, read_flight_log  # noqa: E402

GESTURE_COLOURS = {"up": "tab:green", "down": "tab:red", "left": "tab:blue", "right": "tab:orange"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", type=Path, help="MCAP flight log (fogpilot record / up --record)")
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    parser.add_argument("--uav", default=None, help="drone id (default: the first one logged)")


@dataclass
class Series:
    """Time series by name: seconds since the log start, and values."""

    t: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    v: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))

    def add(self, name: str, t_s: float, value: Any) -> None:
        if isinstance(value, int | float) and not isinstance(value, bool):
            self.t[name].append(t_s)
            self.v[name].append(float(value))


@dataclass
class FlightData:
    uav: str
    series: Series = field(default_factory=Series)
    gestures: list[tuple[float, str]] = field(default_factory=list)
    link_events: list[tuple[float, str]] = field(default_factory=list)


_FIELDS = {
    "telemetry": ("roll", "pitch", "yaw", "z", "thrust"),
    "setpoint": ("roll", "pitch", "yawrate", "thrust"),
    "state": ("z_target", "yaw_target"),
}


def collect(messages: list[LoggedMessage], uav: str | None) -> FlightData:
    """Group a drone's messages into plottable series."""
    uav_keys = [m.key.split("/")[-2] for m in messages if "/uav/" in m.key]
    if uav is None:
        if not uav_keys:
            raise ValueError("the log has no drone messages")
        uav = uav_keys[0]
    start = messages[0].log_time_ns if messages else 0
    data = FlightData(uav)
    last_link = ""
    for m in messages:
        parts = m.key.split("/")
        if len(parts) < 2 or parts[-2] != uav:
            continue
        topic, t_s = parts[-1], (m.log_time_ns - start) / 1e9
        for name in _FIELDS.get(topic, ()):
            data.series.add(f"{topic}.{name}", t_s, m.fields.get(name))
        if topic == "gesture" and not m.fields.get("heartbeat", False):
            data.gestures.append((t_s, str(m.fields.get("gesture"))))
        if topic == "link":
            label = f"{m.fields.get('state')}/{m.fields.get('failsafe')}"
            if label != last_link:
                data.link_events.append((t_s, label))
                last_link = label
    return data


def _line(ax: Any, s: Series, name: str, **style: Any) -> None:
    if s.t.get(name):
        ax.plot(s.t[name], s.v[name], **style)


def draw(data: FlightData, out: Path) -> None:
    s = data.series
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    ax = axes[0]
    _line(ax, s, "telemetry.roll", label="roll", color="tab:blue")
    _line(ax, s, "setpoint.roll", label="roll setpoint", color="tab:blue", ls="--", lw=0.8)
    _line(ax, s, "telemetry.pitch", label="pitch", color="tab:red")
    _line(ax, s, "setpoint.pitch", label="pitch setpoint", color="tab:red", ls="--", lw=0.8)
    ax.set_ylabel("attitude (deg)")
    ax = axes[1]
    _line(ax, s, "telemetry.yaw", label="yaw", color="tab:purple")
    _line(ax, s, "state.yaw_target", label="heading target", color="k", ls="--", lw=0.8)
    ax.set_ylabel("heading (deg)")
    ax = axes[2]
    _line(ax, s, "telemetry.z", label="altitude", color="tab:green")
    _line(ax, s, "state.z_target", label="altitude target", color="k", ls="--", lw=0.8)
    ax.set_ylabel("altitude (m)")
    twin = ax.twinx()
    _line(twin, s, "setpoint.thrust", label="thrust setpoint", color="tab:gray", lw=0.6)
    twin.set_ylabel("thrust (0..65535)")
    ax = axes[3]
    for t_s, gesture in data.gestures:
        ax.axvline(t_s, color=GESTURE_COLOURS.get(gesture, "lightgray"), lw=1.5)
        ax.text(t_s, 0.75, gesture, rotation=90, fontsize=7, va="top")
    for t_s, label in data.link_events:
        ax.axvline(t_s, color="k", ls=":", lw=1)
        ax.text(t_s, 0.25, label, rotation=90, fontsize=7, va="bottom")
    ax.set_yticks([])
    ax.set_ylabel("gestures / link")
    ax.set_xlabel("time (s)")
    for ax in axes[:3]:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(f"fogpilot flight of {data.uav}")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    if not args.log.is_file():
        sys.stderr.write(f"fogpilot plot: no such file {args.log}\n")
        return 2
    try:
        data = collect(list(read_flight_log(args.log)), args.uav)
    except ValueError as exc:
        sys.stderr.write(f"fogpilot plot: {exc}\n")
        return 2
    draw(data, args.out)
    sys.stdout.write(f"wrote {args.out}\n")
    return 0
