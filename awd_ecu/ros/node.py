"""The ECU as a ROS 2 node: a thin adapter around :class:`awd_ecu.control.core.EcuCore`.

Parameters (``config/ecu.yaml``, ``/**/ecu: ros__parameters:``), declared with descriptors:
    strategy (one of the installed ``awd.strategies``, awd_ecu.control.registry), calibration
    (its YAML; '' = the strategy needs none), actuator_names / actuator_kinds (pressure | torque) /
    actuator_min / actuator_max (parallel arrays: what this ECU commands and the ranges),
    fixed_values (the fixed strategy's commands, parallel to actuator_names; NaN: none),
    reset_thermal_on_time_jump (bool), and ``calibration.<field>`` for each number of the
    strategy's calibration (EcuCore.tunables, initialised from the file).
A hang-on calibration whose pack its reference layout commands by another actuator than the
one ``actuator_names`` gives is refused at start-up naming ``calibration`` (hang_on.py): the
node is given its actuators, not the plant's layout, so the pack's geometry, the driven axle
and the gearing are checked against the layout by the awd commands before a run
(awd_tools/calibration_layout.py), not here.
A double parameter takes an integer too (``-p period:=1``, ``[0, 3000000]``), at start-up and
when set. The calibration's numbers and ``fixed_values`` (fixed strategy) can be set while it
runs (``ros2 param set``): checked by the calibration's own rules (a refusal names the range),
applied from the next frame, and each change published on ``/diagnostics`` (status
``awd_ecu/parameters``: parameter, old, new, applies_from) — there, not only on
``/parameter_events``, because the bag records /diagnostics, stamped with sim time and the
frame the change applies from, whereas a parameter event is stamped with the node's wall
clock when it is set. Every other parameter is read-only: ``set`` is refused by rclpy
("Trying to set a read-only parameter: strategy."). Fault, mode and restart changes are
logged (so on /rosout): WARN faults warn, ERROR error, cleared info, at most one line per code
per second of sim time (fault_log.py).
Topic names are relative to the node's namespace (``-r __ns:=/car1``: ``/car1/sensors/imu``,
``/car1/ecu/ack``, ``/car1/diagnostics``; at the root the contract's). It collects the sensor
topics of one frame (the same stamp), runs the strategy, publishes one
command per actuator stamped with that frame, then ``/ecu/ack`` (std_msgs/Header) with the
same stamp and ``frame_id`` = "<strategy>:<number of commands>" (before it, the strategy's
state estimate on ``/ecu/estimate``, sensor_msgs/JointState: one joint per signal, and the
frame's ``/diagnostics``): the
lockstep plant waits for the ack and that many commands. With a session key (the run's, given
in process or as ``$AWD_SESSION_KEY``; never a ROS parameter, which any node may read) every
command's ``frame_id`` and the ack's third field carry its tag, so that the plant knows them
for this ECU's (the contract's ``authentication`` section: HMAC-SHA256 of
"<topic>|<sec>|<nanosec>|<payload>", 16 hex digits; <topic>: the resolved name, /car1/ecu/ack
under the namespace /car1). ``/diagnostics`` reports the
strategy at 1 Hz of sim time, and at once when the set of faults changes (EcuCore.diagnostic).
"""

from __future__ import annotations

import ctypes
import gc
import hmac
import math
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Header

from awd_ecu.control.calibration import CalibrationError
from awd_ecu.control.core import FIXED, EcuCore
from awd_ecu.control.frame import TOPICS, seconds
from awd_ecu.control.registry import strategy_names

from . import wire

QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                 history=HistoryPolicy.KEEP_LAST)
_TYPES = {"sensor_msgs/msg/JointState": JointState, "sensor_msgs/msg/Imu": Imu}
# what the ECU subscribes to: the production sensors' bus and the pedals (frame.TOPICS),
# never the plant's true state (/vehicle/odometry, /vehicle/wheel_slip ...); each as its
# serialized bytes, decoded by wire.py (its docstring says why)
SENSORS = {key: (name, _TYPES[kind], wire.DECODERS[kind]) for key, (name, kind) in TOPICS.items()}


