"""Torque vectoring on the rear-axle left/right layout against the passive car: the yaw-rate
RMS error against the reference is at least 30 % lower on the step steer and the double lane
change, with the side slip bounded; the same figures on tv_tc are reported."""

from __future__ import annotations

import math

import numpy as np
import pytest

from awd_plant.config import load_scenario
from awd_plant.headless import RunSeries, run_direct

WHEELBASE = 3.0


def _yaw_error(scenario: str, layout: str, ecu: str) -> tuple[float, float]:
    """(RMS of r_ref − r over the run, peak |side slip|) with r_ref = v·δ/L capped at g/v."""
    s = RunSeries()
    kpis = run_direct(load_scenario(scenario), layout=layout, ecu=ecu, series=s)
    assert kpis["finite"]
    v, steer, r = np.array(s.v), np.array(s.steer), np.array(s.yaw_rate)
    cap = 9.81 / np.maximum(v, 1.0)
    reference = np.clip(v * steer / WHEELBASE, -cap, cap)
    beta = np.arctan2(np.array(s.vy), np.maximum(v, 0.1))
    return float(np.sqrt(np.mean((reference - r) ** 2))), float(np.max(np.abs(beta)))


@pytest.mark.parametrize("scenario", ["step_steer", "double_lane_change"])
def test_torque_vectoring_cuts_the_yaw_rate_error(scenario):
    passive, beta_p = _yaw_error(scenario, "tv_rear", "passive")
    tv, beta_tv = _yaw_error(scenario, "tv_rear", "torque_vectoring")
    tc_passive, _ = _yaw_error(scenario, "tv_tc", "passive")
    tc, _ = _yaw_error(scenario, "tv_tc", "torque_vectoring")
    print(f"{scenario}: tv_rear RMS {passive:.4f} → {tv:.4f} rad/s "
          f"({100 * (1 - tv / passive):.0f} % lower), |β| ≤ {beta_tv:.3f} rad "
          f"(passive {beta_p:.3f}); tv_tc {tc_passive:.4f} → {tc:.4f} "
          f"({100 * (1 - tc / tc_passive):.0f} %)")
    assert tv < 0.7 * passive
    assert beta_tv < 0.1 and beta_tv <= beta_p + 0.02  # side slip bounded
    assert math.isfinite(tc)
