# ROS 2 parameters of the plant node (`ros2 run awd_plant plant --ros-args --params-file
# config/plant.yaml`, or `plant --ros-args --params-file ...` after a pip install).
# Keyed /**/plant: the node named plant in any namespace (the root's /plant, /car1/plant under
# -r __ns:=/car1); a plain `plant:` key would match /plant only.
/**/plant:
  ros__parameters:
    scenario: mu_transition   # config/scenarios/<name>.yaml
    layout: haldex            # config/drivelines/<name>.yaml; '' = the scenario's or vehicle's
    vehicle: ""               # '' = the scenario's
    ecu: fixed                # the command source recorded in the bag's metadata
    duration: 5.0             # s; 0 = the scenario's
    control_period: 0.01      # s, [0.001, 1.0]
    physics_dt: 0.001         # s, [0.0001, 0.01]
    lockstep_timeout: 5.0     # wall s to wait for each ECU answer, [0.01, 600]
    sensors: ""               # production | ideal; '' = the scenario's or vehicle's
