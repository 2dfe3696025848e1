"""awd_plant/ros/cdr.py against rosbags' serializer: the same bytes for every message it encodes,
over random content (lengths, names of any UTF-8, stamps, values)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_typestore

from awd_plant.ros import cdr

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
stamps = st.floats(0.0, 1e6, allow_nan=False)
values = st.floats(-1e9, 1e9, allow_nan=False)
names = st.text(max_size=12)


def _header(t, frame=""):
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec,
                                                                          nanosec=nanosec),
                                    frame_id=frame)


def _ref(msg, name):
    return bytes(TS.serialize_cdr(msg, name))


@settings(max_examples=200, deadline=None)
@given(stamps, st.lists(names, max_size=6), st.data())
def test_joint_state(t, joint_names, data):
    n = len(joint_names)
    pos, vel, eff = (data.draw(st.lists(values, min_size=k, max_size=k))
                     for k in (n, n, data.draw(st.sampled_from([0, n]))))
    ref = T["sensor_msgs/msg/JointState"](
        header=_header(t), name=joint_names, position=np.array(pos, dtype=float),
        velocity=np.array(vel, dtype=float), effort=np.array(eff, dtype=float))
    assert cdr.joint_state(t, joint_names, pos, vel, eff) == _ref(ref, "sensor_msgs/msg/JointState")


def _product(a: tuple, b: tuple) -> tuple:
    """Hamilton product of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


angles = st.floats(-0.6, 0.6)


@settings(max_examples=100, deadline=None)
@given(stamps, names, names, values, values, st.floats(-10, 10), angles, angles, values,
       values, values, values, values)
def test_odometry_and_imu(t, frame, child, x, y, yaw, roll, pitch, vx, vy, r, p, q_rate):
    # yaw about z, then pitch about y, then roll about x: q = q_z·q_y·q_x
    about = ((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
             (0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2)),
             (math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2)))
    quat = cdr.quaternion(roll, pitch, yaw)
    assert quat == pytest.approx(_product(_product(about[0], about[1]), about[2]), abs=1e-12)
    v3 = T["geometry_msgs/msg/Vector3"]
    q = T["geometry_msgs/msg/Quaternion"](x=quat[0], y=quat[1], z=quat[2], w=quat[3])
    zeros = np.zeros
    odom = T["nav_msgs/msg/Odometry"](
        header=_header(t, frame), child_frame_id=child,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](
                x=x, y=y, z=0.0), orientation=q), covariance=zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=v3(x=vx, y=vy, z=0.0),
                                               angular=v3(x=p, y=q_rate, z=r)),
            covariance=zeros(36)))
    attitude, rates = (roll, pitch, yaw), (p, q_rate, r)
    assert cdr.odometry(t, frame, child, x, y, attitude, vx, vy, rates) == _ref(
        odom, "nav_msgs/msg/Odometry")
    imu = T["sensor_msgs/msg/Imu"](
        header=_header(t, frame), orientation=q, orientation_covariance=zeros(9),
        angular_velocity=v3(x=p, y=q_rate, z=r), angular_velocity_covariance=zeros(9),
        linear_acceleration=v3(x=vx, y=vy, z=9.81), linear_acceleration_covariance=zeros(9))
    assert cdr.imu(t, frame, attitude, rates, vx, vy, 9.81) == _ref(imu, "sensor_msgs/msg/Imu")
    # a sensor without orientation (REP-145): the identity, orientation_covariance[0] = -1
    imu.orientation = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    imu.orientation_covariance = np.array([-1.0, *[0.0] * 8])
    assert cdr.imu(t, frame, None, rates, vx, vy, 9.81) == _ref(imu, "sensor_msgs/msg/Imu")


