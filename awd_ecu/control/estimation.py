"""State estimation shared by the strategies: the vehicle's motion from what a series ECU
measures (pure; SI units, REP-103: x forward, y left, yaw rate r > 0 turning left).

From one sensor frame per control period h (frame.py: wheel-speed sensors, IMU, steering):

* tilt-compensated accelerations: the accelerometer reads the specific force, which the body's
  pitch and roll tilt into gravity (awd_plant sensors: a_x,m = a_x − g·sin θ, a_y,m = a_y +
  g·sin φ); with the suspension's gradients θ = −k_θ·a_x and φ = k_φ·a_y (rad per m/s²)
  a_x = a_x,m/(1 + g·k_θ), a_y = a_y,m/(1 + g·k_φ);
* each wheel's ground speed seen at the centre of mass: v_i = ω_i·r·cos δ_i + r_z·y_i (δ_i
  the front wheels' steering angle, y_i = ±B/2 the wheel's lateral position): zero slip
  makes every v_i the same v_x in a turn;
* vehicle speed v̂ — for the first ``settle`` periods after a (re)start the wheel reference
  itself (the plant's tooth wheels read at once: they ran before the run began), then a
  complementary filter: predicted with the acceleration,
  v̂⁻ = v̂ + h·(a_x + r·v̂_y), then corrected towards the wheel reference v_w (the second
  slowest v_i while driving — one wheel may be braked by a controller — its expected drive
  slip (a_x/g)/S taken out, S the dry tyre's slip stiffness per load; the fastest while
  braking or with the ABS acting: the wheel that slips least)
  with the gain k = k_v/(1 + (max(s·e, 0)/e_0)²), e = v_w − v̂⁻, s = +1 driving, −1 braking.
  An innovation in the direction slip would cause (all wheels spinning up, or all locking)
  is trusted less the larger it is, so v̂ then follows the accelerometer; one the other way is
  taken at once; while creeping (a reference below ``trust_speed``, little throttle, no
  brake: the wheels roll nearly free and the tooth wheels read coarsely) it is taken at the
  full gain k_v either way;
* wheel slips κ_i = (v_i − v̂)/max(v̂, v_min) (the plant's slip ratio seen at the CG);
* lateral velocity v̂_y — kinematic integration blended with the linear single-track model:
  dv̂_y/dt = a_y − r_z·v̂ + (v_y,ss − v̂_y)/τ_y, v_y,ss = r_z·(l_r − m·l_f·v̂²/(L·C_r)) the
  steady-state lateral velocity at the measured yaw rate (C_r the rear axle's cornering
  stiffness, N/rad); the model pulls the integration's drift (bias, tilt) away over τ_y, the
  integration carries the transients; side slip β̂ = atan(v̂_y/max(v̂, v_min));
* the front-over-rear axle speed difference compensated for cornering: on a slip-free turn the
  front axle centre runs on a larger radius than the rear one by 1/cos δ (Ackermann about the
  rear axle), so Δω_c = ω̄_front·cos δ − ω̄_rear is zero without slip (seed 000 eq. 16);
* a friction estimate μ̂ = max(μ_min, used friction √(a_x² + a_y²)/g), decaying slowly
  towards μ_min when the car uses less (a lower bound of what the road gives);
* dynamic axle loads F_z,f = m·g·l_r/L − m·a_x·h/L, F_z,r = m·g − F_z,f (N).

Guarded (E112, WARN): a frame with a non-finite input, or one outside the plausibility
checks' ranges (plausibility.py: |ω_i| ≤ 600 rad/s, the scalars' ranges), leaves the estimate
where it was (a strategy given a non-finite input restarts, :meth:`Estimator.refuse`); the ECU
core conditions every frame first, so this guards a strategy used on its own. An estimate
outside its physical range
(v̂ in [0, ``speed_max``], |v̂_y| ≤ ``lateral_max``, μ̂ ≤ ``mu_max``) is clamped to it, so the
next period starts from a physical state whatever the inputs were.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from operator import attrgetter

from .frame import WHEELS, SensorFrame
from .plausibility import SCALAR_RANGES, PlausibilityLimits

G = 9.81
ESTIMATE_FAULT = "E112"
ESTIMATOR_INPUTS = ("yaw_rate", "ax", "ay", "steering", "brake", "throttle")
WHEEL_SPEED_MAX = PlausibilityLimits().wheel_speed_max  # rad/s, the plausibility checks'
# (name, lo, hi) of each estimator input, looked up once
_INPUT_RANGES = tuple((name, *SCALAR_RANGES[name]) for name in ESTIMATOR_INPUTS)
_INPUTS = attrgetter(*ESTIMATOR_INPUTS)  # a frame's estimator inputs in one call


def _plausible(f: SensorFrame) -> bool:
    """Every input of ``f`` the estimate uses finite and within the plausibility checks'
    range: the test of :func:`_implausible` without naming anything (it runs for every
    frame; the names are formatted only for a frame that fails)."""
    speeds, top = f.wheel_speed, WHEEL_SPEED_MAX
    if len(speeds) != len(WHEELS):  # _implausible's strict zip says what is wrong
        return False
    # every bound is finite (the plausibility checks' constants), so the comparisons alone
    # also fail NaN and ±inf
    for w in speeds:
        if not abs(w) <= top:
            return False
    for value, (_, lo, hi) in zip(_INPUTS(f), _INPUT_RANGES, strict=True):
        if not lo <= value <= hi:
            return False
    return True


def _implausible(f: SensorFrame) -> str:
    """The first input of ``f`` the estimate uses that is non-finite or out of the
    plausibility checks' range, as ``name = value`` (empty when all are plausible)."""
    top = WHEEL_SPEED_MAX
    for name, w in zip(WHEELS, f.wheel_speed, strict=True):
        if not (math.isfinite(w) and abs(w) <= top):
            return f"{name} = {w!r}"
    for name, lo, hi in _INPUT_RANGES:
        value = getattr(f, name)
        if not (math.isfinite(value) and lo <= value <= hi):
            return f"{name} = {value!r}"
    return ""


