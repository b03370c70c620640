"""Judging rules of ``eval stabilization``: the physical bounds that decide where a step
target is judged (units: s, m/s^2, rad/s^2)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fogpilot.services.stabilizer.config import StabilizerConfig
from fogpilot.services.stabilizer.evalsuite import (
    END_S,
    NO_CLIMB_S,
    air_step_bounds,
    attitude_command_fraction,
    draw,
    hover_motors_n,
    metrics,
    script,
    yaw_accels,
    yaw_step_min_s,
)
from fogpilot.services.stabilizer.evaluate import Metrics, targets
from fogpilot.services.stabilizer.simloop import Scenario, simulate
from fogpilot.sim.params import GRAVITY_MS2, CrazyflieParams, Payload, mass_properties
from fogpilot.sim.wind import WindConfig


def test_hover_split_holds_weight_and_every_torque() -> None:
    p = CrazyflieParams()
    payload = Payload.from_grams_mm(10.0, 26.5, -8.7)
    f = hover_motors_n(payload)
    mp = mass_properties(p, payload)
    assert sum(f) == pytest.approx(mp.mass_kg * GRAVITY_MS2)
    assert f[0] == max(f) and f[0] / p.max_thrust_n == pytest.approx(0.978, abs=1e-3)


def test_yaw_bound_from_the_motor_margin() -> None:
    # Bare drone: ~0.2 s for 27 deg (motors at 55 %, plenty of differential thrust).
    assert 0.1 < yaw_step_min_s(None) < 0.3
    # The front-right motor is a counter-clockwise one (+ in the yaw column): the fuller it
    # is, the less a left turn can speed up; stopping uses the idle side and stays easy.
    ccw, cw = yaw_accels(Payload.from_grams_mm(10.0, 26.5, -8.7))
    assert 0.0 < ccw < 0.2 * cw
    by_hand = math.sqrt(2.0 * math.radians(27.0) * (ccw + cw) / (ccw * cw))
    assert yaw_step_min_s(Payload.from_grams_mm(10.0, 26.5, -8.7)) == pytest.approx(by_hand)
    assert yaw_step_min_s(Payload.from_grams_mm(20.0, 40.0, -40.0)) == NO_CLIMB_S  # too heavy


def test_arm_axis_load_is_beyond_the_firmware_attitude_output() -> None:
    # 9 g at 45 mm forward: the motors hold it (99 %), the rate loop cannot (int16).
    assert attitude_command_fraction(Payload.from_grams_mm(9.0, 45.0, 0.0)) > 1.0
    assert attitude_command_fraction(Payload.from_grams_mm(9.0, 31.8, -31.8)) < 1.0
    assert attitude_command_fraction(None) == 0.0
    axis = draw(10, 1)
    assert axis.feasible and not axis.firmware_holdable


def _metrics(
    lifted: bool, alt: float | None, yaw: float | None, bounds: tuple[float, float] = (1.0, 0.5)
) -> Metrics:
    """A run's metrics; ``bounds``: its altitude and heading bounds in the air it met."""
    return {"lifted": lifted, "flipped": False, "alt_step_s": alt, "yaw_step_s": yaw,
            "peak_tilt_deg": 1.0, "flight_peak_tilt_deg": 1.0, "takeoff_peak_tilt_deg": 1.0,
            "flying_at_up": lifted, "flying_at_left": lifted,
            "alt_step_air_min_s": bounds[0], "yaw_step_air_min_s": bounds[1]}  # fmt: skip


def test_a_holdable_run_trim_never_flew_fails_the_steps_and_bounds_excuse_only_beyond_2s() -> None:
    bare = draw(0, 1)  # bare drone, bounds well under 2 s
    slow = dataclasses.replace(draw(13, 1), yaw_step_min_s=2.5, alt_step_min_s=2.4)
    axis = draw(10, 1)  # feasible, beyond the firmware: never judged
    rows = [
        (bare, {"off": _metrics(True, 0.9, 0.9), "trim": _metrics(True, 0.9, 0.9)}),
        (dataclasses.replace(bare, index=1), {"off": _metrics(True, 0.9, 0.9),
                                              "trim": _metrics(False, None, None)}),
        (slow, {"off": _metrics(True, None, None, (2.4, 2.5)),
                "trim": _metrics(True, None, None, (2.4, 2.5))}),
        (axis, {"off": _metrics(False, None, None), "trim": _metrics(False, None, None)}),
    ]  # fmt: skip
    result = targets(rows)
    for key, step in (("yaw_step_within_10pct_under_2s", "yaw_step"),
                      ("alt_step_within_10pct_under_2s", "alt_step")):  # fmt: skip
        assert result[key] is False
        assert result[step]["judged_runs"] == 2 and result[step]["met_runs"] == 1
        assert [f["index"] for f in result[step]["failed"]] == [1]
        reasons = {r["index"]: r["reason"] for r in result[step]["not_judged"]}
        assert "int16" in reasons[axis.index] and ">= 2 s" in reasons[slow.index]
    assert result["trim_grounded_where_off_lifted"][0]["index"] == 1


def test_the_altitude_step_lists_the_air_it_was_climbed_in() -> None:
    """A still-air run climbs with no air speed and no vertical wind; a steady 1 m/s wind
    from the start shows (the drone lags it) and a failure carries both figures."""
    still = metrics(simulate(Scenario(StabilizerConfig(), script(), END_S, seed=2)))
    assert still["step_air_max_ms"] == pytest.approx(0.0, abs=0.05)
    assert still["step_wind_z_ms"] == 0.0
    windy = simulate(
        Scenario(StabilizerConfig(), script(), END_S, wind=WindConfig(mean_ms=1.0), seed=2)
    )
    m = {**metrics(windy), **air_step_bounds(windy.samples, None)}
    assert m["step_air_max_ms"] is not None and 0.0 < m["step_air_max_ms"] <= 1.5
    failed = dataclasses.replace(draw(0, 1), index=5)
    rows = [(failed, {"off": m, "trim": {**m, "alt_step_s": None}})]
    listed = targets(rows)["alt_step"]["failed"][0]
    assert listed["trim_step_air_max_ms"] == m["step_air_max_ms"]
    assert listed["trim_step_wind_z_ms"] == m["step_wind_z_ms"]
