name: parking
description: "Parking manoeuvre at 1 m/s: full lock left, straighten, full lock right (a driveline bound by a locked centre scrubs its tyres)"
duration: 14
road: {default: dry_common}
initial: {speed: 1.0}
driver:
  speed: 1.0
  steer: [[0, 0.6], [5, 0.6], [6, 0.0], [7, 0.0], [8, -0.6], [14, -0.6]]
