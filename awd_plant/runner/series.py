"""A run's time series, one entry per control tick, and the KPIs computed from it.

:func:`record_frame` appends a sensor frame; :func:`kpi_summary` gives the run's key figures,
the same from every transport and from a recorded bag (awd_tools.bags.analysis):

- ``distance_m``: the path length Σ|Δp| of the odometry positions, from the odom origin where
  every run starts (REP-105), so a circle counts its laps; ``final_speed_mps`` and
  ``mean_accel_mps2``: the body-frame v_x, signed along the heading (a car going backwards
  shows it);
- ``time_0_50_kmh_s`` / ``time_0_100_kmh_s``: only for a run that starts from standstill
  (|v_x| < 0.5 m/s in its first frame), else ``None``; timed from the last frame at rest;
- ``spun`` and ``spin_time_s``: the first time the side slip β = atan2(v_y, ±v_x) (against
  the direction the run first moved in) exceeds 0.5 rad in magnitude above 1 m/s, or, in a
  run with no steering input, the heading deviates more than 90° from the initial one;
- ``yaw_rate_rms_error_rps`` / ``yaw_rate_rms_error_understeer_rps``: :func:`yaw_tracking`
  against the neutral-steer yaw rate and against the passive car's own (its bicycle-model K),
  both computed here, independent of any controller; ``yaw_peak_overshoot_understeer``: the
  yaw rate's peak over the passive-understeer reference's (:func:`yaw_peak_overshoot`);
- ``turn_scrub``: :func:`turn_scrub`, the tyres' mean |κ| in steady tight turns;
- ``clutch_slip_energy_kJ``: :func:`slip_energy`, ∫ Σ|T·Δω| dt over the layout's clutches
  (the series' ``couplings``), sampled at the frames' rate; ``peak_pack_temperature_C``: the
  plant's pack temperature (clutch_thermal.py, the plant's state, not an ECU's estimate) at
  its hottest, over the packs and the frames that carry it (10 Hz); None without a pack;
- :func:`step_steer_metrics` (ISO 7401) when the steering is a step, :func:`understeer_gradient`
  (ISO 4138, constant radius) and :func:`roll_gradient` when the run is a circle of slowly
  rising speed (see each).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .frame import ENGINE, Frame


@dataclass
class RunSeries:
    """The time series the KPIs are computed from (one entry per control tick)."""

    t: list[float] = field(default_factory=list)
    v: list[float] = field(default_factory=list)  # |v|, m/s
    ax: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    yaw_rate: list[float] = field(default_factory=list)
    vx: list[float] = field(default_factory=list)  # body frame, m/s, signed along the heading
    y: list[float] = field(default_factory=list)
    yaw: list[float] = field(default_factory=list)  # rad
    ay: list[float] = field(default_factory=list)  # m/s², the IMU's (low-passed)
    slip: list[list[float]] = field(default_factory=list)
    coupling_torque: list[float] = field(default_factory=list)  # largest |T| of the couplings
    steer: list[float] = field(default_factory=list)  # mean road-wheel angle, rad
    vy: list[float] = field(default_factory=list)
    roll: list[float] = field(default_factory=list)  # rad, > 0 right side down
    pitch: list[float] = field(default_factory=list)  # rad, > 0 nose down
    finite: bool = True
    max_wheel_speed: float = 0.0
    wheelbase: float = 3.0  # m, for the yaw-rate reference
    # K of the car as built, rad·s²/m (handling.py's bicycle model on the road's default
    # surface): the second yaw-rate yardstick, the passive car's own steady response
    understeer: float = 0.0
    # the layout's clutches by their /vehicle/driveline name (build.coupling_names), and per
    # frame each one's transmitted torque (N·m) and slip speed (rad/s), in that order
    couplings: list[str] = field(default_factory=list)
    clutch_torque: list[list[float]] = field(default_factory=list)
    clutch_slip: list[list[float]] = field(default_factory=list)
    # per frame, the hottest pack's temperature (°C), NaN in a frame that carries none
    pack_temperature: list[float] = field(default_factory=list)


def yaw_reference(s: RunSeries, understeer: float = 0.0) -> np.ndarray:
    """r_ref = v·δ/(L + K·v²) per frame, capped at g/v (see :func:`yaw_tracking`)."""
    v, steer = np.array(s.v), np.array(s.steer)
    cap = 9.81 / np.maximum(v, 1.0)
    return np.clip(v * steer / (s.wheelbase + understeer * v * v), -cap, cap)


def yaw_peak_overshoot(s: RunSeries, understeer: float) -> float | None:
    """How far the yaw rate's peak exceeds the passive-understeer reference's, as a share of
    it: max|r|/max|r_ref| − 1 (any steered run, a lane change included; < 0 the car turns
    less than its reference's peak). None for a run without steering."""
    reference = yaw_reference(s, understeer)
    peak = float(np.max(np.abs(reference))) if reference.size else 0.0
    if peak < 1e-3:
        return None
    return round(float(np.max(np.abs(s.yaw_rate))) / peak - 1.0, 4)


def yaw_tracking(s: RunSeries, understeer: float = 0.0) -> tuple[float, float]:
    """(RMS of r_ref − r in rad/s, peak |side slip β| in rad) over the run.

    r_ref = v·δ/(L + K·v²), the linear single-track model's steady yaw rate of the steering
    input with understeer gradient K (rad·s²/m; 0: the neutral-steer yardstick), capped at
    the dry-road limit g/v (μ = 1): computed by the analysis from the series alone, not by
    any ECU. β = atan2(v_y, v_x) with v_x ≈ v (REP-103: positive to the left).
    """
    v, r = np.array(s.v), np.array(s.yaw_rate)
    reference = yaw_reference(s, understeer)
    beta = np.arctan2(np.array(s.vy), np.maximum(v, 0.1))
    return float(np.sqrt(np.mean((reference - r) ** 2))), float(np.max(np.abs(beta)))


def record_frame(s: RunSeries, f: Frame) -> None:
    s.t.append(f.stamp)
    s.v.append(math.hypot(f.vx, f.vy))
    s.ax.append(f.ax)
    s.x.append(f.x)
    s.yaw_rate.append(f.yaw_rate)
    s.slip.append(list(f.slip_ratio))
    s.steer.append(f.steering)
    s.vy.append(f.vy)
    s.vx.append(f.vx)
    s.y.append(f.y)
    s.yaw.append(f.yaw)
    s.ay.append(f.ay)
    s.roll.append(f.roll)
    s.pitch.append(f.pitch)
    # the frame's driveline torques are 0 for the shafts, the engine's brake torque and the
    # transmitted torque of each coupling: the largest magnitude but the engine's is the most
    # loaded coupling's
    names, torques = f.driveline_names, f.driveline_torque
    if len(names) != len(torques):
        raise ValueError(f"frame at {f.stamp!r} s: driveline_torque has {len(torques)} values "
                         f"for {len(names)} driveline_names")
    engines, clutches = _driveline_columns(names, s.couplings)
    if len(engines) == 1:  # the frame's case: slice it out (no per-entry Python loop)
        i = engines[0]
        torques = torques[:i] + torques[i + 1:]
    elif engines:
        torques = [t for n, t in zip(names, torques, strict=True) if n != ENGINE]
    s.coupling_torque.append(max(map(abs, torques), default=0.0))
    if clutches:
        torques, speeds = f.driveline_torque, f.driveline_speed
        s.clutch_torque.append([torques[i] for i in clutches])
        s.clutch_slip.append([speeds[i] for i in clutches])
    s.pack_temperature.append(max(f.clutch_temperature) if f.clutch_temperature else math.nan)
    # NaN and ±inf survive a sum, so one test covers every value
    s.finite = s.finite and math.isfinite(f.vx + f.vy + f.yaw_rate + sum(f.wheel_speed)
                                          + sum(f.slip_ratio))
    s.max_wheel_speed = max(s.max_wheel_speed, *f.wheel_speed, -min(f.wheel_speed))


# the frames' driveline entries by their names and the series' couplings (a run's frames all
# name the same): (the engine's positions, each coupling's); a few layouts at a time
_COLUMNS: dict[tuple[tuple[str, ...], tuple[str, ...]], tuple[list[int], list[int]]] = {}


def _driveline_columns(names: list[str], couplings: list[str]) -> tuple[list[int], list[int]]:
    """Where the engine is among a frame's driveline entries ``names`` and where each of
    ``couplings`` is (the last entry of its name; KeyError for one the frame does not
    carry), found once per list of names."""
    key = (tuple(names), tuple(couplings))
    found = _COLUMNS.get(key)
    if found is None:
        if len(_COLUMNS) >= 64:  # many layouts in one process: forget the old ones
            _COLUMNS.clear()
        at = {n: i for i, n in enumerate(names)}
        found = _COLUMNS[key] = ([i for i, n in enumerate(names) if n == ENGINE],
                                 [at[n] for n in couplings])
    return found


STANDSTILL = 0.5  # m/s: a run starting slower than this starts from standstill
SPIN_BETA = 0.5  # rad
SPIN_MIN_SPEED = 1.0  # m/s: below it the side slip angle means nothing


def _time_to(t: np.ndarray, v: np.ndarray, target: float) -> float | None:
    """For a run that starts from standstill: the time from its last frame at rest
    (|v| < 0.01 m/s, or the run's start) to the first frame at ``target``."""
    if not abs(v[0]) < STANDSTILL:
        return None
    hit = np.nonzero(v >= target)[0]
    if not hit.size:
        return None
    rest = np.nonzero(np.abs(v[: hit[0]]) < 0.01)[0]
    start = float(t[rest[-1]]) if rest.size else 0.0
    return round(float(t[hit[0]]) - start, 3)


def path_length(s: RunSeries) -> float:
    """Σ|Δp| over the frames, from the odom origin (m)."""
    x, y = np.array([0.0, *s.x]), np.array([0.0, *s.y])
    return float(np.nansum(np.hypot(np.diff(x), np.diff(y))))  # a NaN frame adds nothing


def spin_time(s: RunSeries) -> float | None:
    """The first time the car is spinning (module docstring), or None."""
    t, vx, vy = np.array(s.t), np.array(s.vx), np.array(s.vy)
    moving = np.hypot(vx, vy) > SPIN_MIN_SPEED
    # β against the direction the run first moves in: a run driven in reverse has not spun
    first = np.nonzero(moving)[0]
    sense = 1.0 if not first.size or vx[first[0]] >= 0.0 else -1.0
    spinning = moving & (np.abs(np.arctan2(vy, sense * vx)) > SPIN_BETA)
    if np.max(np.abs(s.steer)) < 1e-6:  # a straight-line run: the heading must hold too
        yaw = np.unwrap(np.array(s.yaw))
        spinning |= np.abs(yaw - yaw[0]) > 0.5 * math.pi
    hit = np.nonzero(spinning)[0]
    return round(float(t[hit[0]]), 3) if hit.size else None


STEP_STEER_KEYS = ("yaw_response_time_s", "yaw_peak_response_time_s", "yaw_overshoot",
                   "yaw_rate_gain_1ps", "lateral_accel_gain_mps2_per_rad")


def step_steer_metrics(s: RunSeries) -> dict[str, float | None] | None:
    """ISO 7401 step-steer response, when the road-wheel angle δ is a step (from rest at 0 to a
    constant δ_s, held to the end for at least 1 s): with t₅₀ the time δ passes δ_s/2 and r_ss,
    a_y,ss the means over the last 0.5 s,

        response time       t(r first reaches 0.9·r_ss) − t₅₀           s
        peak response time  t(r peaks) − t₅₀                             s
        overshoot           (r_peak − r_ss)/r_ss                         -
        yaw-rate gain       r_ss/δ_s                                     1/s
        lateral-acc. gain   a_y,ss/δ_s (road-wheel angle, not the hand wheel's)  m/s²/rad
    """
    t, steer, r = np.array(s.t), np.array(s.steer), np.array(s.yaw_rate)
    ay = np.array(s.ay)
    if t.size < 10:
        return None
    final = float(np.mean(steer[t >= t[-1] - 0.5]))
    if abs(final) < 1e-4 or abs(steer[0]) > 0.02 * abs(final):
        return None
    reached = np.nonzero(np.abs(steer - final) <= 0.02 * abs(final))[0]
    if not reached.size or t[-1] - t[reached[0]] < 1.0:
        return None
    held = steer[reached[0]:]
    if np.max(np.abs(held - final)) > 0.02 * abs(final):
        return None  # not held: no step
    t50 = float(t[np.nonzero(np.abs(steer) >= 0.5 * abs(final))[0][0]])
    last = t >= t[-1] - 0.5
    r_ss, ay_ss = float(np.mean(r[last])), float(np.mean(ay[last]))
    if abs(r_ss) < 1e-6:
        return None
    after = t >= t50
    rel = r[after] / r_ss
    rise = np.nonzero(rel >= 0.9)[0]
    peak = int(np.argmax(rel))
    values = (round(float(t[after][rise[0]] - t50), 3) if rise.size else None,
              round(float(t[after][peak] - t50), 3), round(float(rel[peak] - 1.0), 4),
              round(r_ss / final, 4), round(ay_ss / final, 3))
    return dict(zip(STEP_STEER_KEYS, values, strict=True))


def _steady_circle(s: RunSeries) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The quasi-steady frames of a circle of slowly rising speed (ISO 4138, constant
    radius): those in the linear range 0.5 m/s² ≤ |a_y| ≤ 0.4 g whose path curvature r/v_x
    is within 2 % of the median (the driver's settling excluded); None unless they are at
    least 80 % of the linear-range frames and sweep at least 1 m/s². Returns (mask, a_y with
    the circle's sign, the sign)."""
    vx, r, ay = (np.array(a) for a in (s.vx, s.yaw_rate, s.ay))
    moving = vx > 2.0
    if np.count_nonzero(moving) < 50:
        return None
    curvature = np.where(moving, r / np.where(moving, vx, 1.0), 0.0)
    median = float(np.median(curvature[moving]))
    if abs(median) < 1e-4:
        return None
    side = math.copysign(1.0, median)  # left or right circle: a_y and δ share its sign
    a = side * ay
    linear = moving & (a >= 0.5) & (a <= 0.4 * 9.81)
    steady = linear & (np.abs(curvature / median - 1.0) <= 0.02)
    n = np.count_nonzero(steady)
    if n < 20 or n < 0.8 * np.count_nonzero(linear) or np.ptp(a[steady]) < 1.0:
        return None
    return steady, a, side


def understeer_gradient(s: RunSeries) -> float | None:
    """ISO 4138 constant-radius understeer gradient K in °/g, when the run is a circle of
    slowly rising speed: the slope of the road-wheel angle over the lateral acceleration,
    δ = L/R + K·a_y, fitted by least squares on the quasi-steady frames (:func:`_steady_circle`).
    Returns K·g·180/π."""
    found = _steady_circle(s)
    if found is None:
        return None
    steady, a, side = found
    slope = float(np.polyfit(a[steady], side * np.array(s.steer)[steady], 1)[0])
    return round(slope * 9.81 * 180.0 / math.pi, 3)


def roll_gradient(s: RunSeries) -> float | None:
    """The roll gradient in °/g on the same quasi-steady circle frames: the slope of the
    body's roll angle over the lateral acceleration (> 0: the body rolls out of the turn)."""
    found = _steady_circle(s) if len(s.roll) == len(s.t) else None
    if found is None:
        return None
    steady, a, side = found
    slope = float(np.polyfit(a[steady], side * np.array(s.roll)[steady], 1)[0])
    return round(slope * 9.81 * 180.0 / math.pi, 3)


# a tight turn: |δ| at least this (rad), at a steady speed within this share of its median
SCRUB_STEER, SCRUB_SPEED = 0.2, 0.1


def scrub_frames(s: RunSeries) -> np.ndarray:
    """The frames of steady tight turning: |δ| ≥ 0.2 rad and |v| within 10 % of the median
    speed of the steered frames (not the speeding up, which carries drive slip instead)."""
    steered = np.abs(np.array(s.steer)) >= SCRUB_STEER
    if not steered.any():
        return steered
    v = np.array(s.v)
    median = float(np.median(v[steered]))
    return steered & (np.abs(v - median) <= SCRUB_SPEED * median)


def turn_scrub(s: RunSeries, slip: np.ndarray) -> float | None:
    """The tyres' scrub in tight turns: mean |κ| over the wheels and the :func:`scrub_frames`
    (a parking or full-lock turn, where a bound driveline makes the wheels slip against each
    other). None without such frames."""
    turning = scrub_frames(s)
    if not turning.any():
        return None
    return round(float(np.mean(np.abs(slip[turning]))), 5)


def slip_energy(t: np.ndarray, torque: np.ndarray, slip: np.ndarray) -> float:
    """Friction energy (J) dissipated in the clutches: ∫ Σ |T·Δω| dt, trapezoidal over the
    frames (their rate, 100 Hz by default, not the plant's 1 kHz: a sampled figure);
    ``torque`` and ``slip`` one row per frame, one column per clutch (NaN counts as 0)."""
    if t.size < 2 or not torque.size:
        return 0.0
    power = np.sum(np.abs(np.nan_to_num(torque * slip)), axis=1)
    return float(np.trapezoid(power, t))


def peak_pack_temperature(s: RunSeries) -> float | None:
    """The hottest pack temperature of the run (°C), None if no frame carries one."""
    temperature = np.array(s.pack_temperature, dtype=float)
    if not np.any(np.isfinite(temperature)):
        return None
    return round(float(np.nanmax(temperature)), 2)


def kpi_summary(s: RunSeries) -> dict[str, object]:
    t = np.array(s.t)
    slip = np.array(s.slip).reshape(-1, 4)
    if not t.size:
        return {"finite": s.finite}
    vx = np.array(s.vx)
    front = slip[:, :2].mean(axis=1)
    rear = slip[:, 2:].mean(axis=1)
    rms, beta = yaw_tracking(s)
    rms_us, _ = yaw_tracking(s, s.understeer)
    spin = spin_time(s)
    return {
        "finite": s.finite,
        "distance_m": round(path_length(s), 3),
        "final_speed_mps": round(float(vx[-1]), 3),
        "mean_accel_mps2": round(float((vx[-1] - vx[0]) / max(t[-1], 1e-9)), 4),
        "peak_accel_mps2": round(float(np.max(s.ax)), 4),
        "time_0_50_kmh_s": _time_to(t, vx, 50 / 3.6),
        "time_0_100_kmh_s": _time_to(t, vx, 100 / 3.6),
        "spun": spin is not None,
        "spin_time_s": spin,
        "peak_front_slip": round(float(np.max(np.abs(slip[:, :2]))), 4),
        "peak_rear_slip": round(float(np.max(np.abs(slip[:, 2:]))), 4),
        "peak_slip_difference": round(float(np.max(np.abs(front - rear))), 4),
        "peak_yaw_rate_rps": round(float(np.max(np.abs(s.yaw_rate))), 4),
        "peak_coupling_torque_Nm": round(float(np.max(s.coupling_torque)), 3),
        "mean_abs_slip": round(float(np.mean(np.abs(slip))), 5),
        "turn_scrub": turn_scrub(s, slip),
        "yaw_rate_rms_error_rps": round(rms, 5),
        "yaw_rate_rms_error_understeer_rps": round(rms_us, 5),
        "yaw_peak_overshoot_understeer": yaw_peak_overshoot(s, s.understeer),
        "peak_sideslip_rad": round(beta, 5),
        "max_wheel_speed_rps": round(s.max_wheel_speed, 3),
        **(step_steer_metrics(s) or dict.fromkeys(STEP_STEER_KEYS)),
        "understeer_gradient_deg_per_g": understeer_gradient(s),
        "roll_gradient_deg_per_g": roll_gradient(s),
        "clutch_slip_energy_kJ": round(slip_energy(
            t, np.array(s.clutch_torque).reshape(-1, len(s.couplings)),
            np.array(s.clutch_slip).reshape(-1, len(s.couplings))) * 1e-3, 3)
        if s.couplings else 0.0,
        "peak_pack_temperature_C": peak_pack_temperature(s),
    }
