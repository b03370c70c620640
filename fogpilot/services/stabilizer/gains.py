"""Rate-gain adaptation of mode ``trim``: ``pid_rate.<axis>_ki`` raised smoothly, early.

When: only when both onboard integrals run out (rate predicted past
``saturation_fraction`` of its range, attitude integral past ``att_fraction`` of its 60
deg/s): while the attitude integral has room the stock controller holds the load by
itself (measured: 5-10 g at 30-45 mm, 27 g drone) and raising ki only trades one
integral for the other through a tilt transient.

Why smoothly: the firmware stores the rate integral in deg and outputs ki x integral, so a
ki step at the clamp (33.3 deg) is an instant torque step (500 -> 700 adds 6,660 units),
which tilts the drone. The gain therefore slews at ``ki_ramp_per_s`` and is written in
small increments. Why early: the integral is predicted ``lookahead_s`` ahead from its slope,
so the raise starts while it is still climbing (take-off), not after it has clamped.
The target is the gain at which the torque the onboard integrators hold (rate integral
plus the attitude integral through the rate kp) would sit at ``ki_target_fraction`` of
the rate integral range. Stock gains come back on the ground.

Optionally (``ki_relax_per_s``, off by default since the drag-relief lean of
``relief`` commands the lean this bought, without its tilt transient) lowered in flight
only while the mixer clips the collective (``relax``, driven by the
correction; no raise meanwhile): the torque the raised gain holds is then paid for with
collective thrust on the busiest motor. Measured (8 g at 40 mm attached in hover, busiest
motor at 99 %): at ki 2000 the drone hangs level, 12,000 units taken off the collective,
and the +0.2 m step takes 3.3 s; with ki back at stock the integral clamps at 16,650, the
drone leans ~1 deg and drifts toward the load at ~1 m/s, the rotor drag of that drift
carries part of the load's torque, the busiest motor gets its margin back and the step
takes 1.7 s. The cost is a tilt transient (peak 6 -> 10 deg, stock's own attach peak) and
the drift. The slew (``ki_relax_per_s``) bounds the torque drop per second. By default
only in a flight where a load was caught arriving in the air (``relax_needs_catch``): a
heavy take-off clips too, and there the lean costs the tilt the fog is there to save.
After a relax the integral sits at its clamp, so a later in-flight raise is ramped, not
jumped (``boost``).

Refusals: the radio answers every write with a ParamResult. A refused write reverts the
belief to the last confirmed value, is retried ``param_retries`` times
``param_retry_s`` apart, and then the axis gives up adapting (``given_up``), so the rest
of the fog never computes with a gain the drone does not run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from fogpilot.services.stabilizer.config import (
    ATT_I_LIMIT,
    ATT_KI,
    RATE_I_LIMIT,
    RATE_KI_DEFAULT,
    RATE_KP,
    TrimConfig,
)

_SLOPE_LPF_S = 0.1  # low-pass of the integral's slope, s


@dataclass(frozen=True, slots=True)
class ParamRequest:
    """One firmware parameter write the fog asks for."""

    name: str  # group.name
    value: float
    reason: str = ""


@dataclass
class AxisGain:
    """Gain state of one axis. ki values in motor units per deg."""

    param: str  # pid_rate.roll_ki
    ki: float = RATE_KI_DEFAULT  # what the drone runs, as far as we know
    confirmed: float = RATE_KI_DEFAULT  # last value the radio confirmed (stock at boot)
    target: float = RATE_KI_DEFAULT
    sent: float = RATE_KI_DEFAULT  # last value written
    last_send_t: float = -math.inf
    last_outi: float | None = None
    last_t: float | None = None
    slope: float = 0.0  # units/s of the rate integral output
    refusals: int = 0
    given_up: bool = False
    history: list[float] = field(default_factory=list)


class GainAdapter:
    """Both roll and pitch; feed ``step`` every tick, collect ``take_requests``."""

    def __init__(self, config: TrimConfig) -> None:
        self.config = config
        self.axes = {"roll": AxisGain("pid_rate.roll_ki"), "pitch": AxisGain("pid_rate.pitch_ki")}
        self.requests: list[ParamRequest] = []
        self._t = 0.0
        # Set by the correction while the mixer clips the collective: no raise then (the
        # gain is slewing back toward stock, see ``relax``).
        self.lowering = False

    def _write(self, axis: AxisGain, value: float, reason: str, t: float) -> None:
        value = round(value, 1)
        axis.ki = axis.sent = value
        axis.last_send_t = t
        axis.history.append(value)
        self.requests.append(ParamRequest(axis.param, value, reason))

    def step(self, name: str, rate_outi: float, att_outi: float | None, t: float) -> None:
        """One airborne sample of the onboard integral outputs (units; deg/s) at ``t``."""
        cfg, axis = self.config, self.axes[name]
        self._t = t
        if axis.last_outi is not None and axis.last_t is not None and t > axis.last_t:
            raw = (rate_outi - axis.last_outi) / (t - axis.last_t)
            axis.slope += (raw - axis.slope) * min(1.0, (t - axis.last_t) / _SLOPE_LPF_S)
        axis.last_outi, axis.last_t = rate_outi, t
        if axis.given_up:
            return
        limit = axis.ki * RATE_I_LIMIT
        ahead = abs(rate_outi + axis.slope * cfg.lookahead_s)
        # Only once the attitude integral is running out too: while it has room the
        # onboard still holds the load, and more rate authority would only displace it
        # (its slow unwinding is a tilt of ~0.044 deg per ki/s of ramp).
        att_short = abs(att_outi or 0.0) >= cfg.att_fraction * ATT_KI * ATT_I_LIMIT
        if ahead > cfg.saturation_fraction * limit and att_short:
            held = abs(rate_outi + RATE_KP * (att_outi or 0.0))
            needed = max(held, ahead) / (cfg.ki_target_fraction * RATE_I_LIMIT)
            axis.target = min(cfg.ki_max, max(axis.target, needed))
        self._ramp(axis, t)

    def _ramp(self, axis: AxisGain, t: float) -> None:
        cfg = self.config
        dt = t - axis.last_send_t
        if self.lowering or axis.target <= axis.sent + 0.5 or dt < cfg.ki_send_every_s:
            return
        step = cfg.ki_ramp_per_s * min(dt, 2.0 * cfg.ki_send_every_s)
        self._write(axis, min(axis.target, axis.sent + step), "rate integral near its limit", t)

    def relax(self, name: str, t: float) -> None:
        """The collective is clipped: ki slews back toward stock (see TrimConfig)."""
        cfg, axis = self.config, self.axes[name]
        if axis.given_up or cfg.ki_relax_per_s <= 0.0 or axis.sent <= RATE_KI_DEFAULT + 0.5:
            return
        dt = t - axis.last_send_t
        if dt < cfg.ki_send_every_s:
            return
        step = cfg.ki_relax_per_s * min(dt, 2.0 * cfg.ki_send_every_s)
        value = max(RATE_KI_DEFAULT, axis.sent - step)
        axis.target = value
        self._write(axis, value, "collective clipped: rate gain back toward stock", t)

    def preload(self, name: str, ki: float, t: float) -> None:
        """Before lift-off (integrals at zero, so a step is harmless): set ki at once."""
        axis = self.axes[name]
        ki = min(self.config.ki_max, ki)
        if not axis.given_up and not self.lowering and ki > axis.sent + 0.5:
            axis.target = ki
            self._write(axis, ki, "learnt trim beyond the stock range", t)

    def boost(self, name: str, ki: float, rate_outi: float | None, t: float) -> None:
        """In flight (a load detected): ki up to ``ki`` at once while the torque step that
        is (the integral is stored in deg, so the output scales with ki) stays within
        ``ki_step_max_units``, else ramped at ``ki_ramp_per_s``. Why: after a relax the
        integral sits at its clamp, and a jump 500 -> 1200 there added ~19,000 units of
        pitch at once, tilting the drone 11 deg against the load (seed 1 run 8, braking
        the climb); a load just arriving finds the integral near zero and jumps."""
        axis = self.axes[name]
        ki = min(self.config.ki_max, ki)
        if axis.given_up or self.lowering or ki <= axis.sent + 0.5:
            return
        held = abs(rate_outi or 0.0)
        if held * (ki / max(axis.sent, 1.0) - 1.0) <= self.config.ki_step_max_units:
            self.preload(name, ki, t)
        else:
            axis.target = max(axis.target, ki)  # ``step`` ramps there

    def restore(self, t: float) -> None:
        """On the ground: stock gains back (also after a refusal: the drone may run it)."""
        for axis in self.axes.values():
            axis.target = RATE_KI_DEFAULT
            axis.last_outi = axis.last_t = None
            axis.slope, axis.refusals, axis.given_up = 0.0, 0, False
            if axis.sent != RATE_KI_DEFAULT or axis.confirmed != RATE_KI_DEFAULT:
                self._write(axis, RATE_KI_DEFAULT, "restore stock gain on the ground", t)

    def on_result(self, name: str, ok: bool, applied: float | None) -> None:
        """The radio's answer to a write of ``name``."""
        for axis in self.axes.values():
            if axis.param != name:
                continue
            if ok:
                axis.confirmed = axis.ki = applied if applied is not None else axis.sent
                axis.refusals = 0
                continue
            axis.refusals += 1
            axis.ki = axis.sent = axis.confirmed  # the drone still runs the old gain
            axis.last_send_t = self._t + self.config.param_retry_s - self.config.ki_send_every_s
            if axis.refusals > self.config.param_retries:
                axis.given_up = True
                axis.target = axis.confirmed

    def take_requests(self) -> list[ParamRequest]:
        requests, self.requests = self.requests, []
        return requests
