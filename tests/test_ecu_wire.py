"""awd_ecu/ros/wire.py against rclpy's own deserialization of the bytes rclpy serializes (what
the ECU's raw subscriptions receive), and against rosbags' big-endian serializer: the same
fields, every double bit for bit (NaN and infinities included), over random content."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import Imu, JointState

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
