"""The nodes' parameters as a user meets them with the ROS 2 CLI (SetParameters service,
``-p name:=value``), the ECU's restart on a jump back in sim time, and its log on /rosout."""

from __future__ import annotations

import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import SetParameters
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Header

from awd_ecu.ros.node import EcuNode
from awd_plant.ros.domain import reserved_domain
from awd_plant.ros.node import PlantNode
from awd_plant.ros.topics import QOS
from conftest import ROOT

# as rcl publishes /rosout (transient local: a line logged before the match still arrives)
ROSOUT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
HALDEX = str(ROOT / "config" / "ecu" / "haldex.yaml")
# integers where the parameters are doubles, as users write them
ACTUATOR = [Parameter("actuator_names", value=["haldex"]),
            Parameter("actuator_kinds", value=["pressure"]),
            Parameter("actuator_min", value=[0]), Parameter("actuator_max", value=[3000000])]


class Loop:
    """A haldex plant, the ECU and a user's node (a SetParameters client, /diagnostics) on
    one executor; :meth:`frame` runs one lockstep frame and returns the ECU's command."""

    def __init__(self, ctx: Context, ecu: list[Parameter]) -> None:
        self.ctx = ctx
        self.ecu = EcuNode(context=ctx, parameter_overrides=[*ACTUATOR, *ecu])
        self.user = Node("user", context=ctx)
        self.client = self.user.create_client(SetParameters, "/ecu/set_parameters")
        self.diagnostics: list[DiagnosticArray] = []
        self.user.create_subscription(DiagnosticArray, "/diagnostics",
                                      self.diagnostics.append, QOS)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.ecu)
        self.executor.add_node(self.user)
        self.plant: PlantNode | None = None
        self.restart_plant()
        self.spin_until(self.client.service_is_ready)

    def restart_plant(self) -> None:
        if self.plant is not None:
            self.executor.remove_node(self.plant)
            self.plant.destroy_node()
        self.plant = PlantNode(context=self.ctx, parameter_overrides=[
            Parameter("scenario", value="mu_transition"), Parameter("layout", value="haldex")])
        self.executor.add_node(self.plant)
        self.spin_until(lambda: self.plant.count_publishers("/ecu/ack") > 0 and self.plant.pub[
            "wheel_speed_sensors"].get_subscription_count() > 0)

    def spin_until(self, done) -> None:
        deadline = time.monotonic() + 20
        while not done():
            assert time.monotonic() < deadline, "timed out"
            self.executor.spin_once(timeout_sec=0.01)

    def frame(self) -> float:
        self.plant.tick()
        self.spin_until(lambda: self.plant.answered(self.plant.tick_count))
        return self.plant.pending["haldex"]

    def set(self, **values) -> list:
        future = self.client.call_async(SetParameters.Request(parameters=[
            Parameter(name.replace("__", "."), value=v).to_parameter_msg()
            for name, v in values.items()]))
        self.spin_until(future.done)
        return future.result().results

    def ecu_statuses(self, name: str) -> list:
        return [(a.header.stamp, s) for a in self.diagnostics for s in a.status
                if s.name == name]


def _seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def test_fixed_values_set_through_the_service_apply_from_the_next_frame_and_are_recorded(ctx):
    loop = Loop(ctx, [Parameter("strategy", value="fixed"),
                      Parameter("fixed_values", value=[200000])])
    assert [loop.frame() for _ in range(5)] == [2e5] * 5
    (result,) = loop.set(fixed_values=[100000])  # integers, as users write them
    assert result.successful, result.reason
    assert [loop.frame() for _ in range(5)] == [1e5] * 5  # from the very next frame
    loop.spin_until(lambda: loop.ecu_statuses("awd_ecu/parameters"))
    ((stamp, status),) = loop.ecu_statuses("awd_ecu/parameters")
    values = {kv.key: kv.value for kv in status.values}
    assert values == {"parameter": "fixed_values.haldex", "old": "200000.0",
                      "new": "100000.0", "applies_from": repr(_seconds(stamp))}
    assert _seconds(stamp) == pytest.approx(0.06)  # the sixth frame: the first after the set
    (result,) = loop.set(fixed_values=[5e6])  # beyond the actuator's range
    assert not result.successful
    assert result.reason == ("parameter 'fixed_values': haldex = 5000000.0: expected NaN "
                             "(none) or a value in [0, 3e+06]")
    assert loop.frame() == 1e5


def test_a_haldex_gain_set_mid_run_applies_from_the_next_frame(ctx):
    loop = Loop(ctx, [Parameter("strategy", value="haldex"),
                      Parameter("calibration", value=HALDEX)])
    before = [loop.frame() for _ in range(30)]
    assert before[-1] > 1e5  # engaged
    # integers for the doubles: the set's pre-check converts them
    results = loop.set(calibration__max_torque=0, calibration__rate_limit=1000000)
    assert all(r.successful for r in results), results
    assert loop.ecu.get_parameter("calibration.max_torque").value == 0.0
    assert [loop.frame() for _ in range(3)] == [0.0] * 3  # the coupling opens at once


