"""Production sensors: what a series AWD ECU receives on the vehicle bus (pure; SI, REP-103).

The plant samples them once per control period h (the bus period) after the tick's physics;
``mode: ideal`` gives the exact values without delay, for comparison: the wheels' true speeds
and the IMU's exact specific force (the tilt's share of gravity included, as any accelerometer
feels it) without bias or noise.

Wheel speed (rad/s, signed): an active Hall sensor with direction detection reading a tooth
wheel of N teeth, p = 2π/N. Tooth k's edge lies at the wheel angle e_k = (k + ε_{k mod N})·p,
ε the pitch errors of that wheel (σ_ε of a pitch, one fixed pattern per wheel drawn from the
seed). Within one period the wheel angle is taken linear in time (its speed changes little in
10 ms), so every edge has a time τ_k, plus a timer jitter ~ N(0, σ_t). The ESC's edge-period
measurement at each sample: with k_0 the last edge seen before and k_1 the last edge of this
period,

    ω̂ = (k_1 − k_0)·p / (τ_1 − τ_0)                     the mean speed between those edges;

the pitch error makes noise ∝ ω, the jitter ∝ ω². A period without an edge reports
sign(ω̂)·min(|ω̂_prev|, p/(t − τ_0)) — the wheel cannot be faster, or an edge would have come —
so the reading decays and its quantisation grows as the wheel slows; after ``edge_timeout``
without an edge it is 0 (below p/edge_timeout, 0.65 rad/s with 48 teeth and 0.2 s).

IMU at the centre of mass, fixed to the body (roll φ > 0 right side down, pitch θ > 0 nose down):

    a_x,m = a_x − g·sin θ + b_x + n_a,   a_y,m = a_y + g·sin φ·cos θ + b_y + n_a,
    r_m = r + b_r + n_r

(the specific force: the body's tilt shows a share of gravity), biases b constant, white noise
n ~ N(0, σ) per sample.

Steering angle (road wheel, rad): quantised to the sensor's resolution. Engine speed (rad/s),
torque and the driver's torque request (N·m, before the traction control's cut), the gear and
the brake system's ABS flag pass as they are.

Bus: every signal is received ``latency`` after it was sampled, a whole number of periods: the
sample published at tick k is the one taken at tick k − latency/h.

Limitations: the road's grade is not in the accelerometer's tilt (only the body's pitch on
its suspension), and a wheel that reverses keeps its old sign until its next new edge.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

G = 9.81
MODES = ("production", "ideal")
NOISE_BLOCK = 1000  # samples of IMU noise drawn at once (one call to the generator)


@dataclass(frozen=True)
class SensorParams:
    mode: str = "production"
    teeth: int = 48  # per wheel
    pitch_error: float = 0.003  # σ_ε, fraction of a tooth pitch (chosen)
    edge_jitter: float = 2e-6  # σ_t, s (chosen: a 1 MHz capture timer and the sensor's own)
    edge_timeout: float = 0.2  # s without an edge: the wheel reads 0
    latency: float = 0.01  # s from sampling to the ECU: one 10 ms bus period (whole periods)
    accel_noise: float = 0.05  # σ, m/s² per sample
    accel_bias: tuple[float, float] = (0.05, -0.04)  # b_x, b_y, m/s²
    gyro_noise: float = 0.002  # σ, rad/s per sample
    gyro_bias: float = 0.003  # b_r, rad/s
    steering_resolution: float = 1e-4  # rad of road-wheel angle (0.1° at the wheel, ratio 16)
    seed: int = 1

    def with_mode(self, mode: str | None) -> SensorParams:
        if mode is None or mode == self.mode:
            return self
        return SensorParams(**{**self.__dict__, "mode": mode})


@dataclass(slots=True)
class Truth:
    """The plant's state at one sample (what the sensors measure)."""

    t: float
    wheel_angle: tuple[float, ...]  # rad
    wheel_speed: tuple[float, ...]  # rad/s
    # m/s², body frame: the plant's accelerations as its load transfer uses them (low-passed
    # over 20 ms in the vehicle kernel, so the IMU lags that much beyond the bus)
    ax: float
    ay: float
    yaw_rate: float  # rad/s
    roll: float  # rad
    pitch: float
    steering: float  # rad
    engine_speed: float  # rad/s
    engine_torque: float  # N·m
    engine_request: float  # N·m: the driver's demand (throttle) before any torque cut
    gear: int
    abs_active: bool


@dataclass(slots=True)
class BusSample:
    """What the ECU receives at one tick (module docstring)."""

    wheel_speed: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)  # rad/s
    ax: float = 0.0  # m/s², specific force
    ay: float = 0.0
    yaw_rate: float = 0.0  # rad/s
    steering: float = 0.0  # rad
    engine_speed: float = 0.0  # rad/s
    engine_torque: float = 0.0  # N·m
    engine_request: float = 0.0  # N·m
    gear: int = 0
    abs_active: bool = False


