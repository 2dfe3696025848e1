"""awd_ecu/ros/wire.py. Its decoders against rclpy's own deserialization of the bytes rclpy
serializes (what the ECU's raw subscriptions receive), and against rosbags' big-endian
serializer: the same fields, every double bit for bit (NaN and infinities included). Its
encoders: the bytes rosbags' serializer writes for the same message (canonical: zero
padding), read back by rclpy. Over random content."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Header

from awd_ecu.ros import wire

TS = get_typestore(Stores.ROS2_JAZZY)
doubles = st.floats(allow_nan=True, allow_infinity=True)
# ROS strings are C strings: no NUL
text = st.text(st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",)),
               max_size=12)
stamps = st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1))


def _bits(values) -> list[bytes]:
    return [struct.pack("<d", v) for v in values]


def _same_header(ours, ref) -> None:
    assert (ours.stamp.sec, ours.stamp.nanosec) == (ref.stamp.sec, ref.stamp.nanosec)
    assert ours.frame_id == ref.frame_id


@settings(max_examples=200, deadline=None)
@given(stamps, text, st.lists(text, max_size=6), st.data())
def test_joint_state_as_rclpy_decodes_it(stamp, frame, names, data):
    n = len(names)
    sizes = {"position": n, "velocity": data.draw(st.sampled_from([0, n])),
             "effort": data.draw(st.sampled_from([0, n]))}
    msg = JointState(name=names, **{field: data.draw(st.lists(doubles, min_size=k, max_size=k))
                                    for field, k in sizes.items()})
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame
    raw = serialize_message(msg)
    ours, ref = wire.joint_state(raw), deserialize_message(raw, JointState)
    _same_header(ours.header, ref.header)
    assert ours.name == list(ref.name)
    for field in ("position", "velocity", "effort"):
        assert _bits(getattr(ours, field)) == _bits(getattr(ref, field)), field


@settings(max_examples=200, deadline=None)
@given(stamps, text, st.lists(doubles, min_size=37, max_size=37))
def test_imu_as_rclpy_decodes_it(stamp, frame, v):
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame
    (msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w) = v[0:4]
    msg.orientation_covariance = v[4:13]
    (msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z) = v[13:16]
    msg.angular_velocity_covariance = v[16:25]
    (msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z) = v[25:28]
    msg.linear_acceleration_covariance = v[28:37]
    raw = serialize_message(msg)
    ours, ref = wire.imu(raw), deserialize_message(raw, Imu)
    _same_header(ours.header, ref.header)
    for name in ("orientation", "angular_velocity", "linear_acceleration"):
        fields = "xyzw" if name == "orientation" else "xyz"
        assert (_bits(getattr(getattr(ours, name), f) for f in fields)
                == _bits(getattr(getattr(ref, name), f) for f in fields)), name
        cov = f"{name}_covariance"
        assert _bits(getattr(ours, cov)) == _bits(getattr(ref, cov)), cov


@settings(max_examples=50, deadline=None)
@given(stamps, st.lists(text, max_size=4), st.lists(doubles, min_size=4, max_size=4))
def test_big_endian_cdr_is_read_too(stamp, names, v):
    types = TS.types
    header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
        sec=stamp[0], nanosec=stamp[1]), frame_id="imu")
    n = len(names)
    ref = types["sensor_msgs/msg/JointState"](header=header, name=names,
                                          position=np.array(v[:n], dtype=np.float64),
                                          velocity=np.array([], dtype=np.float64),
                                          effort=np.array(v[:n], dtype=np.float64))
    ours = wire.joint_state(bytes(TS.serialize_cdr(ref, "sensor_msgs/msg/JointState",
                                                   little_endian=False)))
    _same_header(ours.header, ref.header)
    assert ours.name == names
    assert _bits(ours.position) == _bits(v[:n]) and ours.velocity == ()


@pytest.mark.parametrize("cut", [0, 3, 10, 20, -9])
def test_bytes_that_are_no_message_raise_a_wire_error(cut):
    msg = JointState(name=["wheel_fl", "wheel_fr"], position=[1.0, 2.0], velocity=[3.0, 4.0])
    raw = serialize_message(msg)
    with pytest.raises(wire.WireError):
        wire.joint_state(raw[:cut])
    with pytest.raises(wire.WireError):
        wire.imu(serialize_message(Imu())[:cut or 1])
    assert math.isfinite(wire.joint_state(raw).position[0])


def _header(stamp, frame_id):
    """rosbags' Header (its serializer writes the canonical bytes: zero padding)."""
    types = TS.types
    return types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
        sec=stamp[0], nanosec=stamp[1]), frame_id=frame_id)