def _clip(value: float, lo: float, hi: float) -> float:
    """``value`` within [lo, hi]; NaN becomes lo."""
    return lo if math.isnan(value) else min(max(value, lo), hi)


@dataclass(frozen=True)
class VehicleModel:
    """What the ECU knows of the car (its calibration, the thesis car's values): SI units."""

    mass: float = 1000.0
    cg_to_front: float = 1.4
    cg_to_rear: float = 1.6
    cg_height: float = 0.5
    wheel_radius: float = 0.3
    track: float = 1.5
    # the suspension's tilt per m/s² of acceleration: 1.6 °/g of pitch, 3 °/g of roll
    pitch_gradient: float = 0.00285  # rad per m/s²
    roll_gradient: float = 0.00534
    # the rear axle's cornering stiffness on dry asphalt, the `dry_common` surface the handling
    # scenarios run on (the plant's tyre at the static load:
    # awd_plant.physics.handling.axle_cornering_stiffness gives 95.1 kN/rad; 65.1 on `dry`)
    rear_cornering_stiffness: float = 95000.0  # N/rad
    # the tyres' longitudinal slip stiffness per unit load on dry road, C_κ/F_z (the plant's
    # Magic Formula B·C·D at μ = 1 gives about 15): a driving wheel slips κ ≈ (a_x/g)/S
    slip_stiffness: float = 13.0

    # frozen: the derived constants once (the estimator reads them every frame), each
    # computed as the estimate's equation groups it, so the results are the same to the bit

    @cached_property
    def wheelbase(self) -> float:
        """L = l_f + l_r, m."""
        return self.cg_to_front + self.cg_to_rear

    @cached_property
    def weight(self) -> float:
        """m·g, N."""
        return self.mass * G

    @cached_property
    def static_load_front(self) -> float:
        """m·g·l_r/L, N: the front axle's load at rest."""
        return self.mass * G * self.cg_to_rear / self.wheelbase

    @cached_property
    def pitch_scale(self) -> float:
        """1 + g·k_θ: the accelerometer's a_x,m over a_x."""
        return 1.0 + G * self.pitch_gradient

    @cached_property
    def roll_scale(self) -> float:
        """1 + g·k_φ: the accelerometer's a_y,m over a_y."""
        return 1.0 + G * self.roll_gradient

    @cached_property
    def mass_front(self) -> float:
        """m·l_f, kg·m (the single-track model's steady lateral velocity)."""
        return self.mass * self.cg_to_front

    @cached_property
    def rear_stiffness_moment(self) -> float:
        """L·C_r, N·m/rad (the single-track model's steady lateral velocity)."""
        return self.wheelbase * self.rear_cornering_stiffness

    @cached_property
    def slip_scale(self) -> float:
        """g·S: a driving wheel's slip is a_x over it."""
        return G * self.slip_stiffness


