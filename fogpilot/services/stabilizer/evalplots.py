"""Plots of ``eval stabilization`` (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fogpilot.services.stabilizer.config import CorrectionMode  # noqa: E402
from fogpilot.services.stabilizer.evalsuite import (  # noqa: E402
    ATTACH_AT_S,
    LAND_AT_S,
    LEFT_AT_S,
    TAKEOFF_AT_S,
    UP_AT_S,
    Draw,
    fly,
)

_TRACE_DRAW = dict(
    index=0,
    condition="trace",
    grams=5.0,
    x_mm=21.2,
    y_mm=-21.2,
    wind_dir_deg=90.0,
    feasible=True,
    busiest_motor_fraction=0.0,
    climb_accel_ms2=0.0,  # not used by a trace
    alt_step_min_s=0.0,
)


def plot_peak_tilt(summary: dict[str, Any], modes: tuple[str, ...], path: Path) -> None:
    """Mean peak tilt per condition, one bar per mode."""
    names = list(summary)
    fig, ax = plt.subplots(figsize=(11, 4.5))
    width = 0.8 / max(1, len(modes))
    for k, mode in enumerate(modes):
        values = [summary[n][mode]["flight_peak_tilt_deg"] or 0.0 for n in names]
        ax.bar([i + k * width for i in range(len(names))], values, width, label=mode)
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(names))])
    ax.set_xticklabels(names, rotation=25, ha="right", fontsize=8)
    ax.set_ylabel("mean peak tilt (deg)")
    ax.set_title(
        "Peak tilt from take-off to landing, floor phase included, per condition (paired runs)"
    )
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_traces(path: Path, seed: int) -> None:
    """Fig. 5/6 of the paper: roll, pitch, yaw of an unbalanced drone (8 g at 30 mm front
    right) flying the script -- take-off, ``up`` (dotted), ``left`` (dashed), up to the
    landing; indoor (still air) and outdoor (1.5 m/s wind, turbulence, gusts); onboard-only
    vs fog (trim). Once trimmed both hold the gesture alike; the difference is the take-off."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True, sharey=True)
    for row, (label, wind, sigma) in enumerate(
        (("indoor, still air", 0.0, 0.0), ("outdoor, 1.5 m/s wind", 1.5, 0.6))
    ):
        fields = dict(_TRACE_DRAW, grams=8.0)
        d = Draw(seed=seed, wind_ms=wind, sigma_ms=sigma, **fields)  # type: ignore[arg-type]
        modes: tuple[CorrectionMode, ...] = ("off", "trim")
        for col, mode in enumerate(modes):
            run = fly(d, mode)
            ax = axes[row][col]
            window = [s for s in run.samples if s.t <= LAND_AT_S]
            t = [s.t for s in window]
            ax.plot(t, [s.roll for s in window], label="roll")
            ax.plot(t, [s.pitch for s in window], label="pitch")
            ax.plot(t, [s.yaw_unwrapped for s in window], label="yaw")
            ax.axvline(UP_AT_S, color="k", lw=0.6, ls=":")
            ax.axvline(LEFT_AT_S, color="k", lw=0.6, ls="--")
            name = "onboard only" if mode == "off" else "fog (trim)"
            ax.set_title(f"{label}: {name}", fontsize=10)
            ax.set_ylabel("deg")
            ax.grid(alpha=0.3)
    axes[1][0].set_xlabel("s from arming (take-off at 0.1 s)")
    axes[1][1].set_xlabel("s from arming (take-off at 0.1 s)")
    axes[0][0].legend(loc="upper left", fontsize=8)
    fig.suptitle(
        "Unbalanced drone, 8 g at 30 mm front right: take-off, up, left gesture "
        "(cf. the paper's Fig. 5 and 6)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_heavy(path: Path, seed: int) -> None:
    """Where the heavy end's peak tilt happens: 8 g at 38 mm on the diagonal carried from
    the floor (top) and attached in hover (bottom), onboard-only vs fog (trim): tilt, height
    and the rate-integral output of the loaded axis, from the take-off command."""
    cases = (
        ("8 g @ 38 mm diagonal, take-off", False, TAKEOFF_AT_S - 0.1, TAKEOFF_AT_S + 4.5),
        ("8 g @ 40 mm attached in hover", True, ATTACH_AT_S - 0.5, ATTACH_AT_S + 2.5),
    )
    fig, axes = plt.subplots(2, 3, figsize=(14, 7))
    for row, (label, attach, t0, t1) in enumerate(cases):
        x, y = (26.9, -26.9) if not attach else (40.0, 0.0)
        fields = dict(_TRACE_DRAW, grams=8.0, x_mm=x, y_mm=y, attach=attach)
        d = Draw(seed=seed, wind_ms=0.0, sigma_ms=0.0, **fields)  # type: ignore[arg-type]
        compared: tuple[CorrectionMode, ...] = ("off", "trim")
        for mode in compared:
            run = fly(d, mode)
            window = [s for s in run.samples if t0 <= s.t <= t1]
            t = [s.t for s in window]
            name = "onboard only" if mode == "off" else "fog (trim)"
            axes[row][0].plot(t, [s.tilt for s in window], label=name)
            axes[row][1].plot(t, [s.z for s in window], label=name)
            integral = [max(abs(s.rate_roll_outi), abs(s.rate_pitch_outi)) for s in window]
            axes[row][2].plot(t, integral, label=name)
        axes[row][0].set_ylabel(f"{label}\ntilt (deg)")
        axes[row][1].set_ylabel("height of the centre of mass (m)")
        axes[row][2].set_ylabel("|rate integral output| (units)")
        axes[row][2].axhline(500.0 * 33.3, color="k", lw=0.6, ls="--")
        for ax in axes[row]:
            ax.grid(alpha=0.3)
            ax.set_xlabel("s")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(
        "Heavy end: the stock take-off lifts with the integrators at zero and tips; the fog "
        "presets ki and paces the thrust by the pivot tilt (dashed: stock integral range)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
