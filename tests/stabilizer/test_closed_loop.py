"""The stabilizer logic flying the virtual Crazyflie in-process (simulated time)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fogpilot.cli import main
from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.evalsuite import (
    NO_CLIMB_S,
    climb_accel,
    draw,
    metrics,
    motor_fraction,
    step_min_s,
)
from fogpilot.services.stabilizer.simloop import Event, Scenario, simulate
from fogpilot.sim.params import GRAVITY_MS2, CrazyflieParams, Payload

SCRIPT = (
    Event(0.0, action="arm"),
    Event(0.1, action="takeoff", height=0.5),
    Event(4.0, gesture="up"),
    Event(7.0, gesture="left"),
    Event(10.5, action="land"),
)


def test_hover_altitude_and_heading_steps() -> None:
    run = simulate(Scenario(StabilizerConfig(), SCRIPT, 12.5, seed=2))
    m = metrics(run)
    assert m["lifted"] and not m["flipped"]
    assert m["alt_rms_m"] is not None and m["alt_rms_m"] < 0.08
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.0
    assert m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.0
    assert run.samples[-1].z < 0.1  # landed


@pytest.mark.slow
def test_off_centre_load_pivoting_on_the_floor_gets_rate_authority_before_lift_off() -> None:
    """8 g at 45 mm forward: the frame pivots on its feet during the thrust ramp; trim
    raises pitch ki before lift-off (the step acts on a wound integral, levelling), so
    the take-off tilt and the time the rate integral sits clamped drop. Without a
    payload nothing triggers: trim flies exactly like off."""
    heavy = Payload.from_grams_mm(8.0, 45.0, 0.0)
    result = {}
    for name, payload in (("heavy", heavy), ("bare", None)):
        for mode in ("off", "trim"):
            config = StabilizerConfig(correction=mode)
            run = simulate(Scenario(config, SCRIPT, 12.5, payload=payload, seed=3))
            result[name, mode] = (metrics(run), run.params, run)
    assert not any(m["flipped"] for m, _, _ in result.values())
    assert result["heavy", "off"][1] == []
    raises = [(t, v) for t, n, v in result["heavy", "trim"][1] if n == "pid_rate.pitch_ki"]
    liftoff = next(s.t for s in result["heavy", "trim"][2].samples if s.z > 0.1)
    assert raises and raises[0][0] < liftoff and raises[0][1] == 1200.0
    heavy_off, heavy_trim = result["heavy", "off"][0], result["heavy", "trim"][0]
    assert float(heavy_trim["saturation_s"] or 0.0) < float(heavy_off["saturation_s"] or 0.0)
    assert float(heavy_trim["takeoff_peak_tilt_deg"] or 0.0) < float(
        heavy_off["takeoff_peak_tilt_deg"] or 0.0
    )
    assert result["bare", "trim"][0] == result["bare", "off"][0]
    assert result["bare", "trim"][1] == []


def test_feasibility_by_statics() -> None:
    p = CrazyflieParams()
    hover = p.mass_kg * GRAVITY_MS2 / 4.0 / p.max_thrust_n
    assert motor_fraction(Payload()) == pytest.approx(hover, rel=1e-6)
    assert motor_fraction(Payload.from_grams_mm(20.0, 30.0, -30.0)) > 1.0
    assert draw(0, 1).feasible and not draw(10, 1).feasible  # 15 g @ 45 mm
    # Climb margin: the bare drone has ~6.5 m/s^2 to spare (the 60000 thrust cap binds
    # before the motors' full thrust), 10 g at 28 mm diagonal none.
    assert climb_accel(None) == pytest.approx(GRAVITY_MS2 * (60000 / 65535 / hover - 1.0))
    assert climb_accel(Payload.from_grams_mm(10.0, 28.3, -28.3)) < 0.0
    assert step_min_s(-1.0) == NO_CLIMB_S and 0.25 < step_min_s(6.5) < 0.35


@pytest.mark.slow
def test_eval_cli_writes_json_and_plots(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    assert (
        main(
            [
                "eval",
                "stabilization",
                "--runs",
                "3",
                "--seed",
                "5",
                "--out",
                str(out),
                "--jobs",
                "2",
            ]
        )
        == 0
    )
    report = json.loads((out / "results.json").read_text())
    assert report["runs"] == 3 and len(report["per_run"]) == 3
    assert set(report["modes"]) == {"off", "paper", "trim"}
    assert (out / "peak_tilt.png").stat().st_size > 1000
    assert (out / "traces_indoor_outdoor.png").stat().st_size > 1000
