"""Take-off spool-up of mode ``trim``: a thrust ramp on the floor paced by the pivot tilt.

Why: an off-centre load tilts the drone only once the thrust carries most of its weight.
Below that the floor holds the frame level, the attitude error is zero and the onboard
integrators learn nothing; the stock take-off (thrust straight to above the weight) then
lifts the drone with integrators still near zero, and the whole load torque -- which
grows with the thrust -- tips it until they wind up (the heavy end's peak tilt, 8-10 deg
at 8-10 g, happens there, a few millimetres off the floor).

How: spool quickly to ``spool_fraction`` of the hover estimate (no foot lifts there), then
raise the thrust at ``spool_rate_per_s`` x (1 - tilt / ``spool_tilt_deg``). When the light
side starts to lift, the drone pivots on its heavy foot, the tilt is the onboard
controller's error, its integrators wind up against the load while the floor still holds
the frame, and the ramp waits for them: the thrust rises only as fast as they keep the
frame within ``spool_tilt_deg``. At lift-off (centre of mass ``spool_liftoff_m`` above its
resting height) the integrators already hold the trim for that thrust and the lift-off
thrust is a measurement of the weight. A load the motors cannot level never leaves the
floor: after ``spool_timeout_s`` the take-off is aborted; one that lifts but tips past
``spool_abort_tilt_deg`` before it is clear of the floor (it hops on its heavy foot, where
the stock controller turns it over) is aborted too.

Tilt is measured from the attitude at the start of the spool, clamped to
``spool_floor_tilt_deg`` (an uneven floor is not a load; a frame resting tipped is).
Time is an argument (s).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

from fogpilot.services.stabilizer.config import TrimConfig
from fogpilot.services.stabilizer.estimate import Estimate

_FIRST_DT_S = 0.02  # s, a setpoint period

SpoolState = Literal["idle", "spooling", "lifted", "clearing", "stalled"]


@dataclass(frozen=True, slots=True)
class SpoolOutput:
    """One tick of the spool-up: its state, the thrust to send instead of the flight
    logic's when ``override`` (units), and ``liftoff``, the thrust at which the drone
    left the floor (only on the tick it did). ``stalled``: abort the take-off."""

    thrust: float
    state: SpoolState
    liftoff: float | None = None
    override: bool = True


class SpoolUp:
    """Call ``start`` when the take-off begins and ``step`` every tick until it is done."""

    def __init__(self, config: TrimConfig, max_thrust: float) -> None:
        self.config = config
        self.max_thrust = max_thrust
        self.state: SpoolState = "idle"
        self.stall_detail = ""  # why the last stall was declared, with the measured figure
        self.thrust = 0.0
        self.base = 0.0  # units, the fast part of the spool ends here
        self.floor_z = 0.0  # m, centre of mass at rest
        self.roll0 = self.pitch0 = 0.0  # deg, attitude at rest
        self.t0 = 0.0
        self._lift_t = 0.0
        self._last_t: float | None = None
        self._history: deque[tuple[float, float]] = deque()  # (t s, thrust units)
        # The ramp reached ``max_thrust`` on the floor in this spool (see ``pinned``).
        self.capped = False

    @property
    def active(self) -> bool:
        return self.state == "spooling"

    @property
    def pinned(self) -> bool:
        """Spooling on the floor after the ramp has reached the thrust cap: the drone did
        not lift at the most thrust it may be sent, so nothing the thrust can do frees it
        any more; only the torques the onboard asks for (and the mixer pays for with
        collective) still change -- see ``TrimConfig.floor_att_cancel_pinned``."""
        return self.state == "spooling" and self.capped

    def start(self, est: Estimate, hover_estimate: float, t: float) -> None:
        self.state = "spooling"
        self.thrust = 0.0
        self.base = self.config.spool_fraction * hover_estimate
        self.floor_z = est.z if est.z is not None else 0.0
        # A floor can be uneven by a few degrees; beyond that the frame already rests on
        # a foot or on the load, and that tilt counts.
        floor = self.config.spool_floor_tilt_deg
        self.roll0 = max(-floor, min(floor, est.roll))
        self.pitch0 = max(-floor, min(floor, est.pitch))
        self.t0, self._last_t = t, None
        self._history.clear()
        self.capped = False

    def tilt(self, est: Estimate) -> float:
        """deg away from the resting attitude."""
        return math.hypot(est.roll - self.roll0, est.pitch - self.pitch0)

    def step(self, est: Estimate, t: float, fast_rate_per_s: float) -> SpoolOutput:
        """The thrust for this tick; ``fast_rate_per_s`` paces the part below ``base``."""
        cfg = self.config
        # The first step is one nominal tick: the take-off's first setpoint already spins up.
        dt = _FIRST_DT_S if self._last_t is None else max(0.0, min(0.1, t - self._last_t))
        self._last_t = t
        z = est.z if est.z is not None else self.floor_z
        rise, vz = z - self.floor_z, est.vz or 0.0
        if self.state in ("lifted", "clearing"):
            # Off the floor, the flight logic's thrust; until clear of it, a frame tipping
            # past ``spool_abort_tilt_deg`` is a load the motors cannot hold (it hops on
            # its heavy foot): motors off rather than a flip.
            self.state = "clearing"
            if rise < 0.25 * cfg.spool_liftoff_m and t - self._lift_t > cfg.spool_liftoff_lag_s:
                # Back on the floor (too heavy to climb yet): spool on from here, pinned
                # integrators and all, rather than push the flight logic's full climb.
                self.state = "spooling"
                return SpoolOutput(self.thrust, self.state)
            if self.tilt(est) > cfg.spool_abort_tilt_deg:
                self.state = "stalled"
                self.stall_detail = (
                    f"tipped {self.tilt(est):.1f} deg {100 * rise:.1f} cm off the floor"
                )
                return SpoolOutput(0.0, self.state)
            if rise > cfg.spool_clear_m or t - self._lift_t > cfg.spool_clear_s:
                self.state = "idle"
            return SpoolOutput(self.thrust, self.state, override=False)
        if self.state != "spooling":
            return SpoolOutput(self.thrust, self.state, override=False)
        if rise > cfg.spool_liftoff_m or (rise > 0.25 * cfg.spool_liftoff_m and vz > 0.03):
            # It has been rising for a while already: the weight is the thrust that
            # started it, ``spool_liftoff_lag_s`` ago (the ramp went on since).
            self.state, self._lift_t = "lifted", t
            since = t - cfg.spool_liftoff_lag_s
            weight = min((f for when, f in self._history if when >= since), default=self.thrust)
            return SpoolOutput(self.thrust, self.state, liftoff=weight)
        if t - self.t0 > cfg.spool_timeout_s:
            self.state = "stalled"
            self.stall_detail = (
                f"no lift-off in {cfg.spool_timeout_s:.0f} s, thrust {self.thrust:.0f},"
                f" tilt {self.tilt(est):.1f} deg"
            )
            return SpoolOutput(0.0, self.state)
        if self.thrust < self.base:
            self.thrust = min(self.base, self.thrust + fast_rate_per_s * dt)
        else:
            pace = 1.0 - self.tilt(est) / cfg.spool_tilt_deg
            rate = cfg.spool_rate_per_s * max(-1.0, min(1.0, pace))
            self.thrust = max(0.5 * self.base, min(self.max_thrust, self.thrust + rate * dt))
            self.capped = self.capped or self.thrust >= self.max_thrust
        history = self._history
        history.append((t, self.thrust))
        while history and history[0][0] < t - 2.0 * cfg.spool_liftoff_lag_s:
            history.popleft()
        return SpoolOutput(self.thrust, self.state)
