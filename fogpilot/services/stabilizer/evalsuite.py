"""Monte-Carlo conditions, gesture script and per-run metrics for ``eval stabilization``.

A run draws its payload (front-right quadrant), wind and seed from its condition and is
flown once per correction mode with the *same* seed (paired comparison). Physical
feasibility of a payload is decided by statics, not by any controller: can four motors
of at most ``max_thrust_n`` each hold the weight with zero roll, pitch and yaw torque
about the shifted centre of mass (a small linear programme)?
"""

from __future__ import annotations

import dataclasses
import math
import random
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from fogpilot.services.stabilizer.config import (
    RATE_I_LIMIT,
    THRUST_CAP,
    CorrectionMode,
    StabilizerConfig,
)
from fogpilot.services.stabilizer.evalreach import Rotors, air_of, climb_s, thrust_mix, turn_s
from fogpilot.services.stabilizer.simloop import Event, Run, Sample, Scenario, simulate
from fogpilot.sim.params import GRAVITY_MS2, CrazyflieParams, Payload, mass_properties
from fogpilot.sim.wind import WindConfig

HOVER_M = 0.5
TAKEOFF_AT_S = 0.1
UP_AT_S, LEFT_AT_S, LAND_AT_S, END_S = 5.0, 7.5, 10.5, 12.5
ALT_STEP_M, YAW_STEP_DEG = 0.2, 30.0
FEASIBLE_FRACTION = 1.0  # static hover with the busiest motor at most at full thrust
HEAVY_GRAMS = 8.0  # "the heavy end": onboard rate integral clamps (27 g drone)
ATTACH_AT_S = 3.0  # mid-flight attachment, in hover before the altitude step
CLIMB_DECEL_MS2 = GRAVITY_MS2  # best possible braking of a climb: motors off
NO_CLIMB_S = 99.0  # step-time bound standing for "no thrust margin at all" (JSON has no inf)
STEP_BUDGET_S = 2.0  # the "steps reached within 10 % in under 2 s"
RATE_OUTPUT_MAX = 32767.0  # the firmware's rate PID outputs saturate here (int16)


@dataclass(frozen=True)
class Condition:
    """A band of payloads and winds; each run draws one point in it."""

    name: str
    grams: float
    mm: tuple[float, float]  # distance from the centre, min..max
    wind_ms: tuple[float, float] = (0.0, 0.0)  # mean wind, min..max
    attach: bool = False  # the payload is attached mid-flight (at ATTACH_AT_S), not carried
    axis: bool = False  # on the front or the right arm axis (else anywhere in the quadrant)


CONDITIONS: tuple[Condition, ...] = (
    Condition("no payload, still air", 0.0, (0.0, 0.0)),
    Condition("no payload, wind 0.5-2 m/s", 0.0, (0.0, 0.0), (0.5, 2.0)),
    Condition("5 g @ 20-30 mm, still air", 5.0, (20.0, 30.0)),
    Condition("5 g @ 30 mm, wind 0.5-2 m/s", 5.0, (30.0, 30.0), (0.5, 2.0)),
    Condition("5 g @ 40-45 mm, still air", 5.0, (40.0, 45.0)),
    Condition("8 g @ 30-45 mm, still air", 8.0, (30.0, 45.0)),
    Condition("10 g @ 20-30 mm, wind 0-2 m/s", 10.0, (20.0, 30.0), (0.0, 2.0)),
    Condition("10 g @ 40 mm, wind 0-2 m/s", 10.0, (40.0, 40.0), (0.0, 2.0)),
    Condition("8 g @ 40 mm attached in hover", 8.0, (40.0, 40.0), attach=True),
    Condition("10 g @ 30 mm attached in hover", 10.0, (30.0, 30.0), attach=True),
    # Two motors carry it at 99 %: holdable by the motors, and the stock controller turns
    # it over on take-off (the pitch/roll command it needs is at the firmware's int16 clamp).
    Condition("9 g @ 45 mm on an arm axis, still air", 9.0, (45.0, 45.0), axis=True),
    Condition("15 g @ 45 mm, still air", 15.0, (45.0, 45.0)),
    Condition("20 g @ 20-45 mm, still air", 20.0, (20.0, 45.0)),
)


