"""CDR encoding of the plant's sensor frames: what the plant node publishes (rclpy publishes
serialized bytes as they are) and what the direct transport's recorder writes, so both
transports put the same numbers on the wire from one encoder (DESIGN.md §2).

The bytes are those a ROS 2 publisher puts on the wire (and rosbags' typestore writes):
XCDR1 little-endian — a 4-byte encapsulation header 00 01 00 00, then the fields in order,
each primitive aligned to its own size counted from the end of that header; a string is its
uint32 length including the terminating NUL, the bytes and the NUL; a sequence its uint32
length and its elements; a fixed array its elements only. ``tests/test_cdr.py`` checks every
message here byte for byte against rosbags' serializer. Only the messages the recorder writes
every tick are here (their field order from common_interfaces); the rest go through rosbags
(the recorder) or rclpy's message classes (the node).
"""

from __future__ import annotations

import math
import struct
from functools import lru_cache
from typing import Any

from awd_plant.physics.sensors import BusSample
from awd_plant.runner.frame import Frame

from .contract import CLUTCH_TEMPERATURE

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_ZEROS_9 = (0.0,) * 9
_ZEROS_36 = (0.0,) * 36


class _Writer:
    __slots__ = ("buf",)

    def __init__(self) -> None:
        self.buf = bytearray(b"\x00\x01\x00\x00")

    def align(self, size: int) -> None:
        pad = -(len(self.buf) - 4) % size
        if pad:
            self.buf += bytes(pad)

    def u32(self, value: int) -> None:
        self.align(4)
        self.buf += _U32.pack(value)

    def string(self, text: str) -> None:
        data = text.encode()
        self.u32(len(data) + 1)
        self.buf += data
        self.buf += b"\x00"


def clock(t: float) -> bytes:
    """rosgraph_msgs/msg/Clock at sim time t (s)."""
    w = _Writer()
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    w.buf += _STAMP.pack(sec, nanosec)
    return bytes(w.buf)


def joint_state(t: float, names: list[str], position: list[float], velocity: list[float],
                effort: list[float]) -> bytes:
    """sensor_msgs/msg/JointState."""
    head, tail = _joint_layout(tuple(names), len(position), len(velocity), len(effort))
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    return b"".join((_ENCAPSULATION, _STAMP.pack(sec, nanosec), head,
                     tail.pack(len(position), *position, len(velocity), *velocity, len(effort),
                               *effort)))


_ENCAPSULATION = b"\x00\x01\x00\x00"


@lru_cache(maxsize=64)
def _joint_layout(names: tuple[str, ...], n_position: int, n_velocity: int,
                  n_effort: int) -> tuple[bytes, struct.Struct]:
    """A JointState's bytes after its stamp up to its position (the empty frame_id and the
    names: the same every tick) and the struct of the rest (the three sequences' lengths
    and values, each aligned as :class:`_Writer` aligns them): a topic's messages differ in
    their numbers only, so their layout is made once."""
    w = _Writer()
    w.buf += bytes(_STAMP.size)
    w.string("")
    w.u32(len(names))
    for name in names:
        w.string(name)
    head = bytes(w.buf[4 + _STAMP.size:])
    offset, fmt = len(w.buf) - 4, "<"
    for n in (n_position, n_velocity, n_effort):
        pad = -offset % 4
        fmt += f"{pad}xI"
        offset += pad + 4
        if n:
            pad = -offset % 8
            fmt += f"{pad}x{n}d"
            offset += pad + 8 * n
    return head, struct.Struct(fmt)


def quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation yaw about z, then pitch about y, then roll about x
    (REP-103 fixed-axis roll, pitch, yaw)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def odometry(t: float, frame_id: str, child_frame_id: str, x: float, y: float,
             attitude: tuple[float, float, float], vx: float, vy: float,
             rates: tuple[float, float, float]) -> bytes:
    """nav_msgs/msg/Odometry: pose (x, y on the road; roll, pitch, yaw) in ``frame_id``, twist
    in ``child_frame_id`` (rates: roll, pitch, yaw rate); covariances zero (unknown)."""
    return _stamped(t, (frame_id, child_frame_id), (x, y, 0.0, *quaternion(*attitude),
                                                    *_ZEROS_36, vx, vy, 0.0, *rates,
                                                    *_ZEROS_36))


