# The ROS 2 topic contract (DESIGN.md §5): one file that the plant, the ECU and the recorder
# all read, never two copies. Types are ROS 2 interface names (common_interfaces only);
# rates in Hz at the default 10 ms control period; stamps are sim time.
wheels: [wheel_fl, wheel_fr, wheel_rl, wheel_rr]
driver_inputs: [throttle, brake, steering]
topics:
  clock:        {name: /clock, type: rosgraph_msgs/msg/Clock, rate: 100}
  wheel_states: {name: /vehicle/wheel_states, type: sensor_msgs/msg/JointState, rate: 100}
  wheel_slip:   {name: /vehicle/wheel_slip, type: sensor_msgs/msg/JointState, rate: 100}
  odometry:     {name: /vehicle/odometry, type: nav_msgs/msg/Odometry, rate: 100}
  imu:          {name: /vehicle/imu, type: sensor_msgs/msg/Imu, rate: 100}
  driveline:    {name: /vehicle/driveline, type: sensor_msgs/msg/JointState, rate: 100}
  driver:       {name: /driver/inputs, type: sensor_msgs/msg/JointState, rate: 100}
  brakes:       {name: /vehicle/brakes, type: sensor_msgs/msg/JointState, rate: 100}
  powertrain:   {name: /vehicle/powertrain, type: sensor_msgs/msg/JointState, rate: 100}
  # the production sensors' bus signals (awd_plant/physics/sensors.py): all an ECU reads of the
  # vehicle; bus joints: steering (position rad), engine (velocity rad/s, effort N*m),
  # engine_request (effort N*m: the driver's demand before the traction control's cut),
  # gear (position), abs (position 1 while the ABS acts)
  wheel_speed_sensors: {name: /sensors/wheel_speeds, type: sensor_msgs/msg/JointState, rate: 100}
  imu_sensor:   {name: /sensors/imu, type: sensor_msgs/msg/Imu, rate: 100}
  bus:          {name: /sensors/bus, type: sensor_msgs/msg/JointState, rate: 100}
  diagnostics:  {name: /diagnostics, type: diagnostic_msgs/msg/DiagnosticArray, rate: 1}
# one topic per clutch pack of the layout ({clutch}: its name in the layout file)
per_clutch:
  temperature: {name: "/vehicle/clutch/{clutch}/temperature", type: sensor_msgs/msg/Temperature, rate: 10}
# the topics an ECU subscribes to (awd_ecu/control/frame.py TOPICS): the sensors' bus and the
# pedals, never the plant's true state
ecu_inputs: [wheel_speed_sensors, imu_sensor, bus, driver]
# what the ECU publishes besides its commands: its state estimate (awd_ecu estimation.py),
# joints speed and lateral_speed (m/s), side_slip (rad), mu, slip_<wheel> (-), in position
ecu_outputs:
  estimate: {name: /ecu/estimate, type: sensor_msgs/msg/JointState, rate: 100}
commands:
  pressure: {name: "/ecu/{actuator}/pressure", type: sensor_msgs/msg/FluidPressure, rate: 100}
  torque:   {name: "/ecu/{actuator}/torque", type: geometry_msgs/msg/WrenchStamped, rate: 100}
frames: {odom: odom, base_link: base_link, imu: imu_link}
# Authentic commands (awd_plant/ros/authentication.py, awd_ecu/ros/node.py): header.frame_id of
# every command and the ack's third field are the first `hex_digits` of HMAC-<digest>(key,
# message), the key being the run's (`key_env`); payload = the value's float.hex() for a
# command, "<strategy>:<n>" for the ack; topic = the resolved name (in the namespace /car1:
# /car1/ecu/ack; at the root the name above).
#
# Names: as they are at the root namespace, and as bags record them; every node creates them
# relative (without the leading /), so a namespace (-r __ns:=/car1) moves the whole car,
# /clock and /diagnostics included: /car1/clock, /car1/vehicle/wheel_states ...
# Ready: while no frame comes (none for `period` wall s) the ECU publishes on /ecu/ack, stamp 0,
# "<word>:<inputs>:<outputs>" (tagged as the ack: payload the same text): the fewest publishers
# any of its sensor subscriptions has matched, the fewest subscribers any of its command and
# ack publishers has. A plant sends its first frame once both are >= 1 and its own ends of the
# same pairs are matched: DDS matches a pair at each end at its own moment, and a message sent
# before its reader matched its writer is lost (volatile).
ready: {word: ready, period: 0.05}
authentication:
  message: "{topic}|{sec}|{nanosec}|{payload}"
  digest: sha256
  hex_digits: 16
  key_env: AWD_SESSION_KEY
