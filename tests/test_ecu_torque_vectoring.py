"""Torque vectoring on the rear-axle left/right layout against the passive car: the yaw-rate
RMS error against the reference is at least 30 % lower on the step steer and the double lane
change, with the side slip bounded; on tv_tc (front/rear biasing, far less yaw authority) it
may not beat the passive car, but then the README must say so."""

from __future__ import annotations

import functools
import math
import re

import pytest

from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from awd_plant.runner.series import RunSeries, yaw_tracking
from conftest import ROOT

SCENARIOS = ("step_steer", "double_lane_change")
# the honest handling KPIs (README, strategy comparison): tracking of the passive car's own
# response, the peak yaw over its reference's peak, and the side slip — lower is better
HONEST = ("yaw_rate_rms_error_understeer_rps", "yaw_peak_overshoot_understeer",
          "peak_sideslip_rad")
# the README's statement of the limitation (its first paragraph, "Known limitations")
LIMITATION = re.compile(r"limitations:\s+front/rear torque vectoring on\s+`tv_tc`[^.]{0,80}"
                        r"does\s+not\s+help")


@functools.cache
def _run(scenario: str, layout: str, ecu: str) -> tuple[dict, RunSeries]:
    """The full-length direct run's KPIs and series (each run once per session)."""
    s = RunSeries()
    kpis = run_direct(load_scenario(scenario), layout=layout, ecu=ecu, series=s)
    assert kpis["finite"]
    return kpis, s


def _yaw_error(scenario: str, layout: str, ecu: str) -> tuple[float, float]:
    """(RMS yaw-rate error against r_ref = v·δ/L capped at g/v, peak |side slip|)."""
    kpis, s = _run(scenario, layout, ecu)
    assert kpis["yaw_rate_rms_error_rps"] == pytest.approx(yaw_tracking(s)[0], abs=1e-5)
    return yaw_tracking(s)


@pytest.mark.parametrize("scenario", SCENARIOS)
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


def test_torque_vectoring_on_tv_tc_is_not_worse_than_passive_unless_the_readme_says_so():
    """On tv_tc, torque vectoring worse than the passive car by any honest KPI on the step
    steer or the lane change must be a stated limitation of the README; once it is no worse
    anywhere, the statement must go (this fails either way the two disagree)."""
    worse = []
    for scenario in SCENARIOS:
        passive, _ = _run(scenario, "tv_tc", "passive")
        tv, _ = _run(scenario, "tv_tc", "torque_vectoring")
        worse += [f"{scenario} {kpi} {tv[kpi]:g} vs passive {passive[kpi]:g}" for kpi in HONEST
                  if tv[kpi] is not None and passive[kpi] is not None and tv[kpi] > passive[kpi]]
    print("tv_tc torque vectoring worse than passive:", "; ".join(worse) or "nowhere")
    said = LIMITATION.search((ROOT / "README.md").read_text(encoding="utf-8")) is not None
    if worse:
        assert said, ("torque vectoring on tv_tc is worse than the passive car ("
                      + "; ".join(worse) + ") and the README's known limitations do not say so")
    else:
        assert not said, "torque vectoring on tv_tc is no longer worse: the README still says so"
