"""The vehicle plant: engine (+ torque converter), the driveline network, four tyres, a planar
body with load transfer, Ackermann steering and the road (DESIGN.md §4, seed 001 §3–4).

Body (REP-103: x forward, y left, z up; yaw ψ counter-clockwise; body-frame velocities):
    m·(v̇_x − r·v_y) = Σ F_x − ½·ρ·C_d·A·v_x·|v_x| − m·g·sin θ
    m·(v̇_y + r·v_x) = Σ F_y
    I_z·ṙ          = Σ (x_i·F_y,i − y_i·F_x,i)
with the tyre forces rotated from each wheel's frame by its steer angle (Ackermann, less the
steering compliance: steering.py). Loads (N): the static m·g·l_other/(2L) plus the transfers
of the body's roll and pitch on the suspension (suspension.py), from the low-passed
accelerations.
Tyre slips follow first-order relaxation (well posed at standstill):
    L_x·κ̇ = ω·r − v_cx − max(|v_cx|, v_min)·κ,   L_y·(tan α)˙ = −v_cy − max(|v_cx|, v_min)·tan α
Rolling resistance (seed 000 eq. 18, thesis 0.015) is a moment f_r·F_z·r opposing each wheel's
spin, smoothed by tanh(ω/ω_0) so that a car at rest stays at rest.
The engine (a shaft of the driveline network) drives the driveline's ``input`` port through
the torque converter (or directly) and either the six-speed automatic gearbox (gearbox.py:
its gearset, shift elements and lock-up clutch are elements of the same network, shifted by
its TCU, shift_control.py, which the compiled step runs) or, with no ``gearbox`` parameters,
one fixed ratio that makes engine : propeller shafts the vehicle's ``overall_ratio`` for every
layout (thesis Table 4.1.1: 2 × 1.33 = 2.66).
Each clutch pack of the layout has a temperature (clutch_thermal.py: its friction heat from
the driveline, μ(T)), updated every 10 ms.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field, replace

import numpy as np

from . import vehicle_kernel as kernel
from .actuator import ActuatorModel
from .brakes import BrakeParams, BrakeTractionControl, EdlParams
from .clutch_thermal import ClutchThermalParams, PackTemperatures
from .compliance import ComplianceParams, compliant_layout
from .driveline.elements import (
    Actuator,
    Clutch,
    ClutchFriction,
    ConstantPressure,
    GearPair,
    Layout,
    Shaft,
    TorqueActuator,
    TorqueSource,
)
from .driveline.network import Network
from .energy import VehicleLedger
from .engine import GenericEngine, TorqueConverter
from .gearbox import ELEMENTS, GearboxParams, gear_speeds, gearbox_parts
from .road import Road
from .sensors import SensorParams
from .shift_control import SELECT_SPEED, ShiftControl, Wiring, no_tcu
from .steering import SteeringCompliance, ackermann
from .suspension import SuspensionParams
from .traction_control import TractionControl, TractionControlParams
from .tyre import Surface, TyreParams

WHEELS = ("fl", "fr", "rl", "rr")
G = 9.81
THERMAL_PERIOD = 0.01  # s: the TCU, the pack temperatures, μ(T) and the EDL update at this interval
# an update is due once this much time has passed: the steps' summed dt may fall short of
# THERMAL_PERIOD by rounding
_DUE = THERMAL_PERIOD - 1e-12
# Brake pack geometry (chosen): capacity = μ·n·r_eff·F, so F_max = T_max / (μ·n·r_eff).
_BRAKE = ClutchFriction(outer_radius=0.15, inner_radius=0.10, surfaces=2, piston_area=0.002,
                        mu_kinetic=0.40, mu_static=0.45)


@dataclass(frozen=True)
class VehicleParams:
    """The vehicle (SI units). Defaults: the thesis vehicle, §3.1 and Table 4.1.1."""

    name: str = "thesis"
    mass: float = 1000.0
    cg_to_front: float = 1.4
    cg_to_rear: float = 1.6
    cg_height: float = 0.5
    track: float = 1.5  # chosen
    yaw_inertia: float = 2240.0  # chosen: m·l_f·l_r
    frontal_area: float = 3.0
    drag_coefficient: float = 0.4
    air_density: float = 1.18
    rolling_resistance: float = 0.015
    tyre: TyreParams = field(default_factory=TyreParams)
    engine: GenericEngine = field(default_factory=GenericEngine)
    torque_converter: TorqueConverter | None = field(default_factory=TorqueConverter)
    initial_engine_speed: float = 500.0 * math.pi / 30.0
    overall_ratio: float = 2.66
    gearbox_efficiency: float = 0.99
    brake_torque_front: float = 1500.0  # N·m per wheel at full pedal (chosen)
    brake_torque_rear: float = 800.0
    turbine_inertia: float = 0.05  # chosen
    clutch_thermal: ClutchThermalParams = field(default_factory=ClutchThermalParams)
    brake_system: BrakeParams = field(default_factory=BrakeParams)
    # the automatic gearbox; None: the one fixed ratio ``overall_ratio`` (the thesis's car)
    gearbox: GearboxParams | None = None
    suspension: SuspensionParams = field(default_factory=SuspensionParams)
    compliance: ComplianceParams = field(default_factory=ComplianceParams)
    steering: SteeringCompliance = field(default_factory=SteeringCompliance)
    # what the ECU's sensors make of the car (sensors.py); the plant's runners sample them
    sensors: SensorParams = field(default_factory=SensorParams)

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    def wheel_positions(self) -> dict[str, tuple[float, float]]:
        half = 0.5 * self.track
        return {"fl": (self.cg_to_front, half), "fr": (self.cg_to_front, -half),
                "rl": (-self.cg_to_rear, half), "rr": (-self.cg_to_rear, -half)}

    def static_loads(self) -> dict[str, float]:
        front = self.mass * G * self.cg_to_rear / (2.0 * self.wheelbase)
        rear = self.mass * G * self.cg_to_front / (2.0 * self.wheelbase)
        return {"fl": front, "fr": front, "rl": rear, "rr": rear}


@dataclass
class DriverInput:
    throttle: float = 0.0  # [0, 1]
    brake: float = 0.0  # [0, 1]
    steer: float = 0.0  # mean road-wheel angle, rad, > 0 left


def _slot(i: int, doc: str) -> property:
    def get(self: BodyState) -> float:
        return float(self.a[i])

    def put(self: BodyState, value: float) -> None:
        self.a[i] = value

    return property(get, put, doc=doc)


class BodyState:
    """The body state, a view of the array the kernel integrates (vehicle_kernel.py)."""

    __slots__ = ("a",)

    def __init__(self) -> None:
        self.a = np.zeros(12)

    x = _slot(0, "odom x, m")
    y = _slot(1, "odom y, m")
    yaw = _slot(2, "yaw ψ, rad")
    vx = _slot(3, "body-frame forward speed, m/s")
    vy = _slot(4, "body-frame lateral speed, m/s")
    r = _slot(5, "yaw rate, rad/s")
    ax = _slot(6, "low-passed longitudinal acceleration (load transfer), m/s²")
    ay = _slot(7, "low-passed lateral acceleration, m/s²")
    roll = _slot(8, "roll φ, rad (> 0 right side down)")
    roll_rate = _slot(9, "roll rate, rad/s")
    pitch = _slot(10, "pitch θ, rad (> 0 nose down)")
    pitch_rate = _slot(11, "pitch rate, rad/s")

    def values(self) -> list[float]:
        """All twelve as floats, in the slots' order (x … pitch_rate): one read for a caller
        that needs most of them (the sensor frame, every tick)."""
        return self.a.tolist()


class WheelState:
    """One wheel's row of the tyre state array, after the last step."""

    __slots__ = ("_car", "_i")

    def __init__(self, car: Vehicle, i: int) -> None:
        self._car, self._i = car, i

    def _get(self, column: int) -> float:
        return float(self._car._wheel[self._i, column])

    @property
    def kappa(self) -> float:
        return self._get(kernel.KAPPA)

    @kappa.setter
    def kappa(self, value: float) -> None:
        self._car._wheel[self._i, kernel.KAPPA] = value

    @property
    def tan_alpha(self) -> float:
        return self._get(kernel.TAN_ALPHA)

    @property
    def fz(self) -> float:
        return self._get(kernel.FZ)

    @property
    def fx(self) -> float:
        return self._get(kernel.FX)

    @property
    def fy(self) -> float:
        return self._get(kernel.FY)

    @property
    def steer(self) -> float:
        return float(self._car._steer4[self._i])

    @property
    def angle(self) -> float:
        """Wheel rotation angle since the start, rad."""
        return self._get(kernel.ANGLE)

    @property
    def surface(self) -> str:
        return self._car._surface_names[int(self._get(kernel.SURFACE))]