@dataclass(frozen=True)
class Draw:
    """The random point of one run."""

    index: int
    condition: str
    seed: int
    grams: float
    x_mm: float
    y_mm: float
    wind_ms: float
    wind_dir_deg: float
    sigma_ms: float
    feasible: bool
    busiest_motor_fraction: float  # of max thrust, at hover with zero torque
    climb_accel_ms2: float  # best vertical acceleration with zero torque (motor margin)
    alt_step_min_s: float  # bang-bang lower bound to climb 90 % of the step, s
    attach: bool = False
    # the same bound using only half the climb margin (the previous session's rule,
    # reported for comparison only)
    alt_step_reserve_s: float = 0.0
    # bang-bang lower bound (s) of the heading step at hover: full yaw torque the motors
    # can add with zero roll/pitch torque, counter-clockwise then clockwise to stop
    yaw_step_min_s: float = 0.0
    # roll/pitch rate-loop output a level hover needs / the firmware's int16 clamp: above
    # 1 no setpoint the stock firmware accepts can hold the load level, whatever the fog
    attitude_command_fraction: float = 0.0

    @property
    def firmware_holdable(self) -> bool:
        return self.attitude_command_fraction <= 1.0


def motor_fraction(payload: Payload, params: CrazyflieParams | None = None) -> float:
    """Smallest possible busiest-motor thrust / max thrust holding ``payload`` in a
    torque-free hover (inf when even the best split cannot)."""
    p = params or CrazyflieParams()
    mp = mass_properties(p, payload)
    weight = mp.mass_kg * GRAVITY_MS2
    # Variables f1..f4 (N) and s (the busiest motor); minimise s. Same torque model as
    # the sim's physics (motors at (+-a, +-a) about the frame centre).
    a_eq = np.hstack([thrust_mix(p, mp), np.zeros((4, 1))])
    a_ub = [[1.0 if j == i else 0.0 for j in range(4)] + [-1.0] for i in range(4)]
    result = linprog(
        [0, 0, 0, 0, 1.0],
        A_ub=a_ub,
        b_ub=[0.0] * 4,
        A_eq=a_eq,
        b_eq=[weight, 0.0, 0.0, 0.0],
        bounds=[(0.0, None)] * 5,
    )
    if not result.success:
        return math.inf
    return float(result.x[4]) / p.max_thrust_n


def climb_accel(payload: Payload | None, params: CrazyflieParams | None = None) -> float:
    """Largest upward acceleration (m/s^2) four motors can give ``payload``'s drone with
    zero roll, pitch and yaw torque, each motor at most at full thrust and their mean at
    most the firmware's 60000 thrust cap (negative: it cannot even hover)."""
    p = params or CrazyflieParams()
    mp = mass_properties(p, payload)
    result = linprog(
        [-1.0, -1.0, -1.0, -1.0],
        A_ub=[[1.0, 1.0, 1.0, 1.0]],
        b_ub=[4.0 * p.max_thrust_n * THRUST_CAP / 65535.0],
        A_eq=thrust_mix(p, mp)[1:],  # the roll, pitch and yaw torques held at zero
        b_eq=[0.0, 0.0, 0.0],
        bounds=[(0.0, p.max_thrust_n)] * 4,
    )
    return float(-result.fun) / mp.mass_kg - GRAVITY_MS2 if result.success else -GRAVITY_MS2


def hover_motors_n(payload: Payload | None, params: CrazyflieParams | None = None) -> np.ndarray:
    """The four motor thrusts (N, M1..M4) of a torque-free hover: four equations (weight,
    roll, pitch and yaw torque) in four unknowns, so the split is unique."""
    p = params or CrazyflieParams()
    mp = mass_properties(p, payload)
    system = thrust_mix(p, mp)
    weight = mp.mass_kg * GRAVITY_MS2
    return np.asarray(np.linalg.solve(system, [weight, 0.0, 0.0, 0.0]), dtype=float)


def yaw_accels(
    payload: Payload | None, params: CrazyflieParams | None = None
) -> tuple[float, float]:
    """Largest counter-clockwise and clockwise yaw accelerations (rad/s^2) at hover: with
    weight, roll and pitch torque held, the only freedom left is (+1, -1, +1, -1) on
    M1..M4 (the rotor drag torque), bounded by the busiest and the idlest motors."""
    p = params or CrazyflieParams()
    f = hover_motors_n(payload, p)
    full = p.max_thrust_n
    ccw = min(full - f[0], full - f[2], f[1], f[3])
    cw = min(f[0], f[2], full - f[1], full - f[3])
    per_n = 4.0 * p.torque_per_thrust_m * mass_properties(p, payload).inverse[8]
    return max(0.0, ccw * per_n), max(0.0, cw * per_n)