def imu(t: float, frame_id: str, attitude: tuple[float, float, float] | None,
        rates: tuple[float, float, float], ax: float, ay: float, az: float) -> bytes:
    """sensor_msgs/msg/Imu: orientation (roll, pitch, yaw), angular velocity (roll, pitch,
    yaw rate) and the linear acceleration; covariances zero. ``attitude`` None: a sensor
    without orientation (identity, orientation_covariance[0] = −1, as REP-145 asks)."""
    orientation = ((0.0, 0.0, 0.0, 1.0, -1.0, *_ZEROS_9[1:]) if attitude is None
                   else (*quaternion(*attitude), *_ZEROS_9))
    return _stamped(t, (frame_id,), (*orientation, *rates, *_ZEROS_9, ax, ay, az, *_ZEROS_9))


def fluid_pressure(t: float, pressure: float) -> bytes:
    """sensor_msgs/msg/FluidPressure (Pa), variance 0."""
    return _stamped(t, ("",), (pressure, 0.0))


def temperature(t: float, celsius: float) -> bytes:
    """sensor_msgs/msg/Temperature (°C), variance 0: the same fields as FluidPressure."""
    return fluid_pressure(t, celsius)


def wrench_torque_z(t: float, torque: float) -> bytes:
    """geometry_msgs/msg/WrenchStamped with only a torque about z (N·m)."""
    return _stamped(t, ("",), (0.0, 0.0, 0.0, 0.0, 0.0, torque))


def _stamped(t: float, strings: tuple[str, ...], values: tuple[float, ...]) -> bytes:
    """A message of a header stamped ``t`` (its frame_id the first of ``strings``), the other
    strings, then float64 values only: fixed arrays and structs of them, each aligned to 8
    (once the first value is, so are the rest)."""
    head, body = _stamped_layout(strings, len(values))
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    return b"".join((_ENCAPSULATION, _STAMP.pack(sec, nanosec), head, body.pack(*values)))


@lru_cache(maxsize=64)
def _stamped_layout(strings: tuple[str, ...], n_values: int) -> tuple[bytes, struct.Struct]:
    """The bytes between the stamp and the first value (the strings: the same every tick)
    and the struct of the values with the padding before them (the messages of a topic differ
    in their numbers only, as :func:`_joint_layout` says)."""
    w = _Writer()
    w.buf += bytes(_STAMP.size)
    for text in strings:
        w.string(text)
    head = bytes(w.buf[4 + _STAMP.size:])
    return head, struct.Struct(f"<{-(len(w.buf) - 4) % 8}x{n_values}d")


def _engine(frame: Frame, field: int) -> float:
    """The engine's speed (0, rad/s) or brake torque (1, N·m) from the frame's driveline."""
    k = frame.driveline_names.index("engine") if "engine" in frame.driveline_names else -1
    if k < 0:
        return 0.0
    return frame.driveline_speed[k] if field == 0 else frame.driveline_torque[k]


def frame_brakes(contract: dict[str, Any]) -> list[str]:
    """/vehicle/brakes joint names: brake_<wheel> (position = line pressure Pa, effort = brake
    torque N·m), then abs_<wheel> and edl_<wheel> (position 1 while that controller acts)."""
    wheels = [w.removeprefix("wheel_") for w in contract["wheels"]]
    return [f"{kind}_{w}" for kind in ("brake", "abs", "edl") for w in wheels]