def test_read_only_and_out_of_range_sets_are_refused_naming_why(ctx):
    loop = Loop(ctx, [Parameter("strategy", value="haldex"),
                      Parameter("calibration", value=HALDEX)])
    reasons = {name: loop.set(**{name: value})[0].reason for name, value in [
        ("strategy", "bogus"), ("period", 0.5), ("calibration", ""),
        ("calibration__kp", -1.0), ("calibration__primary_front", 0.0),
        ("calibration__cutoff_temperature", 100.0), ("calibration__kp", "high")]}
    assert reasons["strategy"] == "Trying to set a read-only parameter: strategy."
    assert reasons["period"] == "Trying to set a read-only parameter: period."
    assert reasons["calibration__primary_front"] == (
        "Trying to set a read-only parameter: calibration.primary_front.")
    # the range is the calibration's own (hang_on.RANGES), given to rclpy's descriptor
    assert reasons["calibration__kp"] == ("Wrong parameter type, expected 'Type.DOUBLE' "
                                         "got 'Type.STRING'")
    assert reasons["calibration__cutoff_temperature"] == (
        "calibration: expected recover_temperature < derate_temperature < "
        "cutoff_temperature, got 120, 150, 100")
    (result,) = loop.set(calibration__kp=-1.0)
    assert result.reason == "Parameter calibration.kp out of range Min: 0.0, Max: 10000.0, " \
                            "value: -1.0"
    assert loop.ecu.get_parameter("calibration.kp").value == 60.0  # unchanged
    (result,) = loop.set(calibration__kp=80)  # an integer for the double
    assert result.successful and loop.ecu.get_parameter("calibration.kp").value == 80.0


def test_integers_for_doubles_at_start_up_on_both_nodes(ctx):
    args = ["--ros-args", "-p", "duration:=20", "-p", "lockstep_timeout:=10", "-p",
            "period:=0", "-p", "stale_wait:=1", "-p", "strategy:=fixed", "-p",
            "actuator_names:=[haldex]", "-p", "actuator_kinds:=[pressure]", "-p",
            "actuator_min:=[0]", "-p", "actuator_max:=[3000000]", "-p",
            "fixed_values:=[100000]"]
    with reserved_domain() as domain:
        context = Context()
        rclpy.init(context=context, args=args, domain_id=domain)
        try:
            plant, ecu = PlantNode(context=context), EcuNode(context=context)
            assert plant.duration == 20.0 and plant.ticks == 2000
            assert plant.get_parameter("lockstep_timeout").value == 10.0
            assert list(ecu.get_parameter("actuator_max").value) == [3e6]
            assert ecu.get_parameter("stale_wait").value == 1.0 and ecu.stale_wait == 1.0
            assert ecu.core.strategy.commands == {"haldex": 1e5}
            (result,) = plant.set_parameters([Parameter("duration", value=30.0)])
            assert result.reason == "Trying to set a read-only parameter: duration."
        finally:
            rclpy.shutdown(context=context)


def test_a_restarted_plant_is_answered_exactly_as_the_first_time(ctx):
    """The user's case over ROS: one running ECU, the plant run twice (sim time jumps back
    from 1.2 s to 0.01 s): the same commands bit for bit, the ECU's diagnostics at the same
    sim times."""
    loop = Loop(ctx, [Parameter("strategy", value="haldex"),
                      Parameter("calibration", value=HALDEX),
                      Parameter("reset_thermal_on_time_jump", value=True)])
    runs = []
    for _ in range(2):
        start = len(loop.diagnostics)
        commands = [loop.frame() for _ in range(120)]
        loop.spin_until(lambda: sum(s.hardware_id == "awd_ecu" for a in loop.diagnostics
                                    for s in a.status) == loop.ecu.diagnostics_sent)
        reports = [(_seconds(a.header.stamp), s.message, [(v.key, v.value) for v in s.values])
                   for a in loop.diagnostics[start:] for s in a.status
                   if s.hardware_id == "awd_ecu"]
        runs.append((commands, reports))
        loop.restart_plant()
    (first, first_reports), (second, second_reports) = runs
    assert max(first) > 1e5
    assert second == first
    assert second_reports == first_reports and len(first_reports) >= 2
    assert loop.ecu.core.restarts == 1


