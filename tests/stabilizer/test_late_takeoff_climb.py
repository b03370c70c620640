"""An up stroke during a late take-off makes its climb the step's (``late_takeoff_climb``).
Units: m, deg, s."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fogpilot.services.stabilizer.config import FlightConfig, StabilizerConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.evalsuite import draw, metrics, scenario
from fogpilot.services.stabilizer.flight import FlightLogic
from fogpilot.services.stabilizer.simloop import simulate
from tests.stabilizer.test_relief import CLIPPED, loaded_estimate


def _taking_off(config: FlightConfig) -> FlightLogic:
    logic = FlightLogic(config)
    logic.state, logic.z_goal, logic.z_target = "takeoff", 0.5, 0.1
    logic.yaw_goal = logic.yaw_target = 0.0
    return logic


def test_an_up_stroke_in_the_take_off_is_a_climb_to_its_goal() -> None:
    """In the take-off: no climb before the stroke; after it, a climb until within the
    approach lag of the raised goal. Off: not in the take-off (only once flying)."""
    logic = _taking_off(dataclasses.replace(FlightConfig(), late_takeoff_climb=True))
    low = dataclasses.replace(loaded_estimate(CLIPPED), z=0.1)
    assert not logic.climbing_to_goal(low)
    assert logic.gesture("up") and logic.z_goal == pytest.approx(0.7)
    assert logic.climbing_to_goal(low)
    assert not logic.climbing_to_goal(dataclasses.replace(low, z=0.67))
    off = _taking_off(FlightConfig())  # the default: off
    assert off.gesture("up")
    assert not off.climbing_to_goal(low)


def test_the_lean_comes_in_a_take_off_only_with_that_climb() -> None:
    """The correction leans a clipped drone in a take-off only when it is that climb."""

    def lean(climbing: bool) -> float:
        correction = TrimCorrection(StabilizerConfig())
        est = loaded_estimate(CLIPPED)
        out = correction.correct(
            Attitude(0.0, 0.0, 0.0), est, 0.0, True, taking_off=True, climbing=climbing
        )
        return math.hypot(out.roll - correction.trim[0], out.pitch - correction.trim[1])

    assert lean(climbing=False) == 0.0
    assert (
        2.0
        < lean(climbing=True)
        <= TrimCorrection(StabilizerConfig()).config.trim.relief_climb_max_deg + 1e-9
    )


@pytest.mark.slow
def test_seed_97_run_71_meets_its_step_with_the_late_take_off_lean() -> None:
    """10 g at 29 mm in 1.4 m/s wind, busiest motor at 98 %: pinned on the floor until
    3.9 s, still in its take-off at the up stroke (5 s). Measured: 2.11 s without the
    lean, 1.92 s with it (the true-air bound 0.83-0.85 s), both with the relief and air
    damping directions by command (session 12; the static ones meet it without the lean,
    see ``test_static_relief``)."""
    d = draw(71, 97)
    sc = scenario(d, "trim")
    by_command = dataclasses.replace(sc.config.trim, relief_static_band=0.0, air_tilt_static=False)
    sc = dataclasses.replace(sc, config=dataclasses.replace(sc.config, trim=by_command))
    flight = dataclasses.replace(sc.config.flight, late_takeoff_climb=True)
    without = simulate(sc)  # the lean off (its default)
    with_lean = simulate(
        dataclasses.replace(sc, config=dataclasses.replace(sc.config, flight=flight))
    )
    before, after = metrics(without)["alt_step_s"], metrics(with_lean)["alt_step_s"]
    assert before is not None and before >= 2.0
    assert after is not None and after < 2.0
