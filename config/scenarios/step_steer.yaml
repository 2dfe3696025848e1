name: step_steer
description: "ISO 7401 style: 80 km/h, a 0.04 rad road-wheel step at t = 1 s"
duration: 5
road: {default: dry_common}
initial: {speed: 80 km/h}
driver:
  speed: 80 km/h
  steer: [[0, 0], [1.0, 0], [1.15, 0.04]]
