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

The four wheels' edge-period measurement is one compiled kernel (:func:`sample_wheels`,
numba, cached on disk like vehicle_kernel.py's), called once per sample; the IMU's three lines
stay in Python. The random stream is the seed's one generator, drawn in the same order as the
plain-Python model drew it (each wheel's pitch errors at construction; during the run a block of
NOISE_BLOCK jitter draws for a wheel when its last is used, the IMU's 3 × NOISE_BLOCK block
after the wheels), so a seed gives the same run (tests/test_sensors.py checks the kernel
against that model to the bit).

Limitations: the road's grade is not in the accelerometer's tilt (only the body's pitch on
its suspension), and a wheel that reverses keeps its old sign until its next new edge.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numba import njit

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


# The four tooth wheels' state (module docstring), one row per wheel (fl, fr, rl, rr):
# floats [angle of the last sample rad, its time s, time of the last edge seen s, reading rad/s]
W_ANGLE, W_TIME, W_EDGE_TIME, W_SPEED = range(4)
# integers [last edge seen (tooth count, signed), an edge seen (1/0), sampled before (1/0),
# jitter draws left in the wheel's block]
W_EDGE, W_SEEN, W_STARTED, W_DRAWS = range(4)


@njit(cache=True, inline="always")
def _edge_period(w: int, state: np.ndarray, istate: np.ndarray, errors: np.ndarray,
                 draws: np.ndarray, t: float, angle: float, pitch: float, jitter: float,
                 timeout: float) -> bool:
    """One sample of wheel ``w``'s edge-period measurement at time t (s) and wheel angle
    ``angle`` (rad): ω̂ = (k_1 − k_0)·p/(τ_1 − τ_0) over the edges seen (module docstring),
    written to ``state[w, W_SPEED]``. The edge's time gets the jitter σ_t·z (``jitter`` = σ_t,
    z the wheel's next unit normal draw, taken from the end of its block). Returns False,
    having changed nothing, when it needs a draw and the wheel's block is empty (the caller
    draws a new block and calls again), else True."""
    p = pitch
    a0, t0 = state[w, W_ANGLE], state[w, W_TIME]
    k0, k1 = math.floor(a0 / p), math.floor(angle / p)
    crossed = k1 != k0 and angle != a0
    if crossed and jitter > 0.0 and istate[w, W_DRAWS] == 0:
        return False
    state[w, W_ANGLE], state[w, W_TIME] = angle, t
    if not crossed:
        if istate[w, W_SEEN] == 0 or t - state[w, W_EDGE_TIME] > timeout:
            state[w, W_SPEED] = 0.0
        else:
            bound = p / (t - state[w, W_EDGE_TIME])
            speed = state[w, W_SPEED]
            # min(|ω̂|, bound) as Python's min picks (the first unless the second is smaller)
            size = bound if bound < abs(speed) else abs(speed)
            state[w, W_SPEED] = math.copysign(size, speed)
        return True
    last = k1 if k1 > k0 else k1 + 1  # the last edge crossed
    n = errors.shape[1]
    position = (last + errors[w, last % n]) * p
    tau = t0 + (position - a0) / (angle - a0) * (t - t0)
    if jitter > 0.0:
        istate[w, W_DRAWS] -= 1
        tau += jitter * draws[w, istate[w, W_DRAWS]]
    tau = t0 if t0 > tau else tau  # min(max(τ, t_0), t) in Python's order
    tau = t if t < tau else tau
    seen, edge, edge_time = istate[w, W_SEEN], istate[w, W_EDGE], state[w, W_EDGE_TIME]
    if seen and last != edge and tau > edge_time:
        state[w, W_SPEED] = (last - edge) * p / (tau - edge_time)
    istate[w, W_EDGE], istate[w, W_SEEN], state[w, W_EDGE_TIME] = last, 1, tau
    return True


