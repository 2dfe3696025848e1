name: split_mu_launch
description: "Full-throttle launch with the left wheels on ice and the right wheels on dry asphalt"
duration: 10
road:
  default: dry
  segments:
    - {surface: ice, side: left}
driver:
  throttle: 1.0
  path: {type: straight}
