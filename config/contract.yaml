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
  diagnostics:  {name: /diagnostics, type: diagnostic_msgs/msg/DiagnosticArray, rate: 1}
# one topic per clutch pack of the layout ({clutch}: its name in the layout file)
per_clutch:
  temperature: {name: "/vehicle/clutch/{clutch}/temperature", type: sensor_msgs/msg/Temperature, rate: 10}
commands:
  pressure: {name: "/ecu/{actuator}/pressure", type: sensor_msgs/msg/FluidPressure, rate: 100}
  torque:   {name: "/ecu/{actuator}/torque", type: geometry_msgs/msg/WrenchStamped, rate: 100}
frames: {odom: odom, base_link: base_link}
