"""The ECU's messages as serialized (CDR) bytes: its sensor messages decoded
(sensor_msgs/JointState and sensor_msgs/Imu, as the node's raw subscriptions receive them),
and its commands, estimate, ack and diagnostics encoded (the node publishes the bytes as
they are).

Why not rclpy's messages: rclpy turns each one into Python message objects through their
checking constructors and setters (a JointState's arrays element by element), which cost more
than the ECU's whole control law per frame. The frame reader takes any object with the
messages' fields (awd_ecu.control.frame), so these are plain slotted objects with the same
field names and the same values (float64 as Python floats, bit for bit; tests/test_ecu_wire.py
checks them against rclpy's own deserialization).

The CDR encapsulation (the first 4 bytes: representation id, options) says the byte order:
CDR_BE (0x0000) or CDR_LE (0x0001), both read; fields are aligned to their size, counted from
the end of those 4 bytes (XCDR1, what rmw_fastrtps and rmw_cyclonedds write for these plain
types). Bytes that are no such message raise :class:`WireError`. What this module encodes is
XCDR1 little-endian, as rclpy would serialize the same message (tests/test_ecu_wire.py decodes
it with rclpy).
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

_HEADER = 4  # the encapsulation: representation id (2 bytes) and options (2 bytes)


class WireError(ValueError):
    """Serialized bytes that are not a message of the expected type."""


@dataclass(slots=True)
class Stamp:
    sec: int
    nanosec: int


@dataclass(slots=True)
class Header:
    stamp: Stamp
    frame_id: str


@dataclass(slots=True)
class JointState:
    header: Header
    name: list[str]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


@dataclass(slots=True)
class Vector3:
    x: float
    y: float
    z: float


@dataclass(slots=True)
class Quaternion:
    x: float
    y: float
    z: float
    w: float


@dataclass(slots=True)
class Imu:
    header: Header
    orientation: Quaternion
    orientation_covariance: tuple[float, ...]
    angular_velocity: Vector3
    angular_velocity_covariance: tuple[float, ...]
    linear_acceleration: Vector3
    linear_acceleration_covariance: tuple[float, ...]


_STRUCTS = {order: (struct.Struct(order + "I"), struct.Struct(order + "iI"))
            for order in "<>"}


def _order(data: bytes) -> str:
    if len(data) < _HEADER or data[0] != 0 or data[1] not in (0, 1):
        raise WireError(f"not a plain CDR message (encapsulation {bytes(data[:2]).hex()})")
    return "<" if data[1] == 1 else ">"


# Each reader takes the bytes, the byte order and a position, and returns the value and the
# position after it. Positions count from the start of the bytes; CDR aligns from the end of
# the encapsulation (4 bytes), so an alignment of 4 is the same either way and one of 8 is
# (4 - pos) % 8 bytes of padding.

def _string(data: bytes, order: str, pos: int) -> tuple[str, int]:
    pos += -pos % 4
    (size,) = _STRUCTS[order][0].unpack_from(data, pos)  # with the terminating NUL
    pos += 4
    if size == 0 or pos + size > len(data) or data[pos + size - 1]:
        raise WireError(f"a string of {size} bytes at byte {pos} is malformed")
    return bytes(data[pos:pos + size - 1]).decode("utf-8"), pos + size


def _doubles(data: bytes, order: str, pos: int, count: int) -> tuple[tuple[float, ...], int]:
    if not count:
        return (), pos
    pos += (4 - pos) % 8
    return struct.unpack_from(f"{order}{count}d", data, pos), pos + 8 * count


def _sequence(data: bytes, order: str, pos: int) -> tuple[tuple[float, ...], int]:
    pos += -pos % 4
    (count,) = _STRUCTS[order][0].unpack_from(data, pos)
    if 8 * count > len(data):
        raise WireError(f"a sequence of {count} doubles in {len(data)} bytes")
    return _doubles(data, order, pos + 4, count)


def _header(data: bytes, order: str) -> tuple[Header, int]:
    sec, nanosec = _STRUCTS[order][1].unpack_from(data, _HEADER)
    frame_id, pos = _string(data, order, _HEADER + 8)
    return Header(Stamp(sec, nanosec), frame_id), pos


def joint_state(data: bytes) -> JointState:
    """A sensor_msgs/JointState from its CDR bytes."""
    try:
        order = _order(data)
        header, pos = _header(data, order)
        pos += -pos % 4
        (count,) = _STRUCTS[order][0].unpack_from(data, pos)
        pos += 4
        if 4 * count > len(data):
            raise WireError(f"{count} joint names in {len(data)} bytes")
        names = []
        for _ in range(count):
            name, pos = _string(data, order, pos)
            names.append(name)
        position, pos = _sequence(data, order, pos)
        velocity, pos = _sequence(data, order, pos)
        effort, _ = _sequence(data, order, pos)
        return JointState(header, names, position, velocity, effort)
    except (struct.error, UnicodeDecodeError) as exc:
        raise WireError(f"a JointState's bytes are malformed: {exc}") from None


def imu(data: bytes) -> Imu:
    """A sensor_msgs/Imu from its CDR bytes: after the header, 37 doubles (orientation,
    its covariance, the angular velocity, its covariance, the acceleration, its
    covariance)."""
    try:
        order = _order(data)
        header, pos = _header(data, order)
        v, _ = _doubles(data, order, pos, 37)
        return Imu(header, Quaternion(*v[0:4]), v[4:13], Vector3(*v[13:16]), v[16:25],
                   Vector3(*v[25:28]), v[28:37])
    except (struct.error, UnicodeDecodeError) as exc:
        raise WireError(f"an Imu's bytes are malformed: {exc}") from None


DECODERS = {"sensor_msgs/msg/JointState": joint_state, "sensor_msgs/msg/Imu": imu}

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR_LE


def _head(stamp: Stamp | Any, frame_id: str) -> bytearray:
    """The encapsulation and a std_msgs/Header: the stamp, then frame_id as a CDR string."""
    text = frame_id.encode() + b"\x00"
    return bytearray(_ENCAPSULATION + _STRUCTS["<"][1].pack(stamp.sec, stamp.nanosec)
                     + _STRUCTS["<"][0].pack(len(text)) + text)


def _put_doubles(buf: bytearray, values: tuple[float, ...] | list[float]) -> None:
    buf += bytes((4 - len(buf)) % 8)  # aligned to 8 from the end of the encapsulation
    buf += struct.pack(f"<{len(values)}d", *values)


def _put_sequence(buf: bytearray, values: list[float]) -> None:
    _put_count(buf, len(values))
    if values:
        _put_doubles(buf, values)


def _put_count(buf: bytearray, count: int) -> None:
    buf += bytes(-len(buf) % 4)
    buf += _STRUCTS["<"][0].pack(count)


def _put_string(buf: bytearray, value: str) -> None:
    text = value.encode() + b"\x00"
    _put_count(buf, len(text))
    buf += text


def header_bytes(stamp: Any, frame_id: str) -> bytes:
    """std_msgs/Header (the ack)."""
    return bytes(_head(stamp, frame_id))


def fluid_pressure(stamp: Any, frame_id: str, pressure: float) -> bytes:
    """sensor_msgs/FluidPressure: the pressure (Pa) and a variance of 0 (unknown)."""
    buf = _head(stamp, frame_id)
    _put_doubles(buf, (pressure, 0.0))
    return bytes(buf)


def wrench_torque_z(stamp: Any, frame_id: str, torque: float) -> bytes:
    """geometry_msgs/WrenchStamped with only the torque about z (N·m): the force and the
    other torques 0."""
    buf = _head(stamp, frame_id)
    _put_doubles(buf, (0.0, 0.0, 0.0, 0.0, 0.0, torque))
    return bytes(buf)


def joint_positions(stamp: Any, values: dict[str, float]) -> bytes:
    """sensor_msgs/JointState with one joint per value (its name, the value in position),
    velocity and effort empty, frame_id empty (the estimate)."""
    buf = _head(stamp, "")
    _put_count(buf, len(values))
    for name in values:
        _put_string(buf, name)
    _put_sequence(buf, list(values.values()))
    _put_sequence(buf, [])
    _put_sequence(buf, [])
    return bytes(buf)


# a diagnostic_msgs/DiagnosticStatus: level (0 OK, 1 WARN, 2 ERROR, 3 STALE), name, message,
# hardware_id, and its key-value pairs
Status = tuple[int, str, str, str, Sequence[tuple[str, str]]]


def diagnostic_array(stamp: Any, statuses: Sequence[Status]) -> bytes:
    """diagnostic_msgs/DiagnosticArray (frame_id empty). Encoded here, not by rclpy, for its
    padding too: rclpy leaves the padding after a status's level and its strings as whatever
    the buffer held, so one status could be recorded as different bytes from run to run."""
    buf = _head(stamp, "")
    _put_count(buf, len(statuses))
    for level, name, message, hardware_id, values in statuses:
        buf.append(level)  # an octet: no alignment
        for text in (name, message, hardware_id):
            _put_string(buf, text)
        _put_count(buf, len(values))
        for key, value in values:
            _put_string(buf, key)
            _put_string(buf, value)
    return bytes(buf)
