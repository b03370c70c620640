"""The stabilizer logic flying the virtual Crazyflie in-process (simulated time)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fogpilot.cli import main
from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.evalsuite import (
    END_S,
    NO_CLIMB_S,
    climb_accel,
    draw,
    metrics,
    motor_fraction,
    script,
    step_min_s,
)
from fogpilot.services.stabilizer.simloop import Scenario, simulate
from fogpilot.sim.params import GRAVITY_MS2, CrazyflieParams, Payload

SCRIPT = script()  # arm, take off, up, left, land: the times metrics() measures from


def test_hover_altitude_and_heading_steps() -> None:
    run = simulate(Scenario(StabilizerConfig(), SCRIPT, END_S, seed=2))
    m = metrics(run)
    assert m["lifted"] and not m["flipped"]
    assert m["alt_rms_m"] is not None and m["alt_rms_m"] < 0.08
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.0
    assert m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.0
    assert run.samples[-1].z < 0.1  # landed


@pytest.mark.slow
def test_off_centre_load_is_levelled_on_the_floor_before_lift_off() -> None:
    """8 g at 45 mm forward (the motors hold it at 94 %): off lifts with the integrators at
    zero and tips ~25 deg; trim presets rate ki on the floor and paces the thrust by the
    pivot tilt, so the integrators hold the load when it lifts. A bare drone flies as
    before (ki preset too), and the stock gains come back after landing."""
    heavy = Payload.from_grams_mm(8.0, 45.0, 0.0)
    result = {}
    for name, payload in (("heavy", heavy), ("bare", None)):
        for mode in ("off", "trim"):
            config = StabilizerConfig(correction=mode)
            run = simulate(Scenario(config, SCRIPT, END_S + 2.0, payload=payload, seed=3))
            result[name, mode] = (metrics(run), run.params, run)
    assert not any(m["flipped"] for m, _, _ in result.values())
    assert all(m["lifted"] for m, _, _ in result.values())
    assert result["heavy", "off"][1] == [] and result["bare", "off"][1] == []
    for name in ("heavy", "bare"):
        params, run = result[name, "trim"][1], result[name, "trim"][2]
        pitch = [(t, v) for t, n, v in params if n == "pid_rate.pitch_ki"]
        liftoff = next(s.t for s in run.samples if s.z > 0.1)
        assert pitch[0][0] < liftoff and pitch[0][1] == 2000.0
        assert pitch[-1][1] == 500.0 and run.samples[-1].ki_pitch == 500.0  # landed: stock
    heavy_off, heavy_trim = result["heavy", "off"][0], result["heavy", "trim"][0]
    assert float(heavy_off["flight_peak_tilt_deg"] or 0.0) > 15.0
    assert float(heavy_trim["flight_peak_tilt_deg"] or 0.0) < 0.3 * float(
        heavy_off["flight_peak_tilt_deg"] or 0.0
    )
    assert float(heavy_trim["saturation_s"] or 0.0) < float(heavy_off["saturation_s"] or 0.0)
    bare_off, bare_trim = result["bare", "off"][0], result["bare", "trim"][0]
    assert (
        abs(
            float(bare_trim["flight_peak_tilt_deg"] or 0.0)
            - float(bare_off["flight_peak_tilt_deg"] or 0.0)
        )
        < 0.5
    )


@pytest.mark.slow
def test_stock_flips_a_holdable_load_on_an_axis_the_fog_aborts_the_take_off() -> None:
    """9 g at 45 mm forward: two motors at 99 % could hold it, the stock controller turns
    it over on take-off; trim's spool-up stops the motors, when it sees it tip off the
    floor or, held within the abort tilt, at the spool's timeout (8 s)."""
    payload = Payload.from_grams_mm(9.0, 45.0, 0.0)
    assert motor_fraction(payload) < 1.0
    runs = {
        mode: simulate(
            Scenario(StabilizerConfig(correction=mode), SCRIPT, 9.0, payload=payload, seed=5)
        )
        for mode in ("off", "trim")
    }
    assert metrics(runs["off"])["flipped"]
    trim = metrics(runs["trim"])
    assert not trim["flipped"] and max(s.tilt for s in runs["trim"].samples) < 20.0
    assert runs["trim"].samples[-1].flight == "armed" and runs["trim"].samples[-1].z < 0.02


def test_feasibility_by_statics() -> None:
    p = CrazyflieParams()
    hover = p.mass_kg * GRAVITY_MS2 / 4.0 / p.max_thrust_n
    assert motor_fraction(Payload()) == pytest.approx(hover, rel=1e-6)
    assert motor_fraction(Payload.from_grams_mm(20.0, 30.0, -30.0)) > 1.0
    assert draw(0, 1).feasible and not draw(11, 1).feasible  # 15 g @ 45 mm
    assert draw(10, 1).feasible and draw(10, 1).busiest_motor_fraction > 0.98  # 9 g axis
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