def yaw_step_min_s(payload: Payload | None, angle_deg: float = 0.9 * YAW_STEP_DEG) -> float:
    """Rest-to-rest time (s) of the left (counter-clockwise) heading step to within 10 %:
    no controller turns faster (``NO_CLIMB_S``: no yaw torque left one way)."""
    speed_up, slow_down = yaw_accels(payload)
    if speed_up <= 0.0 or slow_down <= 0.0:
        return NO_CLIMB_S
    angle = math.radians(angle_deg)
    bound = math.sqrt(2.0 * angle * (speed_up + slow_down) / (speed_up * slow_down))
    return min(NO_CLIMB_S, bound)


def attitude_command_fraction(payload: Payload | None) -> float:
    """Largest rate-loop output (roll or pitch, command units) a level hover with
    ``payload`` needs, over the firmware's int16 clamp."""
    p = CrazyflieParams()
    roll, pitch = p.trim_commands(mass_properties(p, payload))
    return max(abs(roll), abs(pitch)) / RATE_OUTPUT_MAX


def step_min_s(accel: float, distance: float = 0.9 * ALT_STEP_M) -> float:
    """Rest-to-rest time (s) over ``distance`` (m) accelerating at ``accel`` and braking at
    ``CLIMB_DECEL_MS2``: no controller can climb the step faster (``NO_CLIMB_S``: it cannot
    climb at all)."""
    if accel <= 0.0:
        return NO_CLIMB_S
    bound = math.sqrt(2.0 * distance * (accel + CLIMB_DECEL_MS2) / (accel * CLIMB_DECEL_MS2))
    return min(NO_CLIMB_S, bound)


def draw(index: int, seed: int) -> Draw:
    """Run ``index``: its condition (round robin) and its random point (from the seed)."""
    cond = CONDITIONS[index % len(CONDITIONS)]
    rng = random.Random(seed * 1_000_003 + index)
    mm = rng.uniform(*cond.mm)
    angle = math.radians(rng.uniform(-90.0, 0.0))  # front-right quadrant: +x, -y
    if cond.axis:
        angle = 0.0 if angle > math.radians(-45.0) else math.radians(-90.0)
    wind = rng.uniform(*cond.wind_ms)
    payload = Payload.from_grams_mm(cond.grams, mm * math.cos(angle), mm * math.sin(angle))
    fraction = motor_fraction(payload) if cond.grams > 0 else motor_fraction(Payload())
    carried = payload if cond.grams > 0 else None
    accel = climb_accel(carried)
    return Draw(
        index=index,
        condition=cond.name,
        seed=rng.getrandbits(31),
        grams=cond.grams,
        x_mm=mm * math.cos(angle),
        y_mm=mm * math.sin(angle),
        wind_ms=wind,
        wind_dir_deg=rng.uniform(0.0, 360.0),
        sigma_ms=rng.uniform(0.3, 1.0) if wind > 0 else 0.0,
        feasible=fraction <= FEASIBLE_FRACTION,
        busiest_motor_fraction=fraction,
        climb_accel_ms2=accel,
        alt_step_min_s=step_min_s(accel),
        attach=cond.attach,
        alt_step_reserve_s=step_min_s(0.5 * accel),
        yaw_step_min_s=yaw_step_min_s(carried) if fraction <= FEASIBLE_FRACTION else NO_CLIMB_S,
        attitude_command_fraction=attitude_command_fraction(carried),
    )


def script() -> tuple[Event, ...]:
    """Arm, take off, one altitude step (up), one heading step (left), land."""
    return (
        Event(0.0, action="arm"),
        Event(TAKEOFF_AT_S, action="takeoff", height=HOVER_M),
        Event(UP_AT_S, gesture="up"),
        Event(LEFT_AT_S, gesture="left"),
        Event(LAND_AT_S, action="land"),
    )


def scenario(d: Draw, mode: CorrectionMode) -> Scenario:
    payload = Payload.from_grams_mm(d.grams, d.x_mm, d.y_mm) if d.grams > 0 else None
    wind = None
    if d.wind_ms > 0:
        wind = WindConfig(
            mean_ms=d.wind_ms,
            direction_deg=d.wind_dir_deg,
            sigma_ms=d.sigma_ms,
            random_gusts=True,
            altitude_m=HOVER_M,
        )
    config = dataclasses.replace(StabilizerConfig(), correction=mode)
    if d.attach:
        changes = ((ATTACH_AT_S, payload),)
        return Scenario(config, script(), END_S, wind=wind, seed=d.seed, payload_changes=changes)
    return Scenario(config, script(), END_S, payload=payload, wind=wind, seed=d.seed)


