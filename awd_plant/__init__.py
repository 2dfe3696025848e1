"""awd_plant: the virtual vehicle and driveline (pure physics) and, later, its ROS 2 node."""