class EcuParameterError(ValueError):
    """A parameter outside what the ECU accepts, naming it and the allowed values."""


KEY_ENV = "AWD_SESSION_KEY"  # the contract's authentication.key_env
READY = "ready"  # the contract's ready.word: what the ack carries while no frame comes
ANNOUNCE_PERIOD = 0.05  # wall s between two announcements (the contract's ready.period)
_LIMIT = 1e9  # |actuator_min|, |actuator_max| (Pa or N·m): beyond any real actuator
_ZERO = wire.Stamp(0, 0)  # the announcement's stamp: it answers no frame


class EcuNode(Node):
    """``session_key``: the run's command key (None: ``$AWD_SESSION_KEY``, else no tags)."""

    def __init__(self, *, session_key: str | None = None, **kwargs: Any) -> None:
        super().__init__("ecu", **kwargs)
        key = session_key if session_key is not None else os.environ.get(KEY_ENV, "")
        self._key = key.encode()
        p = self._param
        strategy = p("strategy", "passive", " | ".join(strategy_names()))
        calibration = p("calibration", "", "the strategy's calibration YAML ('' = none)")
        names = list(p("actuator_names", [""], "the actuators this ECU commands"))
        kinds = list(p("actuator_kinds", [""], "pressure | torque, per actuator"))
        lo = list(p("actuator_min", [0.0], "lower limits (Pa or N·m), per actuator"))
        hi = list(p("actuator_max", [0.0], "upper limits, per actuator"))
        fixed = list(p("fixed_values", [0.0], "the fixed strategy's commands, per actuator "
                                              "(NaN: none)", read_only=strategy != "fixed"))
        period = _in_range("period", p("period", 0.0, "0: answer each frame as it completes "
                                                      "(lockstep); > 0: answer the latest frame "
                                                      "on a wall-clock timer of this period in "
                                                      "s (real time)"), 0.0, 1.0)
        self.stale_wait = _in_range("stale_wait", p("stale_wait", 0.02, "wall s to wait for a "
                                                                        "missing topic before "
                                                                        "answering a frame "
                                                                        "without it"),
                                    0.001, 1.0)
        names = [n for n in names if n]
        if any(len(x) < len(names) for x in (kinds, lo, hi)):
            raise EcuParameterError("parameters 'actuator_kinds', 'actuator_min' and "
                                    "'actuator_max' need one entry per actuator_names entry")
        for name, kind, a, b in zip(names, kinds, lo, hi, strict=False):
            if kind not in ("pressure", "torque") or not (-_LIMIT <= a < b <= _LIMIT):
                raise EcuParameterError(f"actuator '{name}': expected kind pressure|torque and "
                                        f"finite min < max within ±{_LIMIT:g}, got {kind!r} "
                                        f"[{a}, {b}]")
        if strategy == "fixed" and len(fixed) != len(names) and (names or list(fixed) != [0.0]):
            raise EcuParameterError(f"parameter 'fixed_values': expected one entry per "
                                    f"actuator_names entry (NaN: none), got {len(fixed)} for "
                                    f"{len(names)}")
        actuators = {n: (k, float(a), float(b)) for n, k, a, b in zip(names, kinds, lo, hi,
                                                                       strict=False)}
        commands = ({n: v for n, v in zip(names, fixed, strict=False) if not math.isnan(v)}
                    if strategy == "fixed" else {})
        for name, value in commands.items():
            _, a, b = actuators[name]
            if not a <= value <= b:
                raise EcuParameterError(f"parameter 'fixed_values': {name} = {value!r}: "
                                        f"expected NaN (none) or a value in [{a:g}, {b:g}]")
        reset_thermal = p("reset_thermal_on_time_jump", False, "on a restart of the plant's "
                                                               "clock, also the clutch "
                                                               "temperatures")
        try:
            self.core = EcuCore(strategy, actuators, commands, calibration or None,
                                reset_thermal=reset_thermal)
        except CalibrationError as exc:  # the file named by 'calibration'
            raise EcuParameterError(f"parameter 'calibration': {exc}") from None
        except ValueError as exc:
            raise EcuParameterError(f"parameter 'strategy': {exc}") from None
        self._fixed_names = names if strategy == "fixed" else []
        self._declare_tunables()
        # rclpy ignores an override of an undeclared parameter: a typo, or a gain of another
        # strategy (-p calibration.kp:=5 with the fixed one), would pass unnoticed. Warned,
        # not refused: a `/**:` section of a params file shared by both nodes is legitimate.
        for name in sorted(set(self._parameter_overrides) - set(self._parameters)):
            self.get_logger().warning(
                f"parameter '{name}' is not a parameter of this ECU (strategy {strategy}): "
                f"ignored; expected one of {', '.join(sorted(self._parameters))}")
        # relative names: under a namespace (/car1) they resolve to /car1/ecu/... (its
        # diagnostics too, so that another car's plant does not count them)
        self.pub = {n: self.create_publisher(
            WrenchStamped if k == "torque" else FluidPressure,
            f"ecu/{n}/{'torque' if k == 'torque' else 'pressure'}", QOS)
            for n, (k, _, _) in actuators.items()}
        self.ack = self.create_publisher(Header, "ecu/ack", QOS)
        self.estimate = self.create_publisher(JointState, "ecu/estimate", QOS)
        self.diag = self.create_publisher(DiagnosticArray, "diagnostics", QOS)
        # the resolved names the tags cover (rclpy asks rcl for them at every call)
        self._names = {**{n: pub.topic_name for n, pub in self.pub.items()},
                       "ecu/ack": self.ack.topic_name}
        self.frames: dict[int, dict[str, Any]] = {}
        self.first_seen: dict[int, float] = {}  # stamp → wall time of its first message
        self.missing: set[str] = set()  # topics absent from the last answered frame
        self.undecodable = 0  # serialized sensor messages that were no such message
        self._inputs = [
            self.create_subscription(msg_type, topic.lstrip("/"),
                                     lambda raw, k=key, d=decode: self._on_raw(k, d, raw),
                                     QOS, raw=True)
            for key, (topic, msg_type, decode) in SENSORS.items()]
        self._last_input = -math.inf  # monotonic s of the last sensor message
        self._announcer = self.create_timer(ANNOUNCE_PERIOD, self._announce)
        self._told_ready = False  # announced once that all its ends are matched (_on_watch)
        self.answered = 0
        # the frames answered last: a message stamped with one of them is late and dropped
        # (counted), never a frame of its own (stamps out of order are the core's: E111)
        self._done: deque[int] = deque(maxlen=64)
        self.late = 0
        self.diagnostics_sent = 0
        self._latest: dict[str, Any] | None = None
        self._timer = self.create_timer(period, self._on_timer) if period > 0.0 else None
        self._watch = self.create_timer(0.005, self._on_watch)
        self.add_pre_set_parameters_callback(self._as_declared)
        self.add_on_set_parameters_callback(self._on_set)

    def _param(self, name: str, default: Any, doc: str, *, read_only: bool = True,
               limits: tuple[float, float] | None = None) -> Any:
        """The parameter, of the default's type (an integer for a double is taken as that
        double; a params file's wrong type or a malformed value is refused naming it)."""
        descriptor = ParameterDescriptor(description=doc, read_only=read_only)
        if limits is not None:
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=limits[0], to_value=limits[1], step=0.0)]
        try:
            # rclpy refuses an integer for a double: read the override untyped, convert it,
            # and declare the typed parameter with the converted value
            given = self.declare_parameter(name, default,
                                           ParameterDescriptor(dynamic_typing=True)).value
            self.undeclare_parameter(name)
            value = self.declare_parameter(name, _numbers(given, default), descriptor,
                                           ignore_override=True).value
        except Exception as exc:  # rclpy raises its own types for a wrong type or range
            raise EcuParameterError(f"parameter '{name}': expected a {_kind(default)} "
                                    f"({doc}): {_first_line(exc)}") from None
        if Parameter.Type.from_parameter_value(_numbers(value, default)) != (
                Parameter.Type.from_parameter_value(default)):
            raise EcuParameterError(f"parameter '{name}': expected a {_kind(default)} "
                                    f"({doc}), got {value!r}")
        return value

    def _declare_tunables(self) -> None:
        """``calibration.<field>`` per number of the calibration, read-only if it describes
        the hardware (``fixed_values`` is declared with the others: settable with the fixed
        strategy only)."""
        given = {}
        for name, tunable in self.core.tunables().items():
            if not name.startswith(FIXED):
                value = self._param(name, tunable.value, "the calibration file's value at "
                                    "start-up", read_only=not tunable.live,
                                    limits=(tunable.minimum, tunable.maximum))
                if value != tunable.value:
                    given[name] = value
        try:  # -p calibration.kp:=80 at start-up: from the first frame, and recorded
            self.core.retune(given)
        except ValueError as exc:
            raise EcuParameterError(str(exc)) from None

    def _as_declared(self, parameters: list[Parameter]) -> list[Parameter]:
        """A set's integers for double parameters, as doubles (before rclpy's type check)."""
        return [Parameter(p.name, value=_numbers(p.value, self.get_parameter(p.name).value))
                if self.has_parameter(p.name) else p for p in parameters]

    def _on_set(self, parameters: list[Parameter]) -> SetParametersResult:
        """Check a set of the calibration's numbers or ``fixed_values`` with the core's own
        rules; the core applies it from the next frame (read-only ones never get here)."""
        changes: dict[str, float] = {}
        for p in parameters:
            if p.name == "use_sim_time":  # rclpy's own; this node keeps no clock of its own
                continue
            if p.name == "fixed_values":
                values = list(p.value)
                if len(values) != len(self._fixed_names):
                    return SetParametersResult(successful=False, reason=(
                        f"parameter 'fixed_values': expected one entry per actuator_names "
                        f"entry (NaN: none), got {len(values)} for {len(self._fixed_names)}"))
                changes.update({FIXED + n: v for n, v in zip(self._fixed_names, values,
                                                              strict=True)})
            else:
                changes[p.name] = p.value
        try:
            self.core.retune(changes)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _tag(self, topic: str, stamp: Any, payload: str) -> str:
        if not self._key:
            return ""
        text = f"{topic}|{stamp.sec}|{stamp.nanosec}|{payload}"
        return hmac.new(self._key, text.encode(), "sha256").hexdigest()[:16]

    def _announce(self) -> None:
        """While no frame comes, publish on ecu/ack "ready:<inputs>:<outputs>" (stamp 0,
        tagged as the ack): the fewest publishers any sensor subscription has matched and
        the fewest subscribers any command publisher (or the ack's) has. DDS matches each
        pair of endpoints at both ends, at different moments, and a message sent before its
        reader has matched its writer is lost to it (volatile durability); the plant's own
        counts show only its ends, so it sends no frame before this node's are matched too:
        its first frame, and this node's first answer, cannot be lost to discovery."""
        if time.monotonic() - self._last_input < ANNOUNCE_PERIOD:
            return  # frames are coming: the plant is running
        self._tell(*self._matched())

    def _matched(self) -> tuple[int, int]:
        return (min(sub.get_publisher_count() for sub in self._inputs),
                min(pub.get_subscription_count() for pub in [*self.pub.values(), self.ack]))

    def _tell(self, inputs: int, outputs: int) -> None:
        self._told_ready = self._told_ready or min(inputs, outputs) >= 1
        payload = f"{READY}:{inputs}:{outputs}"
        tag = self._tag(self._names["ecu/ack"], _ZERO, payload)
        # CDR bytes, as the acks (wire.py)
        self.ack.publish(wire.header_bytes(_ZERO, f"{payload}:{tag}" if tag else payload))

    def _on_raw(self, key: str, decode: Callable[[bytes], Any], raw: bytes) -> None:
        try:
            msg = decode(raw)
        except wire.WireError as exc:  # bytes no typed subscription would have taken either
            self.undecodable += 1
            self.get_logger().warning(f"dropped a message on {SENSORS[key][0]}: {exc}",
                                      throttle_duration_sec=1.0)
            return
        self._on_sensor(key, msg)

    def _on_sensor(self, key: str, msg: Any) -> None:
        self._last_input = time.monotonic()
        stamp_ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if stamp_ns in self._done:  # a topic late for a frame answered without it
            self.late += 1
            return
        if stamp_ns not in self.frames:
            self.first_seen[stamp_ns] = time.monotonic()
        frame = self.frames.setdefault(stamp_ns, {})
        frame[key] = msg
        if key in self.missing:
            self.missing.discard(key)  # it is back
        expected = set(SENSORS) - self.missing
        if expected <= set(frame):
            self._complete(stamp_ns)

    def _on_watch(self) -> None:
        """A frame whose missing topics have not come within ``stale_wait`` is answered
        without them (they age in the safety monitor). Before the first frame, the moment
        all its ends are matched is announced at once (the plant waits on it to send its
        first frame), not up to an announcement period later."""
        if not self._told_ready and self._last_input == -math.inf:
            matched = self._matched()
            if min(matched) >= 1:
                self._tell(*matched)
        now = time.monotonic()
        for stamp_ns in sorted(self.frames):
            if now - self.first_seen.get(stamp_ns, now) >= self.stale_wait:
                self.missing |= set(SENSORS) - set(self.frames[stamp_ns])
                self._complete(stamp_ns)

    def _complete(self, stamp_ns: int) -> None:
        self._done.append(stamp_ns)
        frame = self.frames.pop(stamp_ns)
        self.first_seen.pop(stamp_ns, None)
        for old in [s for s in self.frames if s < stamp_ns]:  # incomplete, superseded
            del self.frames[old]
            self.first_seen.pop(old, None)
        stamp = next(iter(frame.values())).header.stamp  # the commands' stamp, as a message's
        frame["_stamp"] = Time(sec=stamp.sec, nanosec=stamp.nanosec)
        if self._timer is None:
            self._answer(frame)
        else:
            self._latest = frame

    def _on_timer(self) -> None:
        if self._latest is not None:
            frame, self._latest = self._latest, None
            self._answer(frame)

    def _answer(self, frame: dict[str, Any]) -> None:
        stamp = frame.pop("_stamp")
        restarts = self.core.restarts
        answer = self.core.answer_values(frame, seconds(stamp))
        if self.core.restarts != restarts:  # a new run: the old one's stamps are not late
            self._done = deque([stamp.sec * 10**9 + stamp.nanosec], maxlen=64)
        # serialized here (wire.py) and published as they are: rclpy's message classes cost
        # more than the encoding
        for name, command in answer.items():
            value = float(command)
            tag = self._tag(self._names[name], stamp, value.hex())
            encode = (wire.wrench_torque_z if self.core.ranges[name].kind == "torque"
                      else wire.fluid_pressure)
            self.pub[name].publish(encode(stamp, tag, value))
        estimate = self.core.estimate
        if estimate:
            self.estimate.publish(wire.joint_positions(stamp, estimate))
        # the frame's statuses before its ack: in one process (one executor, its events in
        # the order published) the recorder then has them once the plant has the ack, before
        # the next frame's messages, which the plant hands it directly (recorder_node.py)
        self._report(stamp)
        # topics are not ordered among themselves: the ack says how many commands to expect
        count = f"{self.core.strategy.name}:{len(answer)}"
        tag = self._tag(self._names["ecu/ack"], stamp, count)  # resolved, as the commands'
        self.ack.publish(wire.header_bytes(stamp, f"{count}:{tag}" if tag else count))
        self.answered += 1

    def _report(self, stamp: Any) -> None:
        """/diagnostics after an answer (the status due, the changes applied) and the log."""
        t = seconds(stamp)
        retunes = self.core.take_retunes()
        if retunes:
            self.diag.publish(wire.diagnostic_array(stamp, [
                (0, "awd_ecu/parameters", f"parameter {r.name} set to {r.new:g}", "awd_ecu",
                 [("parameter", r.name), ("old", f"{r.old!r}"), ("new", f"{r.new!r}"),
                  ("applies_from", f"{r.stamp!r}")])
                for r in retunes]))
        log = self.get_logger()
        for severity, line in self.core.notices(t):
            # one call per severity: rclpy refuses a second severity from one call site
            if severity >= 2:
                log.error(line)
            elif severity:
                log.warning(line)
            else:
                log.info(line)
        diagnostic = self.core.diagnostic(t)
        if diagnostic is not None:
            self.diag.publish(wire.diagnostic_array(stamp, [
                (diagnostic.level, "awd_ecu", diagnostic.message, "awd_ecu",
                 list(diagnostic.values.items()))]))
            self.diagnostics_sent += 1