@settings(max_examples=100, deadline=None)
@given(stamps, values)
def test_clock_and_commands(t, value):
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    clock = T["rosgraph_msgs/msg/Clock"](clock=T["builtin_interfaces/msg/Time"](
        sec=sec, nanosec=nanosec))
    assert cdr.clock(t) == _ref(clock, "rosgraph_msgs/msg/Clock")
    pressure = T["sensor_msgs/msg/FluidPressure"](header=_header(t), fluid_pressure=value,
                                                  variance=0.0)
    assert cdr.fluid_pressure(t, value) == _ref(pressure, "sensor_msgs/msg/FluidPressure")
    v3 = T["geometry_msgs/msg/Vector3"]
    wrench = T["geometry_msgs/msg/WrenchStamped"](
        header=_header(t), wrench=T["geometry_msgs/msg/Wrench"](
            force=v3(x=0.0, y=0.0, z=0.0), torque=v3(x=0.0, y=0.0, z=value)))
    assert cdr.wrench_torque_z(t, value) == _ref(wrench, "geometry_msgs/msg/WrenchStamped")


def test_rclpy_decodes_a_frame_to_its_values():
    """What the plant node publishes (rclpy sends the bytes as they are) decodes, with rclpy's
    own deserializer, to the frame's values in the contract's fields."""
    from nav_msgs.msg import Odometry  # noqa: PLC0415
    from rclpy.serialization import deserialize_message  # noqa: PLC0415
    from rosgraph_msgs.msg import Clock  # noqa: PLC0415
    from sensor_msgs.msg import Imu, JointState  # noqa: PLC0415

    from awd_plant.ros.contract import load_contract  # noqa: PLC0415
    from awd_plant.runner.frame import Frame  # noqa: PLC0415

    c = load_contract()
    f = Frame(stamp=12.34, wheel_angle=[0.1, 0.2, 0.3, 0.4], wheel_speed=[10.0, 11.0, 9.0, 8.5],
              hub_torque=[100.0, -5.0, 0.0, 3.0], slip_ratio=[0.01, 0.2, -0.1, 0.0],
              slip_angle=[0.0, 0.01, -0.02, 0.03], x=5.0, y=-1.0, yaw=0.3, vx=12.0, vy=-0.2,
              yaw_rate=0.05, ax=1.5, ay=-0.4, driveline_names=["engine", "coupling"],
              driveline_speed=[300.0, 2.5], driveline_torque=[250.0, 120.0], throttle=0.7,
              brake=0.0, steering=0.02)
    data = cdr.frame_messages(f, c)
    assert set(data) == set(c["topics"]) - {"diagnostics"}
    clock = deserialize_message(data["clock"], Clock).clock
    assert (clock.sec, clock.nanosec) == (12, 340_000_000)
    wheels = deserialize_message(data["wheel_states"], JointState)
    assert list(wheels.name) == c["wheels"] and wheels.header.stamp == clock
    assert (list(wheels.position), list(wheels.velocity), list(wheels.effort)) == (
        f.wheel_angle, f.wheel_speed, f.hub_torque)
    slip = deserialize_message(data["wheel_slip"], JointState)
    assert (list(slip.position), list(slip.velocity)) == (f.slip_ratio, f.slip_angle)
    driveline = deserialize_message(data["driveline"], JointState)
    assert list(driveline.name) == f.driveline_names
    assert (list(driveline.velocity), list(driveline.effort)) == (f.driveline_speed,
                                                                   f.driveline_torque)
    driver = deserialize_message(data["driver"], JointState)
    assert list(driver.name) == c["driver_inputs"]
    assert list(driver.position) == [f.throttle, f.brake, f.steering]
    odom = deserialize_message(data["odometry"], Odometry)
    assert odom.header.frame_id == c["frames"]["odom"]
    assert odom.child_frame_id == c["frames"]["base_link"]
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    assert (p.x, p.y, p.z) == (f.x, f.y, 0.0)
    assert 2.0 * math.atan2(q.z, q.w) == pytest.approx(f.yaw, abs=1e-15)
    tw = odom.twist.twist
    assert (tw.linear.x, tw.linear.y, tw.angular.z) == (f.vx, f.vy, f.yaw_rate)
    imu = deserialize_message(data["imu"], Imu)
    assert imu.header.frame_id == c["frames"]["base_link"]
    assert (imu.linear_acceleration.x, imu.linear_acceleration.y,
            imu.linear_acceleration.z) == (f.ax, f.ay, 9.81)
    assert imu.angular_velocity.z == f.yaw_rate and imu.orientation == q
