"""The stabilizer logic flying the virtual Crazyflie in-process (simulated time)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from fogpilot.cli import main
from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.evalsuite import draw, metrics, motor_fraction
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


def test_heavy_onaxis_payload_trim_relieves_the_saturated_integrator() -> None:
    """5 g at 45 mm: the stock rate integral saturates; trim raises ki and it does not."""
    payload = Payload.from_grams_mm(5.0, 45.0 * math.cos(-0.3), 45.0 * math.sin(-0.3))
    result = {}
    for mode in ("off", "trim"):
        run = simulate(
            Scenario(StabilizerConfig(correction=mode), SCRIPT[:2], 6.0, payload=payload, seed=4)
        )
        result[mode] = (metrics(run), run.params)
    assert not result["off"][0]["flipped"] and not result["trim"][0]["flipped"]
    assert result["off"][1] == []
    assert any(name.startswith("pid_rate.") for _, name, _ in result["trim"][1])
    assert result["trim"][0]["saturation_s"] < result["off"][0]["saturation_s"]


def test_feasibility_by_statics() -> None:
    p = CrazyflieParams()
    hover = p.mass_kg * GRAVITY_MS2 / 4.0 / p.max_thrust_n
    assert motor_fraction(Payload()) == pytest.approx(hover, rel=1e-6)
    assert motor_fraction(Payload.from_grams_mm(20.0, 30.0, -30.0)) > 1.0
    assert draw(0, 1).feasible and not draw(8, 1).feasible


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
