name: tight_turn
description: "Parking-speed turn at full lock (0.6 rad), 2 m/s"
duration: 15
road: {default: dry_common}
initial: {speed: 0.5}
driver:
  speed: 2.0
  steer: 0.6