def _in_range(name: str, value: float, lo: float, hi: float) -> float:
    if not lo <= value <= hi:  # also refuses NaN
        raise EcuParameterError(f"parameter '{name}': expected a number in [{lo:g}, {hi:g}], "
                                f"got {value!r}")
    return float(value)


def _numbers(value: Any, default: Any) -> Any:
    """``value`` with integers turned into floats where ``default`` is a float or a list of
    floats (a list as a list); anything else as it is."""
    value, default = (x.tolist() if hasattr(x, "tolist") else x  # rclpy's array.array
                      for x in (value, default))
    if isinstance(default, float) and type(value) is int:
        return float(value)
    if (isinstance(default, list) and default and isinstance(default[0], float)
            and isinstance(value, list) and value and all(type(v) is int for v in value)):
        return [float(v) for v in value]
    return value


def _kind(default: Any) -> str:
    if isinstance(default, list):
        return f"list of {_kind(default[0])}s"
    return {bool: "boolean", int: "integer", float: "number", str: "string"}[type(default)]


def _die_with_parent() -> None:
    """Started by ``awd run --processes`` (``$AWD_PARENT_PID``): ask the kernel for SIGTERM
    when the parent dies, however it dies (PR_SET_PDEATHSIG), and stop at once if it is
    already gone."""
    parent = os.environ.get("AWD_PARENT_PID")
    if not parent or not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    if os.getppid() != int(parent):
        os.kill(os.getpid(), signal.SIGTERM)