def ideal_sample(x: Truth) -> BusSample:
    """What ideal sensors give: the true wheel speeds, the exact specific force (the tilt's
    share of gravity included, as any accelerometer feels it), no bias, noise or delay."""
    return BusSample(tuple(x.wheel_speed), x.ax - G * math.sin(x.pitch),
                     x.ay + G * math.sin(x.roll) * math.cos(x.pitch), x.yaw_rate, x.steering,
                     x.engine_speed, x.engine_torque, x.engine_request, x.gear, x.abs_active)


class _ToothWheel:
    """One wheel's edge-period measurement (module docstring)."""

    __slots__ = ("angle", "draws", "edge", "edge_time", "errors", "pitch", "rng", "speed",
                 "time")

    def __init__(self, teeth: int, pitch_error: float, rng: np.random.Generator) -> None:
        self.pitch = 2.0 * math.pi / teeth
        self.errors = rng.normal(0.0, pitch_error, teeth).tolist() if pitch_error > 0 \
            else [0.0] * teeth
        self.rng = rng
        self.draws: list[float] = []  # unit normal draws for the jitter, made in blocks
        self.angle: float | None = None
        self.time = 0.0
        self.edge: int | None = None  # the last edge seen and its time
        self.edge_time = 0.0
        self.speed = 0.0

    def sample(self, t: float, angle: float, speed: float, period: float, jitter: float,
               timeout: float) -> float:
        p = self.pitch
        if self.angle is None:
            # the sensor ran before the run began: the wheel turned at its first speed for
            # the two periods before (so a car started at speed is read at once)
            self.angle, self.time = angle - 2.0 * speed * period, t - 2.0 * period
            self.sample(t - period, angle - speed * period, speed, period, 0.0, timeout)
        a0, t0 = self.angle, self.time
        self.angle, self.time = angle, t
        k0, k1 = math.floor(a0 / p), math.floor(angle / p)
        last = k1 if k1 > k0 else (k1 + 1 if k1 < k0 else None)  # the last edge crossed
        if last is None or angle == a0:
            if self.edge is None or t - self.edge_time > timeout:
                self.speed = 0.0
            else:
                bound = p / (t - self.edge_time)
                self.speed = math.copysign(min(abs(self.speed), bound), self.speed)
            return self.speed
        position = (last + self.errors[last % len(self.errors)]) * p
        tau = t0 + (position - a0) / (angle - a0) * (t - t0)
        if jitter > 0.0:
            if not self.draws:
                self.draws = self.rng.normal(0.0, 1.0, NOISE_BLOCK).tolist()
            tau += jitter * self.draws.pop()
        tau = min(max(tau, t0), t)
        if self.edge is not None and last != self.edge and tau > self.edge_time:
            self.speed = (last - self.edge) * p / (tau - self.edge_time)
        self.edge, self.edge_time = last, tau
        return self.speed


class SensorSuite:
    """The car's sensors and bus, sampled once per control period ``period`` (s)."""

    def __init__(self, params: SensorParams, period: float) -> None:
        if params.mode not in MODES:
            raise ValueError(f"sensors.mode: expected one of {', '.join(MODES)}, "
                             f"got {params.mode!r}")
        delay = params.latency / period
        if params.mode == "production" and (params.latency < 0.0
                                            or abs(delay - round(delay)) > 1e-6):
            raise ValueError(f"sensors.latency: expected a whole number of control periods "
                             f"({period:g} s), got {params.latency:g} s")
        self.params, self.period = params, period
        self.ideal = params.mode == "ideal"
        rng = np.random.default_rng(params.seed)
        self.wheels = [_ToothWheel(params.teeth, params.pitch_error, rng) for _ in range(4)]
        self.rng = rng
        self._noise: list[list[float]] = []  # unit normal draws, 3 per sample, made in blocks
        self.queue: deque[BusSample] = deque(maxlen=round(delay) + 1)

    def sample(self, x: Truth) -> BusSample:
        """The bus signals the ECU receives at x.t."""
        if self.ideal:
            return ideal_sample(x)
        # an accelerometer, ideal or not, feels the specific force
        ax = x.ax - G * math.sin(x.pitch)
        ay = x.ay + G * math.sin(x.roll) * math.cos(x.pitch)
        p = self.params
        t, period, jitter, timeout = x.t, self.period, p.edge_jitter, p.edge_timeout
        # a list, not a generator: this runs every tick
        wheels = tuple([w.sample(t, a, v, period, jitter, timeout)
                        for w, a, v in zip(self.wheels, x.wheel_angle, x.wheel_speed,
                                           strict=True)])
        if not self._noise:
            self._noise = self.rng.normal(0.0, 1.0, (NOISE_BLOCK, 3)).tolist()
        noise = self._noise.pop()
        ax += p.accel_bias[0] + p.accel_noise * noise[0]
        ay += p.accel_bias[1] + p.accel_noise * noise[1]
        r = x.yaw_rate + p.gyro_bias + p.gyro_noise * noise[2]
        q = p.steering_resolution
        steering = round(x.steering / q) * q if q > 0.0 else x.steering
        self.queue.append(BusSample(wheels, ax, ay, r, steering, x.engine_speed,
                                    x.engine_torque, x.engine_request, x.gear, x.abs_active))
        return self.queue[0]