@dataclass(slots=True)  # one per frame: slots build and read faster
class Estimate:
    speed: float = 0.0  # v̂, m/s
    lateral_speed: float = 0.0  # v̂_y, m/s
    slip: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    axle_difference: float = 0.0  # compensated ω̄_front·cos δ − ω̄_rear, rad/s
    mu: float = 0.1
    load_front: float = 0.0  # N
    load_rear: float = 0.0
    ax: float = 0.0  # tilt-compensated, m/s²
    ay: float = 0.0

    @property
    def side_slip(self) -> float:
        """β̂, rad."""
        return math.atan2(self.lateral_speed, max(self.speed, 1.0))

    def as_dict(self) -> dict[str, float]:
        """The signals the ECU publishes on /ecu/estimate (names are the joint names)."""
        return {"speed": self.speed, "lateral_speed": self.lateral_speed,
                "side_slip": self.side_slip, "mu": self.mu,
                **{f"slip_{w}": s for w, s in zip(("fl", "fr", "rl", "rr"), self.slip,
                                                  strict=True)}}


@dataclass
class Estimator:
    car: VehicleModel
    period: float = 0.01
    speed_gain: float = 0.05  # k_v per control period
    trust_band: float = 0.02  # e_0, m/s
    # creeping (a wheel reference below trust_speed, throttle below trust_throttle, no brake):
    # the reference is taken at full gain either way
    trust_speed: float = 3.0  # m/s
    trust_throttle: float = 0.3
    lateral_time: float = 0.5  # τ_y, s
    v_min: float = 1.0  # m/s, slip reference at low speed
    mu_min: float = 0.1
    mu_decay: float = 0.002  # per control period
    settle: int = 5  # periods after a (re)start in which v̂ is the wheel reference itself
    # the physical range of the estimate (the guard clamps to it): 600 rad/s·0.3 m is 180 m/s
    speed_max: float = 200.0  # m/s
    lateral_max: float = 50.0  # m/s
    mu_max: float = 3.0
    state: Estimate | None = None
    fault: tuple[str, str] | None = None  # (code, description) of the last update's guard
    _age: int = 0

    def reset(self) -> None:
        self.state = None
        self.fault = None
        self._age = 0

    def refuse(self, why: str) -> None:
        """A frame the estimate cannot use (a non-finite input): restart, flagged."""
        self.reset()
        self.fault = (ESTIMATE_FAULT, f"estimator: {why}: estimates restarted")

    def update(self, f: SensorFrame) -> Estimate:
        """The estimate after frame ``f`` (module docstring), within its physical range."""
        self.fault = None
        bad = "" if _plausible(f) else _implausible(f)
        if bad:
            self.fault = (ESTIMATE_FAULT, f"estimator: implausible input {bad}: estimate held")
            return self.state if self.state is not None else Estimate(mu=self.mu_min)
        self.state = self._estimate(f)
        return self.state

    def _clamped(self, speed: float, lateral: float, mu: float) -> tuple[float, float, float]:
        """Speed, lateral speed and μ within their physical range; E112 when any was not."""
        lateral_max = self.lateral_max
        if (0.0 <= speed <= self.speed_max and -lateral_max <= lateral <= lateral_max
                and self.mu_min <= mu <= self.mu_max):
            return speed, lateral, mu  # the common case: _clip leaves each as it is
        clamped = (_clip(speed, 0.0, self.speed_max),
                   _clip(lateral, -self.lateral_max, self.lateral_max),
                   _clip(mu, self.mu_min, self.mu_max))
        if clamped != (speed, lateral, mu):  # NaN compares unequal: flagged too
            self.fault = (ESTIMATE_FAULT, f"estimator: speed {speed:.3g} m/s, lateral speed "
                                          f"{lateral:.3g} m/s, mu {mu:.3g}, expected "
                                          f"[0, {self.speed_max:g}], ±{self.lateral_max:g}, "
                                          f"[{self.mu_min:g}, {self.mu_max:g}]: clamped")
        return clamped

    def _estimate(self, f: SensorFrame) -> Estimate:
        # max(x, lo) is written `lo if x < lo else x` and min(x, hi) `hi if x > hi else x`
        # (max(lo, x): `x if x > lo else lo`): the builtins' values for every input (NaN
        # and signed zeros included), without CPython 3.11's costly builtin call per frame
        car, h = self.car, self.period
        ax = f.ax / car.pitch_scale
        ay = f.ay / car.roll_scale
        r, half = f.yaw_rate, 0.5 * car.track
        cos_d = math.cos(f.steering)
        scale = car.wheel_radius
        w_fl, w_fr, w_rl, w_rr = f.wheel_speed
        # a left wheel (y = +B/2) runs r·B/2 slower than the centre of mass: add it back
        ground = (w_fl * scale * cos_d + r * half,
                  w_fr * scale * cos_d - r * half,
                  w_rl * scale + r * half,
                  w_rr * scale - r * half)
        braking = f.brake > 0.05 or f.abs_active
        prev = self.state
        self._age += 1
        if prev is None or self._age <= self.settle:
            # (re)starting: no estimate to doubt the wheels with yet (the tooth wheels need
            # two edges for a first reading)
            speed = max(0.0, max(ground) if braking else min(ground))
            lateral, mu = 0.0, self.mu_min
        else:
            # body axes: a_x = v̇_x − r·v_y (a turning car's a_x is not its speed change)
            predicted = prev.speed + h * (ax + r * prev.lateral_speed)
            if braking:
                reference, sign = max(ground), -1.0
            else:  # the least-slipping wheel still slips by its share of the drive force
                # the second slowest: one wheel braked by a torque vectoring or brake-based
                # controller (or the traction control) runs below the ground
                drive = 0.0 if ax < 0.0 else ax  # max(a_x, 0)
                reference = sorted(ground)[1] / (1.0 + drive / car.slip_scale)
                sign = 1.0
            error = reference - predicted
            if reference < self.trust_speed and f.throttle < self.trust_throttle and not braking:
                # creeping: the wheels roll nearly free and are the best guide
                gain = self.speed_gain
            else:
                signed = sign * error
                doubt = (0.0 if signed < 0.0 else signed) / self.trust_band  # max(s·e, 0)/e_0
                gain = self.speed_gain / (1.0 + doubt * doubt)  # inf for absurd readings: 0
            speed = predicted + gain * error
            speed = speed if speed > 0.0 else 0.0  # max(0, v̂)
            steady = r * (car.cg_to_rear - car.mass_front * speed * speed
                          / car.rear_stiffness_moment)
            lateral = prev.lateral_speed + h * (ay - r * speed
                                                + (steady - prev.lateral_speed)
                                                / self.lateral_time)
            if speed < self.v_min:  # nearly stopped: no lateral motion to speak of
                lateral = 0.0
            used = math.hypot(ax, ay) / G
            mu, decayed = self.mu_min, prev.mu - self.mu_decay  # max(μ_min, used, decayed)
            mu = used if used > mu else mu
            mu = decayed if decayed > mu else mu
        speed, lateral, mu = self._clamped(speed, lateral, mu)
        v_min = self.v_min
        den = v_min if v_min > speed else speed  # max(v̂, v_min)
        front = 0.5 * (w_fl + w_fr)
        rear = 0.5 * (w_rl + w_rr)
        weight = car.weight
        load_front = car.static_load_front - car.mass * ax * car.cg_height / car.wheelbase
        load_front = 0.0 if load_front < 0.0 else load_front
        load_front = weight if weight < load_front else load_front  # within [0, m·g]
        g_fl, g_fr, g_rl, g_rr = ground
        # positional, in Estimate's field order (one frame's estimate, every frame)
        return Estimate(speed, lateral,
                        ((g_fl - speed) / den, (g_fr - speed) / den, (g_rl - speed) / den,
                         (g_rr - speed) / den),
                        front * cos_d - rear, mu, load_front, weight - load_front, ax, ay)
