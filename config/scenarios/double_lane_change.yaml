name: double_lane_change
description: "ISO 3888-1 style double lane change at 80 km/h (3.5 m offset, path follower)"
duration: 8
road: {default: dry_common}
initial: {speed: 80 km/h}
driver:
  speed: 80 km/h
  path: {type: lane_change, start: 20}
