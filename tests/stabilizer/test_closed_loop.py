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


@pytest.mark.slow
def test_heavy_forward_payload_trim_adds_rate_authority() -> None:
    """8 g at 45 mm forward (busiest motor ~94 %): both onboard integrals run out, trim
    ramps pitch ki up (small steps) and the rate integral spends less time clamped; at
    5 g at 30 mm (onboard copes) trim changes nothing: same trace as off."""
    heavy = Payload.from_grams_mm(8.0, 45.0, 0.0)
    light = Payload.from_grams_mm(5.0, 30.0 * math.cos(-0.8), 30.0 * math.sin(-0.8))
    result = {}
    for name, payload in (("heavy", heavy), ("light", light)):
        for mode in ("off", "trim"):
            config = StabilizerConfig(correction=mode)
            run = simulate(Scenario(config, SCRIPT, 12.5, payload=payload, seed=3))
            result[name, mode] = (metrics(run), run.params)
    assert not any(m["flipped"] for m, _ in result.values())
    assert result["heavy", "off"][1] == []
    raises = [v for _, n, v in result["heavy", "trim"][1] if n == "pid_rate.pitch_ki"]
    assert raises and raises[0] <= 530.0 and max(raises) > 600.0
    assert result["heavy", "trim"][0]["saturation_s"] < result["heavy", "off"][0]["saturation_s"]
    assert result["light", "trim"] == result["light", "off"]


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