def main(argv: list[str] | None = None) -> int:
    """``ros2 run awd_ecu ecu [--ros-args ...]``: answer sensor frames until SIGINT or SIGTERM
    (handled as a flag checked between spins, never inside rclpy's C++ calls). Discovery
    stays on localhost unless ``ROS_AUTOMATIC_DISCOVERY_RANGE`` says otherwise."""
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.set())
    _die_with_parent()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        rclpy.init(args=sys.argv if argv is None else argv,
                   signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # a malformed --ros-args or params file: rclpy's RCLError
        print(f"ecu: the ROS arguments or parameter file: {_first_line(exc)}", file=sys.stderr)
        return 2
    try:
        try:
            node = EcuNode()
        except EcuParameterError as exc:
            print(f"ecu: {exc}", file=sys.stderr)
            return 2
        executor = EventsExecutor()  # spin_once loops: its spin() hangs (DESIGN.md §5)
        executor.add_node(node)
        # what the start-up made (rclpy, the strategy) left out of the cyclic collector's
        # passes: a full collection would traverse it all between two frames (the plant's tick
        # loops do the same: awd_plant.ros.executor.frozen_heap)
        gc.freeze()
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        return 0
    except ExternalShutdownException:
        return 0
    finally:
        if rclpy.ok():
            rclpy.shutdown()


def _first_line(exc: Exception) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return lines[0] if lines else type(exc).__name__