# without numba's runtime: it allocates nothing, and its arrays then unbox without a record
# each (vehicle_kernel.py's module docstring)
@njit(cache=True, _nrt=False)
def sample_wheels(first: int, state: np.ndarray, istate: np.ndarray, errors: np.ndarray,
                  draws: np.ndarray, t: float, angles: tuple[float, float, float, float],
                  speeds: tuple[float, float, float, float], pitch: float, period: float,
                  jitter: float, timeout: float) -> int:
    """The four wheel-speed sensors' samples at t (s), wheels ``first``… in order (true
    angles rad, speeds rad/s): each reading left in ``state[:, W_SPEED]``. Returns −1 when
    all are done, or the wheel that needs a new block of jitter draws (the wheels before it
    sampled, it and those after not yet: draw the block, then call again from it)."""
    for w in range(first, 4):
        angle, speed = angles[w], speeds[w]
        if not istate[w, W_STARTED]:
            # the sensor ran before the run began: the wheel turned at its first speed for
            # the two periods before (so a car started at speed is read at once)
            state[w, W_ANGLE], state[w, W_TIME] = angle - 2.0 * speed * period, t - 2.0 * period
            _edge_period(w, state, istate, errors, draws, t - period, angle - speed * period,
                         pitch, 0.0, timeout)
            istate[w, W_STARTED] = 1
        if not _edge_period(w, state, istate, errors, draws, t, angle, pitch, jitter, timeout):
            return w
    return -1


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
        teeth = params.teeth
        self.pitch = 2.0 * math.pi / teeth
        # each wheel's pitch errors ε (one fixed pattern per wheel), drawn in wheel order
        self.errors = np.array([rng.normal(0.0, params.pitch_error, teeth)
                                if params.pitch_error > 0 else np.zeros(teeth)
                                for _ in range(4)])
        self.state = np.zeros((4, 4))  # the tooth wheels' (W_ANGLE …)
        self.istate = np.zeros((4, 4), dtype=np.int64)  # and (W_EDGE …)
        self._readings = self.state[:, W_SPEED]  # a view: the four readings
        # unit normal draws for each wheel's edge jitter, made in blocks when a wheel's runs
        # out (taken from the block's end)
        self.draws = np.zeros((4, NOISE_BLOCK))
        self.rng = rng
        self._noise: list[list[float]] = []  # unit normal draws, 3 per sample, made in blocks
        self.queue: deque[BusSample] = deque(maxlen=round(delay) + 1)
        # the IMU's biases (m/s², rad/s) and σ (as the samples add them), read once
        self._imu = (params.accel_bias[0], params.accel_bias[1], params.gyro_bias,
                     params.accel_noise, params.gyro_noise)
        self._wheel_args = (self.pitch, period, params.edge_jitter, params.edge_timeout)

    def sample(self, x: Truth) -> BusSample:
        """The bus signals the ECU receives at x.t."""
        if self.ideal:
            return ideal_sample(x)
        # an accelerometer, ideal or not, feels the specific force
        ax = x.ax - G * math.sin(x.pitch)
        ay = x.ay + G * math.sin(x.roll) * math.cos(x.pitch)
        state, istate, errors, draws = self.state, self.istate, self.errors, self.draws
        angles, speeds = tuple(x.wheel_angle), tuple(x.wheel_speed)
        first = 0
        # the shared generator's draws stay in the order the wheels, then the IMU, need them
        while (first := sample_wheels(first, state, istate, errors, draws, x.t, angles, speeds,
                                      *self._wheel_args)) >= 0:
            draws[first] = self.rng.normal(0.0, 1.0, NOISE_BLOCK)
            istate[first, W_DRAWS] = NOISE_BLOCK
        wheels = tuple(self._readings.tolist())
        if not self._noise:
            self._noise = self.rng.normal(0.0, 1.0, (NOISE_BLOCK, 3)).tolist()
        noise = self._noise.pop()
        bias_x, bias_y, bias_r, accel_noise, gyro_noise = self._imu
        ax += bias_x + accel_noise * noise[0]
        ay += bias_y + accel_noise * noise[1]
        r = x.yaw_rate + bias_r + gyro_noise * noise[2]
        q = self.params.steering_resolution
        steering = round(x.steering / q) * q if q > 0.0 else x.steering
        self.queue.append(BusSample(wheels, ax, ay, r, steering, x.engine_speed,
                                    x.engine_torque, x.engine_request, x.gear, x.abs_active))
        return self.queue[0]
