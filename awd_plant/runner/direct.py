"""The direct transport: the vehicle and the ECU coupled in-process, no DDS (headless runs,
sweeps, CI).

Ordering (DESIGN.md §2): a control period (10 ms) is N physics sub-steps (1 ms); the ECU sees
the sensor frame of tick k and its command applies from tick k+1, as on the ROS transports.
The ECU is found through the ``awd.ecu`` plugin group (the plant never imports it). A run is
recorded by handing it a :class:`FrameRecorder`, such as the ROS adapter's bag recorder
(awd_plant.ros.recorder.BagRecorder): this layer writes no file format of its own.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Protocol

from awd_plant.physics.vehicle import Vehicle

from .build import (
    build_sensors,
    build_vehicle,
    coupling_names,
    default_calibration,
    ecu_actuators,
    reference_understeer,
    run_metadata,
)
from .config import Scenario, VehicleConfig
from .driver import Driver
from .frame import Frame, sensor_frame
from .plugins import load_ecu_class
from .series import RunSeries, kpi_summary, record_frame


class FrameRecorder(Protocol):
    """Where a direct run's messages go: opened with the run's metadata and its actuators
    ({name: "pressure" | "torque"}) once the vehicle is built, then given every frame, the
    commands answering it, the ECU's estimate and status, and closed (also on an error or
    Ctrl-C)."""

    path: Path

    def open(self, metadata: dict[str, str], actuators: dict[str, str]) -> None: ...

    def write_frame(self, frame: Frame) -> None: ...

    def write_commands(self, t: float, commands: dict[str, float]) -> None: ...

    def write_estimate(self, t: float, values: dict[str, float]) -> None: ...

    def write_diagnostics(self, t: float, name: str, level: int, message: str,
                          values: dict[str, str] | None = None) -> None: ...

    def close(self) -> None: ...


def apply_commands(car: Vehicle, commands: dict[str, float]) -> int:
    """Apply ECU commands; a non-finite or out-of-range value is refused (the last valid
    command stays). Returns how many were refused."""
    refused = 0
    actuators = car.actuators  # a merged dict: built once per call, not per command
    for name, value in commands.items():
        act = actuators.get(name)
        if act is None or not math.isfinite(value) or not act.minimum <= value <= act.maximum:
            refused += 1
            continue
        car.command(name, value)
    return refused


def run_direct(scenario: Scenario, *, layout: str | None = None,
               vehicle: str | VehicleConfig | None = None,
               duration: float | None = None, recorder: FrameRecorder | None = None,
               ecu: str = "passive",
               commands: dict[str, float] | None = None, dt: float = 1e-3,
               control_period: float = 0.01,
               progress: Callable[[float, float], None] | None = None,
               series: RunSeries | None = None,
               calibration: str | None = None,
               sensors: str | None = None) -> dict[str, object]:
    """Run a scenario headless; record it to ``recorder`` when given; return the KPI summary
    (and fill ``series`` with the per-tick time series when given). ``sensors``: production |
    ideal (None: the scenario's, else the vehicle's)."""
    car = build_vehicle(scenario, layout, vehicle)
    suite = build_sensors(car, scenario, control_period, sensors)
    acts = ecu_actuators(car)
    # the scenario's fixed commands for the actuators this layout has, then the caller's
    fixed = ({**{k: v for k, v in scenario.commands.items() if k in acts}, **(commands or {})}
             if ecu == "fixed" else {})
    core = load_ecu_class()(ecu, acts, fixed, calibration or default_calibration(ecu))
    refused = 0
    fault_codes: set[str] = set()  # every ECU fault code seen (a plugin ECU may have none)
    driver = Driver(scenario, car.params.wheelbase)
    total = scenario.duration if duration is None else duration
    substeps = max(1, round(control_period / dt))
    ticks = round(total / control_period)
    # what the bag records commands for: the layout's actuators and the wheel brakes
    actuators = {a.name: ("torque" if a.kind == "torque" else "pressure")
                 for a in car.actuators.values()}
    if recorder is not None:
        recorder.open(run_metadata(scenario, car, ecu, "direct",
                                   calibration or default_calibration(ecu),
                                   sensors=suite.params.mode), actuators)
    series = RunSeries() if series is None else series
    series.wheelbase = car.params.wheelbase
    series.understeer = reference_understeer(car)
    couplings = coupling_names(car)
    series.couplings = list(couplings)
    diagnose = getattr(core, "diagnostic", None)
    wall = time.perf_counter()
    try:
        for k in range(ticks):
            inputs = driver(car.time, car.body, control_period)
            car.advance(dt, inputs, substeps)
            # a lean frame when nothing records it (what the series and the ECU read only)
            frame = sensor_frame(car, couplings, (inputs.throttle, inputs.brake, inputs.steer),
                                 suite, full=recorder is not None)
            record_frame(series, frame)
            # the ECU answers frame k; its commands apply from tick k + 1
            answer = core.answer_direct(frame)
            fault_codes.update(getattr(getattr(core, "monitor", None), "faults", ()))
            refused += apply_commands(car, answer)
            if recorder is not None:
                recorder.write_frame(frame)
                recorder.write_commands(frame.stamp, answer)
                estimate = getattr(core, "estimate", None)
                if estimate:
                    recorder.write_estimate(frame.stamp, estimate)
                # the ECU's status as its node would publish it (a plugin ECU may have none)
                status = diagnose(frame.stamp) if diagnose is not None else None
                if status is not None:
                    recorder.write_diagnostics(frame.stamp, "awd_ecu", status.level,
                                               status.message, status.values)
            if not series.finite:
                break
            if progress is not None and (k % 100 == 0 or k == ticks - 1):
                progress(car.time, total)
    finally:
        if recorder is not None:
            recorder.close()
    wall = time.perf_counter() - wall
    kpis = kpi_summary(series)
    kpis.update(scenario=scenario.name, layout=car.layout.name, ecu=ecu,
                refused_commands=refused, ecu_fault_codes=sorted(fault_codes),
                sensors=suite.params.mode, sim_time=round(car.time, 6), wall_time=round(wall, 3),
                real_time_factor=round(car.time / wall, 2) if wall > 0 else None,
                bag=str(recorder.path) if recorder is not None else None,
                energy=car.energy().summary())
    return kpis
