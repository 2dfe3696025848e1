"""Reading vehicles (``config/vehicles/*.yaml``) and scenarios (``config/scenarios/*.yaml``).

Both use the layout reader's field checks (one mechanism for every file kind: Fields, with
yaml_io's bounded reader), so every error is one line naming the file, the section and the
field, and saying what was expected — before anything runs. Types are strict (a flag is true
or false, a name is text, a list is a list), every number is finite, within its dimension's
physical magnitude (units.py) and its field's range, and every name is checked against what
exists (layouts, surfaces; a scenario's commands against the run's actuators when it is built).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from awd_plant.physics.brakes import EdlParams
from awd_plant.physics.clutch_thermal import ClutchThermalParams
from awd_plant.physics.compliance import ComplianceParams
from awd_plant.physics.driveline import units as u
from awd_plant.physics.driveline.layout import Fields
from awd_plant.physics.engine import GenericEngine, TorqueConverter
from awd_plant.physics.gearbox import GearboxParams
from awd_plant.physics.road import Road, Segment
from awd_plant.physics.sensors import MODES as SENSOR_MODES
from awd_plant.physics.sensors import SensorParams
from awd_plant.physics.steering import SteeringCompliance
from awd_plant.physics.suspension import SuspensionParams, check_stable
from awd_plant.physics.traction_control import TractionControlParams
from awd_plant.physics.tyre import TyreParams, load_factor, load_surfaces, scaled_name
from awd_plant.physics.vehicle import VehicleParams
from awd_plant.physics.yaml_io import ConfigError, read_yaml

from .paths import config_dir, layout_names, named_file

# --- vehicles --------------------------------------------------------------------------------

def _gearbox(g: Fields) -> tuple[float, float, GearboxParams | None]:
    """(overall ratio, efficiency, the automatic's parameters or None) of a vehicle's
    ``gearbox`` section: ``type: fixed`` (one ratio, engine : propeller shafts) or
    ``type: automatic`` (gearbox.py; its schedule speeds in rpm)."""
    kind = g.text("type", "fixed", ("fixed", "automatic"))
    if kind == "fixed":
        overall = g.number("overall_ratio", u.DIMENSIONLESS, 2.66, lo=0.0, lo_open=True)
        eta = g.number("efficiency", u.DIMENSIONLESS, 0.99, lo=0.0, lo_open=True, hi=1.0)
        g.finish()
        return overall, eta, None
    d = GearboxParams()
    eta = g.number("efficiency", u.DIMENSIONLESS, d.efficiency, lo=0.0, lo_open=True, hi=1.0)

    def band(key: str, default: tuple[float, float]) -> tuple[float, float]:
        b = Fields(g.raw(key, {}) or {}, g.source, f"gearbox.{key}",
                   f"the gearbox's {key} speeds")
        low = b.number("closed_throttle", u.SPEED, default[0], lo=0.0, lo_open=True)
        high = b.number("full_throttle", u.SPEED, default[1], lo=low)
        b.finish()
        return low, high

    up, down = band("upshift", d.up_speed), band("downshift", d.down_speed)
    if down[0] >= up[0] or down[1] >= up[1]:
        rpm = 1.0 / u.RPM
        raise g.error("downshift", "each downshift speed must be below the upshift speed at "
                                   f"the same throttle: downshift {down[0] * rpm:.0f}, "
                                   f"{down[1] * rpm:.0f} rpm against upshift "
                                   f"{up[0] * rpm:.0f}, {up[1] * rpm:.0f} rpm")
    box = GearboxParams(
        final_ratio=g.number("final_ratio", u.DIMENSIONLESS, d.final_ratio, lo=0.0,
                             lo_open=True),
        efficiency=eta, up_speed=up, down_speed=down,
        kickdown_speed=g.number("kickdown_speed", u.SPEED, d.kickdown_speed, lo=0.0),
        lockup_speed=g.number("lockup_speed", u.VELOCITY, d.lockup_speed, lo=2.0))
    g.finish()
    return 1.0, eta, box


def _compliance(c: Fields) -> ComplianceParams:
    d = ComplianceParams()
    enabled = c.flag("enabled", True)
    params = ComplianceParams(
        half_shaft_stiffness=c.number("half_shaft_stiffness", u.ANGULAR_STIFFNESS,
                                      d.half_shaft_stiffness, lo=0.0, lo_open=True),
        half_shaft_damping=c.number("half_shaft_damping", u.DAMPING, d.half_shaft_damping,
                                    lo=0.0),
        prop_shaft_stiffness=c.number("prop_shaft_stiffness", u.ANGULAR_STIFFNESS,
                                      d.prop_shaft_stiffness, lo=0.0, lo_open=True),
        prop_shaft_damping=c.number("prop_shaft_damping", u.DAMPING, d.prop_shaft_damping,
                                    lo=0.0),
        half_shaft_inertia=c.number("half_shaft_inertia", u.INERTIA, d.half_shaft_inertia,
                                    lo=0.0, lo_open=True),
        pinion_inertia=c.number("pinion_inertia", u.INERTIA, d.pinion_inertia, lo=0.0,
                                lo_open=True),
        enabled=enabled)
    c.finish()
    return params


def _sensors(s: Fields) -> SensorParams:
    d = SensorParams()
    accel = s.raw("accel_bias", list(d.accel_bias))
    if not (isinstance(accel, list) and len(accel) == 2):
        raise s.error("accel_bias", f"expected [b_x, b_y] in m/s^2, got {accel!r}")
    bias = Fields({"x": accel[0], "y": accel[1]}, s.source, f"{s.element}.accel_bias",
                  s.context)
    params = SensorParams(
        mode=s.text("mode", d.mode, SENSOR_MODES),
        teeth=s.integer("teeth", d.teeth, lo=4),
        pitch_error=s.number("pitch_error", u.DIMENSIONLESS, d.pitch_error, lo=0.0, hi=0.1),
        edge_jitter=s.number("edge_jitter", u.TIME, d.edge_jitter, lo=0.0, hi=1e-3),
        edge_timeout=s.number("edge_timeout", u.TIME, d.edge_timeout, lo=0.0, lo_open=True,
                              hi=10.0),
        latency=s.number("latency", u.TIME, d.latency, lo=0.0, hi=1.0),
        accel_noise=s.number("accel_noise", u.ACCELERATION, d.accel_noise, lo=0.0, hi=10.0),
        accel_bias=(bias.number("x", u.ACCELERATION, lo=-5.0, hi=5.0),
                    bias.number("y", u.ACCELERATION, lo=-5.0, hi=5.0)),
        gyro_noise=s.number("gyro_noise", u.SPEED, d.gyro_noise, lo=0.0, hi=1.0),
        gyro_bias=s.number("gyro_bias", u.SPEED, d.gyro_bias, lo=-1.0, hi=1.0),
        steering_resolution=s.number("steering_resolution", u.ANGLE, d.steering_resolution,
                                     lo=0.0, hi=0.1),
        seed=s.integer("seed", d.seed, lo=0))
    s.finish()
    return params


def _suspension(s: Fields) -> SuspensionParams:
    d = SuspensionParams()

    def value(key: str, dim: u.Dimension) -> float:
        return s.number(key, dim, getattr(d, key), lo=0.0, lo_open=dim is not u.LENGTH)

    params = SuspensionParams(
        roll_centre_front=value("roll_centre_front", u.LENGTH),
        roll_centre_rear=value("roll_centre_rear", u.LENGTH),
        roll_stiffness_front=value("roll_stiffness_front", u.ANGULAR_STIFFNESS),
        roll_stiffness_rear=value("roll_stiffness_rear", u.ANGULAR_STIFFNESS),
        roll_damping_front=value("roll_damping_front", u.DAMPING),
        roll_damping_rear=value("roll_damping_rear", u.DAMPING),
        roll_inertia=value("roll_inertia", u.INERTIA),
        pitch_stiffness=value("pitch_stiffness", u.ANGULAR_STIFFNESS),
        pitch_damping=value("pitch_damping", u.DAMPING),
        pitch_inertia=value("pitch_inertia", u.INERTIA))
    s.finish()
    return params


@dataclass(frozen=True)
class VehicleConfig:
    params: VehicleParams
    layout: str
    file: str
    files: tuple[str, ...] = ()  # the file and the bases it inherits, for the run's hash


def _vehicle_data(path: Path, seen: tuple[Path, ...]) -> tuple[Any, tuple[Path, ...]]:
    """A vehicle file's fields, over those of the vehicle it names as ``base`` (sections
    merge key by key), so a variant states only what differs; and the files they came from.
    A ``base`` is a vehicle name or a path relative to the file that names it."""
    data = read_yaml(path)
    if not isinstance(data, dict) or "base" not in data:
        return data, (path,)
    base_name = Fields(data, str(path), None, "a vehicle").text("base")
    data.pop("base")
    candidate = path.parent / str(base_name)
    try:
        base = candidate if candidate.suffix in (".yaml", ".yml") and candidate.is_file() \
            else named_file(str(base_name), "vehicle", "vehicles")
    except ConfigError as exc:
        raise ConfigError(str(path), str(exc), None, "base") from None
    if base.resolve() in {p.resolve() for p in (*seen, path)}:
        raise ConfigError(str(path), f"vehicle {base_name!r} is its own base", None, "base")
    merged, files = _vehicle_data(base, (*seen, path))
    merged["name"] = data.pop("name", path.stem)  # a variant's own name, never its base's
    for key, value in data.items():
        old = merged.get(key)
        merged[key] = ({**old, **value} if isinstance(old, dict) and isinstance(value, dict)
                       and key != "gearbox" else value)
    return merged, (path, *files)


def vehicle_data(name_or_path: str | Path) -> tuple[Path, Any, tuple[Path, ...]]:
    """(the file, its fields merged over its bases', the files they came from) of a vehicle,
    unchecked: what :func:`load_vehicle` reads, for changing fields before it checks them."""
    path = named_file(name_or_path, "vehicle", "vehicles")
    data, files = _vehicle_data(path, ())
    return path, data, files


def load_vehicle(name_or_path: str | Path, data: Any = None) -> VehicleConfig:
    """The vehicle ``name_or_path`` names, checked; ``data``: its fields as
    :func:`vehicle_data` gives them (changed by the caller: a study's overrides), checked as
    the file's own, errors naming the file."""
    path, merged, files = vehicle_data(name_or_path)
    data = merged if data is None else data
    f = Fields(data, str(path), None, "a vehicle")
    layout = f.text("layout", "open_ideal")
    if layout not in layout_names():
        raise f.error("layout", f"unknown layout {layout!r}: expected one of "
                                f"{', '.join(layout_names())}")
    t = f.section("tyre", "the tyre")
    tyre = TyreParams(
        radius=t.number("radius", u.LENGTH, 0.3, lo=0.05, hi=2.0),
        nominal_load=t.number("nominal_load", u.FORCE, 2500.0, lo=100.0, hi=1e5),
        load_sensitivity=t.number("load_sensitivity", u.DIMENSIONLESS, 0.0, lo=0.0, hi=1.0),
        relaxation_long=t.number("relaxation_long", u.LENGTH, 0.15, lo=0.01, hi=2.0),
        relaxation_lat=t.number("relaxation_lat", u.LENGTH, 0.4, lo=0.01, hi=5.0),
        v_min=t.number("v_min", u.VELOCITY, 0.5, lo=0.05, hi=5.0),
        law=t.text("law", "magic_formula", ("magic_formula", "arctan")),
        stiffness_peak_load=t.number("stiffness_peak_load", u.FORCE, 0.0, lo=0.0))
    t.finish()
    suspension = _suspension(f.section("suspension", "the suspension"))
    compliance = _compliance(f.section("compliance", "the driveline compliance"))
    sensors = _sensors(f.section("sensors", "the production sensors"))
    st = f.section("steering", "the steering")
    steering = SteeringCompliance(
        trail=st.number("trail", u.LENGTH, 0.0, lo=0.0, hi=0.2),
        stiffness=st.number("stiffness", u.ANGULAR_STIFFNESS, 0.0, lo=0.0))
    st.finish()
    e = f.section("engine", "the engine")
    engine = GenericEngine(
        max_power=e.number("max_power", u.POWER, 150e3, lo=0.0, lo_open=True),
        speed_at_max_power=e.number("speed_at_max_power", u.SPEED, "4500 rpm", lo=0.0,
                                    lo_open=True),
        max_speed=e.number("max_speed", u.SPEED, "6500 rpm", lo=0.0, lo_open=True),
        stall_speed=e.number("stall_speed", u.SPEED, 0.0, lo=0.0),
        inertia=e.number("inertia", u.INERTIA, 0.2, lo=0.0, lo_open=True),
        redline_band=e.number("redline_band", u.SPEED, "100 rpm", lo=0.0))
    initial_speed = e.number("initial_speed", u.SPEED, "500 rpm", lo=0.0)
    e.finish()
    if engine.max_speed <= engine.speed_at_max_power:
        raise ConfigError(str(path), "must exceed speed_at_max_power", "engine", "max_speed")
    converter = TorqueConverter() if f.flag("torque_converter", True) else None
    overall, gear_eta, gearbox = _gearbox(f.section("gearbox", "the gearbox"))
    th = f.section("clutch_thermal", "the clutch packs' thermal model")
    default = ClutchThermalParams()
    thermal = ClutchThermalParams(
        heat_capacity=th.number("heat_capacity", u.HEAT_CAPACITY, default.heat_capacity, lo=0.0,
                                lo_open=True),
        conductance=th.number("conductance", u.CONDUCTANCE, default.conductance, lo=0.0),
        ambient=th.number("ambient", u.CELSIUS, default.ambient, lo=-60.0, hi=200.0),
        reference=th.number("reference", u.CELSIUS, default.reference, lo=-60.0, hi=400.0),
        mu_coefficient=th.number("mu_coefficient", u.PER_KELVIN, default.mu_coefficient,
                                 lo=-0.05, hi=0.05),
        factor_min=th.number("factor_min", u.DIMENSIONLESS, default.factor_min, lo=0.0,
                             lo_open=True, hi=1.0),
        factor_max=th.number("factor_max", u.DIMENSIONLESS, default.factor_max, lo=1.0, hi=2.0))
    th.finish()
    b = f.section("brakes", "the brakes")
    brake_front = b.number("front", u.TORQUE, 1500.0, lo=0.0)
    brake_rear = b.number("rear", u.TORQUE, 800.0, lo=0.0)
    b.finish()
    params = VehicleParams(
        name=f.text("name", path.stem),
        # the body's ranges: a car, from a city car to a heavy truck
        mass=f.number("mass", u.MASS, lo=100.0, hi=50e3),
        cg_to_front=f.number("cg_to_front", u.LENGTH, lo=0.1, hi=10.0),
        cg_to_rear=f.number("cg_to_rear", u.LENGTH, lo=0.1, hi=10.0),
        cg_height=f.number("cg_height", u.LENGTH, lo=0.0, hi=5.0),
        track=f.number("track", u.LENGTH, lo=0.1, hi=5.0),
        yaw_inertia=f.number("yaw_inertia", u.INERTIA, lo=10.0, hi=1e6),
        frontal_area=f.number("frontal_area", u.AREA, lo=0.0, hi=20.0),
        drag_coefficient=f.number("drag_coefficient", u.DIMENSIONLESS, lo=0.0, hi=3.0),
        air_density=f.number("air_density", u.DENSITY, 1.18, lo=0.0, hi=5.0),
        rolling_resistance=f.number("rolling_resistance", u.DIMENSIONLESS, lo=0.0, hi=0.5),
        tyre=tyre, engine=engine, torque_converter=converter,
        initial_engine_speed=initial_speed, overall_ratio=overall,
        gearbox_efficiency=gear_eta, brake_torque_front=brake_front,
        brake_torque_rear=brake_rear, clutch_thermal=thermal, gearbox=gearbox,
        suspension=suspension, steering=steering, compliance=compliance, sensors=sensors)
    f.text("description", "")
    f.finish()
    if gearbox is not None and max(gearbox.up_speed[1], gearbox.kickdown_speed) \
            > engine.max_speed:
        rpm = 1.0 / u.RPM
        raise ConfigError(str(path), f"the upshift and kick-down speeds must not exceed the "
                          f"engine's max_speed ({engine.max_speed * rpm:.0f} rpm): got upshift "
                          f"{gearbox.up_speed[1] * rpm:.0f} rpm, kick-down "
                          f"{gearbox.kickdown_speed * rpm:.0f} rpm", "gearbox.upshift",
                          "full_throttle")
    heaviest = max(params.static_loads().values())
    if load_factor(heaviest, tyre) < 0.5:  # λ(F_z) of tyre.py
        raise ConfigError(str(path), f"the tyres keep less than half their grip at the static "
                          f"wheel load {heaviest:.0f} N: expected a nominal_load nearer it, or "
                          f"a smaller load_sensitivity", "tyre", "nominal_load")
    unstable = check_stable(suspension, params.mass, params.cg_height, params.cg_to_front,
                            params.cg_to_rear)
    if unstable:
        raise ConfigError(str(path), unstable, "suspension")
    return VehicleConfig(params, layout, str(path), tuple(str(p) for p in files))


# --- scenarios -------------------------------------------------------------------------------

Table = tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class PathSpec:
    """What the path follower tracks: ``straight`` (y = offset), ``circle`` (radius, centre
    on the left at (0, R)) or ``lane_change`` (ISO 3888-1 centre line)."""

    kind: str = "none"
    radius: float = 0.0
    offset: float = 0.0
    start: float = 50.0


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    file: str
    duration: float
    vehicle: str
    layout: str | None
    road: Road
    initial_speed: float
    throttle: Table
    brake: Table
    steer: Table
    speed_target: Table | None
    path: PathSpec
    neutral: bool = False
    commands: dict[str, float] = field(default_factory=dict)
    digest: str = ""
    traction_control: TractionControlParams | None = None  # the engine's TCS: off by default
    abs: bool = True  # the brake system's ABS (production cars have it)
    edl: EdlParams | None = None  # the brake traction control: off by default
    sensors: str | None = None  # production | ideal; None: the vehicle's own (sensors.mode)


def _table(f: Fields, key: str, dim: u.Dimension, default: Table | None,
           lo: float | None = None, hi: float | None = None) -> Table | None:
    raw = f.raw(key, None)
    if raw is None:
        return default
    if isinstance(raw, int | float | str) and not isinstance(raw, bool):
        raw = [[0.0, raw]]
    if not isinstance(raw, list) or not raw:
        raise f.error(key, "expected a value or a list of [time s, value] pairs")
    points = []
    for item in raw:
        if not isinstance(item, list) or len(item) != 2:
            raise f.error(key, f"expected [time s, value] pairs, got {u.short(item)}")
        try:
            t, v = u.to_si(item[0], u.TIME), u.to_si(item[1], dim)
        except u.UnitError as exc:
            raise f.error(key, str(exc)) from None
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise f.error(key, f"expected values in [{lo:g}, {hi:g}] {dim.si}, got "
                               f"{u.short(item[1])}")
        if points and t <= points[-1][0]:
            raise f.error(key, "times must increase")
        points.append((t, v))
    return tuple(points)


def _road(f: Fields, surfaces: set[str]) -> Road:
    r = f.section("road", "the road")
    default = r.text("default", "dry")
    segments = []
    raw = r.raw("segments", [])
    if not isinstance(raw, list):
        raise r.error("segments", f"expected a list of segments, got {u.short(raw)}")
    for k, spec in enumerate(raw):
        s = Fields(spec, f.source, f"road.segments[{k}]", "a road segment")
        side = s.text("side", "both", ("both", "left", "right"))
        def bound(key: str, default: float, s: Fields = s) -> float:
            return s.number(key, u.LENGTH) if s.has(key) else default

        surface = s.text("surface")
        if surface not in surfaces:
            raise s.error("surface", f"unknown surface {surface!r}: expected one "
                                     f"of {', '.join(sorted(surfaces))}")
        segments.append(Segment(
            surface=scaled_name(surface, _mu_scale(s)),
            x_start=bound("x_start", -math.inf), x_end=bound("x_end", math.inf),
            y_min=bound("y_min", 0.0 if side == "left" else -math.inf),
            y_max=bound("y_max", 0.0 if side == "right" else math.inf)))
        s.finish()
    if default not in surfaces:
        raise r.error("default", f"unknown surface {default!r}: expected one of "
                                 f"{', '.join(sorted(surfaces))}")
    grade = r.number("grade", u.ANGLE, 0.0, lo=-0.5, hi=0.5)
    default = scaled_name(default, _mu_scale(r))
    r.finish()
    return Road(default, tuple(segments), grade)


def _mu_scale(f: Fields) -> float:
    """A road's or segment's ``mu_scale``: its surface's μ × this (a continuous grip, e.g. for
    a Monte Carlo over μ), in (0, 2]; 1 (the surface as the surfaces file gives it) unless
    stated."""
    return f.number("mu_scale", u.DIMENSIONLESS, 1.0, lo=0.0, hi=2.0, lo_open=True)


# a controller's parameters: {field: (dimension, lowest, highest)}
Ranges = dict[str, tuple[u.Dimension, float, float | None]]
TCS_RANGES: Ranges = {"target_slip": (u.DIMENSIONLESS, 0.0, 1.0),
                      "min_slip_speed": (u.VELOCITY, 0.0, None),
                      "kp": (u.DIMENSIONLESS, 0.0, None), "ki": (u.DIMENSIONLESS, 0.0, None),
                      "filter_time": (u.TIME, 0.0, 1.0)}
EDL_RANGES: Ranges = {"target_slip": (u.DIMENSIONLESS, 0.0, 1.0),
                      "min_slip_speed": (u.VELOCITY, 0.0, None),
                      "kp": (u.PRESSURE_PER_SPEED, 0.0, None),
                      "ki": (u.PRESSURE_PER_LENGTH, 0.0, None),
                      "max_pressure": (u.PRESSURE, 0.0, None), "max_speed": (u.VELOCITY, 0.0, None)}


def _controller(d: Fields, key: str, context: str, cls: type, ranges: Ranges) -> Any:
    """``driver.<key>``: absent or false (off: None), true (``cls()``, the defaults) or a map
    of some of its parameters, each checked against ``ranges``."""
    raw = d.raw(key, False)
    if raw is False or raw is None:
        return None
    if raw is True:
        return cls()
    f = d.section(key, context)
    base = cls()
    params = cls(**{name: f.number(name, dim, getattr(base, name), lo=lo, hi=hi)
                    for name, (dim, lo, hi) in ranges.items()})
    f.finish()
    return params


MAX_DURATION = 3600.0  # s: the longest run, on every transport (a scenario's or --duration)
MIN_DURATION = 0.01  # s: the shortest, one control period (a run that records a frame)


def _commands(f: Fields) -> dict[str, float]:
    """A scenario's ``commands``: actuator names to finite numbers (Pa or N·m; checked
    against the layout's actuators and their ranges when the run is built)."""
    c = Fields(f.names("commands", "actuator names to values"), f.source, "commands",
               "the fixed commands")
    return {name: c.number(name, u.DIMENSIONLESS) for name in c.data}


def load_scenario(name_or_path: str | Path, data: Any = None) -> Scenario:
    """The scenario ``name_or_path`` names, checked; ``data``: the file's document as read
    (changed by the caller: a study's overrides), checked as the file's own, errors naming the
    file (its digest then covers the changed document)."""
    path = named_file(name_or_path, "scenario", "scenarios")
    f = Fields(read_yaml(path) if data is None else data, str(path), None, "a scenario")
    surfaces = set(load_surfaces(config_dir() / "surfaces.yaml"))
    layout = f.text("layout") if f.has("layout") else None
    if layout is not None and layout not in layout_names():
        raise f.error("layout", f"unknown layout {layout!r}: expected one of "
                                f"{', '.join(layout_names())}")
    d = f.section("driver", "the driver")
    p = d.section("path", "the path")
    path_spec = PathSpec(kind=p.text("type", "none", ("none", "straight", "circle",
                                                       "lane_change")),
                         radius=p.number("radius", u.LENGTH, 0.0, lo=0.0),
                         offset=p.number("offset", u.LENGTH, 0.0),
                         start=p.number("start", u.LENGTH, 50.0))
    p.finish()
    if path_spec.kind == "circle" and path_spec.radius <= 0.0:
        raise ConfigError(str(path), "a circle needs a radius > 0 m", "driver.path", "radius")
    scenario = Scenario(
        name=f.text("name", path.stem),
        description=f.text("description", ""),
        file=str(path),
        duration=f.number("duration", u.TIME, lo=MIN_DURATION, hi=MAX_DURATION),
        vehicle=f.text("vehicle", "thesis"),
        layout=layout,
        road=_road(f, surfaces),
        initial_speed=f.section("initial", "the initial state").number(
            "speed", u.VELOCITY, 0.0, lo=0.0),
        throttle=_table(d, "throttle", u.DIMENSIONLESS, ((0.0, 0.0),), 0.0, 1.0),
        brake=_table(d, "brake", u.DIMENSIONLESS, ((0.0, 0.0),), 0.0, 1.0),
        steer=_table(d, "steer", u.ANGLE, ((0.0, 0.0),), -0.7, 0.7),
        speed_target=_table(d, "speed", u.VELOCITY, None, 0.0, 80.0),
        path=path_spec,
        neutral=d.flag("neutral", False),
        traction_control=_controller(d, "traction_control", "the engine's traction control",
                                     TractionControlParams, TCS_RANGES),
        abs=d.flag("abs", True),
        edl=_controller(d, "edl", "the brake traction control", EdlParams, EDL_RANGES),
        commands=_commands(f),
        sensors=f.text("sensors", None, SENSOR_MODES) if f.has("sensors") else None,
        digest=hashlib.sha256(path.read_bytes() if data is None else
                              json.dumps(data, sort_keys=True, default=str).encode()
                              ).hexdigest()[:16],
    )
    initial = f.section("initial", "the initial state")
    initial.raw("speed", 0.0)
    initial.finish()
    d.finish()
    f.finish()
    return scenario


def scenario_names() -> list[str]:
    return sorted(p.stem for p in (config_dir() / "scenarios").glob("*.yaml"))