def _settle_time(
    samples: list[Sample], start: float, value: str, goal: float, tolerance: float
) -> float | None:
    """s from ``start`` until ``value`` enters goal +- tolerance and stays 0.5 s."""
    entered: float | None = None
    for s in samples:
        if s.t < start:
            continue
        inside = abs(getattr(s, value) - goal) <= tolerance
        if inside and entered is None:
            entered = s.t
        elif not inside:
            entered = None
        if entered is not None and s.t - entered >= 0.5:
            return entered - start
    return None


def metrics(run: Run, attached: bool = False) -> dict[str, float | bool | None]:
    """Per-run figures of merit (deg, m, s); ``attached``: the payload came mid-flight."""
    samples = run.samples
    lifted = [s for s in samples if s.z > 0.1]
    liftoff = lifted[0].t if lifted else None
    air = [s for s in samples if liftoff is not None and liftoff <= s.t < LAND_AT_S]
    tilts = [s.tilt for s in air] or [0.0]
    flipped = run.lock_reason == "tumble" or max(s.tilt for s in samples) > 60.0
    origin = air[0] if air else samples[0]
    before_up = [s for s in air if s.t < UP_AT_S - 0.5 and s.t > (liftoff or 0) + 1.5]
    z_goal = HOVER_M + ALT_STEP_M
    yaw_start = next((s.yaw for s in samples if s.t >= LEFT_AT_S), 0.0)
    recovery = None
    if liftoff is not None:
        recovery = _settle_time(samples, liftoff, "tilt", 0.0, 5.0)
    saturated = sum(
        0.01
        for s in air
        if abs(s.rate_roll_outi) >= 0.95 * s.ki_roll * RATE_I_LIMIT
        or abs(s.rate_pitch_outi) >= 0.95 * s.ki_pitch * RATE_I_LIMIT
    )
    return {
        **_takeoff_metrics(samples, liftoff),
        **_attach_metrics(samples if attached else []),
        "lifted": liftoff is not None and len(air) > 100,
        "flipped": flipped,
        "peak_tilt_deg": max(tilts),
        "flight_peak_tilt_deg": max(
            (s.tilt for s in samples if TAKEOFF_AT_S <= s.t < LAND_AT_S), default=0.0
        ),
        "rms_tilt_deg": math.sqrt(sum(t * t for t in tilts) / len(tilts)),
        "recovery_s": recovery,
        "alt_rms_m": _rms([s.z - HOVER_M for s in before_up]) if before_up else None,
        "alt_step_s": _settle_time(samples, UP_AT_S, "z", z_goal, 0.1 * ALT_STEP_M)
        if air
        else None,
        "yaw_step_s": _settle_time(
            samples, LEFT_AT_S, "yaw_unwrapped", yaw_start + YAW_STEP_DEG, 0.1 * YAW_STEP_DEG
        )
        if air
        else None,
        "drift_m": max(math.hypot(s.x - origin.x, s.y - origin.y) for s in air) if air else 0.0,
        "saturation_s": saturated,
        # whether the step came in flight (during a take-off it moves the height climbed to)
        "flying_at_up": _flight_at(samples, UP_AT_S) == "flying",
        "flying_at_left": _flight_at(samples, LEFT_AT_S) == "flying",
        **_step_air(samples),
    }


def step_payload(d: Draw) -> Payload | None:
    """The payload of ``d`` during the steps (None: the bare drone)."""
    return Payload.from_grams_mm(d.grams, d.x_mm, d.y_mm) if d.grams > 0 else None


def run_metrics(d: Draw, run: Run) -> dict[str, float | bool | None]:
    """:func:`metrics` of ``d``'s ``run`` and its steps' bounds in the air it met."""
    return {**metrics(run, d.attach), **air_step_bounds(run.samples, step_payload(d))}


