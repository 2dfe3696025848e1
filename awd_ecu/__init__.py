"""awd_ecu: the virtual AWD ECU (pure strategies) and, later, its ROS 2 node."""
