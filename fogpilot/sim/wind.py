"""Wind: a mean wind, Dryden turbulence (MIL-F-8785C, low altitude) and 1-cosine gusts.

All velocities are the air's velocity in the world frame (x, y horizontal, z up), m/s. A
wind "direction" is where the air blows *toward*, degrees counter-clockwise from world +x.
Time is an argument (seconds), never read from a clock.
"""

from __future__ import annotations

import functools
import math
import random
from dataclasses import dataclass, field

_FT = 0.3048


@dataclass(frozen=True, slots=True)
class Gust:
    """One 1-cosine gust: v(t) = A/2 (1 - cos(2 pi (t - start) / duration))."""

    start_s: float
    duration_s: float
    amplitude_ms: float
    direction_deg: float = 0.0

    def speed(self, t_s: float) -> float:
        """Gust speed (m/s) at time ``t_s``; zero outside the gust."""
        phase = (t_s - self.start_s) / self.duration_s
        if phase <= 0.0 or phase >= 1.0:
            return 0.0
        return 0.5 * self.amplitude_ms * (1.0 - math.cos(2.0 * math.pi * phase))


@dataclass(frozen=True, slots=True)
class WindConfig:
    """Mean wind, turbulence and gusts.

    ``sigma_ms`` is the horizontal turbulence intensity; None derives it from the mean as
    MIL-F-8785C does (sigma_w = 0.1 W20, the mean taken as W20). ``random_gusts`` draws
    gusts of 1-3 m/s over 0.3-1 s every ``gust_interval_s`` on average, in random
    horizontal directions; ``gusts`` lists fixed ones.
    """

    mean_ms: float = 0.0
    direction_deg: float = 0.0
    sigma_ms: float | None = None
    random_gusts: bool = False
    gust_interval_s: float = 4.0
    gusts: tuple[Gust, ...] = field(default_factory=tuple)
    altitude_m: float = 1.0
    airspeed_ms: float = 1.0  # hover airspeed used in the shaping filters


class _ShapingFilter:
    """Dryden shaping of white noise, normalised so the output has std ``sigma``.

    First order: 1 / (1 + tau s). Second order: (1 + sqrt(3) tau s) / (1 + tau s)^2, built
    as a low-pass cascade so each step costs a few multiplications.
    """

    def __init__(self, tau_s: float, sigma: float, dt: float, second_order: bool) -> None:
        self._a = math.exp(-dt / tau_s)
        self._second = second_order
        self._mix = math.sqrt(3.0)  # b / tau of the numerator
        self._y1 = self._y2 = 0.0
        self.value = 0.0
        self.sigma = sigma
        gain_sq = _impulse_energy(tau_s, dt, second_order) if sigma > 0.0 else 1.0
        self._in_gain = sigma / math.sqrt(gain_sq)

    def step(self, noise: float) -> float:
        a = self._a
        self._y1 = a * self._y1 + (1.0 - a) * noise
        if not self._second:
            self.value = self._y1
            return self.value
        self._y2 = a * self._y2 + (1.0 - a) * self._y1
        self.value = self._mix * self._y1 + (1.0 - self._mix) * self._y2
        return self.value

    def prime(self, rng: random.Random) -> None:
        """Start in the stationary distribution rather than at zero."""
        if self.sigma <= 0.0:
            return
        for _ in range(2000):
            self.step(self._in_gain * rng.gauss(0.0, 1.0))

    def draw(self, rng: random.Random) -> float:
        return self.step(self._in_gain * rng.gauss(0.0, 1.0))


@functools.lru_cache(maxsize=64)
def _impulse_energy(tau_s: float, dt: float, second_order: bool) -> float:
    """Sum of the squared impulse response: output variance per unit input variance."""
    probe = _ShapingFilter.__new__(_ShapingFilter)
    probe._a, probe._second, probe._mix = math.exp(-dt / tau_s), second_order, math.sqrt(3.0)
    probe._y1 = probe._y2 = probe.value = 0.0
    energy = probe.step(1.0) ** 2
    for _ in range(int(20.0 * tau_s / dt) + 10):
        energy += probe.step(0.0) ** 2
    return energy