def gearbox_ratio(layout: Layout, overall: float) -> float:
    """The gearbox ratio that makes engine : propeller shafts = ``overall`` for this layout."""
    net = Network(layout)
    props = {layout.ports[p]: 1.0 for p in ("front", "rear") if p in layout.ports}
    net.set_speeds(props)
    ratio = net.speed(layout.ports["input"])
    if not ratio > 0.0:
        raise ValueError(f"layout {layout.name!r}: its input does not turn with the outputs")
    return overall / ratio


def vehicle_layout(layout: Layout, params: VehicleParams) -> Layout:
    """The layout with the powertrain (engine, converter, gearbox), wheel loads and brakes
    added (as data)."""
    for w in WHEELS:
        if f"wheel_{w}" not in layout.ports:
            raise ValueError(f"layout {layout.name!r} has no port wheel_{w}: give it "
                             "'axles' for both axles or name the wheel shafts")
    ratios = layout  # the gearbox's ratio is set on the rigid layout's kinematics
    layout = compliant_layout(layout, params.compliance)
    tc = params.torque_converter is not None
    source = "turbine" if tc else "engine"
    shafts = [Shaft("engine", params.engine.inertia, speed=0.0)]
    elements: list[object] = [TorqueSource("engine_torque", "engine", "engine_torque")]
    if tc:
        shafts.append(Shaft("turbine", params.turbine_inertia, speed=0.0))
        elements.append(TorqueSource("turbine_torque", "turbine", "turbine_torque"))
    box = params.gearbox
    if box is None:
        elements.append(GearPair("gearbox", source, layout.ports["input"],
                                 gearbox_ratio(ratios, params.overall_ratio), False,
                                 params.gearbox_efficiency))
    else:
        gear_shafts, gear_elements = gearbox_parts(
            box, source, layout.ports["input"], gearbox_ratio(ratios, box.final_ratio))
        shafts += gear_shafts
        elements += gear_elements
        if tc:
            elements.append(Clutch("lockup", "engine", "turbine", box.lockup,
                                   ConstantPressure(0.0)))
    elements += layout.elements
    for w in WHEELS:
        shaft = layout.ports[f"wheel_{w}"]
        elements.append(TorqueSource(f"load_{w}", shaft, f"load_{w}"))
        # the brake system (brakes.py) sets the pack's pressure in the compiled step
        elements.append(Clutch(f"brake_{w}", shaft, None, _BRAKE, ConstantPressure(0.0)))
    return replace(layout, shafts=(*shafts, *layout.shafts), elements=tuple(elements),
                   ports={**layout.ports, "powertrain": source})


