"""What the ECU sees of the vehicle: one frame of the production sensors' bus signals and the
driver's pedals, in SI units (REP-103), and building it from the messages of one tick.

A series AWD ECU has no access to the vehicle's true speed, slips or side-slip: it reads the
wheel-speed sensors, the IMU, the steering-angle sensor and the powertrain's and brake
system's bus signals (``/sensors/*``, made by awd_plant's sensor models), and the pedals
(``/driver/inputs``). Everything else it estimates (estimation.py). The ECU node collects the
topics of ``TOPICS`` that carry the same stamp; :func:`frame_from_messages` reads their fields
by joint name (no message classes imported, so rclpy's messages and rosbags' decoded ones both
do). The strategies are pure functions of these frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
# the topics an ECU reads (contract keys → names and types): nothing else of the vehicle
TOPICS = {"wheel_speed_sensors": ("/sensors/wheel_speeds", "sensor_msgs/msg/JointState"),
          "imu_sensor": ("/sensors/imu", "sensor_msgs/msg/Imu"),
          "bus": ("/sensors/bus", "sensor_msgs/msg/JointState"),
          "driver": ("/driver/inputs", "sensor_msgs/msg/JointState")}
# without any of them no frame is built
REQUIRED = tuple(TOPICS)


@dataclass(frozen=True)
class SensorFrame:
    stamp: float  # sim time of the tick, s
    wheel_speed: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # rad/s, sensors
    yaw_rate: float = 0.0  # rad/s, gyro
    ax: float = 0.0  # m/s², accelerometer (specific force, body axes)
    ay: float = 0.0
    throttle: float = 0.0  # [0, 1]
    brake: float = 0.0  # [0, 1]
    steering: float = 0.0  # road-wheel angle from the steering-angle sensor, rad
    engine_speed: float = 0.0  # rad/s, the engine controller's bus signal
    engine_torque: float = 0.0  # N·m
    engine_request: float = 0.0  # N·m: the driver's demand, before any torque cut
    gear: int = 1  # the gearbox controller's: 1…6, 0 neutral, −1 reverse
    # the brake system's: its ABS controls some wheel
    abs_active: bool = False


def seconds(time: Any) -> float:
    """A builtin_interfaces/Time (sec, nanosec) in s."""
    return time.sec + time.nanosec * 1e-9


def _joints(msg: Any, field: str) -> dict[str, float]:
    return dict(zip(msg.name, (float(x) for x in getattr(msg, field)), strict=False))


def frame_from_messages(msgs: dict[str, Any]) -> SensorFrame:
    """The frame from one message per topic key (all with the same stamp). Wheels and bus
    signals are read by joint name; a wheel missing from the message reads NaN (the
    plausibility checks flag it)."""
    ws, imu, bus, drv = (msgs[k] for k in REQUIRED)
    speeds = _joints(ws, "velocity")
    inputs = _joints(drv, "position")
    position, velocity, effort = (_joints(bus, f) for f in ("position", "velocity", "effort"))
    return SensorFrame(
        stamp=seconds(ws.header.stamp),
        wheel_speed=tuple(speeds.get(w, math.nan) for w in WHEELS),  # type: ignore[arg-type]
        yaw_rate=float(imu.angular_velocity.z),
        ax=float(imu.linear_acceleration.x), ay=float(imu.linear_acceleration.y),
        throttle=inputs.get("throttle", 0.0), brake=inputs.get("brake", 0.0),
        steering=position.get("steering", 0.0), engine_speed=velocity.get("engine", 0.0),
        engine_torque=effort.get("engine", 0.0),
        engine_request=effort.get("engine_request", 0.0), gear=round(position.get("gear", 1.0)),
        abs_active=position.get("abs", 0.0) > 0.5)
