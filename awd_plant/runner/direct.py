"""Headless runs: the vehicle and a command source coupled in-process (the ``direct``
transport), recorded in the bag format of the ROS path.

Ordering (DESIGN.md §2): a control period (10 ms) is N physics sub-steps (1 ms); the command
source sees the sensor frame of tick k and its command applies from tick k+1.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from awd_plant.physics import vehicle_kernel as kernel
from awd_plant.physics.driveline.elements import Clutch
from awd_plant.physics.traction_control import TractionControl
from awd_plant.physics.tyre import load_surfaces
from awd_plant.physics.vehicle import Vehicle
from awd_plant.ros.recorder import BagRecorder, Frame

from .config import Scenario, load_vehicle
from .driver import Driver
from .paths import config_dir, find_layout
from .plugins import load_ecu_class

VERSION = "0.1.0"
ENGINE = "engine"  # the /vehicle/driveline entry of the engine (crankshaft)


@dataclass
class RunSeries:
    """The time series the KPIs are computed from (one entry per control tick)."""

    t: list[float] = field(default_factory=list)
    v: list[float] = field(default_factory=list)
    ax: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    yaw_rate: list[float] = field(default_factory=list)
    slip: list[list[float]] = field(default_factory=list)
    coupling_torque: list[float] = field(default_factory=list)  # largest |T| of the couplings
    steer: list[float] = field(default_factory=list)  # mean road-wheel angle, rad
    vy: list[float] = field(default_factory=list)
    finite: bool = True
    max_wheel_speed: float = 0.0
    wheelbase: float = 3.0  # m, for the yaw-rate reference


def yaw_tracking(s: RunSeries) -> tuple[float, float]:
    """(RMS of r_ref − r in rad/s, peak |side slip β| in rad) over the run.

    r_ref = v·δ/L, the neutral-steer yaw rate of the steering input, capped at the dry-road
    limit g/v (μ = 1): a fixed yardstick for every layout and ECU, independent of any ECU's own
    estimates. β = atan2(v_y, v_x) with v_x ≈ v (REP-103: positive to the left).
    """
    v, steer, r = np.array(s.v), np.array(s.steer), np.array(s.yaw_rate)
    cap = 9.81 / np.maximum(v, 1.0)
    reference = np.clip(v * steer / s.wheelbase, -cap, cap)
    beta = np.arctan2(np.array(s.vy), np.maximum(v, 0.1))
    return float(np.sqrt(np.mean((reference - r) ** 2))), float(np.max(np.abs(beta)))


def build_vehicle(scenario: Scenario, layout: str | None = None,
                  vehicle: str | None = None) -> Vehicle:
    cfg = load_vehicle(vehicle or scenario.vehicle)
    lay = find_layout(layout or scenario.layout or cfg.layout)
    car = Vehicle(cfg.params, lay, scenario.road, load_surfaces(config_dir() / "surfaces.yaml"))
    if scenario.initial_speed > 0.0:
        car.set_speed(scenario.initial_speed)
    car.neutral = scenario.neutral
    if scenario.traction_control is not None:
        car.traction_control = TractionControl(scenario.traction_control)
    return car


def default_calibration(strategy: str) -> str | None:
    """``config/ecu/<strategy>.yaml`` when the strategy has one."""
    path = config_dir() / "ecu" / f"{strategy}.yaml"
    return str(path) if path.is_file() else None


def apply_commands(car: Vehicle, commands: dict[str, float]) -> int:
    """Apply ECU commands; a non-finite or out-of-range value is refused (the last valid
    command stays). Returns how many were refused."""
    refused = 0
    for name, value in commands.items():
        act = car.layout.actuators.get(name)
        if act is None or not math.isfinite(value) or not act.minimum <= value <= act.maximum:
            refused += 1
            continue
        car.command(name, value)
    return refused


def car_file(car: Vehicle) -> str:
    return str(config_dir() / "vehicles" / f"{car.params.name}.yaml")


def config_hash(*files: str) -> str:
    """SHA-256 (first 16 hex digits) over the configuration files a run was built from."""
    digest = hashlib.sha256()
    for name in files:
        path = Path(name)
        digest.update(path.read_bytes() if path.is_file() else name.encode())
    return digest.hexdigest()[:16]


def run_metadata(scenario: Scenario, car: Vehicle, ecu: str, transport: str,
                 calibration: str | None, **extra: str) -> dict[str, str]:
    """What a bag records of its run (rosbag2 custom_data ``awd.*``): the hash covers the
    scenario, layout, vehicle and calibration files."""
    files = [scenario.file, car.layout.file, car_file(car)] + ([calibration] if calibration
                                                                else [])
    return {"scenario": scenario.name, "layout": car.layout.name, "ecu": ecu,
            "calibration": str(calibration or ""), "vehicle": car.params.name,
            "wheelbase": f"{car.params.wheelbase:g}",
            "clutches": ",".join(coupling_names(car)),
            "transport": transport, **extra, "config_hash": config_hash(*files),
            "version": VERSION}


def coupling_names(car: Vehicle) -> list[str]:
    """The layout's clutches (not the wheel brakes the vehicle adds), as /vehicle/driveline
    names them."""
    return [c.name for c in car.layout.elements if isinstance(c, Clutch)]


def _frame(car: Vehicle, couplings: list[str], drive: tuple[float, float, float]) -> Frame:
    """The sensor frame of the present state: wheels, body, every shaft and coupling."""
    net, b = car.net, car.body
    names = [*net.shaft_names]
    speeds = net.omega.tolist()
    torques = [0.0] * len(speeds)
    # the engine (crankshaft): its speed and brake torque, on its shaft when it is one
    if ENGINE in names:
        torques[names.index(ENGINE)] = car.engine_torque
    else:
        names.append(ENGINE)
        speeds.append(car.engine_speed)
        torques.append(car.engine_torque)
    names += couplings
    slips, transmitted = net.clutch_slips_torques(couplings)
    speeds += slips.tolist()
    torques += transmitted.tolist()
    wheel = car.wheel_array
    return Frame(
        stamp=car.time, wheel_angle=wheel[:, kernel.ANGLE].tolist(),
        wheel_speed=net.omega[car.wheel_index].tolist(),
        hub_torque=car.hub_torques(),
        slip_ratio=wheel[:, kernel.KAPPA].tolist(),
        slip_angle=np.arctan(wheel[:, kernel.TAN_ALPHA]).tolist(),
        x=b.x, y=b.y, yaw=b.yaw, vx=b.vx, vy=b.vy, yaw_rate=b.r, ax=b.ax, ay=b.ay,
        driveline_names=names, driveline_speed=speeds, driveline_torque=torques,
        throttle=drive[0], brake=drive[1], steering=drive[2])


def run_direct(scenario: Scenario, *, layout: str | None = None, vehicle: str | None = None,
               duration: float | None = None, out: Path | None = None, ecu: str = "passive",
               commands: dict[str, float] | None = None, dt: float = 1e-3,
               control_period: float = 0.01,
               progress: Callable[[float, float], None] | None = None,
               series: RunSeries | None = None,
               calibration: str | None = None) -> dict[str, object]:
    """Run a scenario headless; record to ``out`` when given; return the KPI summary (and
    fill ``series`` with the per-tick time series when given)."""
    car = build_vehicle(scenario, layout, vehicle)
    acts = car.layout.actuators
    # the scenario's fixed commands for the actuators this layout has, then the caller's
    fixed = ({**{k: v for k, v in scenario.commands.items() if k in acts}, **(commands or {})}
             if ecu == "fixed" else {})
    core = load_ecu_class()(ecu, {a.name: (a.kind, a.minimum, a.maximum)
                                  for a in acts.values()}, fixed,
                            calibration or default_calibration(ecu))
    refused = 0
    fault_codes: set[str] = set()  # every ECU fault code seen (a plugin ECU may have none)
    driver = Driver(scenario, car.params.wheelbase)
    total = scenario.duration if duration is None else duration
    substeps = max(1, round(control_period / dt))
    ticks = round(total / control_period)
    actuators = {a.name: ("torque" if a.kind == "torque" else "pressure")
                 for a in car.layout.actuators.values()}
    recorder = None
    if out is not None:
        meta = run_metadata(scenario, car, ecu, "direct",
                            calibration or default_calibration(ecu))
        recorder = BagRecorder(out, meta, actuators)
    series = RunSeries() if series is None else series
    series.wheelbase = car.params.wheelbase
    couplings = coupling_names(car)
    diagnose = getattr(core, "diagnostic", None)
    wall = time.perf_counter()
    try:
        for k in range(ticks):
            inputs = driver(car.time, car.body, control_period)
            for _ in range(substeps):
                car.step(dt, inputs)
            frame = _frame(car, couplings, (inputs.throttle, inputs.brake, inputs.steer))
            _record_series(series, frame)
            # the ECU answers frame k; its commands apply from tick k + 1
            answer = core.answer_direct(frame)
            fault_codes.update(getattr(getattr(core, "monitor", None), "faults", ()))
            refused += apply_commands(car, answer)
            if recorder is not None:
                recorder.write_frame(frame)
                recorder.write_commands(frame.stamp, answer)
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
                sim_time=round(car.time, 6), wall_time=round(wall, 3),
                real_time_factor=round(car.time / wall, 2) if wall > 0 else None,
                bag=str(out) if out is not None else None)
    return kpis


def _record_series(s: RunSeries, f: Frame) -> None:
    s.t.append(f.stamp)
    s.v.append(math.hypot(f.vx, f.vy))
    s.ax.append(f.ax)
    s.x.append(f.x)
    s.yaw_rate.append(f.yaw_rate)
    s.slip.append(list(f.slip_ratio))
    s.steer.append(f.steering)
    s.vy.append(f.vy)
    # the frame's driveline torques are 0 for the shafts, the engine's brake torque and the
    # transmitted torque of each coupling: the largest magnitude but the engine's is the most
    # loaded coupling's
    s.coupling_torque.append(max((abs(t) for n, t in zip(f.driveline_names, f.driveline_torque,
                                                         strict=True) if n != ENGINE),
                                 default=0.0))
    # NaN and ±inf survive a sum, so one test covers every value
    s.finite = s.finite and math.isfinite(f.vx + f.vy + f.yaw_rate + sum(f.wheel_speed)
                                          + sum(f.slip_ratio))
    s.max_wheel_speed = max(s.max_wheel_speed, *f.wheel_speed, -min(f.wheel_speed))


def _time_to(t: np.ndarray, v: np.ndarray, target: float) -> float | None:
    hit = np.nonzero(v >= target)[0]
    return round(float(t[hit[0]]), 3) if hit.size else None


def kpi_summary(s: RunSeries) -> dict[str, object]:
    t, v = np.array(s.t), np.array(s.v)
    slip = np.array(s.slip).reshape(-1, 4)
    if not t.size:
        return {"finite": s.finite}
    front = slip[:, :2].mean(axis=1)
    rear = slip[:, 2:].mean(axis=1)
    rms, beta = yaw_tracking(s)
    return {
        "finite": s.finite,
        "distance_m": round(float(s.x[-1]), 3),
        "final_speed_mps": round(float(v[-1]), 3),
        "mean_accel_mps2": round(float((v[-1] - v[0]) / max(t[-1], 1e-9)), 4),
        "peak_accel_mps2": round(float(np.max(s.ax)), 4),
        "time_0_50_kmh_s": _time_to(t, v, 50 / 3.6),
        "time_0_100_kmh_s": _time_to(t, v, 100 / 3.6),
        "peak_front_slip": round(float(np.max(np.abs(slip[:, :2]))), 4),
        "peak_rear_slip": round(float(np.max(np.abs(slip[:, 2:]))), 4),
        "peak_slip_difference": round(float(np.max(np.abs(front - rear))), 4),
        "peak_yaw_rate_rps": round(float(np.max(np.abs(s.yaw_rate))), 4),
        "peak_coupling_torque_Nm": round(float(np.max(s.coupling_torque)), 3),
        "mean_abs_slip": round(float(np.mean(np.abs(slip))), 5),
        "yaw_rate_rms_error_rps": round(rms, 5),
        "peak_sideslip_rad": round(beta, 5),
        "max_wheel_speed_rps": round(s.max_wheel_speed, 3),
    }
