"""Failsafes of the supervisor: flying blind (stale telemetry) and lost gesture input.

Blind (telemetry older than ``telemetry_stale_s``): level and descend open-loop. A fixed
thrust deficit would accelerate the whole way down (0.67 m/s^2 for 2,500 units on the
stock 27 g drone: ~1 m/s into the floor from 0.5 m), so the deficit lasts only until the
sink rate ``failsafe_descent_ms`` is reached and 30 % of it stays (so the drone keeps
sinking against drag and ground effect, and with a slightly high hover estimate). The
motors stop once the drone should have been on the floor for a while (its last height /
the sink rate + 1.5 s), never later than ``failsafe_cut_s``. Telemetry that returns within
``telemetry_resume_s`` while the drone is still in the air resumes the flight it
interrupted: a radio fade must not end a flight.

Gesture input lost (stream stale or the gesture service's liveliness gone) after it had
been present in this flight: hold at once, land after ``gesture_land_after_s``. Without
any gesture input since take-off the drone is flown from ``control`` alone and just holds.
"""

from __future__ import annotations

from dataclasses import dataclass

from fogpilot.services.stabilizer.config import EnvelopeConfig
from fogpilot.services.stabilizer.flight import AIRBORNE, FlightState

GRAVITY_MS2 = 9.81
_KEEP_DEFICIT = 0.3  # of the deficit, after the sink rate is reached
_FLOOR_MARGIN_S = 1.5  # on the floor this long (by dead reckoning) before the cut
RESUME_MIN_Z_M = 0.1  # m: above this the drone counts as still airborne


@dataclass
class BlindDescent:
    """One blind episode: started at ``t0`` (s) from ``z0`` (m, None without a flow deck),
    with the hover-thrust estimate ``hover`` (units), interrupting ``resume_state`` and its
    altitude goal."""

    config: EnvelopeConfig
    t0: float
    z0: float | None
    hover: float
    resume_state: FlightState
    resume_z_goal: float | None  # m, the altitude goal to return to

    @property
    def deficit_s(self) -> float:
        """s of full deficit to reach the sink rate (thrust ~ mass, so a = g dT / T)."""
        cfg = self.config
        accel = GRAVITY_MS2 * cfg.failsafe_descent_thrust / max(self.hover, 1.0)
        return cfg.failsafe_descent_ms / accel

    def thrust(self, t: float) -> float:
        """The open-loop thrust at ``t`` (units)."""
        deficit = self.config.failsafe_descent_thrust
        if t - self.t0 > self.deficit_s:
            deficit *= _KEEP_DEFICIT
        return self.hover - deficit

    def cut_due(self, t: float) -> bool:
        """True once the motors should stop (on the floor by dead reckoning)."""
        cfg = self.config
        limit = cfg.failsafe_cut_s
        if self.z0 is not None:
            down = self.z0 / cfg.failsafe_descent_ms + self.deficit_s / 2 + _FLOOR_MARGIN_S
            limit = min(limit, down)
        return t - self.t0 > limit

    def may_resume(self, t: float, z: float | None) -> bool:
        """Telemetry is back at ``t``: resume when soon enough and still in the air."""
        soon = t - self.t0 <= self.config.telemetry_resume_s
        return soon and z is not None and z > RESUME_MIN_Z_M


@dataclass
class GestureWatch:
    """Tracks lost gesture input within one flight (times in s)."""

    seen: bool = False  # fresh gesture input at some point since take-off
    lost_since: float | None = None

    def update(self, state: FlightState, stale: bool, t: float) -> None:
        if state not in AIRBORNE:  # on the floor: the next flight starts afresh
            self.seen, self.lost_since = False, None
        elif state == "landing":
            # A landing can still turn back into the flight (a radio fade's blind descent
            # resumes): keep what we know, or a fade while holding would forget that the
            # gestures were lost and the resumed flight would hold for ever.
            return
        elif not stale:
            self.seen, self.lost_since = True, None
        elif self.seen and self.lost_since is None:
            self.lost_since = t

    def land_due(self, config: EnvelopeConfig, state: FlightState, t: float) -> bool:
        """Time to land: input lost long enough while taking off or flying."""
        lost = self.lost_since is not None and t - self.lost_since > config.gesture_land_after_s
        return lost and state in ("takeoff", "flying")
