name: split_mu_spin
description: "Full-throttle launch, left wheels on ice, right wheels on dry asphalt, traction control off: the ice wheels spin up to the engine's speed limit"
duration: 10
road:
  default: dry
  segments:
    - {surface: ice, side: left}
driver:
  throttle: 1.0
  path: {type: straight}
