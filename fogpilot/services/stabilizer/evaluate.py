"""Paired Monte-Carlo of the fog stabilizer against onboard-only, faster than real time.

Every run draws a payload (front-right quadrant, 0-20 g at 20-45 mm) and a wind (mean
0-2 m/s, Dryden turbulence, random 1-cosine gusts) from its condition and flies the same
script -- arm, take off to 0.5 m, an ``up`` gesture, a ``left`` gesture, land -- once per
correction mode with the same seed. The drone is the virtual Crazyflie (6-DOF physics,
stock firmware PID, mixer, tumble rule); the fog is the live service's own logic, driven
by simulated time. Runs are spread over the CPU cores.

Each payload is also checked by statics: "feasible" means four motors can hold it in a
torque-free hover (roll, pitch and yaw) with the busiest one at <= 100 % of its maximum
thrust; the per-condition range of that fraction is the margin. Targets on
flips and tilt apply to feasible runs only. The thrust margin is also reported as the
best vertical acceleration with zero torque (``climb``, m/s^2) and its bang-bang bound on
the altitude step.

Tilt is measured four ways: ``fPeak`` from the take-off command to the landing command,
floor phase included (the heavy-end target is judged on it: a loaded drone tips while
it leaves the floor, and that is where it can turn turtle), ``peak`` in the air (from
10 cm to landing), ``toPk`` over the take-off (floor phase included, to 1.5 s after
lift-off), ``gnd`` on the floor alone. Two conditions attach the payload mid-flight (at
3 s, in hover): ``atPk`` peak tilt until the altitude step, ``atRec`` time until the
tilt stays under 2 deg for 0.5 s.

The altitude step target is judged where the climb margin leaves a reserve: the
bang-bang bound using half of it (the other half kept for attitude control) at most
1 s; every other feasible run is listed with its bound.

writes to DIR: results.json (every run, per-condition summary, target checks),
peak_tilt.png, traces_indoor_outdoor.png (the paper's Fig. 5/6: left gesture,
unbalanced drone, still air vs wind, onboard-only vs fog), heavy_end.png (tilt, height and
rate integral around a heavy take-off and a mid-flight attachment, onboard-only vs fog).

example:
  fogpilot eval stabilization --runs 100 --seed 1 --out eval/stab
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from tqdm import tqdm

from fogpilot.services.stabilizer.config import CORRECTION_MODES, CorrectionMode
from fogpilot.services.stabilizer.evalsuite import (
    CONDITIONS,
    HEAVY_GRAMS,
    Draw,
    draw,
    fly,
    metrics,
)

Metrics = dict[str, float | bool | None]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", type=int, default=100, help="paired runs (default: 100)")
    parser.add_argument("--seed", type=int, default=1, help="master seed (default: 1)")
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument(
        "--modes",
        nargs="+",
        choices=CORRECTION_MODES,
        default=list(CORRECTION_MODES),
        help="modes to compare (default: all)",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes (default: one per core)",
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")


def _one(job: tuple[int, int, tuple[CorrectionMode, ...]]) -> tuple[Draw, dict[str, Metrics]]:
    index, seed, modes = job
    d = draw(index, seed)
    return d, {mode: metrics(fly(d, mode), d.attach) for mode in modes}


def _mean(values: list[Any]) -> float | None:
    present = [float(v) for v in values if v is not None]
    return statistics.fmean(present) if present else None


def _p95(values: list[Any]) -> float | None:
    present = sorted(float(v) for v in values if v is not None)
    return present[min(len(present) - 1, int(0.95 * len(present)))] if present else None


def summarise(
    rows: list[tuple[Draw, dict[str, Metrics]]], modes: tuple[str, ...]
) -> dict[str, Any]:
    """Per condition and mode: rates, means and paired peak-tilt reduction vs ``off``."""
    out: dict[str, Any] = {}
    for cond in CONDITIONS:
        group = [(d, m) for d, m in rows if d.condition == cond.name]
        if not group:
            continue
        fractions = [d.busiest_motor_fraction for d, _ in group]
        entry: dict[str, Any] = {
            "runs": len(group),
            "feasible_runs": sum(d.feasible for d, _ in group),
            "busiest_motor_fraction_min": min(fractions),
            "busiest_motor_fraction_max": max(fractions),
            "climb_accel_min_ms2": min(d.climb_accel_ms2 for d, _ in group),
            "alt_step_min_s_max": max(d.alt_step_min_s for d, _ in group),
        }
        for mode in modes:
            ms = [m[mode] for _, m in group]
            stats: dict[str, Any] = {
                "lifted_rate": _mean([x["lifted"] for x in ms]),
                "flip_rate": _mean([x["flipped"] for x in ms]),
            }
            for key in (
                "peak_tilt_deg",
                "flight_peak_tilt_deg",
                "rms_tilt_deg",
                "recovery_s",
                "alt_rms_m",
                "alt_step_s",
                "yaw_step_s",
                "drift_m",
                "saturation_s",
                "takeoff_peak_tilt_deg",
                "ground_peak_tilt_deg",
                "attach_peak_tilt_deg",
                "attach_recovery_s",
            ):
                stats[key] = _mean([x[key] for x in ms])
            stats["peak_tilt_p95_deg"] = _p95([x["peak_tilt_deg"] for x in ms])
            stats["alt_step_reached_rate"] = _mean([x["alt_step_s"] is not None for x in ms])
            stats["yaw_step_reached_rate"] = _mean([x["yaw_step_s"] is not None for x in ms])
            if mode != "off" and "off" in modes:
                stats["peak_tilt_reduction_vs_off"] = _paired_reduction(group, mode)
                stats["flight_tilt_reduction_vs_off"] = _paired_reduction(
                    group, mode, "flight_peak_tilt_deg"
                )
                stats["takeoff_tilt_reduction_vs_off"] = _paired_reduction(
                    group, mode, "takeoff_peak_tilt_deg"
                )
                stats["attach_tilt_reduction_vs_off"] = _paired_reduction(
                    group, mode, "attach_peak_tilt_deg"
                )
            entry[mode] = stats
        out[cond.name] = entry
    return out


def _paired_reduction(
    group: list[tuple[Draw, dict[str, Metrics]]], mode: str, key: str = "peak_tilt_deg"
) -> float | None:
    """1 - mean(``key`` of mode) / mean(``key`` off), over runs that lifted in both."""
    pairs = [
        (m["off"][key], m[mode][key])
        for _, m in group
        if m["off"]["lifted"] and m[mode]["lifted"] and m["off"][key] is not None
    ]
    base = sum(float(p[0] or 0.0) for p in pairs)
    if not pairs or base <= 0:
        return None
    return 1.0 - sum(float(p[1] or 0.0) for p in pairs) / base


def targets(rows: list[tuple[Draw, dict[str, Metrics]]]) -> dict[str, Any]:
    """The issue's targets, checked on these runs (None: not measurable here)."""
    feasible = [m for d, m in rows if d.feasible]
    heavy = [m for d, m in rows if d.grams >= HEAVY_GRAMS]
    heavy_feasible = [(d, m) for d, m in rows if d.grams >= HEAVY_GRAMS and d.feasible]
    has_trim = bool(rows) and "trim" in rows[0][1]
    # The heading step needs differential thrust too: judged where the climb margin is at
    # least YAW_MIN_CLIMB_MS2 (below it the busiest motor has ~1 % of its thrust left).
    steps = (
        [m["trim"] for d, m in rows if d.feasible and m["trim"]["lifted"] and _yaw_roomy(d)]
        if has_trim
        else []
    )
    yaw_limited = [
        {
            "index": d.index,
            "condition": d.condition,
            "climb_accel_ms2": round(d.climb_accel_ms2, 3),
            "yaw_step_s": {mode: m[mode]["yaw_step_s"] for mode in m},
        }
        for d, m in rows
        if d.feasible and not _yaw_roomy(d)
    ]
    # The altitude step is judged where the motors leave room for it with a reserve: the
    # bang-bang bound (best climb with zero torque, then motors off) using half the climb
    # margin at most half the 2 s budget. The others are listed with their bounds.
    roomy = [m["trim"] for d, m in rows if d.feasible and d.alt_step_reserve_s <= 1.0 and has_trim]
    tight = [d for d, _ in rows if d.feasible and d.alt_step_reserve_s > 1.0]
    limited = [
        {
            "index": d.index,
            "condition": d.condition,
            "climb_accel_ms2": round(d.climb_accel_ms2, 3),
            "bound_s": round(d.alt_step_min_s, 2),
            "bound_half_margin_s": round(d.alt_step_reserve_s, 2),
            "alt_step_s": {mode: m[mode]["alt_step_s"] for mode in m},
        }
        for d, m in rows
        if d.feasible and d.alt_step_reserve_s > 1.0
    ]
    return {
        "trim_no_flip_when_feasible": all(not m["trim"]["flipped"] for m in feasible)
        if feasible and "trim" in feasible[0]
        else None,
        "off_flips_at_heavy_end": any(m["off"]["flipped"] for m in heavy) if heavy else None,
        "off_flips_at_heavy_end_when_feasible": any(m["off"]["flipped"] for _, m in heavy_feasible)
        if heavy_feasible
        else None,
        "off_flip_rate_heavy_feasible": _mean([m["off"]["flipped"] for _, m in heavy_feasible])
        if heavy_feasible
        else None,
        "heavy_feasible_runs": len(heavy_feasible),
        "heavy_feasible_peak_tilt_reduction": _paired_reduction(heavy_feasible, "trim")
        if heavy_feasible and "trim" in rows[0][1] and "off" in rows[0][1]
        else None,
        "heavy_feasible_flight_peak_tilt_reduction": _paired_reduction(
            heavy_feasible, "trim", "flight_peak_tilt_deg"
        )
        if heavy_feasible and has_trim and "off" in rows[0][1]
        else None,
        "heavy_feasible_takeoff_tilt_reduction": _paired_reduction(
            heavy_feasible, "trim", "takeoff_peak_tilt_deg"
        )
        if heavy_feasible and has_trim and "off" in rows[0][1]
        else None,
        "alt_step_within_10pct_under_2s_where_margin_allows": all(
            m["lifted"] and m["alt_step_s"] is not None and m["alt_step_s"] < 2.0 for m in roomy
        )
        if roomy
        else None,
        "alt_step_margin_allows_runs": len(roomy),
        "alt_step_margin_limited_runs": len(tight),
        "alt_step_margin_limited_climb_accel_ms2_max": max(
            (d.climb_accel_ms2 for d in tight), default=None
        ),
        "alt_step_margin_limited": limited,
        "yaw_step_within_10pct_under_2s": all(
            m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.0 for m in steps
        )
        if steps
        else None,
        "yaw_step_judged_runs": len(steps),
        "yaw_step_margin_limited": yaw_limited,
    }