def _stamp(t: float) -> Time:
    ns = round(t * 1e9)
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def test_faults_are_logged_to_rosout_at_their_severity_and_rate_limited(ctx):
    """A wheel-speed reading flapping between plausible and 1e30 rad/s every frame for 1 s of
    sim time (100 changes of E107, WARN): its line on /rosout from node 'ecu' at WARN, at
    most two (the first, and the state once the second is over)."""
    # rcl gives one /rosout publisher per fully qualified node name in a process: an 'ecu'
    # of an earlier test not yet collected would leave this one without; its own namespace
    # makes it /rosout_test/ecu (logger rosout_test.ecu), and its topics relative to it
    ecu = EcuNode(context=ctx, namespace="/rosout_test",
                  parameter_overrides=[*ACTUATOR, Parameter("strategy", value="fixed"),
                                       Parameter("fixed_values", value=[1e5])])
    sender = Node("sensors", context=ctx, namespace="/rosout_test")
    pubs = {key: sender.create_publisher(kind, name, QOS) for key, name, kind in [
        ("wheels", "sensors/wheel_speeds", JointState), ("imu", "sensors/imu", Imu),
        ("bus", "sensors/bus", JointState), ("driver", "driver/inputs", JointState)]}
    lines: list[Log] = []
    rosout = sender.create_subscription(Log, "/rosout", lines.append, ROSOUT)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(ecu)
    executor.add_node(sender)

    def spin_until(done, what: str) -> None:
        deadline = time.monotonic() + 20
        while not done():
            assert time.monotonic() < deadline, (
                f"timed out waiting for {what}; /rosout had {[(m.name, m.msg) for m in lines]}")
            executor.spin_once(timeout_sec=0.01)

    spin_until(lambda: all(p.get_subscription_count() for p in pubs.values())
               and rosout.get_publisher_count() >= 2,  # the ecu's and the sender's own
               "discovery")
    for k in range(101):
        header = Header(stamp=_stamp(0.01 * (k + 1)))
        fl = 1e30 if k % 2 else 30.0
        pubs["wheels"].publish(JointState(header=header, name=["wheel_fl", "wheel_fr",
                                                                "wheel_rl", "wheel_rr"],
                                          velocity=[fl, 30.0, 30.0, 30.0]))
        pubs["imu"].publish(Imu(header=header))
        # every bus joint the ECU reads (frame.JOINTS): one missing is a malformed message
        pubs["bus"].publish(JointState(header=header, name=["steering", "engine",
                                                             "engine_request", "gear", "abs"],
                                       position=[0.0, 0.0, 0.0, 3.0, 0.0],
                                       velocity=[0.0, 300.0, 0.0, 0.0, 0.0],
                                       effort=[0.0, 100.0, 100.0, 0.0, 0.0]))
        pubs["driver"].publish(JointState(header=header, name=["throttle", "brake",
                                                                "steering"],
                                          position=[0.3, 0.0, 0.0]))
        spin_until(lambda k=k: ecu.answered == k + 1, f"the answer to frame {k}")
    spin_until(lambda: any("E107" in m.msg for m in lines), "E107 on /rosout")
    for _ in range(50):  # what else is on its way
        executor.spin_once(timeout_sec=0.01)
    e107 = [m for m in lines if m.name == "rosout_test.ecu" and "E107" in m.msg]
    assert 1 <= len(e107) <= 2
    assert e107[0].level == Log.WARN and "implausible wheel_fl speed" in e107[0].msg
    print("rosout lines of the ecu:", [(m.level, m.msg) for m in lines
                                        if m.name == "rosout_test.ecu"])
    ecu.destroy_node()
    sender.destroy_node()


def test_the_plants_refusals_are_logged_once_a_second_of_sim_time(ctx):
    """150 frames each answered with 9 GPa (out of range, refused): two WARN lines on
    /rosout from node 'plant', one second of sim time apart, the second naming the 99 left
    out."""
    # its own namespace: one /rosout publisher per node name in a process (see above)
    plant = PlantNode(context=ctx, namespace="/rosout_test", parameter_overrides=[
        Parameter("scenario", value="coast_down"), Parameter("layout", value="haldex")])
    sender = Node("sender", context=ctx, namespace="/rosout_test")
    pub = sender.create_publisher(FluidPressure, "ecu/haldex/pressure", QOS)
    lines: list[Log] = []
    rosout = sender.create_subscription(Log, "/rosout", lines.append, ROSOUT)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(plant)
    executor.add_node(sender)
    deadline = time.monotonic() + 20
    while pub.get_subscription_count() == 0 or rosout.get_publisher_count() < 2:
        assert time.monotonic() < deadline
        executor.spin_once(timeout_sec=0.01)
    for k in range(150):
        plant.tick()
        pub.publish(FluidPressure(header=Header(stamp=_stamp(plant.car.time)),
                                  fluid_pressure=9e9))
        while plant.refused < k + 1:
            assert time.monotonic() < deadline + 60
            executor.spin_once(timeout_sec=0.01)
    while (sum(m.name == "rosout_test.plant" for m in lines) < 2
           and time.monotonic() < deadline + 60):
        executor.spin_once(timeout_sec=0.01)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    refused = [(m.level, m.msg) for m in lines if m.name == "rosout_test.plant"]
    text = "refused command haldex = 9000000000.0: expected a finite value in [0, 3e+06] Pa"
    assert refused == [(Log.WARN, text), (Log.WARN, f"{text} (99 more since the last line)")]
    assert plant.refused == 150
    plant.destroy_node()
    sender.destroy_node()
