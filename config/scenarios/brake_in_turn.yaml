name: brake_in_turn
description: "Braking in a turn (ISO 7975 style): 80 km/h on a 100 m radius, full pedal with ABS at 2 s"
duration: 7
road: {default: dry_common}
initial: {speed: 80 km/h}
driver:
  speed: [[0, 80 km/h], [2.0, 80 km/h], [2.01, 0]]
  brake: [[0, 0], [2.0, 0], [2.1, 1]]
  path: {type: circle, radius: 100}
  abs: true