def brake_actuators(params: VehicleParams) -> dict[str, Actuator]:
    """The four wheel brakes as pressure actuators (Pa) an ECU may command: [0, p_max], p_max
    giving the vehicle file's full-pedal torque per wheel."""
    per_pascal = _BRAKE.capacity_per_pascal()[0]  # kinetic N·m per Pa
    return {f"brake_{w}": Actuator(f"brake_{w}", "pressure", 0.0,
                                   (params.brake_torque_front if w[0] == "f"
                                    else params.brake_torque_rear) / per_pascal)
            for w in WHEELS}


class Vehicle:
    """The plant: step(dt, driver input) advances everything by dt (1 ms by default)."""

    def __init__(self, params: VehicleParams, layout: Layout, road: Road,
                 surfaces: dict[str, Surface]) -> None:
        missing = sorted(road.surfaces - set(surfaces))
        if missing:
            raise ValueError(f"unknown surface {missing[0]!r}: expected one of "
                             f"{', '.join(sorted(surfaces))}")
        self.params = params
        self.layout = layout
        self.source_files: tuple[str, ...] = ()  # the configuration it was read from, if any
        self.road = road
        self.surfaces = surfaces
        self.net = Network(vehicle_layout(layout, params))
        self.body = BodyState()
        # the powertrain for the kernel: [mode (0 neutral, 1 engine on the gearbox, 2 through
        # the torque converter), engine shaft, turbine shaft, engine source, turbine source,
        # curve…] (vehicle_kernel.physics_step)
        tc = params.torque_converter
        shafts = self.net.shaft_names
        self._engine_idx = shafts.index("engine")
        self._pt = np.array([
            1.0 if tc is None else 2.0, self._engine_idx,
            shafts.index("turbine") if tc is not None else -1,
            self.net.source_index("engine_torque"),
            self.net.source_index("turbine_torque") if tc is not None else -1,
            *params.engine.curve])
        self._tc_tables = tc.tables if tc is not None else np.zeros((3, 1))
        self._pt_state = np.array([params.initial_engine_speed, 0.0])  # Ω_engine, τ_engine
        self.tcu: ShiftControl | None = None
        self._tcu_par, self._tcu_state = no_tcu()  # the TCU's arrays (shift_control.py)
        if params.gearbox is not None:
            self._gearbox_control(params)
        # the engine's TCS, stepped in the compiled step (vehicle_kernel.tcs_factor)
        self._tcs = np.zeros(10)
        self._tcs_new = np.zeros(3)
        self._tcs_params: TractionControlParams | None = None
        self._batch = np.zeros(1, dtype=np.int64)
        self._energy = np.zeros(9)  # vehicle_kernel's energy books (energy.py)
        # vehicle_kernel.physics_step's working arrays (vwork: the wheels' ω, the body's start)
        self._kernel_work = np.zeros(4 + self.body.a.size)
        self.time = 0.0
        self._wheel_shaft = {w: self.net.layout.ports[f"wheel_{w}"] for w in WHEELS}
        self.brake_actuators = brake_actuators(params)
        bp = params.brake_system
        self._brakes = np.array([[self.net.clutch_names.index(f"brake_{w}"),
                                  self.brake_actuators[f"brake_{w}"].maximum, bp.time_constant,
                                  0.0, 0.0, 0.0, 0.0,
                                  self.brake_actuators[f"brake_{w}"].maximum, 0.0, 1.0, 0.0]
                                 for w in WHEELS])
        self._abs_par = bp.abs_array()
        self._brake_new = np.zeros((4, 4))
        # the 10 ms controllers' arrays the compiled step runs (vehicle_kernel.SL_*); the EDL's
        # stand in for it while it is off
        self._slow = np.zeros(kernel.SL_SIZE)
        self._slow[kernel.SL_PERIOD] = _DUE
        self._edl: BrakeTractionControl | None = None  # the brake traction control, when on
        self._edl_arrays = BrakeTractionControl(EdlParams())
        self._brake = -1.0
        self._steer_in = 0.0
        self._steer4 = np.zeros(4)
        # the driveline elements (not brakes or tyre loads) acting on each wheel shaft
        self._drivers = {w: self.net.elements_on(self._wheel_shaft[w]) for w in WHEELS}
        self._arrays(params, road, surfaces)
        self._dynamic_actuators(layout)
        pairs = [(e, self._wheel_shaft[w], k) for k, w in enumerate(WHEELS)
                 for e in self._drivers[w]]
        self._driver_rows = self.net.row_index([e for e, _, _ in pairs], [s for _, s, _ in pairs])
        self._driver_wheel = np.array([k for _, _, k in pairs], dtype=np.int64)
        # a compliant half shaft drives its hub (compliance.py)
        springs = self.net.spring_names
        self._half_shafts = [(springs.index(f"half_shaft_{w}"), k) for k, w in enumerate(WHEELS)
                             if f"half_shaft_{w}" in springs]
        self.wheels = {w: WheelState(self, i) for i, w in enumerate(WHEELS)}
        # the layout's clutch packs heat up (clutch_thermal.py); the wheel brakes do not
        self.pack_names = [c.name for c in layout.elements if isinstance(c, Clutch)]
        self._packs = PackTemperatures(params.clutch_thermal, len(self.pack_names))
        # per pack: [clutch, its capacities per Pa at friction scale 1, its scale, the heat
        # it had at the last update J] (vehicle_kernel.PK_*)
        clutches = [self.net.clutch_names.index(n) for n in self.pack_names]
        self._pack_rows = np.array([[i, *self.net.friction_capacity(i), 1.0, 0.0]
                                    for i in clutches]).reshape(-1, 5)
        self._pack_controller_args()
        if params.torque_converter is None:
            self.net.set_speeds({"engine": params.initial_engine_speed})
        else:
            self.net.omega[self._engine_idx] = params.initial_engine_speed
        self.reset_energy()

    def _gearbox_control(self, params: VehicleParams) -> None:
        """The TCU, wired to the network's shafts and packs it reads and drives (the compiled
        step runs it: vehicle_kernel.physics_steps)."""
        box, tc = params.gearbox, params.torque_converter
        speeds = np.linspace(0.0, params.engine.max_speed, 200)
        engine_max = max(params.engine.torque(w, 1.0) for w in speeds)
        stall = max(tc.torque_ratio) if tc is not None else 1.0
        names, shafts = self.net.clutch_names, self.net.shaft_names
        self._ring_idx = shafts.index("gearbox_ring")
        self._tcu_packs = [names.index(f"shift_{e}") for e in ELEMENTS]
        if tc is not None:
            self._tcu_packs.append(names.index("lockup"))
        wiring = Wiring(ring=self._ring_idx,
                        input=shafts.index("turbine" if tc is not None else "engine"),
                        engine=self._engine_idx, packs=tuple(self._tcu_packs[:5]),
                        lockup_pack=self._tcu_packs[5] if tc is not None else -1,
                        engine_inertia=params.engine.inertia,
                        turbine_inertia=params.turbine_inertia if tc is not None else 0.0,
                        period=_DUE)
        self.tcu = ShiftControl(box, engine_max * stall, engine_max, wiring)
        self._tcu_par, self._tcu_state = self.tcu.par, self.tcu.state
        self._apply_shift()

    def _apply_shift(self) -> None:
        """The TCU's pressures onto the shift elements' and the lock-up's packs (the compiled
        step does the same after its updates: shift_control.apply)."""
        tcu = self.tcu
        values = list(tcu.pressures.values())
        if len(self._tcu_packs) > 5:
            values.append(tcu.lockup)
        self.net.set_pack_pressures(self._tcu_packs, values)

    def _arrays(self, p: VehicleParams, road: Road, surfaces: dict[str, Surface]) -> None:
        """The flat arrays the kernel works on (layouts in vehicle_kernel.py)."""
        t, s = p.tyre, p.suspension
        self._par = np.array([
            p.mass, p.cg_to_front, p.cg_to_rear, p.cg_height, p.track, p.yaw_inertia,
            0.5 * p.air_density * p.drag_coefficient * p.frontal_area, p.rolling_resistance,
            t.radius, t.relaxation_long, t.relaxation_lat, t.v_min, t.nominal_load,
            t.load_sensitivity, road.grade, G, t.low_speed_damping, t.low_speed,
            s.roll_centre_front, s.roll_centre_rear, s.roll_stiffness_front,
            s.roll_stiffness_rear, s.roll_damping_front, s.roll_damping_rear, s.roll_inertia,
            s.pitch_stiffness, s.pitch_damping, s.pitch_inertia,
            s.roll_arm(p.cg_height, p.cg_to_front, p.cg_to_rear), p.steering.per_newton,
            t.stiffness_peak_load])
        positions, static = p.wheel_positions(), p.static_loads()
        inertia = {s.name: s.inertia for s in self.net.layout.shafts}
        self._geo = np.array([[*positions[w], static[w], 1.0 if w[0] == "f" else 0.0,
                               inertia[self._wheel_shaft[w]]] for w in WHEELS])
        self._surface_names = sorted(surfaces)
        index = {name: k for k, name in enumerate(self._surface_names)}
        self._mf = np.array([[s.law.B, s.law.C, s.law.D, s.law.E, s.mu_peak, s.slip_peak]
                             for s in (surfaces[n] for n in self._surface_names)])
        self._seg = np.array([[g.x_start, g.x_end, g.y_min, g.y_max, index[g.surface]]
                              for g in road.segments]).reshape(-1, 5)
        self._default_surface = index[road.default]
        self._arctan = t.law == "arctan"
        self._wheel = np.zeros((4, 11))
        self._wheel[:, kernel.STIFFNESS] = 1.0
        self._wheel[:, kernel.SURFACE] = self._default_surface
        self._load = np.zeros(4)
        self._wheel_idx = np.array([self.net.shaft_names.index(self._wheel_shaft[w])
                                    for w in WHEELS])
        self._load_idx = np.array([self.net.source_index(f"load_{w}") for w in WHEELS])

    def _pack_kernel_args(self) -> None:
        """The vehicle's part of physics_step's state tuple (the network's arrays follow it),
        rebuilt when an array is replaced (the actuators' dead-time queues at a new step)."""
        self._kernel_args = (self._pt, self._tc_tables, self._pt_state, self.body.a,
                             self._wheel, self._steer4, self._par, self._geo, self._mf,
                             self._seg, self._default_surface, self._arctan, self._load,
                             self._wheel_idx, self._load_idx, self._brakes, self._abs_par,
                             self._brake_new, self._act, self._act_queue, self._act_targets,
                             self._act_new, self.net.springs, self.net.twist, self._energy,
                             self._kernel_work)

    def _dynamic_actuators(self, layout: Layout) -> None:
        """The layout's actuators with dynamics (dead time, lag or rate limit), stepped in the
        compiled step by actuator.ActuatorModel's law (vehicle_kernel.actuator_outputs)."""
        self._dynamic = [a for a in layout.actuators.values()
                         if not ActuatorModel(a, 1e-3).ideal]
        self._act_row = {a.name: k for k, a in enumerate(self._dynamic)}
        self._act = np.array([[a.time_constant, a.rate_limit, a.minimum, a.maximum, a.default,
                               a.default, 0.0, 0.0, a.release_lag]
                              for a in self._dynamic]).reshape(-1, 9)
        self._act_new = np.zeros((len(self._dynamic), 2))
        self._act_targets = np.array([[k, kind, index, factor]
                                      for k, a in enumerate(self._dynamic)
                                      for kind, index, factor in
                                      self.net.command_targets(a.name)]).reshape(-1, 4)
        self._act_dt = 0.0
        self._actuator_step(1e-3)

    def _actuator_step(self, dt: float) -> None:
        """Count the dead times in steps of ``dt``: the queues restart, full of each
        actuator's present output (what it was doing, not a command yet to pass)."""
        delays = [round(a.dead_time / dt) for a in self._dynamic]
        self._act_queue = np.zeros((len(self._dynamic), max([1, *delays])))
        for k, n in enumerate(delays):
            self._act_queue[k, :n] = self._act[k, kernel.A_VALUE]
            self._act[k, kernel.A_DELAY], self._act[k, kernel.A_HEAD] = n, 0.0
        self._act_dt = dt
        self._pack_kernel_args()

    # --- helpers ------------------------------------------------------------------------

    def set_speed(self, speed: float) -> None:
        """Start rolling at ``speed`` (m/s) straight ahead, wheels free-rolling (and, with
        the automatic gearbox, in the gear its TCU would hold there, lock-up as it would be)."""
        self.body.a[3:] = 0.0  # rolling straight: no yaw, roll, pitch or their transients
        self.body.vx = speed
        self._wheel[:, kernel.FY_LAST] = 0.0
        if self.tcu is not None:
            self.tcu.pending = None
        omega = speed / self.params.tyre.radius
        wheels = {self._wheel_shaft[w]: omega for w in WHEELS}
        self.net.set_speeds(wheels)
        tc = self.params.torque_converter
        if self.tcu is not None:
            ring = float(self.net.omega[self._ring_idx])
            gear = self.tcu.initial_gear(ring) if self.tcu.selector == "D" else None
            if gear is not None:
                self.tcu.engage(gear)
                speeds = gear_speeds(self.params.gearbox, gear, ring,
                                     "turbine" if tc is not None else "engine")
                self.net.set_speeds({**wheels, **speeds})
            self.tcu.start_lockup(gear is not None and gear >= 2
                                  and speed > self.params.gearbox.lockup_speed)
            self._apply_shift()
        if tc is None:
            self.engine_speed = self.net.speed("engine")
        elif self.tcu is not None and self.tcu.lockup > 0.0:
            self.engine_speed = self.net.speed("turbine")
        else:
            self.engine_speed = max(self.net.speed("turbine"), self.params.initial_engine_speed)
        self.reset_energy()

    # --- energy ---------------------------------------------------------------------------

    def _body_energy(self) -> float:
        b, p = self.body, self.params
        return 0.5 * p.mass * (b.vx**2 + b.vy**2) + 0.5 * p.yaw_inertia * b.r**2

    def _suspension_energy(self) -> float:
        b, s, p = self.body, self.params.suspension, self.params
        arm = s.roll_arm(p.cg_height, p.cg_to_front, p.cg_to_rear)
        return (0.5 * s.roll_inertia * b.roll_rate**2 + 0.5 * s.pitch_inertia * b.pitch_rate**2
                + 0.5 * (s.roll_stiffness - p.mass * G * arm) * b.roll**2
                + 0.5 * (s.pitch_stiffness - p.mass * G * p.cg_height) * b.pitch**2)

    def reset_energy(self) -> None:
        """Start the vehicle's energy ledger (energy.py) afresh from the present state."""
        self.net.reset_ledger()
        self._energy[:] = 0.0
        self._energy_start = (self._body_energy(), self._suspension_energy(),
                              self._brake_heat())

    def _brake_heat(self) -> float:
        heat = self.net.clutch_heat
        return float(sum(heat[self.net.clutch_names.index(f"brake_{w}")] for w in WHEELS))

    def energy(self) -> VehicleLedger:
        """The vehicle's energy ledger since :meth:`reset_energy` (energy.py)."""
        e, net = self._energy, self.net
        works = net.works
        body0, susp0, brakes0 = self._energy_start
        ledger = net.ledger
        brakes = self._brake_heat() - brakes0
        shafts = works.get("engine_torque", 0.0) + works.get("turbine_torque", 0.0)
        actuators = sum(works.get(a.name, 0.0) for a in net.layout.elements
                        if isinstance(a, TorqueActuator))
        return VehicleLedger(
            engine_work=float(e[kernel.E_ENGINE]), actuator_work=actuators,
            kinetic_change=(self._body_energy() - body0
                            + ledger.kinetic - ledger.kinetic_initial),
            converter=float(e[kernel.E_ENGINE]) - shafts,
            driveline_losses=ledger.loss - brakes, brakes=brakes,
            rolling=float(e[kernel.E_ROLLING]),
            tyre_slip=float(e[kernel.E_TRACTION] - e[kernel.E_TYRE_BODY]),
            aero=float(e[kernel.E_AERO]), climbing=float(e[kernel.E_CLIMB]),
            numerical=ledger.numerical - float(e[kernel.E_BODY_NUMERICAL]),
            suspension_input=float(e[kernel.E_SUSP_IN]),
            suspension_damping=float(e[kernel.E_SUSP_DAMPING]),
            suspension_energy_change=self._suspension_energy() - susp0)

    @property
    def actuators(self) -> dict[str, Actuator]:
        """What an ECU may command: the layout's actuators and the four wheel brakes."""
        return {**self.layout.actuators, **self.brake_actuators}

    @property
    def abs(self) -> bool:
        """The brake system's ABS is on (the scenario's ``driver.abs``)."""
        return bool(self._brakes[0, kernel.B_ON])

    @abs.setter
    def abs(self, on: bool) -> None:
        self._brakes[:, kernel.B_ON] = 1.0 if on else 0.0

    @property
    def brake_pressures(self) -> list[float]:
        """The wheel brakes' line pressures (fl, fr, rl, rr), Pa."""
        return self._brakes[:, kernel.B_P].tolist()

    @property
    def abs_active(self) -> list[bool]:
        """Which wheels are under ABS control (fl, fr, rl, rr)."""
        return [bool(x) for x in self._brakes[:, kernel.B_ACTIVE].tolist()]

    @property
    def edl_active(self) -> list[bool]:
        """Which wheels the brake traction control brakes (fl, fr, rl, rr)."""
        return [p > 0.0 for p in self._brakes[:, kernel.B_EDL]]

    def command(self, actuator: str, value: float) -> None:
        """An ECU command to one of the layout's actuators (through the actuator's dynamics,
        actuator.py) or a wheel brake's pressure (through the hydraulics, brakes.py), from
        the next physics step."""
        if actuator in self.brake_actuators:
            self._brakes[WHEELS.index(actuator[len("brake_"):]), kernel.B_ECU] = value
            return
        row = self._act_row.get(actuator)
        if row is None:
            self.net.set_command(actuator, value)  # no dynamics: at once
        else:
            self._act[row, kernel.A_COMMAND] = value

    @property
    def wheel_array(self) -> np.ndarray:
        """The tyre state array (rows fl, fr, rl, rr; columns in vehicle_kernel)."""
        return self._wheel

    @property
    def road_mu(self) -> list[float]:
        """The peak friction coefficient of the surface under each wheel (fl, fr, rl, rr)."""
        return self._mf[self._wheel[:, kernel.SURFACE].astype(int), 4].tolist()

    @property
    def wheel_index(self) -> np.ndarray:
        """Positions of the wheel shafts (fl, fr, rl, rr) in ``net.omega``."""
        return self._wheel_idx

    def hub_torques(self) -> list[float]:
        """Drive torque (N·m) the driveline delivered into each wheel (fl, fr, rl, rr) in the
        last step."""
        # Python floats (the same sums as float64 arrays', cheaper for four wheels); with
        # compliant half shafts there may be no rows to read at all
        hubs = (np.bincount(self._driver_wheel, self.net.row_torques(self._driver_rows),
                            minlength=4).astype(float).tolist()
                if len(self._driver_wheel) else [0.0] * 4)
        if self._half_shafts:
            torques = self.net.spring_torques().tolist()
            for spring, k in self._half_shafts:
                hubs[k] += torques[spring]
        return hubs

    @property
    def speed(self) -> float:
        return math.hypot(self.body.vx, self.body.vy)

    # --- the step -----------------------------------------------------------------------

    def step(self, dt: float, driver: DriverInput) -> None:
        """Advance dt (s): the driver's inputs (Python, they change at their own rates), then
        the compiled physics step (traction control, actuators, brakes, powertrain, tyres,
        driveline, body) and the plant's controllers when they are due (the TCU, the EDL,
        the pack temperatures)."""
        self.advance(dt, driver, 1)

    def advance(self, dt: float, driver: DriverInput, n: int) -> None:
        """``n`` steps of dt with the same driver input, exactly as ``n`` calls of
        :meth:`step` (the same operations in the same order), in one compiled call: the
        plant's own controllers update inside it (the TCU every 10 ms and every step while
        it shifts, the EDL and the pack temperatures every 10 ms). ``n`` ≤ 0 applies the
        inputs and takes no step."""
        if not dt > 0.0:  # before the actuators count their dead times in steps of it
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        n = operator.index(n)  # a whole number of steps (a float would never be done)
        p = self.params
        if driver.steer != self._steer_in:
            self._steer_in = driver.steer
            self._steer4[:2] = ackermann(driver.steer, p.track, p.wheelbase)
        if driver.brake != self._brake:
            self._brake = driver.brake
            pedal = min(max(driver.brake, 0.0), 1.0)
            self._brakes[:, kernel.B_PEDAL] = pedal * self._brakes[:, kernel.B_PMAX]
        self._slow[kernel.SL_DRIVING] = driver.throttle > 0.05 and driver.brake <= 0.0
        if dt != self._act_dt and self._dynamic:
            self._actuator_step(dt)  # the dead times are counted in steps of dt
        if n <= 0:
            return
        # traction control, powertrain, tyres, driveline, body, the TCU, the EDL and the pack
        # temperatures (vehicle_kernel.py)
        self.net.steps_through(kernel.physics_steps, dt, n, self._batch, driver.throttle,
                               *self._controller_args, *self._kernel_args)
        for _ in range(n):
            self.time += dt

    def _pack_controller_args(self) -> None:
        """The arrays of the controllers physics_steps runs between its steps (the traction
        control's, the TCU's, the EDL's, the packs'), rebuilt when the EDL is replaced (the
        others' arrays are the vehicle's for its life)."""
        edl = self._edl if self._edl is not None else self._edl_arrays
        self._controller_args = (self._tcs, self._tcs_new, self._tcu_par, self._tcu_state,
                                 self._slow, edl.par, edl.state, self._packs.par,
                                 self._packs.state, self._pack_rows)

    @property
    def edl(self) -> BrakeTractionControl | None:
        """The brake traction control (brakes.py), run every 10 ms in the compiled step, or
        None when it is off; assign one (or None) to switch it."""
        return self._edl

    @edl.setter
    def edl(self, edl: BrakeTractionControl | None) -> None:
        if edl is not None and not isinstance(edl, BrakeTractionControl):
            raise TypeError(f"edl: expected a BrakeTractionControl or None, got {edl!r}")
        self._edl = edl
        self._slow[kernel.SL_EDL] = edl is not None
        if edl is None:  # off: it brakes no wheel any more
            self._brakes[:, kernel.B_EDL] = 0.0
        self._pack_controller_args()

    @property
    def packs(self) -> PackTemperatures:
        """The layout's clutch packs' temperatures (``pack_names``; clutch_thermal.py),
        updated every 10 ms in the compiled step."""
        return self._packs

    @property
    def pack_temperatures(self) -> list[float]:
        """°C of the layout's clutch packs (``pack_names``), at the last update."""
        return self._packs.temperature

    @property
    def gear(self) -> int:
        """The gear engaged: 1…6, −1 reverse (the automatic; 1 for the one fixed ratio), 0 in
        neutral."""
        if self.tcu is not None:
            return {"N": 0}.get(self.tcu.selector, self.tcu.gear)
        return 0 if self.neutral else 1

    @property
    def traction_control(self) -> TractionControl | None:
        """The engine's traction control (traction_control.py) and its present state, or
        None when it is off; assign a TractionControl (or None) to switch it."""
        if self._tcs_params is None:
            return None
        t = self._tcs
        return TractionControl(self._tcs_params, integral=float(t[6]), reduction=float(t[7]),
                               wheel_speed=float(t[8]) if t[9] > 0.5 else None)

    @traction_control.setter
    def traction_control(self, tcs: TractionControl | None) -> None:
        if tcs is None:
            self._tcs_params = None
            self._tcs[:] = 0.0
            return
        p = tcs.params
        self._tcs_params = p
        self._tcs[:] = (1.0, p.target_slip, p.min_slip_speed, p.kp, p.ki, p.filter_time,
                        tcs.integral, tcs.reduction,
                        0.0 if tcs.wheel_speed is None else tcs.wheel_speed,
                        0.0 if tcs.wheel_speed is None else 1.0)

    @property
    def tcs_reduction(self) -> float:
        """The engine traction control's cut of the throttle (0…1), 0 when it is off."""
        return float(self._tcs[7]) if self._tcs_params is not None else 0.0

    @property
    def engine_speed(self) -> float:
        """rad/s; on the gearbox's input shaft when there is no torque converter."""
        return float(self._pt_state[0])

    @engine_speed.setter
    def engine_speed(self, value: float) -> None:
        self._pt_state[0] = value
        if self.params.torque_converter is None:
            self.net.set_speeds({"engine": value})
        else:  # the engine turns free of the gearbox but for the lock-up clutch
            self.net.omega[self._engine_idx] = value

    @property
    def engine_torque(self) -> float:
        """The engine's brake torque in the last step, N·m."""
        return float(self._pt_state[1])

    @property
    def neutral(self) -> bool:
        """Gearbox in neutral: the engine drives nothing (the automatic: selector N)."""
        if self.tcu is not None:
            return self.tcu.selector == "N"
        return self._pt[0] == 0.0

    @neutral.setter
    def neutral(self, value: bool) -> None:
        if self.tcu is not None:
            if value != self.neutral:
                self.select("N" if value else "D")
            return
        self._pt[0] = 0.0 if value else (1.0 if self.params.torque_converter is None else 2.0)

    def select(self, selector: str) -> None:
        """The automatic's selector lever: "D" (in the gear for the present speed), "R" or "N"
        (the elements engage at once). A drive range against the car's motion (D while it
        rolls backwards, R while it rolls forwards, faster than ``SELECT_SPEED``) is held in
        neutral until the car is that slow, as a TCU's reverse interlock does."""
        if self.tcu is None:
            raise ValueError("select: this vehicle has one fixed ratio (no gearbox section)")
        if selector not in ("D", "R", "N"):
            raise ValueError(f"selector: expected D, R or N, got {selector!r}")
        against = {"D": -1.0, "R": 1.0}.get(selector, 0.0) * self.body.vx > SELECT_SPEED
        # a garage shift ends any shift's torque intervention (ShiftControl.select)
        self.tcu.select("N" if against else selector,
                        self.tcu.initial_gear(float(self.net.omega[self._ring_idx])),
                        pending=selector if against else None)
        self._apply_shift()
