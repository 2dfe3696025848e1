"""The run KPIs (awd_plant/runner/series.py) on series with known answers: path length of a
circle, times from standstill only, signed speed, the spin flag, ISO 7401 step-steer metrics of
a second-order yaw response, the ISO 4138 understeer gradient of a circle; and the CLI's JSON
(no NaN) and baseline change (none against a near-zero baseline)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from awd_plant.runner.series import (
    RunSeries,
    kpi_summary,
    path_length,
    roll_gradient,
    spin_time,
    step_steer_metrics,
    turn_scrub,
    understeer_gradient,
    yaw_peak_overshoot,
)
from awd_tools.cli.tables import percent_change, to_json

DT = 0.01


def series(t: np.ndarray, vx: np.ndarray, *, vy=None, x=None, y=None, yaw=None, r=None,
           ay=None, steer=None) -> RunSeries:
    zero = np.zeros_like(t)
    vy = zero if vy is None else vy
    s = RunSeries(t=list(t), v=list(np.hypot(vx, vy)), ax=list(zero),
                  x=list(np.cumsum(vx) * DT if x is None else x), yaw_rate=list(zero if r is None
                                                                                else r),
                  slip=[[0.0] * 4 for _ in t], coupling_torque=list(zero),
                  steer=list(zero if steer is None else steer), vy=list(vy), vx=list(vx),
                  y=list(zero if y is None else y), yaw=list(zero if yaw is None else yaw),
                  ay=list(zero if ay is None else ay))
    return s


def test_distance_is_the_path_length_of_a_circle():
    radius, speed = 40.0, 10.0
    t = np.arange(1, 2001) * DT  # 20 s: 200 m, 0.796 laps
    angle = speed / radius * t
    s = series(t, np.full_like(t, speed), x=radius * np.sin(angle),
               y=radius * (1.0 - np.cos(angle)), yaw=angle)
    assert path_length(s) == pytest.approx(speed * t[-1], rel=1e-4)
    assert kpi_summary(s)["distance_m"] == pytest.approx(200.0, rel=1e-4)
    s.x[500] = math.nan  # one bad frame costs its two steps, not the figure
    assert path_length(s) == pytest.approx(speed * t[-1], rel=2e-2)
    # displacement would be the chord, far shorter
    assert math.hypot(s.x[-1], s.y[-1]) < 0.8 * 200.0


def test_launch_times_only_from_standstill_and_speed_signed_along_the_heading():
    t = np.arange(1, 1001) * DT
    launch = kpi_summary(series(t, 2.0 * t))  # 2 m/s²
    assert launch["time_0_50_kmh_s"] == pytest.approx(50 / 3.6 / 2.0, abs=DT)
    assert launch["time_0_100_kmh_s"] is None  # never reached (20 m/s at 10 s)
    rolling = kpi_summary(series(t, 22.0 + 0.5 * t))
    assert rolling["time_0_50_kmh_s"] is None and rolling["time_0_100_kmh_s"] is None
    backwards = kpi_summary(series(t, -1.0 * t))
    assert backwards["final_speed_mps"] == pytest.approx(-10.0)
    assert backwards["mean_accel_mps2"] == pytest.approx(-1.0, rel=1e-2)
    assert backwards["spun"] is False  # driven in reverse: no spin
    # 2 s at rest before the launch do not count
    waiting = kpi_summary(series(t, np.where(t > 2.0, 2.0 * (t - 2.0), 0.0)))
    assert waiting["time_0_50_kmh_s"] == pytest.approx(50 / 3.6 / 2.0, abs=2 * DT)
    # a forward run that ends going backwards has spun
    turned = kpi_summary(series(t, 10.0 - 2.0 * t))
    assert turned["spun"] is True and turned["spin_time_s"] == pytest.approx(5.5, abs=DT)


def test_a_spin_is_flagged_at_the_time_the_side_slip_passes_half_a_radian():
    t = np.arange(1, 1001) * DT
    beta = 0.1 * t  # rad: 0.5 at 5 s
    speed = 10.0
    s = series(t, speed * np.cos(beta), vy=speed * np.sin(beta), steer=np.full_like(t, 0.01))
    assert spin_time(s) == pytest.approx(5.0, abs=DT)
    kpis = kpi_summary(s)
    assert kpis["spun"] is True and kpis["spin_time_s"] == pytest.approx(5.0, abs=DT)
    calm = kpi_summary(series(t, np.full_like(t, speed), vy=np.full_like(t, 0.3)))
    assert calm["spun"] is False and calm["spin_time_s"] is None


def test_a_straight_run_whose_heading_turns_past_90_degrees_has_spun():
    t = np.arange(1, 1001) * DT
    yaw = 0.3 * t  # rad: π/2 at 5.24 s, with no steering input
    s = series(t, np.full_like(t, 0.5), yaw=yaw)  # slow: the side slip test is off
    # deviation from the first frame's heading (0.3 rad/s × 0.01 s)
    assert spin_time(s) == pytest.approx((0.5 * math.pi + yaw[0]) / 0.3, abs=DT)


def second_order(t, zeta, omega):
    wd = omega * math.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2)
                                            * np.sin(wd * t))


def test_step_steer_metrics_of_a_second_order_yaw_response():
    """r(t) = r_ss·(unit step response of ζ = 0.5, ω_n = 8 rad/s) from the steering step at
    t₅₀ = 1 s: overshoot exp(−πζ/√(1−ζ²)) = 16.3 %, peak at π/ω_d, and the 90 % rise time
    found by bisection on the analytic response."""
    zeta, omega, delta, r_ss, ay_ss = 0.5, 8.0, 0.04, 0.28, 6.2
    t = np.arange(1, 501) * DT
    steer = np.where(t >= 1.0, delta, 0.0)
    tau = np.clip(t - 1.0, 0.0, None)
    resp = second_order(tau, zeta, omega)
    s = series(t, np.full_like(t, 22.0), r=r_ss * resp, ay=ay_ss * resp, steer=steer)
    m = step_steer_metrics(s)
    wd = omega * math.sqrt(1 - zeta**2)
    lo, hi = 0.0, math.pi / wd
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if second_order(np.array([mid]), zeta, omega)[0] < 0.9 else (lo, mid)
    assert m["yaw_overshoot"] == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                               abs=2e-3)
    assert m["yaw_peak_response_time_s"] == pytest.approx(math.pi / wd, abs=DT)
    assert m["yaw_response_time_s"] == pytest.approx(hi, abs=DT)
    assert m["yaw_rate_gain_1ps"] == pytest.approx(r_ss / delta, rel=1e-3)
    assert m["lateral_accel_gain_mps2_per_rad"] == pytest.approx(ay_ss / delta, rel=1e-3)
    assert {k: kpi_summary(s)[k] for k in m} == m  # the run's KPIs are these
    assert step_steer_metrics(series(t, np.full_like(t, 22.0), steer=0.04 * t)) is None  # ramp


def test_understeer_gradient_of_a_constant_radius_circle():
    """δ = L/R + K·a_y with K = 2 °/g, speed rising on R = 40 m, after a settling transient
    in which the driver's path curvature wanders: K is recovered."""
    wheelbase, radius, k_deg_g = 3.0, 40.0, 2.0
    k = k_deg_g * math.pi / 180.0 / 9.81  # rad per m/s²
    t = np.arange(1, 6001) * DT
    vx = 5.0 + 0.25 * t
    curvature = (1.0 / radius) * (1.0 + 0.2 * np.exp(-t) * np.sin(5.0 * t))  # settling
    ay = vx**2 * curvature
    s = series(t, vx, r=vx * curvature, ay=ay, steer=wheelbase / radius + k * ay)
    assert understeer_gradient(s) == pytest.approx(k_deg_g, rel=1e-3)
    assert kpi_summary(s)["understeer_gradient_deg_per_g"] == pytest.approx(k_deg_g, rel=1e-3)
    right = series(t, vx, r=-vx * curvature, ay=-ay, steer=-(wheelbase / radius + k * ay))
    assert understeer_gradient(right) == pytest.approx(k_deg_g, rel=1e-3)
    straight = series(t, vx)
    assert understeer_gradient(straight) is None