YAW_MIN_CLIMB_MS2 = 0.1  # m/s^2 of climb margin below which the heading step is not judged


def _yaw_roomy(d: Draw) -> bool:
    return d.climb_accel_ms2 >= YAW_MIN_CLIMB_MS2


def run(args: argparse.Namespace) -> int:
    modes: tuple[CorrectionMode, ...] = tuple(args.modes)
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [(i, args.seed, modes) for i in range(args.runs)]
    started = time.perf_counter()
    rows: list[tuple[Draw, dict[str, Metrics]]] = []
    workers = max(1, min(args.jobs, args.runs))
    context = multiprocessing.get_context("spawn" if sys.platform == "darwin" else "fork")
    with context.Pool(workers) as pool:
        for row in tqdm(
            pool.imap_unordered(_one, jobs),
            total=len(jobs),
            unit="run",
            desc="paired runs",
            file=sys.stderr,
        ):
            rows.append(row)
    rows.sort(key=lambda row: row[0].index)
    wall = time.perf_counter() - started
    report = {
        "runs": args.runs,
        "seed": args.seed,
        "modes": list(modes),
        "wall_s": wall,
        "workers": workers,
        "summary": summarise(rows, modes),
        "targets": targets(rows),
        "per_run": [{"draw": asdict(d), "metrics": m} for d, m in rows],
    }
    (args.out / "results.json").write_text(json.dumps(report, indent=1))
    if not args.no_plots:
        from fogpilot.services.stabilizer.evalplots import plot_heavy, plot_peak_tilt, plot_traces

        plot_peak_tilt(report["summary"], modes, args.out / "peak_tilt.png")
        plot_traces(args.out / "traces_indoor_outdoor.png", args.seed)
        plot_heavy(args.out / "heavy_end.png", args.seed)
    sys.stdout.write(format_table(report))
    return 0