def dryden_scales(
    altitude_m: float, mean_ms: float, sigma_ms: float | None
) -> tuple[float, float, float, float]:
    """(L_uv, L_w) in metres and (sigma_uv, sigma_w) in m/s, MIL-F-8785C low altitude."""
    h_ft = min(1000.0, max(10.0, altitude_m / _FT))
    k = 0.177 + 0.000823 * h_ft
    l_w, l_uv = h_ft * _FT, h_ft / k**1.2 * _FT
    if sigma_ms is None:
        sigma_w = 0.1 * mean_ms
        sigma_uv = sigma_w / k**0.4
    else:
        sigma_uv = sigma_ms
        sigma_w = sigma_ms * k**0.4
    return l_uv, l_w, sigma_uv, sigma_w


class WindModel:
    """Samples the wind at increasing times; the turbulence advances in ``dt`` steps."""

    def __init__(self, config: WindConfig, rng: random.Random, dt: float = 0.01) -> None:
        self.config = config
        self._rng = rng
        self._dt = dt
        l_uv, l_w, s_uv, s_w = dryden_scales(config.altitude_m, config.mean_ms, config.sigma_ms)
        speed = max(config.airspeed_ms, config.mean_ms, 0.1)
        self._u = _ShapingFilter(l_uv / speed, s_uv, dt, second_order=False)
        self._v = _ShapingFilter(l_uv / speed, s_uv, dt, second_order=True)
        self._w = _ShapingFilter(l_w / speed, s_w, dt, second_order=True)
        for f in (self._u, self._v, self._w):
            f.prime(rng)
        heading = math.radians(config.direction_deg)
        self._cos, self._sin = math.cos(heading), math.sin(heading)
        self._t = 0.0
        self._fixed = sorted(config.gusts, key=lambda g: g.start_s)
        self._random_gust: Gust | None = None
        if config.random_gusts:
            self._random_gust = self._draw_gust(0.0)
        self.last: tuple[float, float, float] = self._compose(0.0)

    def _draw_gust(self, after_s: float) -> Gust:
        rng = self._rng
        return Gust(
            start_s=after_s + rng.expovariate(1.0 / self.config.gust_interval_s),
            duration_s=rng.uniform(0.3, 1.0),
            amplitude_ms=rng.uniform(1.0, 3.0),
            direction_deg=rng.uniform(-180.0, 180.0),
        )

    def sample(self, t_s: float) -> tuple[float, float, float]:
        """Wind (m/s, world) at ``t_s``; times must not go backwards."""
        rng = self._rng
        while self._t + self._dt <= t_s:
            self._t += self._dt
            self._u.draw(rng)
            self._v.draw(rng)
            self._w.draw(rng)
        gust = self._random_gust
        if gust is not None and t_s >= gust.start_s + gust.duration_s:
            self._random_gust = self._draw_gust(t_s)
        self.last = self._compose(t_s)
        return self.last

    def _compose(self, t_s: float) -> tuple[float, float, float]:
        along = self.config.mean_ms + self._u.value
        across = self._v.value
        wx = along * self._cos - across * self._sin
        wy = along * self._sin + across * self._cos
        for gust in self._active_gusts(t_s):
            speed = gust.speed(t_s)
            heading = math.radians(gust.direction_deg)
            wx += speed * math.cos(heading)
            wy += speed * math.sin(heading)
        return wx, wy, self._w.value

    def _active_gusts(self, t_s: float) -> list[Gust]:
        active = [g for g in self._fixed if g.start_s < t_s < g.start_s + g.duration_s]
        if self._random_gust is not None:
            active.append(self._random_gust)
        return active
