"""A run's time series, one entry per control tick, and the KPIs computed from it.

:func:`record_frame` appends a sensor frame; :func:`kpi_summary` gives the run's key figures
(distance m, speeds m/s, accelerations m/s², slips, yaw rate rad/s, coupling torque N·m ...),
the same from every transport and from a recorded bag (awd_tools.bags.analysis).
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
    v: list[float] = field(default_factory=list)
    ax: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    yaw_rate: list[float] = field(default_factory=list)
    slip: list[list[float]] = field(default_factory=list)
    coupling_torque: list[float] = field(default_factory=list)  # largest |T| of the couplings
    steer: list[float] = field(default_factory=list)  # mean road-wheel angle, rad
    vy: list[float] = field(default_factory=list)
    finite: bool = True
    max_wheel_speed: float = 0.0
    wheelbase: float = 3.0  # m, for the yaw-rate reference


def yaw_tracking(s: RunSeries) -> tuple[float, float]:
    """(RMS of r_ref − r in rad/s, peak |side slip β| in rad) over the run.

    r_ref = v·δ/L, the neutral-steer yaw rate of the steering input, capped at the dry-road
    limit g/v (μ = 1): a fixed yardstick for every layout and ECU, independent of any ECU's own
    estimates. β = atan2(v_y, v_x) with v_x ≈ v (REP-103: positive to the left).
    """
    v, steer, r = np.array(s.v), np.array(s.steer), np.array(s.yaw_rate)
    cap = 9.81 / np.maximum(v, 1.0)
    reference = np.clip(v * steer / s.wheelbase, -cap, cap)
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
    # the frame's driveline torques are 0 for the shafts, the engine's brake torque and the
    # transmitted torque of each coupling: the largest magnitude but the engine's is the most
    # loaded coupling's
    s.coupling_torque.append(max((abs(t) for n, t in zip(f.driveline_names, f.driveline_torque,
                                                         strict=True) if n != ENGINE),
                                 default=0.0))
    # NaN and ±inf survive a sum, so one test covers every value
    s.finite = s.finite and math.isfinite(f.vx + f.vy + f.yaw_rate + sum(f.wheel_speed)
                                          + sum(f.slip_ratio))
    s.max_wheel_speed = max(s.max_wheel_speed, *f.wheel_speed, -min(f.wheel_speed))


def _time_to(t: np.ndarray, v: np.ndarray, target: float) -> float | None:
    hit = np.nonzero(v >= target)[0]
    return round(float(t[hit[0]]), 3) if hit.size else None


def kpi_summary(s: RunSeries) -> dict[str, object]:
    t, v = np.array(s.t), np.array(s.v)
    slip = np.array(s.slip).reshape(-1, 4)
    if not t.size:
        return {"finite": s.finite}
    front = slip[:, :2].mean(axis=1)
    rear = slip[:, 2:].mean(axis=1)
    rms, beta = yaw_tracking(s)
    return {
        "finite": s.finite,
        "distance_m": round(float(s.x[-1]), 3),
        "final_speed_mps": round(float(v[-1]), 3),
        "mean_accel_mps2": round(float((v[-1] - v[0]) / max(t[-1], 1e-9)), 4),
        "peak_accel_mps2": round(float(np.max(s.ax)), 4),
        "time_0_50_kmh_s": _time_to(t, v, 50 / 3.6),
        "time_0_100_kmh_s": _time_to(t, v, 100 / 3.6),
        "peak_front_slip": round(float(np.max(np.abs(slip[:, :2]))), 4),
        "peak_rear_slip": round(float(np.max(np.abs(slip[:, 2:]))), 4),
        "peak_slip_difference": round(float(np.max(np.abs(front - rear))), 4),
        "peak_yaw_rate_rps": round(float(np.max(np.abs(s.yaw_rate))), 4),
        "peak_coupling_torque_Nm": round(float(np.max(s.coupling_torque)), 3),
        "mean_abs_slip": round(float(np.mean(np.abs(slip))), 5),
        "yaw_rate_rms_error_rps": round(rms, 5),
        "peak_sideslip_rad": round(beta, 5),
        "max_wheel_speed_rps": round(s.max_wheel_speed, 3),
    }
