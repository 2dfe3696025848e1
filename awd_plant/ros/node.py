"""The plant as a ROS 2 node: a thin adapter around the vehicle simulation.

Parameters (ROS params YAML ``config/plant.yaml``, ``/**/plant: ros__parameters:``), each declared
with a descriptor and range; an invalid value stops the node at start-up naming the parameter
and what is allowed:

    scenario (string), layout (string, '' = the scenario's), vehicle (string, ''),
    ecu (string: an installed strategy, the command source named in the bag), duration (s,
    0 = the scenario's), control_period (s), physics_dt (s), lockstep_timeout (s),
    sensors (production | ideal, '' = the scenario's or vehicle's), transport (lockstep |
    realtime, read-only: how ``main`` ticks)

Topic names are created relative (topics.relative): under a namespace (``-r __ns:=/car1``,
``Node(namespace=...)``) every topic, ``/clock`` and ``/diagnostics`` included, moves with the
car (``/car1/clock``); at the root they are the contract's.

All are read-only (they shape the run: ``ros2 param set`` is refused); a number may be given
as an integer (``-p duration:=20``). Refused commands and lockstep timeouts are also logged
(to /rosout), at most once a second of sim time per kind.

Each :meth:`tick` advances one control period (``control_period / physics_dt`` physics steps),
then publishes ``/clock`` and the sensor frame stamped with the new sim time (topic contract,
``config/contract.yaml``). ECU commands arrive on ``/ecu/<actuator>/pressure|torque`` (the
layout's actuators and the wheel brakes ``brake_<wheel>``) stamped
with the frame they answer. A command that is not the run's ECU answering a frame the plant
sent (authentication.py: the stamp, and the tag when the run has a session key) is refused,
counted in ``foreign`` and reported on /diagnostics, and never reaches the car or the bag. An
authentic command is checked (finite, in range — otherwise refused, the last valid command
kept, a diagnostic raised) and applies from the next tick. The ECU's ``/ecu/ack``
(std_msgs/Header, stamped with the frame, frame_id "<strategy>:<n>[:<tag>]") tells a lockstep
runner how many commands answer that frame; :meth:`answered` is true once they are all in.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Header

from awd_plant.physics.sensors import MODES as SENSOR_MODES
from awd_plant.runner.build import (
    build_sensors,
    build_vehicle,
    coupling_names,
    reference_understeer,
)
from awd_plant.runner.config import load_scenario, scenario_names
from awd_plant.runner.driver import Driver
from awd_plant.runner.frame import sensor_frame
from awd_plant.runner.paths import layout_names
from awd_plant.runner.plugins import strategy_names
from awd_plant.runner.series import RunSeries, record_frame

from .authentication import authentic
from .authentication import session_key as session_key_bytes
from .cdr import frame_messages
from .contract import CLUTCH_TEMPERATURE, load_contract, topic
from .executor import (
    LockstepTimeoutError,
    catch_signals,
    check_interrupted,
    drive_lockstep,
    drive_realtime,
    events_executor,
    init_error,
)
from .messages import command_value, plant_diagnostics
from .topics import MESSAGE_TYPES, QOS, relative


class ParameterError(ValueError):
    """A parameter outside what the node accepts; the message names it and the allowed."""


def _float_param(node: Node, name: str, default: float, lo: float, hi: float,
                 doc: str) -> float:
    """A read-only double that also takes an integer (``-p duration:=20``: rclpy alone
    refuses an integer for a double, so the override is read untyped first)."""
    descriptor = ParameterDescriptor(description=doc, read_only=True, floating_point_range=[
        FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])
    try:
        given = node.declare_parameter(name, default,
                                       ParameterDescriptor(dynamic_typing=True)).value
        node.undeclare_parameter(name)
        given = float(given) if type(given) is int else given
        value = node.declare_parameter(name, given, descriptor, ignore_override=True).value
    except Exception as exc:  # rclpy raises its own types for type and range errors
        raise ParameterError(f"parameter '{name}': expected a number in [{lo:g}, {hi:g}] "
                             f"({doc}): {exc}") from None
    if not isinstance(value, float) or not lo <= value <= hi:
        raise ParameterError(f"parameter '{name}': expected a number in [{lo:g}, {hi:g}] "
                             f"({doc}), got {value!r}")
    return value


def _string_param(node: Node, name: str, default: str, doc: str) -> str:
    try:
        value = node.declare_parameter(name, default, ParameterDescriptor(
            description=doc, read_only=True)).value
    except Exception as exc:  # a params file's wrong type: rclpy's own exception
        raise ParameterError(f"parameter '{name}': expected a string ({doc}): {exc}") from None
    return value


def _choice_param(node: Node, name: str, default: str, choices: list[str], doc: str) -> str:
    value = _string_param(node, name, default, doc)
    if value not in choices:
        raise ParameterError(f"parameter '{name}': expected one of "
                             f"{', '.join(c or repr(c) for c in choices)} "
                             f"({doc}), got {value!r}")
    return value


TRANSPORTS = ("lockstep", "realtime")  # indexed by ``realtime``
_STARTUP_WAIT = 15.0  # s: the least time ``main`` waits for the ECU to appear
READY_GRACE = 5.0  # s the plant waits for the ECU's announcement once its endpoints are seen
_FRAMES_KEPT = 200  # the frames a real-time ECU may still answer (2 s at 10 ms)
_LOG_EVERY = 1.0  # s of sim time between two log lines of one kind (chosen: the 1 Hz report)


class PlantNode(Node):
    """``session_key``: the run's command key (authentication.py; None: ``$AWD_SESSION_KEY``,
    else stamps checked only). ``realtime``: commands may answer any of the last frames (the
    ECU runs on its own clock), else only the frame the lockstep waits on."""

    def __init__(self, *, session_key: str | None = None, realtime: bool = False,
                 **kwargs: Any) -> None:
        super().__init__("plant", **kwargs)
        self._key = session_key_bytes(session_key)
        # read-only: the tick loop and which frames a command may answer are set at start-up
        self.transport = _choice_param(self, "transport", TRANSPORTS[realtime], list(TRANSPORTS),
                                       "lockstep: wait for each ECU answer; realtime: tick on "
                                       "the wall clock, the ECU on its own timer")
        self.realtime = self.transport == "realtime"
        self.contract = load_contract()
        scenario = _string_param(self, "scenario", "mu_transition",
                                 "scenario name (config/scenarios) or .yaml path")
        if scenario not in scenario_names() and not scenario.endswith((".yaml", ".yml")):
            raise ParameterError(f"parameter 'scenario': expected one of "
                                 f"{', '.join(scenario_names())} or a .yaml path, got "
                                 f"{scenario!r}")
        layout = _choice_param(self, "layout", "", ["", *layout_names()],
                               "driveline layout; '' = the scenario's or vehicle's")
        vehicle = _string_param(self, "vehicle", "", "vehicle name; '' = the scenario's")
        self.ecu_name = _choice_param(self, "ecu", "passive", strategy_names(),
                                      "the command source, recorded in the bag")
        duration = _float_param(self, "duration", 0.0, 0.0, 3600.0,
                                "run length in s; 0 = the scenario's")
        self.control_period = _float_param(self, "control_period", 0.01, 0.001, 1.0,
                                           "ECU period in s")
        self.physics_dt = _float_param(self, "physics_dt", 0.001, 1e-4, 0.01,
                                       "physics step in s")
        self.lockstep_timeout = _float_param(self, "lockstep_timeout", 5.0, 0.01, 600.0,
                                             "wall seconds to wait for the ECU's answer")
        sensors = _choice_param(self, "sensors", "", ["", *SENSOR_MODES],
                                "production | ideal sensors; '' = the scenario's or vehicle's")
        # rclpy ignores an override of an undeclared parameter: a typo would pass unnoticed.
        # Warned, not refused: a `/**:` section of a params file shared by both nodes is
        # legitimate.
        for name in sorted(set(self._parameter_overrides) - set(self._parameters)):
            self.get_logger().warning(
                f"parameter '{name}' is not a parameter of the plant: ignored; expected one "
                f"of {', '.join(sorted(self._parameters))}")
        self.substeps = max(1, round(self.control_period / self.physics_dt))
        self.scenario = load_scenario(scenario)
        self.car = build_vehicle(self.scenario, layout or None, vehicle or None)
        # a latency that is no whole number of control periods names the vehicle file
        self.sensors = build_sensors(self.car, self.scenario, self.control_period,
                                     sensors or None)
        self.driver = Driver(self.scenario, self.car.params.wheelbase)
        self.duration = duration or self.scenario.duration
        self.ticks = round(self.duration / self.control_period)
        self.couplings = coupling_names(self.car)
        # the contract's topics and one temperature topic per clutch pack
        self.topic_keys = [*self.contract["topics"],
                           *(f"{CLUTCH_TEMPERATURE}{name}" for name in self.car.pack_names)]
        # the contract's name of each (the bag's: at the root namespace)
        self.topic_names = {key: topic(self.contract, key)[0] for key in self.topic_keys}
        self.pub = {}
        for key in self.topic_keys:
            name, msg_type = topic(self.contract, key)
            self.pub[key] = self.create_publisher(MESSAGE_TYPES[msg_type], relative(name), QOS)
        # the ECU's actuators (the layout's), and all the plant accepts commands for: those and
        # the four wheel brakes (/ecu/brake_<wheel>/pressure)
        self.actuators = {a.name: a for a in self.car.layout.actuators.values()}
        self.commandable = dict(self.car.actuators)
        self.pending: dict[str, float] = {}
        self.refused = 0  # every refused command: out of range, non-finite or foreign
        self.foreign = 0  # of which not the run's ECU answering a frame (and foreign acks)
        # what the recorder keeps of each authentic command: (topic, message) → None
        self.record_command: Callable[[str, Any], None] | None = None
        # what the recorder keeps of the messages a tick published but /diagnostics, handed
        # over in one call at the end of the tick: [(topic, CDR bytes)] → None
        self.record_raw: Callable[[list[tuple[str, bytes]]], None] | None = None
        self._published_raw: list[tuple[str, bytes]] = []  # this tick's, for record_raw
        self._frames: OrderedDict[int, int] = OrderedDict()  # sent frames: stamp (ns) → tick
        self._last_answer: dict[str, int] = {}  # actuator (or "/ecu/ack") → tick answered
        self.closed = False  # the run is over: what still arrives is not taken or counted
        self.acked: dict[int, int] = {}  # tick → number of commands the ECU sent for it
        self.received: dict[int, int] = {}  # tick → number of commands received
        self.commands_received: dict[str, int] = {}  # actuator → messages received
        self.ecu_diagnostics = 0  # the ECU's /diagnostics messages seen
        # the ECU's latest "ready" ack: the fewest publishers its sensor subscriptions have
        # matched, the fewest subscribers its command and ack publishers have (ecu_ready)
        self.ecu_sees: tuple[int, int] | None = None
        self.published: dict[str, int] = {}
        self.tick_count = 0
        self.series = RunSeries(wheelbase=self.car.params.wheelbase,
                                understeer=reference_understeer(self.car),
                                couplings=list(self.couplings))
        self._last_diag = -math.inf
        self._log_state: dict[str, tuple[float, int]] = {}  # kind → (sim time, left out)
        # the subscriptions, whose resolved names (the namespace's) the tags are checked on
        self.command_subscriptions = {act.name: self.create_subscription(
            WrenchStamped if act.kind == "torque" else FluidPressure,
            relative(self.command_topic(act.name)),
            lambda m, a=act.name: self._on_command(a, m), QOS)
            for act in self.commandable.values()}
        self.ack_subscription = self.create_subscription(Header, relative("/ecu/ack"),
                                                         self._on_ack, QOS)
        self.create_subscription(DiagnosticArray,
                                 relative(self.contract["topics"]["diagnostics"]["name"]),
                                 self._on_diagnostics, QOS)

    # --- commands -----------------------------------------------------------------------

    def command_topic(self, actuator: str) -> str:
        """``/ecu/<actuator>/pressure`` or ``/ecu/<actuator>/torque`` (the contract)."""
        kind = "torque" if self.commandable[actuator].kind == "torque" else "pressure"
        return self.contract["commands"][kind]["name"].format(actuator=actuator)

    def _on_command(self, actuator: str, msg: Any) -> None:
        if self.closed:
            return
        value = command_value(msg)
        topic_name = self.command_topic(actuator)  # the contract's: the bag's name
        tick = self._answered_frame(actuator, self.command_subscriptions[actuator].topic_name,
                                    msg.header, value.hex(), msg.header.frame_id)
        if tick is None:
            return
        self.received[tick] = self.received.get(tick, 0) + 1
        self.commands_received[actuator] = self.commands_received.get(actuator, 0) + 1
        if self.record_command is not None:
            msg.header.frame_id = ""  # the tag has served; the bag keeps no key material
            self.record_command(topic_name, msg)
        act = self.commandable[actuator]
        if not math.isfinite(value) or not act.minimum <= value <= act.maximum:
            self.refused += 1
            text = (f"refused command {actuator} = {value!r}: expected a finite value in "
                    f"[{act.minimum:g}, {act.maximum:g}] {act.unit}")
            self._log(1, "refused", text)
            self._publish("diagnostics", plant_diagnostics(self.car.time, 1, text))
            return
        self.pending[actuator] = value

    def _on_ack(self, msg: Header) -> None:
        if self.closed:
            return
        # "<strategy>:<n>:<tag>" with a session key, "<strategy>:<n>" without
        strategy_count, _, tag = (msg.frame_id.rpartition(":") if self._key
                                  else (msg.frame_id, "", ""))
        word, _, counts = strategy_count.partition(":")
        if word == self.contract["ready"]["word"]:
            self._on_ready(msg, strategy_count, counts, tag)
            return
        tick = self._answered_frame("/ecu/ack", self.ack_subscription.topic_name, msg,
                                    strategy_count, tag)
        if tick is None:
            return
        count = strategy_count.rpartition(":")[2]
        self.acked[tick] = int(count) if count.isdigit() else 0

    def _on_ready(self, msg: Header, payload: str, counts: str, tag: str) -> None:
        """The ECU's announcement "ready:<inputs>:<outputs>" (its node's _announce): kept
        when authentic, a foreign message otherwise."""
        inputs, _, outputs = counts.partition(":")
        topic_name = self.ack_subscription.topic_name
        if not (inputs.isdigit() and outputs.isdigit()):
            self._foreign(topic_name, f"a malformed announcement {msg.frame_id!r}")
        elif not authentic(self._key, topic_name, msg.stamp.sec, msg.stamp.nanosec, payload,
                           tag):
            self._foreign(topic_name, "its tag is not the run's ECU's")
        else:
            self.ecu_sees = (int(inputs), int(outputs))

    @property
    def ecu_ready(self) -> bool:
        """The ECU has announced that each of its sensor subscriptions has matched a
        publisher and each of its command and ack publishers a subscriber: with the plant's
        own ends matched (its publishers' subscription counts, its subscriptions' publisher
        counts), no frame or answer can be lost to discovery."""
        return self.ecu_sees is not None and min(self.ecu_sees) >= 1

    def _answered_frame(self, source: str, topic_name: str, header: Any, payload: str,
                        tag: str) -> int | None:
        """The tick of the frame this message authentically answers, or None: refused (not
        a frame sent, not the frame awaited, a second answer, or a wrong tag), counted and
        reported. ``topic_name``: the resolved name it came on (the namespace's, as the
        ECU's publisher resolves it), the one its tag covers."""
        sec, nanosec = header.stamp.sec, header.stamp.nanosec
        tick = self._frames.get(sec * 10**9 + nanosec)
        last = self._last_answer.get(source, 0)
        if tick is None:
            reason = f"stamp {sec}.{nanosec:09d} s is no frame the plant sent"
        elif not self.realtime and tick != self.tick_count:
            reason = f"answers frame {tick}, the plant waits on frame {self.tick_count}"
        elif tick <= last:
            reason = f"frame {tick} was answered already (latest answer: frame {last})"
        elif not authentic(self._key, topic_name, sec, nanosec, payload, tag):
            reason = "its tag is not the run's ECU's"
        else:
            self._last_answer[source] = tick
            return tick
        self._foreign(topic_name, reason)
        return None

    def _foreign(self, topic_name: str, reason: str) -> None:
        """A message refused as not the run's ECU's: counted, logged and reported."""
        self.refused += 1
        self.foreign += 1
        text = f"refused a foreign message on {topic_name}: {reason}"
        self._log(2, "foreign", text)
        self._publish("diagnostics", plant_diagnostics(
            self.car.time, 2, text, {"foreign_messages": str(self.foreign)}))

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        if any(status.hardware_id != "awd_plant" for status in msg.status):
            self.ecu_diagnostics += 1

    def answered(self, tick: int) -> bool:
        """The ECU acknowledged frame ``tick`` and all its commands have arrived."""
        expected = self.acked.get(tick)
        return expected is not None and self.received.get(tick, 0) >= expected

    def report_timeout(self, stamp: float) -> None:
        text = f"lockstep timeout: no ECU answer for the frame at t = {stamp:.3f} s"
        self._log(2, "timeout", text)
        self._publish("diagnostics", plant_diagnostics(stamp, 2, text))

    def apply_pending(self) -> None:
        for name, value in self.pending.items():
            self.car.command(name, value)
        self.pending.clear()

    def _log(self, severity: int, kind: str, text: str) -> None:
        """Log ``text`` (WARN 1, ERROR 2), at most one line per ``kind`` per second of sim
        time, naming how many were left out since: a flood of refusals stays readable. (Sim
        time, not rclpy's wall-clock throttle: in lockstep the count depends on the run only.)"""
        last, skipped = self._log_state.get(kind, (-math.inf, 0))
        if self.car.time - last < _LOG_EVERY - 1e-9:
            self._log_state[kind] = (last, skipped + 1)
            return
        self._log_state[kind] = (self.car.time, 0)
        line = f"{text} ({skipped} more since the last line)" if skipped else text
        if severity >= 2:
            self.get_logger().error(line)
        else:
            self.get_logger().warning(line)

    # --- the tick -----------------------------------------------------------------------

    def _publish(self, key: str, msg: Any) -> None:
        self.pub[key].publish(msg)
        self.published[key] = self.published.get(key, 0) + 1
        # the recorder takes what the plant publishes from here (recorder_node.py says why),
        # but /diagnostics from its subscription: the ECU's statuses are on it too
        if self.record_raw is not None and key != "diagnostics":
            self._published_raw.append(
                (self.topic_names[key], msg if isinstance(msg, bytes) else serialize_message(msg)))

    def tick(self) -> float:
        """Advance one control period and publish its frame; returns its sim time."""
        self.apply_pending()
        inputs = self.driver(self.car.time, self.car.body, self.control_period)
        self.car.advance(self.physics_dt, inputs, self.substeps)
        self.tick_count += 1
        frame = sensor_frame(self.car, self.couplings,
                             (inputs.throttle, inputs.brake, inputs.steer), self.sensors)
        self._frames[round(frame.stamp * 1e9)] = self.tick_count  # as cdr.header stamps it
        if len(self._frames) > _FRAMES_KEPT:
            self._frames.popitem(last=False)
        record_frame(self.series, frame)
        # the status first: an ECU in another process answers the frame (its own status too)
        # as soon as it has it, and the recorder gets the two in this order either way
        if frame.stamp - self._last_diag >= 1.0 - 1e-9:
            self._last_diag = frame.stamp
            self._publish("diagnostics", plant_diagnostics(
                frame.stamp, 0, "running", {"layout": self.car.layout.name,
                                            "refused_commands": str(self.refused),
                                            "foreign_messages": str(self.foreign)}))
        try:
            for key, data in frame_messages(frame, self.contract).items():
                self._publish(key, data)  # serialized: rclpy publishes the bytes as they are
        finally:  # nothing else is recorded during a tick (no callbacks): the order is kept
            if self._published_raw:
                self.record_raw(self._published_raw)
                self._published_raw = []
        return frame.stamp


def wait_for_ecu(executor: Executor, node: PlantNode, timeout: float,
                 recorded: Mapping[str, Subscription] | None = None) -> None:
    """Wait until every ECU input has a subscriber, the ECU's ack and command publishers
    reach the plant, and ``recorded`` (the recorder's subscriptions by the contract's topic
    name: the ECU's outputs and /diagnostics, recorder_node.py) have their publishers — the
    ECU's, on /diagnostics the plant's too — and the plant's publishers of those topics the
    recorder: all of them, not the first, since discovery matches topic by topic; then for
    the ECU's own ends of the plant's pairs (:func:`wait_for_announcement`). With volatile
    durability a message sent before its reader matched its writer is lost, leaving that
    frame unanswered (or unrecorded). Spins, never sleeps; LockstepTimeoutError naming what
    is not matched after ``timeout`` s."""
    recorded = recorded or {}
    inputs = set(node.contract["ecu_inputs"])
    commands = [node.command_subscriptions[a] for a in node.actuators]
    diagnostics = node.topic_names["diagnostics"]
    deadline = time.monotonic() + timeout
    while True:
        unmatched = [node.pub[k].topic_name for k in node.topic_keys
                     if node.pub[k].get_subscription_count()
                     < (k in inputs) + (node.topic_names[k] in recorded)]
        unmatched += [sub.topic_name for sub in [node.ack_subscription, *commands]
                      if sub.get_publisher_count() < 1]
        unmatched += [f"{sub.topic_name} (recorder)" for name, sub in recorded.items()
                      if sub.get_publisher_count() < 1 + (name == diagnostics)]
        if not unmatched:
            break
        if time.monotonic() > deadline:
            raise LockstepTimeoutError(
                f"the plant found no ECU on {node.ack_subscription.topic_name} within "
                f"{timeout:g} s: not matched yet: {', '.join(unmatched)}")
        executor.spin_once(timeout_sec=0.01)
        check_interrupted()
    wait_for_announcement(executor, node)


def wait_for_announcement(executor: Executor, node: PlantNode,
                          grace: float | None = None) -> bool:
    """Spin until the ECU has announced that its ends are matched (PlantNode.ecu_ready), at
    most ``grace`` s. An ECU of your own may not announce (the contract's `ready` came after
    it): the run then starts anyway, warned on stderr, as it did before the announcement
    existed. Returns whether it announced. ``grace``: READY_GRACE unless given."""
    grace = READY_GRACE if grace is None else grace
    deadline = time.monotonic() + grace
    while not node.ecu_ready:
        if time.monotonic() > deadline:
            print(f"plant: warning: the ECU on {node.ack_subscription.topic_name} has not "
                  f"announced that its subscriptions and publishers are matched (ready: "
                  f"config/contract.yaml) within {grace:g} s: starting anyway; a first frame "
                  f"sent before they match can be lost", file=sys.stderr)
            return False
        executor.spin_once(timeout_sec=0.05)
        check_interrupted()
    return True


def main(argv: list[str] | None = None) -> int:
    """``ros2 run awd_plant plant [--ros-args ...]``: the plant with an ECU that runs in
    another process: it waits for the ECU to appear, then, by its ``transport`` parameter,
    for each answer (lockstep, executor.drive_lockstep) or ticks on the wall clock while the
    ECU answers on its timer (realtime, executor.drive_realtime: start the ECU with
    ``-p period:=<control_period>``), as ``awd run --transport`` does. Discovery
    stays on localhost unless ``ROS_AUTOMATIC_DISCOVERY_RANGE`` says otherwise; commands are
    authenticated with ``$AWD_SESSION_KEY`` when both nodes have it (authentication.py)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        rclpy.init(args=sys.argv if argv is None else argv,
                   signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # a malformed --ros-args or params file: rclpy's RCLError
        print(f"plant: the ROS arguments or parameter file: {init_error(exc)}",
              file=sys.stderr)
        return 2
    catch_signals()
    try:
        try:
            node = PlantNode()
        except (ParameterError, ValueError, KeyError) as exc:
            print(f"plant: {exc}", file=sys.stderr)
            return 2
        executor = events_executor()  # its spin_once is fast (DESIGN.md §5)
        executor.add_node(node)
        # an ECU process starting beside this one takes seconds to import and to be discovered
        wait = max(node.lockstep_timeout, _STARTUP_WAIT)
        deadline = time.monotonic() + wait
        while node.ack_subscription.get_publisher_count() == 0:
            if time.monotonic() > deadline:
                print(f"plant: no ECU found on {node.ack_subscription.topic_name} within "
                      f"{wait:g} s", file=sys.stderr)
                return 1
            executor.spin_once(timeout_sec=0.05)
            check_interrupted()
        try:
            wait_for_ecu(executor, node, wait)
        except LockstepTimeoutError as exc:
            print(f"plant: {exc}", file=sys.stderr)
            return 1
        print(f"plant: ECU found, running {node.ticks} frames of {node.scenario.name}",
              file=sys.stderr, flush=True)
        try:
            if node.realtime:
                drive_realtime(executor, node)
            else:
                drive_lockstep(executor, node, node.lockstep_timeout)
        except LockstepTimeoutError as exc:
            print(f"plant: {exc}", file=sys.stderr)
            return 1
        print(f"plant: {node.tick_count} frames, {node.car.time:.2f} s of sim time, "
              f"{sum(node.commands_received.values())} commands received, {node.refused} "
              f"refused ({node.transport})", file=sys.stderr)
        return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130
    finally:
        if rclpy.ok():
            rclpy.shutdown()
