"""The ROS 2 transports of a run started by ``awd run``: plant, ECU and recorder nodes over real
DDS, in one process, or with the ECU as its own process (``processes=True``).

``lockstep`` (default, deterministic): the plant ticks and publishes frame k; the runner spins
the executor until the ECU's ``/ecu/ack`` for frame k has arrived (its commands, published
before the ack on reliable topics, are then in), or fails after ``timeout`` wall seconds with a
clear error; the commands apply from tick k + 1, as on the direct transport, so both give the
same numbers. ``realtime``: the plant ticks on the wall clock and the ECU answers on its own
timer. The ECU node is found through the ``awd.ecu_node`` plugin group (the plant never
imports the ECU). One Context per run; the tick loops are executor.py's, the recorder node
recorder_node.py's.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from awd_plant.runner.build import default_calibration, run_metadata
from awd_plant.runner.plugins import load_ecu_node_class
from awd_plant.runner.series import RunSeries, kpi_summary

from .authentication import KEY_ENV, new_key
from .contract import topic
from .domain import ROOT, reserved_domain, ros_namespace
from .executor import (
    LockstepTimeoutError,
    catch_signals,
    check_interrupted,
    drive_lockstep,
    drive_realtime,
    events_executor,
)
from .node import PlantNode, wait_for_ecu
from .recorder import MessageSink
from .recorder_node import RecorderNode


def _ecu_overrides(plant: PlantNode, ecu: str, commands: dict[str, float],
                   calibration: str | None) -> list[Parameter]:
    acts = list(plant.commandable.values())  # the layout's and the wheel brakes
    names = [a.name for a in acts] or [""]
    return [Parameter("strategy", value=ecu),
            Parameter("calibration", value=calibration or default_calibration(ecu) or ""),
            Parameter("actuator_names", value=names),
            Parameter("actuator_kinds", value=[("torque" if a.kind == "torque" else "pressure")
                                               for a in acts] or [""]),
            Parameter("actuator_min", value=[float(a.minimum) for a in acts] or [0.0]),
            Parameter("actuator_max", value=[float(a.maximum) for a in acts] or [0.0]),
            # the fixed strategy commands the layout's actuators (NaN: not the brakes)
            Parameter("fixed_values", value=[float(commands.get(
                a.name, a.default if a.name in plant.actuators else math.nan))
                for a in acts] or [0.0])]


_REAP_WAIT = 0.2  # s a terminated ECU process is given before it is killed
_LOCKSTEP_STALE_WAIT = 1.0  # wall s, the most the ECU's stale_wait allows


def run_lockstep(scenario: str, *, layout: str | None = None, vehicle: str | None = None,
                 ecu: str = "passive", commands: dict[str, float] | None = None,
                 duration: float | None = None, out: Path | None = None,
                 timeout: float = 5.0, transport: str = "lockstep", processes: bool = False,
                 progress: Callable[[float, float], None] | None = None,
                 series: RunSeries | None = None,
                 calibration: str | None = None,
                 sensors: str | None = None, domain: int | None = None,
                 sinks: Sequence[MessageSink] = (),
                 namespace: str = ROOT) -> dict[str, object]:
    """Run a scenario over ROS 2 and record it to ``out`` when given (``series``, when given,
    receives the per-tick time series).

    ``transport``: ``lockstep`` (the plant waits for each ECU answer; deterministic) or
    ``realtime`` (the plant ticks on the wall clock, the ECU answers on its own timer, commands
    apply from the first tick after they arrive). ``processes``: the ECU runs as a separate
    process (the installed ``ecu`` executable), dying with this one.

    Isolation: the run's nodes live on a ROS domain of their own (domain.py: reserved for the
    run, so concurrent runs never see each other; ``domain``: this one, shared on purpose),
    discovered on localhost unless ``ROS_AUTOMATIC_DISCOVERY_RANGE`` says otherwise, and the
    plant takes only its ECU's commands (authentication.py: a fresh session key per run).
    ``sinks`` get a copy of what the bag records (recorder.MessageSink).

    ``namespace`` (``car1`` or ``/car1``; default the root): the plant, ECU and recorder nodes
    run in it, so every topic is ``/car1/...`` (``/car1/clock`` too) and another car in another
    namespace may share the domain (domain.py reserves it per namespace). The bag records the
    names relative to it (the contract's, as at the root) and the namespace in its metadata
    (``namespace``; recorder_node.py says why).
    """
    if transport not in ("lockstep", "realtime"):
        raise ValueError(f"unknown transport {transport!r}: expected lockstep or realtime")
    # the run's topics stay on this machine unless the user chose otherwise
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if processes and os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "OFF":
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # OFF reaches no process
    namespace = ros_namespace(namespace)
    with reserved_domain(domain, namespace) as domain_id:
        return _run(scenario, domain_id, layout=layout, vehicle=vehicle, ecu=ecu,
                    commands=commands, duration=duration, out=out, timeout=timeout,
                    transport=transport, processes=processes, progress=progress,
                    series=series, calibration=calibration, sensors=sensors, sinks=sinks,
                    namespace=namespace)


def _run(scenario: str, domain: int, *, layout: str | None, vehicle: str | None, ecu: str,
         commands: dict[str, float] | None, duration: float | None, out: Path | None,
         timeout: float, transport: str, processes: bool,
         progress: Callable[[float, float], None] | None, series: RunSeries | None,
         calibration: str | None, sensors: str | None,
         sinks: Sequence[MessageSink] = (), namespace: str = ROOT) -> dict[str, object]:
    key = new_key()
    ctx = Context()
    # signals are ours: a flag the loops check, so nothing is raised inside rclpy's C++ calls
    rclpy.init(context=ctx, args=[], domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    previous = catch_signals()
    nodes: list[Node] = []
    recorder: RecorderNode | None = None
    ecu_process: subprocess.Popen | None = None
    try:
        overrides = [Parameter("scenario", value=scenario), Parameter("ecu", value=ecu),
                     Parameter("layout", value=layout or ""),
                     Parameter("sensors", value=sensors or ""),
                     Parameter("vehicle", value=vehicle or ""),
                     Parameter("lockstep_timeout", value=float(timeout))]
        if duration is not None:
            overrides.append(Parameter("duration", value=float(duration)))
        plant = PlantNode(context=ctx, parameter_overrides=overrides, session_key=key,
                          realtime=transport == "realtime", namespace=namespace)
        if series is not None:  # the caller's, with the car's yardsticks the KPIs need
            series.wheelbase, series.understeer = plant.series.wheelbase, plant.series.understeer
            series.couplings = list(plant.series.couplings)  # the slip energy's packs
            plant.series = series
        fixed = ({**{k: v for k, v in plant.scenario.commands.items() if k in plant.actuators},
                  **(commands or {})} if ecu == "fixed" else {})
        ecu_params = _ecu_overrides(plant, ecu, fixed, calibration)
        if transport == "realtime":
            ecu_params.append(Parameter("period", value=plant.control_period))
        else:
            # the plant publishes every topic of a frame before it waits: one can only be
            # missing through a fault, so the ECU waits long for it (wall time, not the
            # default 20 ms) rather than answer a frame without it when the machine is loaded
            # (an ECU process on busy cores) — that would change the numbers of the run
            ecu_params.append(Parameter("stale_wait", value=min(_LOCKSTEP_STALE_WAIT,
                                                                timeout / 2)))
        nodes = [plant]
        if processes:
            ecu_process = _spawn_ecu(ecu_params, domain, key, namespace)
        else:
            nodes.append(load_ecu_node_class()(context=ctx, parameter_overrides=ecu_params,
                                               session_key=key, namespace=namespace))
        if out is not None:
            names = {key: topic(plant.contract, key) for key in [*plant.topic_keys,
                                                                 *plant.contract["ecu_outputs"]]}
            topics = dict(names.values())
            # subscribed: the ECU's outputs and /diagnostics (the ECU's and the plant's); the
            # plant hands over its frame messages and the commands it accepted as its ECU's
            # (recorder_node.py says why)
            subscribed = [names[key][0] for key in ["diagnostics", *plant.contract["ecu_outputs"]]]
            for name, act in plant.commandable.items():
                kind = "torque" if act.kind == "torque" else "pressure"
                topics[plant.command_topic(name)] = plant.contract["commands"][kind]["type"]
            car = plant.car
            # the namespace only when there is one: a root run's metadata stays as it was
            meta = run_metadata(plant.scenario, car, ecu, transport,
                                calibration or default_calibration(ecu),
                                processes=str(processes), sensors=plant.sensors.params.mode,
                                **({"namespace": namespace} if namespace != ROOT else {}))
            recorder = RecorderNode(out, topics, meta, subscribed=subscribed, sinks=sinks,
                                    context=ctx, namespace=namespace)
            plant.record_command = recorder.push
            plant.record_raw = recorder.push_raw
            nodes.append(recorder)
        executor = events_executor(ctx)
        for node in nodes:
            executor.add_node(node)
        wait_for_ecu(executor, plant, timeout,
                     recorded=recorder.subscriptions_by_topic if recorder else None)
        wall = time.perf_counter()
        try:
            if transport == "lockstep":
                drive_lockstep(executor, plant, timeout, progress)
            else:
                drive_realtime(executor, plant, progress)
        except (LockstepTimeoutError, KeyboardInterrupt):
            _flush(executor, 0.1)  # let the recorder take the last frames and the diagnostic
            raise
        plant.closed = True  # the summary counts what came during the run, all recorded
        if recorder is not None:
            _drain(executor, recorder, plant, timeout)
        wall = time.perf_counter() - wall
        return {**kpi_summary(plant.series), "scenario": plant.scenario.name,
                "layout": plant.car.layout.name, "ecu": ecu, "transport": transport,
                "processes": processes, "sim_time": round(plant.car.time, 6),
                "wall_time": round(wall, 3),
                "real_time_factor": round(plant.car.time / wall, 2) if wall > 0 else None,
                "frames": plant.tick_count, "refused_commands": plant.refused,
                "foreign_messages": plant.foreign, "domain": domain, "namespace": namespace,
                "published": dict(plant.published),
                "recorded": dict(recorder.counts) if recorder else None,
                "bag": str(out) if out is not None else None,
                "energy": plant.car.energy().summary()}
    finally:
        if ecu_process is not None:
            ecu_process.terminate()  # first: its shutdown overlaps ours
        if recorder is not None:
            recorder.close()
        for node in nodes:
            node.destroy_node()
        rclpy.shutdown(context=ctx)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if ecu_process is not None:
            _reap(ecu_process)


def _reap(process: subprocess.Popen) -> None:
    """Wait briefly for a terminated child, then kill it: an exit stays within a second."""
    try:
        process.wait(timeout=_REAP_WAIT)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def _flush(executor: Executor, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            executor.spin_once(timeout_sec=0.01)
        except Exception:
            return


def _spawn_ecu(params: list[Parameter], domain: int, key: str,
               namespace: str) -> subprocess.Popen:
    """The installed ``ecu`` executable with these parameters (``-p name:=value``) on the
    run's domain and in its namespace (``-r __ns:=/car1``), given the session key through its
    environment (a ROS parameter would be readable by any node of the domain) and told to die
    with this process (``AWD_PARENT_PID``: the ECU asks the kernel for SIGTERM when its
    parent dies)."""
    exe = Path(sys.executable).parent / "ecu"
    if not exe.is_file():
        raise FileNotFoundError(f"--processes needs the installed 'ecu' executable, not found "
                                f"at {exe}")
    args = [str(exe), "--ros-args", "-r", f"__ns:={namespace}"]
    for p in params:
        value = p.value
        text = ("[" + ",".join(_ros_value(v) for v in value) + "]"
                if isinstance(value, list) else _ros_value(value))
        args += ["-p", f"{p.name}:={text}"]
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), KEY_ENV: key,
           "AWD_PARENT_PID": str(os.getpid())}
    return subprocess.Popen(args, env=env, stderr=subprocess.PIPE, text=True)


def _ros_value(value: object) -> str:
    if isinstance(value, str):
        return f"'{value}'" if value else "''"
    return repr(float(value)) if isinstance(value, float) else str(value)


def _drain(executor: Executor, recorder: RecorderNode, plant: PlantNode,
           timeout: float) -> None:
    """Spin until the recorder has every message the plant published and every command the
    plant received (what the ECU sent)."""
    deadline = time.monotonic() + timeout
    expected = {topic(plant.contract, k)[0]: n for k, n in plant.published.items()}
    for name in plant.commandable:
        expected[plant.command_topic(name)] = plant.commands_received.get(name, 0)
    diagnostics = plant.contract["topics"]["diagnostics"]["name"]
    expected[diagnostics] = expected.get(diagnostics, 0) + plant.ecu_diagnostics
    while any(recorder.counts.get(t, 0) < n for t, n in expected.items()):
        if time.monotonic() > deadline:
            missing = {t: n - recorder.counts.get(t, 0) for t, n in expected.items()
                       if recorder.counts.get(t, 0) < n}
            raise LockstepTimeoutError(f"recorder: messages still missing after {timeout:g} s: "
                                       f"{missing}")
        executor.spin_once(timeout_sec=0.01)
        check_interrupted()
