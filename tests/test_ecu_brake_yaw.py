"""Issue 12: brake yaw control (awd_ecu/control/brake_yaw.py), a stability controller braking
one wheel at a time, against the passive car and rear-axle torque vectoring, judged by the
analysis's own references (not the controller's)."""

from __future__ import annotations

import pytest

from awd_ecu.control.brake_yaw import BrakeYawStrategy
from awd_ecu.control.frame import SensorFrame
from awd_ecu.control.strategy import ActuatorRange
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from awd_plant.runner.series import RunSeries, yaw_peak_overshoot, yaw_tracking
from conftest import ROOT

CAL = ROOT / "config" / "ecu" / "brake_yaw.yaml"
P_MAX = 9e6
BRAKES = {f"brake_{w}": ActuatorRange(f"brake_{w}", "pressure", 0.0, P_MAX)
          for w in ("fl", "fr", "rl", "rr")}


def _strategy() -> BrakeYawStrategy:
    return BrakeYawStrategy.create("brake_yaw", BRAKES, {}, str(CAL))


def _held(strategy: BrakeYawStrategy, yaw_rate: float, steering: float = 0.05,
          speed: float = 20.0) -> dict[str, float]:
    w = speed / 0.3
    out: dict[str, float] = {}
    for k in range(30):
        out = strategy.step(SensorFrame(stamp=0.01 * (k + 1), wheel_speed=(w,) * 4,
                                        yaw_rate=yaw_rate, steering=steering,
                                        ay=speed * yaw_rate))
    return out


def test_understeer_brakes_the_inner_rear_and_oversteer_the_outer_front():
    """A left turn (δ = 0.05 rad at 20 m/s, r_ref = 0.22 rad/s): turning too little brakes the
    left rear, too much the right front; the pressure is the moment's: p = |M|·r/(B/2)/T_max
    ·p_max with M = k_p·(|e| − e_0), held past the rate limit."""
    s = _strategy()
    c = s.calibration
    under = _held(s, yaw_rate=0.20)
    e = s.reference - 0.20
    moment = min(c.kp * (e - c.deadband), c.max_moment)
    v = s.estimator.state.speed  # the second slowest wheel's ground speed at the CG
    assert v == pytest.approx(20.0 - 0.2 * 0.75, abs=0.02)
    assert s.reference == pytest.approx(v * 0.05 / (3.0 + c.reference_understeer * v * v))
    # the estimate still creeps by mm/s, so the PD's derivative adds a little: within 1 %
    assert s.moment == pytest.approx(moment, rel=0.01)
    assert under["brake_rl"] == pytest.approx(s.moment * 0.3 / 0.75 / c.brake_torque_rear
                                              * P_MAX, rel=1e-9)
    assert under["brake_fl"] == under["brake_fr"] == under["brake_rr"] == 0.0
    over = _held(_strategy(), yaw_rate=0.35)
    assert over["brake_fr"] > 0.0
    assert over["brake_fl"] == over["brake_rl"] == over["brake_rr"] == 0.0
    calm = _held(_strategy(), yaw_rate=s.reference + 0.5 * c.deadband)
    assert set(calm.values()) == {0.0}  # within the deadband: nothing


def test_the_side_slip_guard_yaws_the_car_to_shrink_its_side_slip():
    """Yaw rate on its reference (nothing for the PD to do) but the estimated body sliding
    (β̂ < −β_max in a left turn: the rear out to the right): dβ/dt ≈ a_y/v − r, so the guard
    asks for a negative yaw moment — the outer front (right) brake — never the inner rear,
    which would yaw the car further into the slide. Mirrored for a right turn."""
    for steer, wheel in ((0.05, "brake_fr"), (-0.05, "brake_fl")):
        s = _strategy()
        w = 20.0 / 0.3
        for k in range(300):
            r = s.reference  # on the reference: no yaw-rate error
            out = s.step(SensorFrame(stamp=0.01 * (k + 1), wheel_speed=(w,) * 4, yaw_rate=r,
                                     steering=steer, ay=0.0))
        beta = s.estimator.state.side_slip
        assert abs(beta) > s.calibration.beta_max and beta * steer < 0.0
        assert s.moment * beta > 0.0
        assert out[wheel] > 0.0
        assert sum(v > 0.0 for v in out.values()) == 1


