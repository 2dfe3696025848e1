"""The vehicle plant: engine (+ torque converter), the driveline network, four tyres, a planar
body with load transfer, Ackermann steering and the road (DESIGN.md §4, seed 001 §3–4).

Body (REP-103: x forward, y left, z up; yaw ψ counter-clockwise; body-frame velocities):
    m·(v̇_x − r·v_y) = Σ F_x − ½·ρ·C_d·A·v_x·|v_x| − m·g·sin θ
    m·(v̇_y + r·v_x) = Σ F_y
    I_z·ṙ          = Σ (x_i·F_y,i − y_i·F_x,i)
with the tyre forces rotated from each wheel's frame by its steer angle. Loads (N):
    F_z = m·g·l_other/(2L) ∓ m·a_x·h/(2L) ∓ m·a_y·h/B·(l_other/L)
(longitudinal transfer to the rear under acceleration; lateral to the outer side, shared
between the axles in proportion to their static loads), from the low-passed accelerations.
Tyre slips follow first-order relaxation (well posed at standstill):
    L_x·κ̇ = ω·r − v_cx − max(|v_cx|, v_min)·κ,   L_y·(tan α)˙ = −v_cy − max(|v_cx|, v_min)·tan α
Rolling resistance (seed 000 eq. 18, thesis 0.015) is a moment f_r·F_z·r opposing each wheel's
spin, smoothed by tanh(ω/ω_0) so that a car at rest stays at rest.
The engine drives the driveline's ``input`` port through the torque converter (or directly)
and a fixed gearbox whose ratio makes the overall ratio engine : propeller shafts the
vehicle's ``overall_ratio`` for every layout (thesis Table 4.1.1: 2 × 1.33 = 2.66).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .driveline.elements import (
    Actuator,
    ActuatorPressure,
    Clutch,
    ClutchFriction,
    GearPair,
    Layout,
    Shaft,
    TorqueSource,
)
from .driveline.network import Network
from .engine import GenericEngine, TorqueConverter
from .road import Road
from .steering import ackermann
from .tyre import Surface, TyreParams, slip_forces

WHEELS = ("fl", "fr", "rl", "rr")
G = 9.81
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


@dataclass
class BodyState:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    r: float = 0.0
    ax: float = 0.0  # low-passed accelerations for the load transfer (m/s²)
    ay: float = 0.0


@dataclass
class WheelState:
    """Per wheel, after the last step."""

    kappa: float = 0.0
    tan_alpha: float = 0.0
    fz: float = 0.0
    fx: float = 0.0
    fy: float = 0.0
    steer: float = 0.0
    surface: str = ""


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
    """The layout with the powertrain, wheel loads and brakes added (as data)."""
    for w in WHEELS:
        if f"wheel_{w}" not in layout.ports:
            raise ValueError(f"layout {layout.name!r} has no port wheel_{w}: give it "
                             "'axles' for both axles or name the wheel shafts")
    ratio = gearbox_ratio(layout, params.overall_ratio)
    source = "turbine" if params.torque_converter is not None else "engine"
    inertia = (params.turbine_inertia if params.torque_converter is not None
               else params.engine.inertia)
    shafts = (Shaft(source, inertia, speed=0.0), *layout.shafts)
    elements = [GearPair("gearbox", source, layout.ports["input"], ratio, False,
                         params.gearbox_efficiency),
                *layout.elements, TorqueSource(f"{source}_torque", source, f"{source}_torque")]
    actuators = dict(layout.actuators)
    kin_per_n = _BRAKE.mu_kinetic * _BRAKE.surfaces * _BRAKE.effective_radius
    for w in WHEELS:
        shaft = layout.ports[f"wheel_{w}"]
        elements.append(TorqueSource(f"load_{w}", shaft, f"load_{w}"))
        elements.append(Clutch(f"brake_{w}", shaft, None, _BRAKE, ActuatorPressure(f"brake_{w}")))
        t_max = params.brake_torque_front if w[0] == "f" else params.brake_torque_rear
        actuators[f"brake_{w}"] = Actuator(f"brake_{w}", "force", 0.0, t_max / kin_per_n)
    return replace(layout, shafts=shafts, elements=tuple(elements), actuators=actuators,
                   ports={**layout.ports, "powertrain": source})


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
        self.road = road
        self.surfaces = surfaces
        self.net = Network(vehicle_layout(layout, params))
        self.body = BodyState()
        self.wheels = {w: WheelState() for w in WHEELS}
        self.engine_speed = params.initial_engine_speed
        self.engine_torque = 0.0
        self.neutral = False  # gearbox in neutral: the engine drives nothing
        self.time = 0.0
        self._positions = params.wheel_positions()
        self._static = params.static_loads()
        self._wheel_shaft = {w: layout.ports[f"wheel_{w}"] for w in WHEELS}
        self._brake_force = {w: self.net.layout.actuators[f"brake_{w}"].maximum for w in WHEELS}
        self._brake = -1.0
        self._wheel_geometry = [(w, *self._positions[w],
                                 self.net.shaft_names.index(self._wheel_shaft[w]))
                                for w in WHEELS]
        self._steer_in, self._steer_lr = 0.0, (0.0, 0.0)
        # the driveline elements (not brakes or tyre loads) acting on each wheel shaft
        self._drivers = {w: [r.element for r in self.net._rows
                             if self._wheel_shaft[w] in (*r.port_a, *r.port_b)]
                         for w in WHEELS}
        if params.torque_converter is None:
            self.net.set_speeds({"engine": params.initial_engine_speed})

    # --- helpers ------------------------------------------------------------------------

    def set_speed(self, speed: float) -> None:
        """Start rolling at ``speed`` (m/s) straight ahead, wheels free-rolling."""
        self.body.vx = speed
        omega = speed / self.params.tyre.radius
        self.net.set_speeds({self._wheel_shaft[w]: omega for w in WHEELS})
        if self.params.torque_converter is None:
            self.engine_speed = self.net.speed("engine")
        else:
            self.engine_speed = max(self.net.speed("turbine"), self.params.initial_engine_speed)

    def command(self, actuator: str, value: float) -> None:
        """An ECU command to one of the layout's actuators."""
        self.net.set_command(actuator, value)

    def hub_torques(self) -> dict[str, float]:
        """Drive torque (N·m) the driveline delivered into each wheel in the last step."""
        out = {}
        for w in WHEELS:
            shaft = self._wheel_shaft[w]
            out[w] = sum(self.net.element_torque(e, shaft) for e in self._drivers[w])
        return out

    @property
    def speed(self) -> float:
        return math.hypot(self.body.vx, self.body.vy)

    # --- the step -----------------------------------------------------------------------

    def step(self, dt: float, driver: DriverInput) -> None:
        p, b, tyre = self.params, self.body, self.params.tyre
        if driver.steer != self._steer_in:
            self._steer_in = driver.steer
            self._steer_lr = ackermann(driver.steer, p.track, p.wheelbase)
        steer_l, steer_r = self._steer_lr
        steers = {"fl": steer_l, "fr": steer_r, "rl": 0.0, "rr": 0.0}
        cos_y, sin_y = math.cos(b.yaw), math.sin(b.yaw)
        long_t = p.mass * b.ax * p.cg_height / (2.0 * p.wheelbase)
        lat = p.mass * b.ay * p.cg_height / p.track
        lat_t = {"f": lat * p.cg_to_rear / p.wheelbase, "r": lat * p.cg_to_front / p.wheelbase}
        fx_body = fy_body = mz = 0.0
        contact = {}
        omega_now = self.net.omega.tolist()
        for w, xi, yi, shaft in self._wheel_geometry:
            st = self.wheels[w]
            delta = steers[w]
            c, s = math.cos(delta), math.sin(delta)
            vxi, vyi = b.vx - b.r * yi, b.vy + b.r * xi
            vcx, vcy = c * vxi + s * vyi, -s * vxi + c * vyi
            contact[w] = (vcx, vcy)
            side = 1.0 if yi > 0.0 else -1.0  # left wheels lose load when a_y > 0
            fz = self._static[w] + (-long_t if w[0] == "f" else long_t) - side * lat_t[w[0]]
            fz = max(fz, 0.0)
            surface = self.road.surface_at(b.x + cos_y * xi - sin_y * yi,
                                           b.y + sin_y * xi + cos_y * yi)
            fx, fy = slip_forces(st.kappa, st.tan_alpha, fz, self.surfaces[surface], tyre)
            st.fz, st.fx, st.fy, st.steer, st.surface = fz, fx, fy, delta, surface
            rolling = p.rolling_resistance * fz * tyre.radius * math.tanh(omega_now[shaft] / 0.5)
            self.net.set_input(f"load_{w}", -fx * tyre.radius - rolling)
            bx, by = c * fx - s * fy, s * fx + c * fy
            fx_body += bx
            fy_body += by
            mz += xi * by - yi * bx
        if driver.brake != self._brake:
            self._brake = driver.brake
            pedal = min(max(driver.brake, 0.0), 1.0)
            for w in WHEELS:
                self.net.set_command(f"brake_{w}", pedal * self._brake_force[w])
        self._drive(dt, driver.throttle)
        self.net.step(dt)

        aero = 0.5 * p.air_density * p.drag_coefficient * p.frontal_area * b.vx * abs(b.vx)
        ax = (fx_body - aero - p.mass * G * math.sin(self.road.grade)) / p.mass
        ay = fy_body / p.mass
        b.vx += dt * (ax + b.r * b.vy)
        b.vy += dt * (ay - b.r * b.vx)
        b.r += dt * mz / p.yaw_inertia
        b.x += dt * (cos_y * b.vx - sin_y * b.vy)
        b.y += dt * (sin_y * b.vx + cos_y * b.vy)
        b.yaw += dt * b.r
        alpha = dt / (0.02 + dt)  # load-transfer accelerations, low-passed (20 ms)
        b.ax += alpha * (ax - b.ax)
        b.ay += alpha * (ay - b.ay)
        omega_now = self.net.omega.tolist()
        for w, _, _, shaft in self._wheel_geometry:
            st = self.wheels[w]
            vcx, vcy = contact[w]
            omega = omega_now[shaft]
            damp = max(abs(vcx), tyre.v_min)
            st.kappa += dt * (omega * tyre.radius - vcx - damp * st.kappa) / tyre.relaxation_long
            st.tan_alpha += dt * (-vcy - damp * st.tan_alpha) / tyre.relaxation_lat
        self.time += dt

    def _drive(self, dt: float, throttle: float) -> None:
        p = self.params
        if self.neutral:
            self.engine_torque = 0.0
            self.net.set_input(f"{self.net.layout.ports['powertrain']}_torque", 0.0)
            return
        if p.torque_converter is None:
            self.engine_speed = self.net.speed("engine")
            self.engine_torque = p.engine.torque(self.engine_speed, throttle)
            self.net.set_input("engine_torque", self.engine_torque)
            return
        self.engine_torque = p.engine.torque(self.engine_speed, throttle)
        pump, turbine = p.torque_converter.torques(self.engine_speed, self.net.speed("turbine"))
        self.net.set_input("turbine_torque", turbine)
        self.engine_speed = max(0.0, self.engine_speed
                                + dt * (self.engine_torque - pump) / p.engine.inertia)