def _canonical(msg, name) -> bytes:
    return bytes(TS.serialize_cdr(msg, name))


@settings(max_examples=200, deadline=None)
@given(stamps, text, doubles)
def test_commands_and_ack_are_the_bytes_rosbags_writes_and_rclpy_reads(stamp, tag, value):
    types = TS.types
    t = Time(sec=stamp[0], nanosec=stamp[1])
    ours = wire.fluid_pressure(t, tag, value)
    assert ours == _canonical(types["sensor_msgs/msg/FluidPressure"](
        header=_header(stamp, tag), fluid_pressure=value, variance=0.0),
        "sensor_msgs/msg/FluidPressure")
    pressure = deserialize_message(ours, FluidPressure)
    assert (pressure.header.stamp, pressure.header.frame_id) == (t, tag)
    assert _bits([pressure.fluid_pressure]) == _bits([value])
    vector = types["geometry_msgs/msg/Vector3"]
    ours = wire.wrench_torque_z(t, tag, value)
    assert ours == _canonical(types["geometry_msgs/msg/WrenchStamped"](
        header=_header(stamp, tag), wrench=types["geometry_msgs/msg/Wrench"](
            force=vector(x=0.0, y=0.0, z=0.0), torque=vector(x=0.0, y=0.0, z=value))),
        "geometry_msgs/msg/WrenchStamped")
    assert _bits([deserialize_message(ours, WrenchStamped).wrench.torque.z]) == _bits([value])
    ours = wire.header_bytes(t, tag)
    assert ours == _canonical(_header(stamp, tag), "std_msgs/msg/Header")
    assert deserialize_message(ours, Header) == Header(stamp=t, frame_id=tag)


@settings(max_examples=200, deadline=None)
@given(stamps, st.dictionaries(text, doubles, max_size=10))
def test_the_estimate_is_the_bytes_rosbags_writes_and_rclpy_reads(stamp, values):
    t = Time(sec=stamp[0], nanosec=stamp[1])
    ours = wire.joint_positions(t, values)
    assert ours == _canonical(TS.types["sensor_msgs/msg/JointState"](
        header=_header(stamp, ""), name=list(values),
        position=np.array(list(values.values()), dtype=np.float64),
        velocity=np.array([], dtype=np.float64), effort=np.array([], dtype=np.float64)),
        "sensor_msgs/msg/JointState")
    msg = deserialize_message(ours, JointState)
    assert msg.header.stamp == t and list(msg.name) == list(values)
    assert _bits(msg.position) == _bits(values.values())
    assert len(msg.velocity) == 0 and len(msg.effort) == 0


pairs = st.lists(st.tuples(text, text), max_size=4)


@settings(max_examples=200, deadline=None)
@given(stamps, st.lists(st.tuples(st.integers(0, 3), text, text, text, pairs), max_size=3))
def test_the_diagnostics_are_the_bytes_rosbags_writes_and_rclpy_reads(stamp, statuses):
    """Every padding byte zero (rosbags' canonical bytes), where rclpy's own serialization
    leaves what its buffer held."""
    types = TS.types
    t = Time(sec=stamp[0], nanosec=stamp[1])
    ours = wire.diagnostic_array(t, statuses)
    assert ours == _canonical(types["diagnostic_msgs/msg/DiagnosticArray"](
        header=_header(stamp, ""), status=[types["diagnostic_msgs/msg/DiagnosticStatus"](
            level=level, name=name, message=message, hardware_id=hardware_id,
            values=[types["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in values])
            for level, name, message, hardware_id, values in statuses]),
        "diagnostic_msgs/msg/DiagnosticArray")
    msg = deserialize_message(ours, DiagnosticArray)
    assert msg.header.stamp == t and msg.header.frame_id == ""
    assert [(s.level[0], s.name, s.message, s.hardware_id, [(kv.key, kv.value) for kv in s.values])
            for s in msg.status] == [(*status[:4], list(status[4])) for status in statuses]
