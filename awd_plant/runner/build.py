"""Building a run from its configuration files: the vehicle of a scenario (layout, road,
surfaces, traction control), the ECU's default calibration, and what a bag records of the run
(its metadata and the hash of the files it was built from).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Mapping
from pathlib import Path

from awd_plant.physics.brakes import BrakeTractionControl
from awd_plant.physics.driveline.elements import Actuator, Clutch, Layout
from awd_plant.physics.handling import understeer_gradient
from awd_plant.physics.sensors import SensorSuite
from awd_plant.physics.traction_control import TractionControl
from awd_plant.physics.tyre import load_surfaces, with_scaled
from awd_plant.physics.vehicle import Vehicle, brake_actuators

from .config import ConfigError, Scenario, VehicleConfig, load_vehicle
from .paths import config_dir, find_layout

VERSION = "0.1.0"


def build_vehicle(scenario: Scenario, layout: str | None = None,
                  vehicle: str | VehicleConfig | None = None) -> Vehicle:
    """The car of ``scenario``: ``vehicle`` a name, a file or a loaded vehicle (a study's,
    with its overrides), else the scenario's own."""
    cfg = vehicle if isinstance(vehicle, VehicleConfig) else load_vehicle(vehicle or
                                                                          scenario.vehicle)
    lay = find_layout(layout or scenario.layout or cfg.layout)
    surfaces = with_scaled(load_surfaces(config_dir() / "surfaces.yaml"), scenario.road.surfaces)
    car = Vehicle(cfg.params, lay, scenario.road, surfaces)
    car.source_files = cfg.files or (cfg.file,)
    for name, value in scenario.commands.items():
        problem = command_problem(name, value, car.actuators)
        if problem:
            raise ConfigError(scenario.file, f"{problem} (layout {lay.name})", "commands", name)
    if scenario.initial_speed > 0.0:
        car.set_speed(scenario.initial_speed)
    car.neutral = scenario.neutral
    if scenario.traction_control is not None:
        car.traction_control = TractionControl(scenario.traction_control)
    car.abs = scenario.abs
    if scenario.edl is not None:
        car.edl = BrakeTractionControl(scenario.edl)
    return car


def run_actuators(scenario: Scenario, layout: str | None = None,
                  vehicle: str | VehicleConfig | None = None) -> dict[str, Actuator]:
    """What a run of ``scenario`` may command (the layout's actuators and the wheel brakes),
    from the files alone: for checking commands before the run starts."""
    cfg = vehicle if isinstance(vehicle, VehicleConfig) else load_vehicle(vehicle or
                                                                          scenario.vehicle)
    return {**run_layout(scenario, layout, cfg).actuators, **brake_actuators(cfg.params)}


def run_layout(scenario: Scenario, layout: str | None = None,
               vehicle: str | VehicleConfig | None = None) -> Layout:
    """The layout a run of ``scenario`` is built on (``layout``, else the scenario's, else
    the vehicle's), from the files alone: for checking what depends on it before the run."""
    cfg = vehicle if isinstance(vehicle, VehicleConfig) else load_vehicle(vehicle or
                                                                          scenario.vehicle)
    return find_layout(layout or scenario.layout or cfg.layout)


def run_clutches(scenario: Scenario, layout: str | None = None,
                 vehicle: str | None = None) -> list[str]:
    """The clutch packs of a run of ``scenario`` (each has its temperature topic), from the
    files alone, as :class:`Vehicle` names them."""
    cfg = load_vehicle(vehicle or scenario.vehicle)
    lay = find_layout(layout or scenario.layout or cfg.layout)
    return [e.name for e in lay.elements if isinstance(e, Clutch)]


_UNITS = {"pressure": "Pa", "force": "N", "torque": "N*m"}


def command_problem(name: str, value: float, actuators: Mapping[str, Actuator]) -> str | None:
    """Why ``name = value`` is no command for these actuators (an unknown name, a value
    that is not finite or outside the actuator's range), or None."""
    act = actuators.get(name)
    if act is None:
        return f"unknown actuator: expected one of {', '.join(actuators) or '(none)'}"
    if not (math.isfinite(value) and act.minimum <= value <= act.maximum):
        return (f"expected a value in [{act.minimum:g}, {act.maximum:g}] "
                f"{_UNITS.get(act.kind, '')}, got {value!r}")
    return None


def build_sensors(car: Vehicle, scenario: Scenario, period: float,
                  mode: str | None = None) -> SensorSuite:
    """The car's sensors and bus at the control period (s): the vehicle's own sensors, in
    ``mode`` (production | ideal) when given, else the scenario's, else the vehicle's."""
    try:
        return SensorSuite(car.params.sensors.with_mode(mode or scenario.sensors), period)
    except ValueError as exc:  # the vehicle file's settings against this control period
        where, _, message = str(exc).partition(": ")  # "sensors.<field>: what is expected"
        raise ConfigError(car_files(car)[0], message, "sensors",
                          where.removeprefix("sensors.")) from None


def reference_understeer(car: Vehicle) -> float:
    """The car's understeer gradient K (rad·s²/m) from its linear bicycle model on the road's
    default surface (handling.py): the yardstick of the passive car's own yaw response."""
    return understeer_gradient(car.params, car.surfaces[car.road.default])


def default_calibration(strategy: str) -> str | None:
    """``config/ecu/<strategy>.yaml`` when the strategy has one."""
    path = config_dir() / "ecu" / f"{strategy}.yaml"
    return str(path) if path.is_file() else None


def car_files(car: Vehicle) -> list[str]:
    """The vehicle files the car was built from (the file and its bases)."""
    return list(car.source_files) or [str(config_dir() / "vehicles" / f"{car.params.name}.yaml")]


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
    files = [scenario.file, car.layout.file, *car_files(car)] + ([calibration] if calibration
                                                                 else [])
    return {"scenario": scenario.name, "layout": car.layout.name, "ecu": ecu,
            "calibration": str(calibration or ""), "vehicle": car.params.name,
            "wheelbase": f"{car.params.wheelbase:g}",
            "understeer": f"{reference_understeer(car):.6g}",
            "clutches": ",".join(coupling_names(car)),
            "transport": transport, **extra, "config_hash": config_hash(*files),
            "version": VERSION}


def actuator_ranges(actuators: Iterable[Actuator]) -> dict[str, tuple[str, float, float]]:
    """{name: (pressure | torque, min, max)}: actuators as an ECU is given them."""
    return {a.name: ("torque" if a.kind == "torque" else "pressure", a.minimum, a.maximum)
            for a in actuators}


def ecu_actuators(car: Vehicle) -> dict[str, tuple[str, float, float]]:
    """What an ECU may command: the layout's actuators and the four wheel brakes
    (``brake_<wheel>``, Pa), which brake-based strategies use."""
    return actuator_ranges(car.actuators.values())


def coupling_names(car: Vehicle) -> list[str]:
    """The layout's clutches (not the wheel brakes the vehicle adds), as /vehicle/driveline
    names them."""
    return [c.name for c in car.layout.elements if isinstance(c, Clutch)]