def frame_messages(frame: Frame, contract: dict[str, Any]) -> dict[str, bytes]:
    """{contract topic key: serialized message} for one sensor frame, the clock included:
    wheel states (angle rad, speed rad/s, hub torque N·m), wheel slips (slip ratio, slip angle
    rad, and in effort the peak friction coefficient of the surface under the wheel), the
    driveline (speed rad/s, torque N·m by name), the driver's inputs, odometry and IMU
    (REP-103 body axes; the body's roll and pitch in the orientations and rates, the position
    on the road, z = 0; gravity on the IMU's z), the powertrain's bus
    signals (``engine``: velocity = speed rad/s, effort = brake torque N·m; ``gear``: position =
    the gear, 0 neutral; ``tcs``: position = the engine traction control's throttle cut 0…1),
    the brake system (:func:`frame_brakes`), each clutch pack's temperature (°C) under
    ``clutch_temperature:<name>``; and the production sensors' bus (:func:`bus_messages`)."""
    t, wheels, frames = frame.stamp, contract["wheels"], contract["frames"]
    n_dl = len(frame.driveline_names)
    attitude = (frame.roll, frame.pitch, frame.yaw)
    rates = (frame.roll_rate, frame.pitch_rate, frame.yaw_rate)
    return {
        "clock": clock(t),
        "wheel_states": joint_state(t, wheels, frame.wheel_angle, frame.wheel_speed,
                                    frame.hub_torque),
        "wheel_slip": joint_state(t, wheels, frame.slip_ratio, frame.slip_angle,
                                  frame.road_mu),
        "odometry": odometry(t, frames["odom"], frames["base_link"], frame.x, frame.y,
                             attitude, frame.vx, frame.vy, rates),
        "imu": imu(t, frames["base_link"], attitude, rates, frame.ax, frame.ay, 9.81),
        "driveline": joint_state(t, frame.driveline_names, [0.0] * n_dl, frame.driveline_speed,
                                 frame.driveline_torque),
        "driver": joint_state(t, contract["driver_inputs"],
                              [frame.throttle, frame.brake, frame.steering], [0.0] * 3,
                              [0.0] * 3),
        "powertrain": joint_state(t, ["engine", "gear", "tcs"],
                                  [0.0, float(frame.gear), frame.tcs_reduction],
                                  [_engine(frame, 0), 0.0, 0.0], [_engine(frame, 1), 0.0, 0.0]),
        "brakes": joint_state(t, [*frame_brakes(contract)],
                              [*frame.brake_pressure, *map(float, frame.abs_active),
                               *map(float, frame.edl_active)], [0.0] * 12,
                              [*frame.brake_torque, *[0.0] * 8]),
        **bus_messages(t, frame.bus, contract),
        **{f"{CLUTCH_TEMPERATURE}{name}": temperature(t, value)
           for name, value in zip(frame.clutch_names, frame.clutch_temperature, strict=True)},
    }


BUS_JOINTS = ["steering", "engine", "engine_request", "gear", "abs"]


def bus_messages(t: float, bus: BusSample, contract: dict[str, Any]) -> dict[str, bytes]:
    """The production sensors' topics: the wheel speeds (velocity rad/s), the IMU (yaw rate
    rad/s and the specific force m/s², no orientation; gravity on z) and the bus
    (``BUS_JOINTS``: steering position rad, engine velocity rad/s and effort N·m, the
    driver's engine torque request effort N·m, gear position, abs position 1/0)."""
    return {
        "wheel_speed_sensors": joint_state(t, contract["wheels"], [0.0] * 4,
                                           list(bus.wheel_speed), [0.0] * 4),
        "imu_sensor": imu(t, contract["frames"]["imu"], None, (0.0, 0.0, bus.yaw_rate), bus.ax,
                          bus.ay, 9.81),
        "bus": joint_state(t, BUS_JOINTS, [bus.steering, 0.0, 0.0, float(bus.gear),
                                           float(bus.abs_active)],
                           [0.0, bus.engine_speed, 0.0, 0.0, 0.0],
                           [0.0, bus.engine_torque, bus.engine_request, 0.0, 0.0]),
    }