def test_json_has_null_for_non_finite_values():
    text = to_json({"a": math.nan, "b": [1.0, math.inf], "c": {"d": -math.inf}, "e": 2})
    assert json.loads(text) == {"a": None, "b": [1.0, None], "c": {"d": None}, "e": 2}
    assert "NaN" not in text and "Infinity" not in text


def test_no_change_in_percent_against_a_near_zero_baseline():
    assert percent_change(53.0, 105.2) == "-49.6 %"
    assert percent_change(53.0, 2.77e-2) == "n/a"  # an undriven axle's slip against a spinning one
    assert percent_change(0.0, 0.0) == "+0.0 %"
    assert percent_change(1.0, None) == "" and percent_change(True, 1.0) == ""


def test_the_yaw_error_against_the_cars_own_understeer_reference():
    """A car that follows r = v·δ/(L + K·v²) exactly: zero error against the K yardstick,
    and against the neutral one the difference between the two references."""
    wheelbase, k_us = 3.0, 0.0033
    t = np.arange(1, 501) * DT
    v = np.full_like(t, 22.0)
    steer = np.where(t > 1.0, 0.04, 0.0)
    r = v * steer / (wheelbase + k_us * v * v)
    s = series(t, v, r=r, steer=steer)
    s.wheelbase, s.understeer = wheelbase, k_us
    kpis = kpi_summary(s)
    assert kpis["yaw_rate_rms_error_understeer_rps"] == pytest.approx(0.0, abs=1e-12)
    neutral = v * steer / wheelbase
    assert kpis["yaw_rate_rms_error_rps"] == pytest.approx(
        float(np.sqrt(np.mean((neutral - r) ** 2))), rel=1e-3)