def air_step_bounds(samples: list[Sample], payload: Payload | None) -> dict[str, float]:
    """Lower bounds (s) of the altitude and heading steps (to within 10 %, to rest) in the
    true air of ``samples`` (:mod:`evalreach`), from each step's command to the landing
    command (``NO_CLIMB_S``: not even by then). No controller makes a step faster in that
    air, so the step verdicts judge a run only where its bound is under 2 s.

    The climb starts at rest at the hover height, or -- whichever is sooner -- from the
    drone's true height and vertical speed at the command (a step that came during the
    take-off's climb has a head start; one the drone met low or on the floor is not given
    a longer bound for it). In still air the altitude bound is the ``Draw``'s still-air
    bound plus the climb's own vertical rotor drag; the heading one lets the collective go
    (a turn need not hold the altitude), so it is at most the ``Draw``'s, which holds the
    weight."""
    rotors = Rotors(payload)
    first = next((k for k, s in enumerate(samples) if s.t >= UP_AT_S), len(samples))
    up = [s for s in samples[first:] if s.t < LAND_AT_S]
    left = [s for s in samples if LEFT_AT_S <= s.t < LAND_AT_S]
    climb: float | None = None
    if up:
        air = air_of(up)
        lower_edge = HOVER_M + 0.9 * ALT_STEP_M
        nominal = climb_s(rotors, air, lower_edge - HOVER_M, CLIMB_DECEL_MS2)
        climb = nominal
        if first > 0:
            before = samples[first - 1]
            speed = (up[0].z - before.z) / (up[0].t - before.t)
            actual = climb_s(rotors, air, lower_edge - up[0].z, CLIMB_DECEL_MS2, speed)
            if actual is not None and (nominal is None or actual < nominal):
                climb = actual
    turn = turn_s(rotors, air_of(left), math.radians(0.9 * YAW_STEP_DEG)) if left else None
    return {
        "alt_step_air_min_s": NO_CLIMB_S
        if climb is None
        else min(NO_CLIMB_S, up[0].t - UP_AT_S + climb),
        "yaw_step_air_min_s": NO_CLIMB_S
        if turn is None
        else min(NO_CLIMB_S, left[0].t - LEFT_AT_S + turn),
    }


def _step_air(samples: list[Sample]) -> dict[str, float | None]:
    """The air the altitude step was climbed in (ground truth, for the failure listing,
    not for judging): the largest horizontal air speed (m/s) over the step's 2 s -- its
    rotor drag puts pitch, roll and yaw torque on an off-centre load, paid for with
    collective once the busiest motor is full -- and the mean vertical wind (m/s, up +):
    a downdraft's drag on the rotors takes lift (~1.3 % of a 37 g drone's weight per
    0.5 m/s, half the margin of a drone at 97.5 % of its motors). The ``Draw``'s
    bang-bang bounds are for still air; :func:`air_step_bounds` has them in this air."""
    window = [s for s in samples if UP_AT_S <= s.t < UP_AT_S + STEP_BUDGET_S]
    if not window:
        return {"step_air_max_ms": None, "step_wind_z_ms": None}
    return {
        "step_air_max_ms": max(s.air_xy for s in window),
        "step_wind_z_ms": sum(s.wind_z for s in window) / len(window),
    }


def _flight_at(samples: list[Sample], t: float) -> str:
    return next((s.flight for s in samples if s.t >= t), "")


def _takeoff_metrics(samples: list[Sample], liftoff: float | None) -> dict[str, float | None]:
    """Peak tilt (deg) from the take-off command to 1.5 s after lift-off, the floor phase
    included (a loaded drone pivots on its feet there), and on the floor alone."""
    end = (liftoff if liftoff is not None else UP_AT_S) + 1.5
    window = [s for s in samples if TAKEOFF_AT_S <= s.t < min(end, UP_AT_S)]
    ground = [s.tilt for s in window if s.on_ground]
    return {
        "takeoff_peak_tilt_deg": max((s.tilt for s in window), default=0.0),
        "ground_peak_tilt_deg": max(ground, default=0.0),
    }


def _attach_metrics(samples: list[Sample]) -> dict[str, float | None]:
    """After a mid-flight attachment: peak tilt (deg) until the altitude step and the time
    (s) until the tilt stays under 2 deg for 0.5 s (None: no attachment, or never before
    the landing)."""
    window = [s for s in samples if ATTACH_AT_S <= s.t < UP_AT_S]
    if not window or window[0].z < 0.1:
        return {"attach_peak_tilt_deg": None, "attach_recovery_s": None}
    later = [s for s in samples if ATTACH_AT_S <= s.t < LAND_AT_S]
    recovery = _settle_time(later, ATTACH_AT_S, "tilt", 0.0, 2.0)
    return {"attach_peak_tilt_deg": max(s.tilt for s in window), "attach_recovery_s": recovery}


def _rms(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values) / len(values))


def fly(d: Draw, mode: CorrectionMode) -> Run:
    """Run ``d`` once with correction ``mode``."""
    return simulate(scenario(d, mode))
