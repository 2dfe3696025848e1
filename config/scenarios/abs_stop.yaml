name: abs_stop
description: "ABS straight stop from 100 km/h on dry asphalt (dry_common), full pedal at 0.5 s"
duration: 6
road: {default: dry_common}
initial: {speed: 100 km/h}
driver:
  throttle: [[0, 0]]
  brake: [[0, 0], [0.5, 0], [0.6, 1]]
  abs: true
