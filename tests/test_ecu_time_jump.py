"""A restarted plant (sim time jumping back) against one running ECU core: the replayed run
is answered exactly as the first time; the fault log's rate limit."""

from __future__ import annotations

import pytest

from awd_ecu.control.core import EcuCore
from awd_ecu.control.fault_log import FaultLog
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from conftest import ROOT

HALDEX = str(ROOT / "config" / "ecu" / "haldex.yaml")


@pytest.fixture(scope="module")
def frames():
    """The ECU's input frames of 3 s of mu_transition on the haldex layout (a direct run)."""
    seen = []
    original = EcuCore.answer_direct
    EcuCore.answer_direct = lambda self, frame: (seen.append(frame), original(self, frame))[1]
    try:
        run_direct(load_scenario("mu_transition"), layout="haldex", ecu="haldex",
                   duration=3.0, calibration=HALDEX)
    finally:
        EcuCore.answer_direct = original
    return seen


def _pass(core, frames):
    answers, diagnostics = [], []
    for frame in frames:
        answers.append(core.answer_direct(frame))
        diagnostic = core.diagnostic(frame.stamp)
        if diagnostic is not None:
            diagnostics.append((frame.stamp, diagnostic))
    return answers, diagnostics


@pytest.mark.parametrize("reset_thermal", [False, True])
def test_the_same_frames_twice_are_answered_bit_identically(frames, reset_thermal):
    """The user's case: the same 3 s replayed; the second pass's commands used to differ by
    up to 1.31 MPa and no diagnostics came until the first pass's last report's time."""
    core = EcuCore("haldex", {"haldex": ("pressure", 0.0, 3e6)}, None, HALDEX,
                   reset_thermal=reset_thermal)
    first, first_diag = _pass(core, frames)
    heated = core.strategy.thermal.temperature
    second, second_diag = _pass(core, frames)
    assert max(a["haldex"] for a in first) > 1e5  # the coupling did engage
    assert second == first  # every command, bit for bit
    assert core.restarts == 1
    assert [t for t, _ in second_diag] == [t for t, _ in first_diag]
    assert [d.message for _, d in second_diag] == [d.message for _, d in first_diag]
    if reset_thermal:  # then even the temperatures reported are the first pass's
        assert [d.values for _, d in second_diag] == [d.values for _, d in first_diag]
    else:  # the pack kept its heat (physics), reported as such
        assert heated > core.strategy.thermal.params.ambient
        assert (second_diag[0][1].values["clutch_temperature_C"]
                != first_diag[0][1].values["clutch_temperature_C"])
    restarts = [(level, line) for level, line in core.notices(frames[-1].stamp)
                if "jumped back" in line]
    assert restarts == [(1, "sim time jumped back from 3.000 s to 0.010 s: the plant "
                            "restarted; the ECU starts again (clutch temperatures "
                            f"{'reset' if reset_thermal else 'kept'})")]  # a warning


def test_a_frame_less_than_a_second_back_is_still_out_of_order(frames):
    core = EcuCore("haldex", {"haldex": ("pressure", 0.0, 3e6)}, None, HALDEX)
    _pass(core, frames[:150])
    core.answer_direct(frames[60])  # 0.89 s back: a late frame, E111, no restart
    assert core.restarts == 0 and "E111" in core.monitor.faults


def test_a_flapping_fault_gives_at_most_one_line_per_second_and_ends_on_its_state():
    log = FaultLog()
    lines = []
    for k in range(100):  # on and off every 10 ms for 1 s of sim time
        t = 0.01 * (k + 1)
        states = {"E107": (1, "E107 implausible wheel_fl speed")} if k % 2 == 0 else {}
        lines += log.update(t, states)
    assert lines == [(1, "E107 implausible wheel_fl speed")]
    # the interval over, the code's state (cleared at t = 1.0) is logged with the count
    lines = log.update(1.02, {})
    assert lines == [(0, "E107 cleared (99 changes since its last line)")]
    assert log.update(1.03, {}) == []
