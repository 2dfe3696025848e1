name: mu_jump
description: "Accelerating at half throttle on dry asphalt onto ice at x = 60 m"
duration: 12
road:
  default: dry
  segments:
    - {surface: ice, x_start: 60}
driver:
  throttle: 0.5
  path: {type: straight}