_COLUMNS = (  # header, summary key, format
    ("lift", "lifted_rate", "5.2f"),
    ("flip", "flip_rate", "5.2f"),
    ("fPeak", "flight_peak_tilt_deg", "5.1f"),
    ("peak", "peak_tilt_deg", "5.1f"),
    ("rms", "rms_tilt_deg", "5.2f"),
    ("toPk", "takeoff_peak_tilt_deg", "5.1f"),
    ("gnd", "ground_peak_tilt_deg", "5.1f"),
    ("atPk", "attach_peak_tilt_deg", "5.1f"),
    ("atRec", "attach_recovery_s", "5.2f"),
    ("altS", "alt_step_s", "5.2f"),
    ("yawS", "yaw_step_s", "5.2f"),
    ("drift", "drift_m", "5.2f"),
    ("sat", "saturation_s", "5.2f"),
    ("dFPk", "flight_tilt_reduction_vs_off", "6.1%"),
    ("dPeak", "peak_tilt_reduction_vs_off", "6.1%"),
    ("dToPk", "takeoff_tilt_reduction_vs_off", "6.1%"),
    ("dAtPk", "attach_tilt_reduction_vs_off", "6.1%"),
)


def format_table(report: dict[str, Any]) -> str:
    """A plain-text table of the summary, one line per condition and mode (motor: busiest
    motor fraction at hover; climb: smallest thrust margin as acceleration, m/s^2)."""
    header = " ".join(f"{h:>{len(format(0.5, fmt))}}" for h, _, fmt in _COLUMNS)
    lines = [
        f"{report['runs']} paired runs, seed {report['seed']}, "
        f"{report['wall_s']:.1f} s wall on {report['workers']} workers\n",
        f"{'condition':30} {'mode':5} {'motor':>9} {'climb':>5} {'feas':>5} {header}",
    ]
    for name, entry in report["summary"].items():
        for mode in report["modes"]:
            s = entry[mode]
            cells = " ".join(
                "-" * len(format(0.5, fmt)) if s.get(key) is None else format(s[key], fmt)
                for _, key, fmt in _COLUMNS
            )
            lines.append(
                f"{name[:30]:30} {mode:5} {entry['busiest_motor_fraction_min']:.2f}-"
                f"{entry['busiest_motor_fraction_max']:.2f} {entry['climb_accel_min_ms2']:5.2f} "
                f"{entry['feasible_runs']:>2}/{entry['runs']:<2} {cells}"
            )
    targets_ = dict(report["targets"])
    limited = targets_.pop("alt_step_margin_limited", [])
    yaw_limited = targets_.pop("yaw_step_margin_limited", [])
    lines.append("targets: " + json.dumps(targets_))
    if limited:
        lines.append("altitude step not judged (climb margin too small), bound s / measured s:")
        for run_ in limited:
            measured = " ".join(
                f"{mode} {'-' if v is None else format(v, '.2f')}"
                for mode, v in run_["alt_step_s"].items()
            )
            lines.append(
                f"  run {run_['index']:3} {run_['condition'][:30]:30} climb "
                f"{run_['climb_accel_ms2']:5.2f} m/s^2 bound {run_['bound_s']:5.2f} "
                f"(half margin {run_['bound_half_margin_s']:5.2f}) {measured}"
            )
    if yaw_limited:
        lines.append(f"heading step not judged (climb margin < {YAW_MIN_CLIMB_MS2} m/s^2):")
        for run_ in yaw_limited:
            measured = " ".join(
                f"{mode} {'-' if v is None else format(v, '.2f')}"
                for mode, v in run_["yaw_step_s"].items()
            )
            lines.append(
                f"  run {run_['index']:3} {run_['condition'][:30]:30} climb "
                f"{run_['climb_accel_ms2']:5.2f} m/s^2 {measured}"
            )
    return "\n".join(lines) + "\n"
