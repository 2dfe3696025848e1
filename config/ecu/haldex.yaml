# Calibration of the haldex strategy (awd_ecu/control/hang_on.py) for the thesis vehicle on the
# haldex layout. The coupling's pack is read from config/drivelines/haldex.yaml itself
# (`pack`), so the ECU's inverse clutch model and the plant share one kiss point.
primary_front: 1          # front-driven: the coupling feeds the rear axle
torque_ratio: 1.0         # the rear prop shaft gets the clutch torque
# feedforward: the engine torque (bus) × the gear's ratio to the propeller shafts, shared as
# the axle loads, × this map on the estimated speed (m/s, rows) and |lateral acceleration|
# (m/s², columns): above the axle-load split when pulling away straight (the coupling
# locks: each axle takes what its tyres can), the load split at speed, less as the car
# corners hard (no wind-up on a circle)
feedforward:
  x: [0.0, 10.0, 30.0]
  y: [0.0, 3.0, 6.0]
  z: [[1.5, 0.7, 0.3],
      [1.0, 0.5, 0.2],
      [0.6, 0.3, 0.1]]
# engine speed per propeller-shaft speed by gear (-1 reverse, 0 neutral): the ZF 6HP26 ratios
# of the thesis car × its final ratio 2.83 (awd_plant/physics/gearbox.py)
gear_ratio:
  x: [-1, 0, 1, 2, 3, 4, 5, 6]
  y: [-9.629, 0.0, 11.803, 6.621, 4.305, 3.234, 2.454, 1.956]
kp: 60                    # N·m per rad/s of front-over-rear speed difference
ki: 300                   # N·m per rad
deadband: 1.0             # rad/s
max_torque: 1200          # N·m
launch_speed: 3.0         # m/s
launch_torque: 300        # N·m pre-engaged at a launch
# the coupling opens in tight turns and parking: a factor on |steering| (rad, rows) and the
# estimated speed (m/s, columns); 1 wherever the car is straight or fast
turn_factor:
  x: [0.0, 0.1, 0.25, 0.6]
  y: [0.0, 4.0, 8.0]
  z: [[1.0, 1.0, 1.0],
      [1.0, 1.0, 1.0],
      [0.1, 0.4, 1.0],
      [0.02, 0.1, 1.0]]
# less coupling at high speed: full up to 90 km/h, 8 % at 160 km/h (m/s → factor)
speed_factor:
  x: [0.0, 25.0, 35.0, 44.4]
  y: [1.0, 1.0, 0.4, 0.08]
brake_attenuation: 0.8
rate_limit: 20000         # N·m/s
# the coupling's pack as the plant's layout defines it (one kiss point for ECU and plant)
pack: {layout: ../drivelines/haldex.yaml, element: coupling}
slip_ratio: 1.33      # the coupling sits in the prop shaft: 1.33 × the axle speed difference
thermal_capacity: 4000    # J/K, the pack's lumped heat capacity (chosen)
thermal_resistance: 0.05  # K/W to the oil and housing (chosen: 1.6 kW at 120 K above ambient)
ambient_temperature: 40   # °C
derate_temperature: 150   # °C: the capacity is derated from here ...
cutoff_temperature: 200   # °C: ... to zero here, and cut off until below
recover_temperature: 120  # °C
