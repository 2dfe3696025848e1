"""Hostile inputs through the ECU core (no ROS): poisoned wheel readings, stamps from the future
or going backwards, non-finite and out-of-range values into the thermal model and the
estimator; and the stale-input detection pinned to its configured time for every stale code,
on the message path the ROS node uses (:meth:`EcuCore.answer_values`) and the direct one.

Each test reproduces an attack of issue 13 and asserts its outcome: the clutch temperature
estimate stays physical, the coupling resumes, the fault code is raised, and the stale checks
still fire at their pinned time afterwards."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from awd_ecu.control.core import EcuCore
from awd_ecu.control.estimation import ESTIMATE_FAULT, Estimator, VehicleModel
from awd_ecu.control.frame import TOPICS, WHEELS, SensorFrame
from awd_ecu.control.hang_on import HangOnStrategy
from awd_ecu.control.safety import CODES, OUT_OF_ORDER
from awd_ecu.control.strategy import ActuatorRange
from awd_ecu.control.thermal import THERMAL_FAULT, ClutchThermal, ThermalParams
from conftest import ROOT

PERIOD = 0.01  # s, the control period the frames come at
TIMEOUT = 0.05  # s: the stale-input timeout the README states (written out, not read back)
V = 10.0  # m/s
OMEGA = V / 0.3  # rad/s
HALDEX = {"haldex": ("pressure", 0.0, 3e6)}
# every stale code: one per sensor topic the ECU reads (frame.TOPICS), E102/E103 retired
STALE = {"wheel_speed_sensors": "E101", "imu_sensor": "E104", "bus": "E105", "driver": "E106"}


def _core() -> EcuCore:
    return EcuCore("haldex", HALDEX, None, str(ROOT / "config" / "ecu" / "haldex.yaml"))


def _frame(k: int, wheels=(1.3 * OMEGA, 1.3 * OMEGA, OMEGA, OMEGA)) -> SensorFrame:
    """Frame k of a launch on ice: the front axle 30 % ahead, full throttle (the coupling
    engaged), stamped (k + 1) control periods."""
    return SensorFrame(stamp=PERIOD * (k + 1), wheel_speed=tuple(wheels), throttle=1.0, ax=3.0,
                       engine_request=200.0)


def _time(t: float) -> SimpleNamespace:
    """A builtin_interfaces/Time; a non-finite t (no message can carry one) reads 0."""
    if not math.isfinite(t):
        return SimpleNamespace(sec=0, nanosec=0)
    sec = math.floor(t)
    return SimpleNamespace(sec=sec, nanosec=round((t - sec) * 1e9))


def _messages(t: float, wheels=(1.3 * OMEGA, 1.3 * OMEGA, OMEGA, OMEGA)) -> dict:
    """One tick's messages, with the fields the ROS messages have (frame.frame_from_messages
    reads them by name)."""
    header = SimpleNamespace(stamp=_time(t))
    return {
        "wheel_speed_sensors": SimpleNamespace(header=header, name=list(WHEELS),
                                               velocity=list(wheels)),
        "imu_sensor": SimpleNamespace(header=header,
                                      angular_velocity=SimpleNamespace(z=0.0),
                                      linear_acceleration=SimpleNamespace(x=3.0, y=0.0)),
        "bus": SimpleNamespace(header=header, name=["steering", "gear", "abs", "engine",
                                                    "engine_request"],
                               position=[0.0, 1.0, 0.0, 0.0, 0.0],
                               velocity=[0.0, 0.0, 0.0, 300.0, 0.0],
                               effort=[0.0, 0.0, 0.0, 200.0, 200.0]),
        "driver": SimpleNamespace(header=header, name=["throttle", "brake"],
                                  position=[1.0, 0.0]),
    }


def test_the_stale_codes_are_one_per_sensor_topic():
    """The monitor checks every topic the ECU reads, each with its own code: a topic dropped
    from the check (as odometry once was) fails here."""
    assert set(TOPICS) == set(STALE)
    assert CODES == STALE


# --- poisoned wheel readings -------------------------------------------------------------

@pytest.mark.parametrize("poisoned", [(0,), (0, 1)], ids=["one wheel", "both front wheels"])
def test_huge_finite_wheel_readings_never_reach_the_strategy(poisoned):
    """Two frames with 1e30 rad/s on the wheel(s): the substitute is the last *plausible*
    reading (or the axle partner), so the clutch temperature estimate stays physical (it
    reached 2e27 °C when the substitute was the previous finite reading), the coupling
    resumes at once and the faults are raised while it lasts and cleared after."""
    core = _core()
    for k in range(100):
        core.decide(_frame(k))
    engaged = core.last["haldex"]
    temperature = core.strategy.thermal.temperature
    assert engaged > 1e6
    for k in range(100, 102):
        wheels = [1e30 if i in poisoned else w for i, w in enumerate(_frame(k).wheel_speed)]
        core.decide(_frame(k, wheels))
        assert set(core.monitor.faults) == ({"E107"} if len(poisoned) == 1 else {"E108"})
    assert core.strategy.thermal.temperature < temperature + 1.0  # °C: 20 ms of slip
    for k in range(102, 130):
        core.decide(_frame(k))
    assert core.monitor.faults == {} and core.mode == "normal"
    assert core.strategy.thermal.temperature < 60.0
    assert core.last["haldex"] == pytest.approx(engaged, rel=0.05)  # the coupling resumed
    assert core.status["derating"] == 1.0


def test_a_spike_is_never_the_reference_the_next_reading_is_judged_by():
    """After a 1e30 rad/s spike, the next reading is judged against the last plausible one:
    no jump is flagged for the wheel coming back."""
    core = _core()
    for k in range(10):
        core.decide(_frame(k))
    core.decide(_frame(10, (1e30, 1.3 * OMEGA, OMEGA, OMEGA)))
    assert "E107" in core.monitor.faults
    core.decide(_frame(11))
    assert core.monitor.faults == {}


def test_a_real_step_is_accepted_once_the_time_since_the_last_plausible_reading_allows_it():
    """A wheel that really steps by 60 rad/s (6000 rad/s² over one period, beyond the 5000
    bound) is flagged, then accepted when 60 rad/s fits in the time since its last plausible
    reading (12 ms at 5000 rad/s²): flagged, not latched."""
    core = _core()
    for k in range(10):
        core.decide(_frame(k, (OMEGA,) * 4))
    stepped = (OMEGA + 60.0, OMEGA, OMEGA, OMEGA)
    core.decide(_frame(10, stepped))
    assert "jump of +60.0 rad/s in 10 ms" in core.monitor.faults["E107"]
    core.decide(_frame(11, stepped))
    assert core.monitor.faults == {}


# --- stamps out of order -----------------------------------------------------------------

def _stale_time(core: EcuCore, topic: str, start: int, through_messages: bool) -> float:
    """Frames from ``start`` on without ``topic`` after the one at stamp ``start`` periods:
    the time from its last fresh frame to the first frame its stale code is raised in."""
    last_fresh = PERIOD * start
    for k in range(start, start + 50):
        t = PERIOD * (k + 1)
        if through_messages:
            msgs = {key: m for key, m in _messages(t).items() if key != topic}
            core.answer_values(msgs, t)
        else:
            core.decide(_frame(k), set(CODES) - {topic}, t)
        if STALE[topic] in core.monitor.faults:
            assert core.monitor.level == 2 and core.mode == "safe"
            return t - last_fresh
    raise AssertionError(f"{topic} never went stale")


@pytest.mark.parametrize("through_messages", [True, False], ids=["messages", "direct"])
@pytest.mark.parametrize("topic", sorted(STALE))
def test_each_stale_code_fires_at_the_configured_timeout(topic, through_messages):
    """A topic that stops is stale after the 50 ms timeout, to within one control period
    (a timeout of 25 or 75 ms, or no check for the topic, fails this); its code alone."""
    core = _core()
    for k in range(50):
        t = PERIOD * (k + 1)
        core.answer_values(_messages(t), t) if through_messages else core.decide(_frame(k))
    assert core.monitor.faults == {}
    age = _stale_time(core, topic, 50, through_messages)
    assert TIMEOUT - 1e-9 <= age <= TIMEOUT + PERIOD + 1e-9
    assert set(core.monitor.faults) == {STALE[topic]}


@pytest.mark.parametrize(("stamp", "level"), [(1e6, 2), (0.0, 2), (0.2, 2), (0.5, 1),
                                               (math.inf, 2), (math.nan, 2)],
                         ids=["future", "zero", "backwards", "repeated", "inf", "nan"])
def test_a_stamp_out_of_order_is_a_fault_and_never_disables_the_stale_checks(stamp, level):
    """One frame stamped t = 1e6 s used to make every later frame look fresh (E101–E106
    disabled for good). Now any stamp out of order (from the future, backwards, non-finite)
    is E111 at ERROR — a late duplicate of the last stamp at WARN — nothing of its frame is
    used (its 1e30 rad/s wheel reading is not kept as the topic's last message) and the stale
    check still fires at its pinned time afterwards."""
    core = _core()
    for k in range(50):
        t = PERIOD * (k + 1)
        core.answer_values(_messages(t), t)
    engaged = core.last["haldex"]
    answer = core.answer_values(_messages(stamp, (1e30,) * 4), stamp)
    assert set(core.monitor.faults) == {OUT_OF_ORDER} and core.monitor.level == level
    assert "input stamp out of order" in core.monitor.faults[OUT_OF_ORDER]
    diagnostic = core.diagnostic(0.5)  # reported at once: the faults changed
    assert diagnostic is not None and diagnostic.level == level
    assert diagnostic.message.startswith(f"{OUT_OF_ORDER} input stamp out of order")
    if level == 2:
        assert 0.0 < answer["haldex"] < engaged  # the last command, ramping down
    else:
        assert answer["haldex"] == engaged  # a duplicate: the same answer again
    for k in range(50, 60):  # the stream resumes in order: E111 clears, the coupling resumes
        t = PERIOD * (k + 1)
        core.answer_values(_messages(t), t)
    assert core.monitor.faults == {} and core.strategy.thermal.temperature < 60.0
    age = _stale_time(core, "wheel_speed_sensors", 60, through_messages=True)
    assert TIMEOUT - 1e-9 <= age <= TIMEOUT + PERIOD + 1e-9
    # the wheels the ECU held while the topic was stale were the last accepted ones
    assert core.strategy.thermal.temperature < 60.0


def test_a_stream_of_out_of_order_frames_alone_ramps_to_the_safe_state_and_recovers():
    """Only stamps from the past (a replayed stream): E111 with the factor ramping one period
    per frame, so the safe state (exactly 0) after the 100 ms ramp; in-order frames bring the
    command back."""
    core = _core()
    for k in range(50):
        core.decide(_frame(k))
    factors = []
    for k in range(12):
        core.decide(_frame(k))
        factors.append(core.monitor.factor)
        assert set(core.monitor.faults) == {OUT_OF_ORDER}
    assert factors[0] == pytest.approx(0.9) and factors[9] == 0.0
    assert core.last["haldex"] == 0.0
    for k in range(50, 70):
        core.decide(_frame(k))
    assert core.monitor.faults == {} and core.monitor.factor == 1.0
    assert core.last["haldex"] > 1e6


def test_a_first_frame_out_of_order_gets_the_safe_state():
    core = _core()
    assert core.decide(_frame(0, (math.nan,) * 4), stamp=math.nan) == {"haldex": 0.0}
    assert set(core.monitor.faults) == {OUT_OF_ORDER}


# --- the thermal model's and the estimator's own guards ----------------------------------

@pytest.mark.parametrize(("power", "dt"), [(math.nan, 0.01), (math.inf, 0.01), (1e30, 0.01),
                                           (-1e30, 0.01), (1e3, math.nan), (1e3, -1.0),
                                           (1e3, math.inf)])
def test_the_thermal_model_clamps_or_holds_absurd_inputs(power, dt):
    th = ClutchThermal(ThermalParams())
    th.update(5e3, 0.01)
    before = th.temperature
    th.update(power, dt)
    p = th.params
    assert math.isfinite(th.temperature) and p.ambient <= th.temperature <= p.max_temperature
    assert th.fault is not None and th.fault[0] == THERMAL_FAULT
    if not (math.isfinite(power) and math.isfinite(dt) and dt >= 0.0):
        assert th.temperature == before  # held
    else:  # clamped to the largest power: at most 1 MW for 10 ms on 4 kJ/K
        assert th.temperature <= before + p.max_power * dt / p.capacity + 1e-9
    th.update(5e3, 0.01)
    assert th.fault is None  # the next valid update clears it


def test_the_thermal_model_never_leaves_its_range():
    th = ClutchThermal(ThermalParams(capacity=1.0))
    for _ in range(100):
        th.update(1e6, 1.0)  # 1 MJ/K per step
    assert th.temperature == th.params.max_temperature and th.cut_off
    assert th.fault is not None and th.fault[0] == THERMAL_FAULT


def test_the_hang_on_strategy_alone_holds_its_estimate_on_absurd_wheel_readings():
    """The strategy without the core's conditioning (a plugin or test using it directly):
    1e30 rad/s on the front wheels is E112 and the estimate is held, so the slip power and
    the temperature stay physical and the coupling resumes."""
    acts = {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)}
    strategy = HangOnStrategy.from_file(acts, ROOT / "config" / "ecu" / "haldex.yaml")
    for k in range(100):
        strategy.step(_frame(k))
    engaged = strategy.step(_frame(100))["haldex"]
    temperature = strategy.thermal.temperature
    for k in range(101, 103):
        strategy.step(_frame(k, (1e30, 1e30, OMEGA, OMEGA)))
        assert set(strategy.faults) == {ESTIMATE_FAULT}
        assert "implausible input wheel_fl = 1e+30" in strategy.faults[ESTIMATE_FAULT][1]
    assert strategy.thermal.temperature < temperature + 1.0
    commands = [strategy.step(_frame(k))["haldex"] for k in range(103, 110)]
    assert strategy.faults == {} and commands[-1] == pytest.approx(engaged, rel=0.05)


def test_the_estimator_clamps_an_estimate_outside_its_physical_range():
    """In-range inputs at their extremes (600 rad/s wheels, 10 rad/s of yaw, 50 m/s² of lateral
    acceleration) would integrate a lateral speed of km/s: clamped to the physical range, E112
    raised, every value finite."""
    est = Estimator(VehicleModel())
    faults = set()
    for k in range(300):
        e = est.update(SensorFrame(stamp=PERIOD * (k + 1), wheel_speed=(600.0,) * 4,
                                   yaw_rate=10.0, ax=50.0, ay=50.0, throttle=1.0))
        assert 0.0 <= e.speed <= est.speed_max and abs(e.lateral_speed) <= est.lateral_max
        assert est.mu_min <= e.mu <= est.mu_max
        assert all(math.isfinite(s) for s in e.slip)
        faults.add(est.fault[0] if est.fault else None)
    assert ESTIMATE_FAULT in faults


@pytest.mark.parametrize("name", ["haldex", "torque_vectoring", "brake_yaw"])
def test_every_estimating_strategy_reports_its_guard_through_the_core(name):
    """The strategies' own guards reach the safety monitor as WARN (degraded)."""
    acts = {"haldex": ("pressure", 0.0, 3e6), "tv": ("torque", -800.0, 800.0),
            **{f"brake_{w}": ("pressure", 0.0, 9e6) for w in ("fl", "fr", "rl", "rr")}}
    if name == "torque_vectoring":
        acts.pop("haldex")
    if name == "haldex":
        acts.pop("tv")
    core = EcuCore(name, acts, None, str(ROOT / "config" / "ecu" / f"{name}.yaml"))
    for k in range(300):  # as above: in range, but the lateral speed is absurd
        core.decide(SensorFrame(stamp=PERIOD * (k + 1), wheel_speed=(600.0,) * 4,
                                yaw_rate=10.0, ax=50.0, ay=50.0, throttle=1.0, steering=1.0))
        if ESTIMATE_FAULT in core.monitor.faults:
            break
    assert ESTIMATE_FAULT in core.monitor.faults and core.monitor.level >= 1
    assert all(math.isfinite(v) for v in core.last.values())
