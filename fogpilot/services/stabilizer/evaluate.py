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

The step targets (altitude +0.2 m, heading +30 deg, within 10 % in under 2 s) are judged
in every run whose payload the motors can hold and the stock firmware can hold level
(the rate loop's int16 output clamp: 9 g at 45 mm on an arm axis needs 1.02 x it), a run
where trim never flew counting as a miss, unless physics already rules the step out: a
step no controller can make in the air the run met is not a controller miss, exactly as
the flip rule only counts payloads the motors can hold. The verdict uses the true-air
bound: every 10 ms of the step, from the sim's ground truth (the evaluator's; the
stabilizer never reads it), the largest collective the motors give while holding the
roll, pitch and yaw torque of the rotor drag of the actual air through the rotors (gusts
on an off-centre load), less the vertical rotor drag of the climb against the vertical
wind (a downdraft takes lift), climbed at that and braked with the motors off; the heading
bound turns with the largest yaw torque the motors can add in that air with roll and pitch
torque held at any collective (a turn need not hold the altitude: near full motors a
little sag frees the busiest motor, and measured turns beat the weight-holding still-air
bound) and brakes with the window's strongest clockwise torque. Both are optimistic
(level, no motor lag or delay, the torques held with nothing to spare): a step they rule
out is out of any controller's reach, while a judged step may still be harder than its
bound. The still-air
bounds (best zero-torque acceleration in still air; heading: the largest yaw torque at a
still-air hover, the idle side stops it) are reported alongside, with the counts they
would judge ("judged (still-air bound)"). Every failure and every holdable run not judged
is listed with both bounds, and for the altitude step with the air trim climbed it in
(the largest horizontal air speed and the mean vertical wind over the step's 2 s).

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
    STEP_BUDGET_S,
    Draw,
    draw,
    fly,
    run_metrics,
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
    return d, {mode: run_metrics(d, fly(d, mode)) for mode in modes}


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


def _steps_judged(d: Draw, bound_s: float) -> bool:
    """A step is judged in every run whose payload the motors can hold (statics) and the
    stock firmware can hold level (its int16 rate output), unless the bound ``bound_s``
    already reaches the 2 s budget: then no controller could make it."""
    return d.feasible and d.firmware_holdable and bound_s < STEP_BUDGET_S


def _step_met(m: Metrics, key: str) -> bool:
    value = m[key]
    return bool(m["lifted"]) and value is not None and float(value) < STEP_BUDGET_S


def _not_judged_reason(d: Draw, air_s: float, still_s: float) -> str:
    if not d.feasible:
        return "motors cannot hold it"
    if not d.firmware_holdable:
        return f"needs {d.attitude_command_fraction:.3f} x the firmware's int16 rate output"
    return f"true-air bound {air_s:.2f} s >= {STEP_BUDGET_S:.0f} s (still air {still_s:.2f} s)"


# Per step (the metric): its still-air bound (a Draw field) and true-air bound (a metric).
_STEP_BOUNDS = {
    "alt_step_s": ("alt_step_min_s", "alt_step_air_min_s"),
    "yaw_step_s": ("yaw_step_min_s", "yaw_step_air_min_s"),
}


def _step_report(rows: list[tuple[Draw, dict[str, Metrics]]], key: str) -> dict[str, Any]:
    """The step target ``key`` (``alt_step_s`` | ``yaw_step_s``) judged on trim with its
    true-air bound (in the air trim's run met): judged runs, failures and the holdable
    runs not judged, each with both bounds and what every mode measured; and the counts
    the still-air bound would judge, for comparison."""
    still_name, air_name = _STEP_BOUNDS[key]

    def still(d: Draw) -> float:
        return float(getattr(d, still_name))

    def air(m: dict[str, Metrics]) -> float:
        return float(m["trim"][air_name] or 0.0)

    def entry(d: Draw, m: dict[str, Metrics]) -> dict[str, Any]:
        return {
            "index": d.index,
            "condition": d.condition,
            "climb_accel_ms2": round(d.climb_accel_ms2, 3),
            "bound_s": round(still(d), 2),  # still air
            "true_air_bound_s": round(air(m), 2),  # the air trim's run met
            "measured_s": {mode: m[mode][key] for mode in m},
            "trim_lifted": bool(m["trim"]["lifted"]),
            "trim_flying_at_step": m["trim"].get("flying_at_up" if key == "alt_step_s" else
                                                  "flying_at_left"),
            # the air trim climbed the altitude step in (truth)
            "trim_step_air_max_ms": m["trim"].get("step_air_max_ms"),
            "trim_step_wind_z_ms": m["trim"].get("step_wind_z_ms"),
        }  # fmt: skip

    judged = [(d, m) for d, m in rows if _steps_judged(d, air(m))]
    failed = [entry(d, m) for d, m in judged if not _step_met(m["trim"], key)]
    skipped = [
        {**entry(d, m), "reason": _not_judged_reason(d, air(m), still(d))}
        for d, m in rows
        if d.feasible and not _steps_judged(d, air(m))
    ]
    still_judged = [(d, m) for d, m in rows if _steps_judged(d, still(d))]
    still_failed = [d.index for d, m in still_judged if not _step_met(m["trim"], key)]
    return {
        "met": not failed if judged else None,
        "judged_by": "true-air bound",
        "judged_runs": len(judged),
        "met_runs": len(judged) - len(failed),
        "failed": failed,
        "not_judged": skipped,
        "still_air_judged_runs": len(still_judged),
        "still_air_met_runs": len(still_judged) - len(still_failed),
        "still_air_failed": still_failed,
    }


def targets(rows: list[tuple[Draw, dict[str, Metrics]]]) -> dict[str, Any]:
    """The issue's targets, checked on these runs (None: not measurable here)."""
    feasible = [m for d, m in rows if d.feasible]
    heavy = [m for d, m in rows if d.grams >= HEAVY_GRAMS]
    heavy_feasible = [(d, m) for d, m in rows if d.grams >= HEAVY_GRAMS and d.feasible]
    has_trim = bool(rows) and "trim" in rows[0][1]
    has_off = bool(rows) and "off" in rows[0][1]
    out: dict[str, Any] = {
        "trim_no_flip_when_feasible": all(not m["trim"]["flipped"] for m in feasible)
        if feasible and has_trim
        else None,
        "off_flips_at_heavy_end": any(m["off"]["flipped"] for m in heavy)
        if heavy and has_off
        else None,
        "off_flips_at_heavy_end_when_feasible": any(m["off"]["flipped"] for _, m in heavy_feasible)
        if heavy_feasible and has_off
        else None,
        "off_flip_rate_heavy_feasible": _mean([m["off"]["flipped"] for _, m in heavy_feasible])
        if heavy_feasible and has_off
        else None,
        "heavy_feasible_runs": len(heavy_feasible),
        "heavy_feasible_peak_tilt_reduction": None,
        "heavy_feasible_flight_peak_tilt_reduction": None,
        "heavy_feasible_takeoff_tilt_reduction": None,
        # Off lifted, trim did not (feasible or not): trim refuses what it cannot level.
        "trim_grounded_where_off_lifted": [
            {
                "index": d.index,
                "condition": d.condition,
                "feasible": d.feasible,
                "busiest_motor_fraction": round(d.busiest_motor_fraction, 3),
            }
            for d, m in rows
            if has_trim and has_off and m["off"]["lifted"] and not m["trim"]["lifted"]
        ],  # fmt: skip
    }
    if heavy_feasible and has_trim and has_off:
        out["heavy_feasible_peak_tilt_reduction"] = _paired_reduction(heavy_feasible, "trim")
        out["heavy_feasible_flight_peak_tilt_reduction"] = _paired_reduction(
            heavy_feasible, "trim", "flight_peak_tilt_deg"
        )
        out["heavy_feasible_takeoff_tilt_reduction"] = _paired_reduction(
            heavy_feasible, "trim", "takeoff_peak_tilt_deg"
        )
    if not has_trim:
        return out
    alt = _step_report(rows, "alt_step_s")
    yaw = _step_report(rows, "yaw_step_s")
    out["alt_step_within_10pct_under_2s"] = alt.pop("met")
    out["yaw_step_within_10pct_under_2s"] = yaw.pop("met")
    out["alt_step"], out["yaw_step"] = alt, yaw
    # The previous session's altitude rule (half the climb margin kept in reserve, bound
    # <= 1 s), kept for comparison only.
    reserve = [m["trim"] for d, m in rows if d.feasible and d.alt_step_reserve_s <= 1.0]
    out["alt_step_met_where_half_margin_bound_le_1s"] = (
        all(_step_met(m, "alt_step_s") for m in reserve) if reserve else None
    )
    return out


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
    steps = {name: targets_.pop(name, None) for name in ("alt_step", "yaw_step")}
    lines.append("targets: " + json.dumps(targets_))
    for name, title in (("alt_step", "altitude"), ("yaw_step", "heading")):
        step = steps[name]
        if not step:
            continue
        lines.append(
            f"{title} step (10 % in < 2 s, judged where holdable and the bound < 2 s): met in "
            f"{step['met_runs']}/{step['judged_runs']} judged (true-air bound), "
            f"{step['still_air_met_runs']}/{step['still_air_judged_runs']} judged "
            f"(still-air bound)"
        )
        for label, listed in (("failed", step["failed"]), ("not judged", step["not_judged"])):
            for run_ in listed:
                measured = " ".join(
                    f"{mode} {'-' if v is None else format(v, '.2f')}"
                    for mode, v in run_["measured_s"].items()
                )
                why = f" ({run_['reason']})" if "reason" in run_ else ""
                air, wind_z = run_.get("trim_step_air_max_ms"), run_.get("trim_step_wind_z_ms")
                if name == "alt_step" and air is not None and wind_z is not None:
                    why += f" [step air <= {air:.1f} m/s, wind z {wind_z:+.2f} m/s]"
                lines.append(
                    f"  {label:10} run {run_['index']:3} {run_['condition'][:30]:30} climb "
                    f"{run_['climb_accel_ms2']:5.2f} m/s^2 bound still {run_['bound_s']:5.2f} s "
                    f"air {run_['true_air_bound_s']:5.2f} s {measured}{why}"
                )
    return "\n".join(lines) + "\n"