def test_roll_gradient_of_a_constant_radius_circle():
    """Roll φ = k·a_y on the circle of the understeer test: k is recovered in °/g, through
    kpi_summary too."""
    wheelbase, radius, k_deg_g = 3.0, 40.0, 4.5
    t = np.arange(1, 6001) * DT
    vx = 5.0 + 0.25 * t
    ay = vx**2 / radius
    s = series(t, vx, r=vx / radius, ay=ay, steer=np.full_like(t, wheelbase / radius))
    s.roll = list(k_deg_g * math.pi / 180.0 / 9.81 * ay)
    assert roll_gradient(s) == pytest.approx(k_deg_g, rel=1e-3)
    assert kpi_summary(s)["roll_gradient_deg_per_g"] == pytest.approx(k_deg_g, rel=1e-3)
    s.roll = s.roll[:-1]  # a series without a roll per frame has none
    assert roll_gradient(s) is None


def test_turn_scrub_is_the_mean_slip_of_the_steady_tight_turn():
    """|κ| = 0.02 on every wheel while turning at full lock at a steady 2 m/s, 0.5 while
    speeding up to it and 0 while straight: only the steady turn counts."""
    t = np.arange(1, 1001) * DT
    v = np.where(t < 2.0, t, 2.0)
    steer = np.where(t > 1.0, 0.5, 0.0)
    s = series(t, v, steer=steer)
    scrub = np.where((steer > 0.2) & (v >= 1.8), 0.02, 0.0)
    scrub = np.where((steer > 0.2) & (v < 1.8), 0.5, scrub)
    s.slip = [[k, -k, k, -k] for k in scrub]
    slip = np.array(s.slip)
    assert turn_scrub(s, slip) == pytest.approx(0.02, abs=1e-9)
    assert kpi_summary(s)["turn_scrub"] == pytest.approx(0.02, abs=1e-5)
    assert turn_scrub(series(t, v), slip) is None


def test_yaw_peak_overshoot_against_the_passive_reference():
    """The yaw rate peaks 30 % above the reference's peak: 0.3, through kpi_summary too."""
    wheelbase, k_us = 3.0, 0.0033
    t = np.arange(1, 501) * DT
    v = np.full_like(t, 22.0)
    steer = np.where(t > 1.0, 0.04, 0.0)
    reference = v * steer / (wheelbase + k_us * v * v)
    r = reference * (1.0 + 0.3 * np.exp(-((t - 1.5) / 0.1) ** 2))
    s = series(t, v, r=r, steer=steer)
    s.wheelbase, s.understeer = wheelbase, k_us
    assert yaw_peak_overshoot(s, k_us) == pytest.approx(0.3, abs=1e-3)
    assert kpi_summary(s)["yaw_peak_overshoot_understeer"] == pytest.approx(0.3, abs=1e-3)
    assert yaw_peak_overshoot(series(t, v, r=r), k_us) is None  # no steering


@pytest.mark.parametrize("engine_at", [0, 2, None])
def test_record_frame_reads_the_couplings_by_name_and_leaves_the_engine_out(engine_at):
    """The coupling torque per frame is the largest |T| of the driveline entries but the
    engine's (which here is larger), and each coupling's torque and slip is the entry of its
    name, wherever the frames put them, in the series' order of couplings."""
    from awd_plant.runner.frame import Frame  # noqa: PLC0415
    from awd_plant.runner.series import record_frame  # noqa: PLC0415

    s = RunSeries(couplings=["rear", "front"])
    for k, layout in enumerate((["prop", "front", "rear"], ["rear", "prop", "front", "axle"])):
        names = list(layout)
        torques = [{"front": -40.0, "rear": 30.0 + k}.get(n, 0.0) for n in names]
        speeds = [{"front": 1.5, "rear": -2.5}.get(n, 9.0) for n in names]
        if engine_at is not None:
            names.insert(engine_at, "engine")
            torques.insert(engine_at, 500.0)
            speeds.insert(engine_at, 300.0)
        record_frame(s, Frame(0.01 * (k + 1), [0.0] * 4, [10.0] * 4, None, [0.0] * 4, None,
                              0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 0.0, names, speeds, torques,
                              0.0, 0.0, 0.0))
    assert s.coupling_torque == [40.0, 40.0]
    assert s.clutch_torque == [[30.0, -40.0], [31.0, -40.0]]
    assert s.clutch_slip == [[-2.5, 1.5], [-2.5, 1.5]]
