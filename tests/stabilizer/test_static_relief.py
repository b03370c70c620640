"""Flown runs of the relief and air-damping directions from the static hover
(``TrimConfig.relief_static_band``, ``air_tilt_static``) against the busiest motor by
command. Units: s, m."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.evalsuite import draw, metrics, scenario
from fogpilot.services.stabilizer.simloop import simulate


def _fly(seed: int, index: int, static: bool) -> dict[str, float | bool | None]:
    d = draw(index, seed)
    sc = scenario(d, "trim")
    if not static:
        trim = dataclasses.replace(sc.config.trim, relief_static_band=0.0, air_tilt_static=False)
        sc = dataclasses.replace(sc, config=dataclasses.replace(sc.config, trim=trim))
    return metrics(simulate(sc), d.attach)


@pytest.mark.slow
def test_an_attach_on_the_axis_climbs_without_the_flipping_lean() -> None:
    """Seed 89 run 74: 10 g attached at (30, -1) mm, between the two front motors. By
    command the lean's roll flipped +-5 deg every 60 ms and the drone sagged to 0.38 m;
    measured 1.47 s -> 1.04 s for the step and 3.9 -> 2.0 m of drift."""
    by_command, static = _fly(89, 74, False), _fly(89, 74, True)
    before, after = by_command["alt_step_s"], static["alt_step_s"]
    assert isinstance(before, float) and isinstance(after, float)
    assert after < before - 0.3
    drift_before, drift_after = by_command["drift_m"], static["drift_m"]
    assert isinstance(drift_before, float) and isinstance(drift_after, float)
    assert drift_after < drift_before


@pytest.mark.slow
def test_seed_97_run_71_meets_its_step_with_the_static_directions() -> None:
    """Seed 97 run 71: 10 g at (8, -28) mm in 1.4 m/s wind, near the axis between two
    motors, still in its take-off at the up stroke. Measured 2.11 s by command, 1.93 s
    with the static directions (true-air bound 0.85 s)."""
    before, after = _fly(97, 71, False)["alt_step_s"], _fly(97, 71, True)["alt_step_s"]
    assert isinstance(before, float) and before >= 2.0
    assert isinstance(after, float) and after < 2.0
