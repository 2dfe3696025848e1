"""The plant's sensor frame: what one control tick publishes, in SI units (REP-103 axes).

:func:`sensor_frame` reads it off the vehicle after the tick's physics steps: wheel angles,
speeds (rad/s) and hub drive torques (N·m); longitudinal slip ratios and slip angles (rad);
the body's planar pose, velocities (m/s, body frame) and accelerations (m/s²); every shaft of
the layout by name with its speed (rad/s), the engine (speed, brake torque N·m) and each
coupling (slip speed rad/s, transmitted torque N·m); the driver's inputs; the powertrain's bus
signals (engine speed and torque, gear, traction-control cut); the brake system
(line pressures Pa, brake torques N·m, ABS and EDL activity per wheel); each clutch pack's
temperature (°C, every 0.1 s of sim time); and the production sensors' bus signals
(awd_plant.physics.sensors: wheel speeds off the tooth wheels, the IMU, steering angle, engine
speed and torque, gear, ABS flag), the only part of the frame an ECU reads. The plant node
publishes it (awd_plant.ros.cdr encodes it) and the direct transport hands it to the ECU and
the recorder, so every transport carries the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from awd_plant.physics import vehicle_kernel as kernel
from awd_plant.physics.sensors import BusSample, SensorSuite, Truth, ideal_sample
from awd_plant.physics.vehicle import Vehicle

ENGINE = "engine"  # the /vehicle/driveline entry of the engine (crankshaft)
BRAKES = ("brake_fl", "brake_fr", "brake_rl", "brake_rr")
# the pack temperatures are sampled at 10 Hz of sim time: they change over minutes
TEMPERATURE_PERIOD = 0.1  # s


@dataclass(slots=True)  # slots: a frame is built every control tick
class Frame:
    """One sensor frame of the plant, in SI units (what the ROS node will publish).

    A lean frame (:func:`sensor_frame` with ``full=False``: a direct run that records
    nothing) leaves None the fields only a message or a recording carries — hub_torque,
    slip_angle, brake_pressure, brake_torque, edl_active, road_mu: what the run's series (the
    couplings' slips and the packs' temperatures included) and the ECU read is the same in
    both."""

    stamp: float
    wheel_angle: list[float]
    wheel_speed: list[float]
    hub_torque: list[float] | None
    slip_ratio: list[float]
    slip_angle: list[float] | None
    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    yaw_rate: float
    ax: float
    ay: float
    driveline_names: list[str]
    driveline_speed: list[float]
    driveline_torque: list[float]
    throttle: float
    brake: float
    steering: float
    # the powertrain's bus signals: the gear engaged (0 neutral) and the engine traction
    # control's throttle cut (0…1); the engine's speed and torque are in the driveline entries
    gear: int = 1
    tcs_reduction: float = 0.0
    # the brake system (brakes.py): line pressure Pa, transmitted torque N·m, ABS and EDL
    # active, per wheel (fl, fr, rl, rr)
    brake_pressure: list[float] | None = field(default_factory=lambda: [0.0] * 4)
    brake_torque: list[float] | None = field(default_factory=lambda: [0.0] * 4)
    abs_active: list[bool] = field(default_factory=lambda: [False] * 4)
    edl_active: list[bool] | None = field(default_factory=lambda: [False] * 4)
    # the layout's clutch packs and their temperatures (°C, plant state: clutch_thermal.py),
    # in the frames on the TEMPERATURE_PERIOD grid (empty in the others)
    clutch_names: list[str] = field(default_factory=list)
    clutch_temperature: list[float] = field(default_factory=list)
    # the body on its suspension (suspension.py): roll > 0 right side down, pitch > 0 nose
    # down, rad and rad/s
    roll: float = 0.0
    pitch: float = 0.0
    roll_rate: float = 0.0
    pitch_rate: float = 0.0
    # the peak friction coefficient of the surface under each wheel (the road's truth)
    road_mu: list[float] | None = field(default_factory=lambda: [1.0] * 4)
    # what the production sensors put on the bus at this tick (the ECU's only vehicle input)
    bus: BusSample = field(default_factory=BusSample)


def sensor_frame(car: Vehicle, couplings: list[str], drive: tuple[float, float, float],
                 sensors: SensorSuite | None = None, full: bool = True) -> Frame:
    """The sensor frame of the present state: wheels, body, every shaft and coupling, and
    the bus signals of ``sensors`` (sampled once per call: call it once per control tick;
    None: the exact values, as ideal sensors give). ``full=False``: a lean frame (see
    :class:`Frame`), for a run whose frames go to no message or recording."""
    net = car.net
    # the body's twelve values in one read, Python floats as its properties give them
    x, y, yaw, vx, vy, r, ax, ay, roll, roll_rate, pitch, pitch_rate = car.body.values()
    engine_speed, engine_torque, gear, t = car.engine_speed, car.engine_torque, car.gear, \
        car.time
    names = [*net.shaft_names]
    torques = [0.0] * len(names)
    speeds = net.omega.tolist()  # the network's speeds in one read: the wheels' among them
    wheel_speed = [speeds[i] for i in car.wheel_index.tolist()]
    # the engine (crankshaft): its speed and brake torque, on its shaft when it is one
    if ENGINE in names:
        torques[names.index(ENGINE)] = engine_torque
    else:
        names.append(ENGINE)
        torques.append(engine_torque)
        speeds.append(engine_speed)
    names += couplings
    n = len(couplings)
    # the couplings' (and for a full frame the brakes') figures in one query
    slips, transmitted = net.clutch_slips_torques([*couplings, *BRAKES] if full else couplings)
    speeds += slips[:n]
    torques += transmitted[:n]
    wheel = car.wheel_array
    wheel_angle = wheel[:, kernel.ANGLE].tolist()
    abs_active = car.abs_active
    request = car.params.engine.torque(engine_speed, drive[0])
    truth = Truth(t, tuple(wheel_angle), tuple(wheel_speed), ax, ay, r, roll, pitch, drive[2],
                  engine_speed, engine_torque, request, gear, any(abs_active))
    bus = sensors.sample(truth) if sensors is not None else ideal_sample(truth)
    frame = Frame(
        stamp=t, wheel_angle=wheel_angle, wheel_speed=wheel_speed, hub_torque=None,
        slip_ratio=wheel[:, kernel.KAPPA].tolist(), slip_angle=None,
        x=x, y=y, yaw=yaw, vx=vx, vy=vy, yaw_rate=r, ax=ax, ay=ay,
        driveline_names=names, driveline_speed=speeds, driveline_torque=torques,
        throttle=drive[0], brake=drive[1], steering=drive[2],
        gear=gear, tcs_reduction=car.tcs_reduction, brake_pressure=None, brake_torque=None,
        abs_active=abs_active, edl_active=None,
        roll=roll, pitch=pitch, roll_rate=roll_rate, pitch_rate=pitch_rate, road_mu=None,
        bus=bus)
    if full:
        frame.hub_torque = car.hub_torques()
        frame.slip_angle = np.arctan(wheel[:, kernel.TAN_ALPHA]).tolist()
        frame.brake_pressure = car.brake_pressures
        frame.brake_torque = transmitted[n:]
        frame.edl_active = car.edl_active
        frame.road_mu = car.road_mu
    if _on_grid(t, TEMPERATURE_PERIOD):  # the series' peak pack temperature reads them
        frame.clutch_names = list(car.pack_names)
        frame.clutch_temperature = car.pack_temperatures
    return frame


def _on_grid(t: float, period: float) -> bool:
    return abs(t / period - round(t / period)) < 1e-6
