# ROS 2 parameters of the ECU node (`ros2 run awd_ecu ecu --ros-args --params-file
# config/ecu.yaml`). The actuator arrays are parallel: one entry per commanded actuator.
# Keyed /**/ecu: the node named ecu in any namespace (the root's /ecu, /car1/ecu under
# -r __ns:=/car1); a plain `ecu:` key would match /ecu only.
/**/ecu:
  ros__parameters:
    strategy: fixed              # passive | fixed | haldex | active_torque_bias | torque_vectoring
    actuator_names: [haldex]
    actuator_kinds: [pressure]   # pressure (Pa) | torque (N·m)
    actuator_min: [0.0]
    actuator_max: [3.0e6]
    fixed_values: [2.0e5]        # the fixed strategy's commands
    reset_thermal_on_time_jump: false  # a restarted plant (sim time back > 1 s) also resets
                                       # the clutch temperatures
