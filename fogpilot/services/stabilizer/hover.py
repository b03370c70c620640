"""Hover-thrust observer: the drone's weight (in thrust units) from its vertical speed.

The altitude loop's integrator learns a new weight (a payload picked up in flight, a
battery sagging) only through a position error it has to integrate first, and it has to
be frozen while a step moves the target (tracking lag is not a wrong weight): after an
8 g attachment it took ~6 s and a 15 cm sag. The vertical speed tells faster: with the
thrust ``T`` that was sent (``delay_s`` ago, for the link and the motor lag), the model
climbs at ``g (T cos(tilt) / H - 1)``; the observer predicts the vertical speed with it and
moves ``H`` by the innovation (a two-state observer, speed and weight, bandwidth about
``bandwidth_rad_s``). It runs only in the air (on the floor the speed says nothing) and
at any target motion: the model already contains the thrust that moved it.

A load that arrives at once (attached in hover) is a step of weight, and near full motors
the first 0.1-0.2 s decide the sag: every 0.1 m/s of sinking taken on before the thrust
catches up costs ~0.5-1 s to stop at the ~0.1-0.2 m/s^2 the motors have left (measured:
8 g @ 40 mm attached, the observer at 3 rad/s: it sank at 0.29 m/s, from 0.5 to 0.20 m).
So while holding a height the observer also fits the slope of the measured speed against
the model's over a short window (``catch_window_s``): a residual acceleration beyond
``catch_ms2`` -- far above the speed's noise -- is taken as a new weight at once (the
estimate jumps most of the way to the weight that explains it), not integrated through
the slow innovation gain. Measured there: the sag ends at 0.33 m, the step 3.5 -> 2.0 s.

Time is an argument (s); thrusts in command units, speeds m/s.
"""

from __future__ import annotations

from collections import deque

GRAVITY_MS2 = 9.81


class HoverObserver:
    """Feed ``update`` once per tick with the speed measured and the thrust sent."""

    def __init__(
        self,
        bandwidth_rad_s: float = 3.0,
        delay_s: float = 0.04,
        catch_ms2: float = 0.0,
        catch_window_s: float = 0.06,
        catch_gain: float = 0.8,
    ) -> None:
        self.l1 = 2.0 * bandwidth_rad_s  # 1/s, speed innovation gain (damping ~1)
        self.l2 = bandwidth_rad_s**2  # 1/s^2, weight innovation gain
        self.delay_s = delay_s
        self.catch_ms2 = catch_ms2  # residual acceleration taken as a new weight (0: off)
        self.catch_window_s = catch_window_s
        self.vz_hat: float | None = None
        self.catches = 0  # weight steps taken at once (diagnostics)
        self._sent: deque[tuple[float, float]] = deque()  # (t s, thrust x cos tilt)
        # (t s, measured speed - the model's speed integrated since the window began,
        # the thrust acting then)
        self._residual: deque[tuple[float, float, float]] = deque()
        self._model_v = 0.0  # m/s, the model's acceleration integrated
        self._quiet_until = 0.0  # s, no catch before (the last one's thrust not acting yet)
        # Share of the weight step a catch takes, the rest left to the observer: a catch
        # is a dead-beat step through the thrust's delay, at full gain two in a row rang.
        self.catch_gain = catch_gain

    def reset(self) -> None:
        self.vz_hat = None
        self._sent.clear()
        self._residual.clear()
        self._quiet_until = 0.0

    def sent(self, t: float, thrust: float, tilt_cos: float) -> None:
        """The thrust (units) that went out at ``t`` and the attitude it acts through."""
        self._sent.append((t, thrust * tilt_cos))
        while len(self._sent) > 2 and self._sent[1][0] <= t - self.delay_s:
            self._sent.popleft()

    def update(self, t: float, vz: float, hover: float, dt: float, catching: bool = False) -> float:
        """The hover thrust (units) corrected by one step of the observer. ``catching``:
        the height is held (a weight step now is a load, not the thrust's own transient
        at a step's start or end), so a residual acceleration beyond ``catch_ms2`` is
        taken as the new weight at once."""
        if self.vz_hat is None or not self._sent or dt <= 0.0:
            self.vz_hat = vz
            self._residual.clear()
            return hover
        acting = self._sent[0][1]  # the oldest kept: sent about ``delay_s`` ago
        accel = GRAVITY_MS2 * (acting / max(hover, 1.0) - 1.0)
        self.vz_hat += accel * dt
        innovation = vz - self.vz_hat
        self.vz_hat += self.l1 * innovation * dt
        # Climbing faster than the model: the weight is less than it believes.
        corrected = hover * (1.0 - self.l2 * innovation * dt / GRAVITY_MS2)
        caught = self._catch(t, vz, accel, dt, acting, hover) if catching else None
        if not catching:
            self._residual.clear()
        if caught is None:
            return corrected
        self.catches += 1
        self.vz_hat = vz
        self._residual.clear()
        return caught

    def _catch(
        self, t: float, vz: float, accel: float, dt: float, acting: float, hover: float
    ) -> float | None:
        """The weight (units) that explains the speed's slope over the window (``accel``:
        the model's acceleration with ``hover`` and the ``acting`` thrust), when it is off
        the model's by more than ``catch_ms2``; None otherwise."""
        if self.catch_ms2 <= 0.0:
            return None
        points = self._residual
        if not points:
            self._model_v = 0.0
        else:
            self._model_v += accel * dt
        points.append((t, vz - self._model_v, acting))
        while points and points[0][0] < t - self.catch_window_s - 1e-9:
            points.popleft()
        if t < self._quiet_until or len(points) < 3:
            return None
        if points[-1][0] - points[0][0] < 0.5 * self.catch_window_s:
            return None
        slope = _slope(list(points))
        if abs(slope) < self.catch_ms2:
            return None
        # The window's fit is significant but may span the moment the weight changed, so
        # it underestimates the step: the newest points alone (all after it) tell its size.
        recent = [p for p in points if p[0] >= t - 0.5 * self.catch_window_s - 1e-9]
        if len(recent) >= 2:
            newest = _slope(recent)
            if newest * slope > 0.0 and abs(newest) > abs(slope):
                slope, points = newest, deque(recent)
        # Over the window the drone accelerated at g (acting / H' - 1), the model's
        # g (acting / H - 1) plus the slope: H' from the thrust that acted then.
        mean_acting = sum(p[2] for p in points) / len(points)
        specific = mean_acting / max(hover, 1.0) + slope / GRAVITY_MS2  # acting / H'
        if specific <= 0.05:
            return None
        # The new thrust acts only ``delay_s`` later: until then the speed still shows
        # the old weight's deficit, and a second look would count it twice.
        self._quiet_until = t + self.delay_s + 0.5 * self.catch_window_s
        return hover + self.catch_gain * (mean_acting / specific - hover)


def _slope(points: list[tuple[float, float, float]] | deque[tuple[float, float, float]]) -> float:
    """Least-squares slope of the residual speed over time (m/s^2)."""
    mean_t = sum(p[0] for p in points) / len(points)
    mean_r = sum(p[1] for p in points) / len(points)
    spread = sum((p[0] - mean_t) ** 2 for p in points)
    if spread <= 0.0:
        return 0.0
    return sum((p[0] - mean_t) * (p[1] - mean_r) for p in points) / spread
