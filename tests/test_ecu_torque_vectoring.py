"""Torque vectoring on the rear-axle left/right layout against the passive car: the yaw-rate
RMS error against the reference is at least 30 % lower on the step steer and the double lane
change, with the side slip bounded; the same figures on tv_tc are reported."""

from __future__ import annotations

import math

import pytest

from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from awd_plant.runner.series import RunSeries, yaw_tracking


def _yaw_error(scenario: str, layout: str, ecu: str) -> tuple[float, float]:
    """(RMS yaw-rate error against r_ref = v·δ/L capped at g/v, peak |side slip|)."""
    s = RunSeries()
    kpis = run_direct(load_scenario(scenario), layout=layout, ecu=ecu, series=s)
    assert kpis["finite"]
    assert kpis["yaw_rate_rms_error_rps"] == pytest.approx(yaw_tracking(s)[0], abs=1e-5)
    return yaw_tracking(s)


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
