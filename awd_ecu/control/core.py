"""The ECU without transport: input conditioning, the safety monitor and the strategy, from
one sensor frame to the actuator commands (no ROS here).

The ROS node (awd_ecu.ros.node) and the bag regression both call :meth:`EcuCore.answer_values`
with the messages of one tick, the direct transport :meth:`EcuCore.answer_direct` with the
plant's frame; both reach :meth:`EcuCore.decide`, so every transport computes the same
commands. Registered as the ``awd.ecu`` plugin ``default``.

A frame whose stamp is out of order (safety.py: backwards, repeated, from the future or not
finite) is used for nothing — not conditioned, not stepped, its messages not kept as the
topics' last ones — and answered with the last commands scaled by the monitor's ramping
factor (E111).

A frame stamped more than :data:`RESTART_JUMP` before the last accepted one is a restart of
the plant's clock (a new run, a bag replayed again), not a late frame: the core starts again
as new — estimates, controller states, filters, the safety monitor, the diagnostic timing and
the fault log — keeping its calibration (and the clutch packs' temperatures unless
``reset_thermal``), so a replayed run is answered exactly as the first time.

The scalar calibration fields and the fixed strategy's commands can be changed while it runs
(:meth:`EcuCore.retune`): checked at once by the calibration's own rules, applied from the
next frame, and recorded (:meth:`EcuCore.take_retunes`) with the sim time they apply from.

A sensor message that is malformed (joints.py: a joint missing, unknown or repeated, an array
of the wrong length or empty where the ECU needs it) is refused: E114 WARN naming the topic and
the fault, for as long as that topic's messages stay malformed. Its topic is not fresh, so the
ECU goes on with the topic's last valid message, which ages as a topic that stopped does: stale
after the monitor's timeout (E101/E105/E106, ERROR, the ramp to the safe state). A malformed
message is never read as zeros, and before every topic has had a valid message the ECU commands
the safe state and reports it (safety.py: "no valid ... message yet", ERROR).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .calibration import CalibrationError, retuned, scalar_fields
from .fault_log import FaultLog
from .frame import (
    MALFORMED,
    REQUIRED,
    TOPICS,
    SensorFrame,
    frame_from_readings,
    read_topic,
    seconds,
)
from .joints import JointStateError
from .plausibility import WARN, Faults, InputConditioner
from .registry import make_strategy
from .safety import CODES, SafetyMonitor
from .strategy import ActuatorRange, FixedStrategy, Strategy

# s: a stamp this far behind the last accepted one is a restarted clock (chosen: as far back
# as the monitor's max_step looks ahead, longer than any late message the node passes on —
# it drops those of the last 64 frames it answered, 0.64 s at 10 ms)
RESTART_JUMP = 1.0
CALIBRATION, FIXED = "calibration.", "fixed_values."
ALL_TOPICS = frozenset(CODES)  # a frame of the direct transport: every topic fresh


@dataclass(frozen=True)
class Tunable:
    """A number of the ECU's configuration by its parameter name: its value and range;
    ``live``: it may change while the ECU runs (else it describes the hardware)."""

    value: float
    minimum: float
    maximum: float
    live: bool = True


@dataclass(frozen=True)
class Retune:
    """An accepted change of ``name`` from ``old`` to ``new``, applied from the frame at
    ``stamp`` (s of sim time)."""

    name: str
    old: float
    new: float
    stamp: float


@dataclass(frozen=True)
class Diagnostic:
    """One /diagnostics status of the ECU: level 0 OK, 1 WARN, 2 ERROR; values by key."""

    level: int
    message: str
    values: dict[str, str]


class EcuCore:
    """Strategy + message conversion. ``actuators``: {name: (kind, min, max)}."""

    def __init__(self, strategy: str, actuators: dict[str, tuple[str, float, float]],
                 commands: dict[str, float] | None = None,
                 calibration: str | None = None, reset_thermal: bool = False) -> None:
        self.ranges = {name: ActuatorRange(name, kind, lo, hi)
                       for name, (kind, lo, hi) in actuators.items()}
        self.strategy: Strategy = make_strategy(strategy, self.ranges, commands, calibration)
        self.reset_thermal = reset_thermal
        self.monitor = SafetyMonitor()
        self.conditioner = InputConditioner()
        self.restarts = 0
        self._pending: dict[str, Any] = {}  # accepted changes for the next frame
        self._retunes: list[Retune] = []  # applied, not yet taken
        self._notes: list[tuple[int, str]] = []  # log lines not yet taken (notices)
        self._start()

    def _start(self) -> None:
        """The state of a new run (at construction and on a restarted clock)."""
        self.last: dict[str, float] = {}
        self._commands: dict[str, float] | None = None  # the strategy's last, unscaled
        self._readings: dict[str, Any] = {}  # topic key → its last valid message, read
        self._wheel_stamp = math.nan  # s: the stamp of the last valid wheel-speed message
        self._malformed: dict[str, str] = {}  # topic key → why its last message was refused
        self._last_diagnostic = -math.inf
        self._diagnosed_faults: set[str] = set()
        self._fault_log = FaultLog()

    def restart(self, stamp: float) -> None:
        """Start again as new before the frame at ``stamp`` (module docstring)."""
        last = self.monitor.last_stamp
        self.strategy.reset()
        thermal = getattr(self.strategy, "thermal", None)
        if self.reset_thermal and thermal is not None:
            thermal.reset()
        m = self.monitor
        self.monitor = SafetyMonitor(timeout=m.timeout, ramp=m.ramp, max_step=m.max_step)
        self.conditioner.reset()
        self._start()
        self.restarts += 1
        kept = ("no clutch temperatures" if thermal is None else
                f"clutch temperatures {'reset' if self.reset_thermal else 'kept'}")
        self._notes.append((1, f"sim time jumped back from {last:.3f} s to {stamp:.3f} s: the "
                               f"plant restarted; the ECU starts again ({kept})"))

    def _restarted(self, stamp: float) -> bool:
        last = self.monitor.last_stamp
        return last is not None and math.isfinite(stamp) and stamp < last - RESTART_JUMP

    # --- run-time changes ----------------------------------------------------------------

    def tunables(self) -> dict[str, Tunable]:
        """What :meth:`retune` takes, by parameter name: ``calibration.<field>`` for each
        number of the strategy's calibration, ``fixed_values.<actuator>`` for the fixed
        strategy's commands (NaN: none)."""
        found: dict[str, Tunable] = {}
        strategy: Any = self.strategy
        if hasattr(strategy, "calibration") and hasattr(strategy, "ranges"):
            fixed = getattr(strategy, "fixed_fields", ())
            for name, (value, lo, hi) in scalar_fields(strategy.calibration,
                                                       strategy.ranges).items():
                found[CALIBRATION + name] = Tunable(value, lo, hi, name not in fixed)
        if isinstance(strategy, FixedStrategy):
            for name, r in self.ranges.items():
                found[FIXED + name] = Tunable(strategy.commands.get(name, math.nan),
                                              r.minimum, r.maximum)
        return found

    def retune(self, changes: dict[str, float]) -> None:
        """Accept ``changes`` {parameter name: value} for the next frame, all or none:
        ValueError naming the parameter, what it expects and what it got."""
        tunables = self.tunables()
        pending = {**self._pending}
        calibration = pending.get("calibration", getattr(self.strategy, "calibration", None))
        fields = {}
        for name, value in changes.items():
            tunable = tunables.get(name)
            if tunable is None or not tunable.live:
                # the ROS parameters: fixed_values.<actuator> are the entries of fixed_values
                live = ", ".join(dict.fromkeys(
                    "fixed_values" if n.startswith(FIXED) else n
                    for n, t in tunables.items() if t.live)) or "none"
                raise ValueError(f"parameter '{name}': cannot change while the ECU runs "
                                 f"(expected one of {live})")
            if name.startswith(FIXED):
                x = float(value)
                if not (math.isnan(x) or tunable.minimum <= x <= tunable.maximum):
                    raise ValueError(f"parameter 'fixed_values': {name.removeprefix(FIXED)} = "
                                     f"{x!r}: expected NaN (none) or a value in "
                                     f"[{tunable.minimum:g}, {tunable.maximum:g}]")
                pending.setdefault("fixed", {})[name.removeprefix(FIXED)] = x
            else:
                fields[name.removeprefix(CALIBRATION)] = value
        if fields:
            strategy: Any = self.strategy
            try:
                calibration = retuned(calibration, strategy.ranges, fields, "calibration")
            except CalibrationError as exc:
                raise ValueError(f"parameter '{CALIBRATION}{exc.field}': {exc.detail}"
                                 ) from None
            if hasattr(strategy, "check"):
                strategy.check(calibration)
            pending["calibration"] = calibration
        self._pending = pending

    def _apply_pending(self, t: float) -> None:
        if not self._pending:
            return
        before = {n: x.value for n, x in self.tunables().items()}
        strategy: Any = self.strategy
        if "calibration" in self._pending:
            new = self._pending["calibration"]
            if hasattr(strategy, "recalibrate"):
                strategy.recalibrate(new)
            else:
                strategy.calibration = new
        if "fixed" in self._pending:
            values = {**strategy.commands, **self._pending["fixed"]}
            strategy.set_commands({n: v for n, v in values.items() if not math.isnan(v)})
        self._pending = {}
        for name, x in self.tunables().items():
            old = before[name]
            if x.value != old and not (math.isnan(x.value) and math.isnan(old)):
                self._retunes.append(Retune(name, old, x.value, t))
                self._notes.append((0, f"parameter {name}: {old:g} -> {x.value:g} from "
                                       f"t = {t:.3f} s"))

    def take_retunes(self) -> list[Retune]:
        """The changes applied since the last call, in order."""
        taken, self._retunes = self._retunes, []
        return taken

    def notices(self, t: float) -> list[tuple[int, str]]:
        """The log lines due after the answer at ``t`` (s): [(severity 0 info, 1 warn,
        2 error, line)] — a restart, applied changes, and the faults and mode that changed,
        rate-limited per code (fault_log.py)."""
        states = {code: (self.monitor.severities.get(code, 0), f"{code} {why}")
                  for code, why in self.monitor.faults.items()}
        states["mode"] = (self.monitor.level, f"mode {self.mode}")
        lines = [*self._notes, *self._fault_log.update(t, states)]
        self._notes = []
        return lines

    @property
    def status(self) -> dict[str, float]:
        """The strategy's key estimates (temperatures, derating ...), for /diagnostics."""
        return {**getattr(self.strategy, "status", {}), "safety_factor": self.monitor.factor}

    @property
    def estimate(self) -> dict[str, float]:
        """The strategy's state estimate (estimation.py: speed, lateral speed, side slip, μ,
        slips) for /ecu/estimate; empty for a strategy that estimates nothing."""
        state = getattr(getattr(self.strategy, "estimator", None), "state", None)
        return state.as_dict() if state is not None else {}

    @property
    def mode(self) -> str:
        """normal, degraded (a substitute input in use) or safe (ramping to the safe state)."""
        return self.monitor.mode

    def diagnostic(self, t: float) -> Diagnostic | None:
        """The status due at t (s), after an answer: once a second, and at once when the set
        of faults changes (so a fault is never hidden between two periodic reports)."""
        faults = self.monitor.faults
        changed = set(faults) != self._diagnosed_faults
        self._diagnosed_faults = set(faults)
        if not changed and t - self._last_diagnostic < 1.0 - 1e-9:
            return None
        self._last_diagnostic = t
        message = ("; ".join(f"{c} {d}" for c, d in faults.items()) if faults
                   else f"strategy {self.strategy.name}")
        values = {"mode": self.mode, **{k: f"{v:g}" for k, v in {**self.last,
                                                                  **self.status}.items()}}
        return Diagnostic(self.monitor.level, message, values)

    def decide(self, frame: SensorFrame, fresh: set[str] | None = None,
               stamp: float | None = None, found: Faults | None = None) -> dict[str, float]:
        """{actuator: command} for one frame: the frame is conditioned (plausibility), the
        safety monitor told which topics in it are fresh (all when ``fresh`` is None), the
        strategy stepped, and its commands scaled by the monitor's factor and clamped to
        each actuator's range. ``stamp``: the time of the answer when it differs from the
        frame's own (that of its wheel-speed message, older while that topic is stale);
        ``found``: faults found before the frame was built (refused messages)."""
        t = frame.stamp if stamp is None else stamp
        if self._restarted(t):
            self.restart(t)
        if not self.monitor.accepts(t):
            return self._rejected(t)
        if self._pending:
            self._apply_pending(t)
        clean, checks = self.conditioner.condition(frame)
        strategy = self.strategy
        self._commands = strategy.step(clean)
        # the strategy's own guards (estimator, thermal model), found in this step
        guards = getattr(strategy, "faults", None)
        if guards:
            checks.update(guards)
        if found:
            checks.update(found)
        factor = self.monitor.update(t, ALL_TOPICS if fresh is None else fresh, checks)
        return self._scaled(factor)

    def _scaled(self, factor: float) -> dict[str, float]:
        """The strategy's last commands scaled by ``factor`` and clamped (also ``last``)."""
        ranges, last = self.ranges, {}
        for name, v in (self._commands or {}).items():
            clamp = ranges[name].clamp
            last[name] = clamp(clamp(v) * factor)
        self.last = last
        return dict(last)

    def _rejected(self, stamp: float) -> dict[str, float]:
        """The answer to an out-of-order frame: nothing of it used (E111), the last
        commands at the ramping factor; the safe state before any command."""
        factor = self.monitor.reject(stamp)
        if self._commands is None:
            return {n: r.clamp(0.0) for n, r in self.ranges.items()}
        return self._scaled(factor)

    def answer_values(self, msgs: dict[str, Any], stamp: float) -> dict[str, float]:
        """{actuator: command} for one frame of messages at ``stamp`` (s). A topic missing
        from ``msgs`` is taken from its last message and ages: the safety monitor ramps the
        commands to the safe state while any input is stale. Any objects with the ROS
        messages' fields will do (rclpy messages, or rosbags' when replaying a bag). A
        malformed message is refused (E114): its topic is not fresh and keeps its last valid
        message."""
        if self._restarted(stamp):
            self.restart(stamp)
        if not self.monitor.accepts(stamp):
            return self._rejected(stamp)
        fresh = set()
        for key, msg in msgs.items():
            try:
                reading = read_topic(key, msg)
            except JointStateError as exc:
                self._malformed[key] = f"malformed {TOPICS[key][0]}: {exc}"
                continue
            self._malformed.pop(key, None)
            self._readings[key] = reading
            fresh.add(key)
            if key == "wheel_speed_sensors":
                self._wheel_stamp = seconds(msg.header.stamp)
        found: Faults = {}
        if self._malformed:
            found[MALFORMED] = (WARN, "; ".join(v for _, v in sorted(self._malformed.items())))
        if not all(k in self._readings for k in REQUIRED):
            self.monitor.update(stamp, fresh, found)
            return {n: r.clamp(0.0) for n, r in self.ranges.items()}  # never seen: safe
        return self.decide(frame_from_readings(self._readings, self._wheel_stamp), fresh,
                           stamp, found)

    def answer_direct(self, frame: Any) -> dict[str, float]:
        """{actuator: command} for the plant's own frame object (the direct transport): its
        bus signals and pedals, the same fields as the messages carry, without building
        them."""
        bus = frame.bus
        # positional, in SensorFrame's field order (a frame per call: keywords cost more)
        return self.decide(SensorFrame(
            frame.stamp, tuple(bus.wheel_speed), bus.yaw_rate, bus.ax, bus.ay, frame.throttle,
            frame.brake, bus.steering, bus.engine_speed, bus.engine_torque, bus.engine_request,
            bus.gear, bus.abs_active))
