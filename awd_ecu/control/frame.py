"""What the ECU sees of the vehicle: one frame of the production sensors' bus signals and the
driver's pedals, in SI units (REP-103), and building it from the messages of one tick.

A series AWD ECU has no access to the vehicle's true speed, slips or side-slip: it reads the
wheel-speed sensors, the IMU, the steering-angle sensor and the powertrain's and brake
system's bus signals (``/sensors/*``, made by awd_plant's sensor models), and the pedals
(``/driver/inputs``). Everything else it estimates (estimation.py). The ECU node collects the
topics of ``TOPICS`` that carry the same stamp; :func:`read_topic` reads each JointState's
joints by name and refuses a malformed one (joints.py: ``JOINTS`` says which joints and arrays
the ECU needs of each topic; the core raises E114 and keeps the topic's last valid message), and
:func:`frame_from_readings` builds the frame (no message classes imported, so rclpy's messages
and rosbags' decoded ones both do). The strategies are pure functions of these frames.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from .joints import FIELDS, Joints, JointSpec, JointStateError

WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
# the topics an ECU reads (contract keys → names and types): nothing else of the vehicle
TOPICS = {"wheel_speed_sensors": ("/sensors/wheel_speeds", "sensor_msgs/msg/JointState"),
          "imu_sensor": ("/sensors/imu", "sensor_msgs/msg/Imu"),
          "bus": ("/sensors/bus", "sensor_msgs/msg/JointState"),
          "driver": ("/driver/inputs", "sensor_msgs/msg/JointState")}
# without any of them no frame is built
REQUIRED = tuple(TOPICS)
# the powertrain's and brake system's bus signals (awd_plant's sensors.py, config/contract.yaml)
BUS_JOINTS = ("steering", "engine", "engine_request", "gear", "abs")
# what the ECU reads of each JointState topic, by name: the joints it needs, those it accepts
# besides (the driver's steering: the ECU reads the steering-angle sensor's, on the bus) and
# the arrays it needs filled. Anything else is malformed (E114)
JOINTS = {"wheel_speed_sensors": JointSpec(WHEELS, need=("velocity",)),
          "bus": JointSpec(BUS_JOINTS, need=FIELDS),
          "driver": JointSpec(("throttle", "brake"), allowed=("steering",))}
MALFORMED = "E114"  # a sensor message refused by its form (core.py)


class SensorFrame(NamedTuple):
    """One frame of what the ECU reads (immutable). A NamedTuple, not a frozen dataclass:
    the ECU builds one per frame, and a frozen dataclass's constructor sets each of the 13
    fields through ``object.__setattr__`` (several times the cost); change one with
    :meth:`replace`."""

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

    def replace(self, **changes: Any) -> SensorFrame:
        """This frame with the fields ``changes`` names set (as dataclasses.replace)."""
        return self._replace(**changes)


def seconds(time: Any) -> float:
    """A builtin_interfaces/Time (sec, nanosec) in s."""
    return time.sec + time.nanosec * 1e-9


def read_topic(key: str, msg: Any) -> Any:
    """What the frame reads of topic ``key``'s message: a JointState's :class:`Joints` by name
    (:class:`~awd_ecu.control.joints.JointStateError` if malformed), any other message as
    it is."""
    spec = JOINTS.get(key)
    if spec is None:
        return msg
    joints = spec.read(msg)
    # the gear is a number the frame rounds: one that is none cannot be held as a value
    if key == "bus" and not math.isfinite(gear := joints.position["gear"]):
        raise JointStateError(f"gear = {gear!r}: expected a gear number")
    return joints


def frame_from_readings(readings: dict[str, Any], stamp: float) -> SensorFrame:
    """The frame at ``stamp`` (s: that of its wheel-speed message) from one reading per topic
    key (:func:`read_topic`). Every joint is there: the reader refused a message without one."""
    speeds: Joints = readings["wheel_speed_sensors"]
    bus: Joints = readings["bus"]
    inputs: Joints = readings["driver"]
    imu = readings["imu_sensor"]
    return SensorFrame(
        stamp=stamp, wheel_speed=tuple(speeds.velocity[w] for w in WHEELS),  # type: ignore[arg-type]
        yaw_rate=float(imu.angular_velocity.z),
        ax=float(imu.linear_acceleration.x), ay=float(imu.linear_acceleration.y),
        throttle=inputs.position["throttle"], brake=inputs.position["brake"],
        steering=bus.position["steering"], engine_speed=bus.velocity["engine"],
        engine_torque=bus.effort["engine"], engine_request=bus.effort["engine_request"],
        gear=round(bus.position["gear"]), abs_active=bus.position["abs"] > 0.5)


def frame_from_messages(msgs: dict[str, Any]) -> SensorFrame:
    """The frame from one message per topic key (all with the same stamp), read by joint
    name; :class:`~awd_ecu.control.joints.JointStateError` for a malformed one."""
    readings = {k: read_topic(k, msgs[k]) for k in REQUIRED}
    return frame_from_readings(readings, seconds(msgs["wheel_speed_sensors"].header.stamp))