def test_a_layout_without_the_wheel_brakes_is_refused():
    with pytest.raises(ValueError, match="needs the four wheel brakes, missing brake_rr"):
        BrakeYawStrategy.create("brake_yaw", {k: v for k, v in BRAKES.items()
                                              if k != "brake_rr"}, {}, str(CAL))


def _run(scenario: str, ecu: str) -> tuple[dict, RunSeries]:
    series = RunSeries()
    kpis = run_direct(load_scenario(scenario), layout="tv_rear", ecu=ecu, series=series)
    assert kpis["finite"] and kpis["refused_commands"] == 0
    return kpis, series


def test_brake_yaw_control_tracks_the_passive_reference_better_on_the_lane_change():
    """ISO 3888 double lane change on tv_rear (its torque-vectoring unit idle): against the
    passive car, the yaw-rate RMS error to the passive-understeer reference (recomputed from
    the series) is lower, with no more peak overshoot over that reference and no more side
    slip; the speed loss and the brake energy it costs are reported."""
    passive, ps = _run("double_lane_change", "passive")
    brake, bs = _run("double_lane_change", "brake_yaw")
    tv, _ = _run("double_lane_change", "torque_vectoring")
    err_p, beta_p = yaw_tracking(ps, ps.understeer)
    err_b, beta_b = yaw_tracking(bs, bs.understeer)
    assert brake["yaw_rate_rms_error_understeer_rps"] == pytest.approx(err_b, abs=1e-5)
    loss = passive["final_speed_mps"] - brake["final_speed_mps"]
    tv_err = tv["yaw_rate_rms_error_understeer_rps"]
    print(f"lane change: yaw error {err_p:.4f} → {err_b:.4f} rad/s (TV {tv_err:.4f}); peak "
          f"overshoot "
          f"{passive['yaw_peak_overshoot_understeer']} → "
          f"{brake['yaw_peak_overshoot_understeer']}; |β| {beta_p:.4f} → {beta_b:.4f}; speed "
          f"loss {loss:.3f} m/s; brakes {brake['energy']['brakes_kJ']} kJ, engine work "
          f"{brake['energy']['engine_work_kJ'] - passive['energy']['engine_work_kJ']:+.1f} kJ")
    assert err_b < 0.85 * err_p
    assert yaw_peak_overshoot(bs, bs.understeer) <= yaw_peak_overshoot(ps, ps.understeer)
    assert beta_b <= beta_p + 1e-3
    assert brake["energy"]["brakes_kJ"] > 1.0  # it did brake


def test_brake_yaw_control_on_the_step_steer_against_torque_vectoring():
    """ISO 7401 step steer: brake yaw control lowers the passive-reference error without more
    overshoot than the passive car; torque vectoring, tuned to a neutral-steer target, is
    reported beside it (it tracks the neutral reference, at the cost of overshoot)."""
    passive, _ = _run("step_steer", "passive")
    brake, _ = _run("step_steer", "brake_yaw")
    tv, _ = _run("step_steer", "torque_vectoring")
    for name, k in (("passive", passive), ("brake_yaw", brake), ("torque_vectoring", tv)):
        print(f"step steer {name}: error (understeer ref) "
              f"{k['yaw_rate_rms_error_understeer_rps']}, (neutral) "
              f"{k['yaw_rate_rms_error_rps']}; overshoot {k['yaw_overshoot']}; response "
              f"{k['yaw_response_time_s']} s; rear slip {k['peak_rear_slip']}")
    assert (brake["yaw_rate_rms_error_understeer_rps"]
            < passive["yaw_rate_rms_error_understeer_rps"])
    assert brake["yaw_overshoot"] <= passive["yaw_overshoot"]
