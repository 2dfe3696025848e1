name: circle_40m
description: "Constant speed on a 40 m dry circle, 14 m/s (0.5 g): a coupling locked at 50:50 winds the driveline up"
duration: 20
road: {default: dry_common}
initial: {speed: 14}
driver:
  speed: 14
  path: {type: circle, radius: 40}
