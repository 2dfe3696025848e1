name: steady_state_circle
description: "ISO 4138 style: 40 m radius, speed rising slowly from 5 to 20 m/s"
duration: 60
road: {default: dry_common}
initial: {speed: 5}
driver:
  speed: [[0, 5], [60, 20]]
  path: {type: circle, radius: 40}
