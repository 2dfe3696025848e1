name: coast_down
description: "Coast-down from 30 m/s in neutral: rolling resistance and aerodynamic drag only"
duration: 30
road: {default: dry}
initial: {speed: 30}
driver:
  neutral: true
