# The thesis vehicle (seed 001 §3.1 Fig. 3-4 body and tyre parameters, Figs. 3-2/3-3 engine,
# a six-speed automatic; thesis_one_gear.yaml keeps Table 4.1.1's one ratio).
# Combined with any driveline layout by name (`awd run --layout`).
name: thesis
description: "1000 kg AWD test vehicle of the thesis, 150 kW generic SI engine, torque converter"
layout: open_ideal
mass: 1000             # kg
cg_to_front: 1.4       # m
cg_to_rear: 1.6
cg_height: 0.5
track: 1.5             # chosen: not given by the thesis
yaw_inertia: 2240      # chosen: m·l_f·l_r (dynamic index 1)
frontal_area: 3        # m²
drag_coefficient: 0.4
air_density: 1.18      # kg/m³
rolling_resistance: 0.015
tyre:
  radius: 0.3            # m (rolling radius)
  nominal_load: 2450     # N, the static wheel load
  # Michelin MXV8 (Pacejka '89 set, Genta 1997; awd_plant/physics/tyre.py): μ falls with load
  # as (a1·Fz + a2), a1 = -22.1 /kN, a2 = 1011, so k_load = 0.057 at 2.45 kN; its cornering
  # stiffness a3·sin(2·atan(Fz/a4)) peaks at a4 = 1.82 kN. The surfaces' μ curves stay the thesis's.
  load_sensitivity: 0.057
  stiffness_peak_load: 1820   # N
  relaxation_long: 0.15  # m, chosen
  relaxation_lat: 0.4    # m, chosen
  v_min: 0.5             # m/s, slip reference speed at standstill (chosen)
  law: magic_formula
suspension:              # awd_plant/physics/suspension.py: roll and pitch on springs and dampers
  roll_centre_front: 0.05       # m, chosen: a strut front axle
  roll_centre_rear: 0.10        # m, chosen
  # chosen: 3 °/g of roll (a firm passenger car), 60 % of the roll stiffness at the front
  roll_stiffness_front: 50500   # N·m/rad
  roll_stiffness_rear: 33600
  roll_damping_front: 2350      # N·m·s/rad, chosen: ζ ≈ 0.4 in roll
  roll_damping_rear: 1570
  roll_inertia: 300             # kg·m², chosen: m·(0.55 m)²
  # chosen: axle ride rates for 1.3 Hz front / 1.5 Hz rear, Σ k·l² = 176 kN·m/rad (1.6 °/g of pitch)
  pitch_stiffness: 176000       # N·m/rad
  pitch_damping: 13000          # N·m·s/rad, chosen: ζ ≈ 0.4 in pitch
  pitch_inertia: 1500           # kg·m², chosen
steering:                # compliance: the front wheels turn back under their aligning torque
  trail: 0.04            # m, chosen: pneumatic ~25 mm + mechanical ~15 mm
  stiffness: 4500        # N·m/rad per road wheel, chosen: with the tyres, 1.9 °/g of understeer
compliance:              # awd_plant/physics/compliance.py: torsional springs in the driven shafts
  half_shaft_stiffness: 8000    # N·m/rad per side, chosen (published 5-15 kN·m/rad)
  half_shaft_damping: 5         # N·m·s/rad, chosen: light material damping
  prop_shaft_stiffness: 25000   # N·m/rad into each final drive, chosen (published 15-40 kN·m/rad)
  prop_shaft_damping: 2
sensors:                 # awd_plant/physics/sensors.py: what the ECU receives on the bus
  mode: production       # production | ideal (exact, undelayed: for comparison)
  teeth: 48              # per tooth wheel, edge-timed
  pitch_error: 0.003     # σ of the tooth pitch, fraction of a pitch (chosen)
  edge_jitter: 2.0e-6    # s, σ of the edge capture (chosen)
  edge_timeout: 0.2      # s without an edge: the wheel reads 0
  latency: 0.01          # s, sampling to the ECU: one 10 ms bus period
  accel_noise: 0.05      # m/s², σ per sample (chosen: an ESC cluster)
  accel_bias: [0.05, -0.04]   # m/s², x and y after calibration (chosen)
  gyro_noise: 0.002      # rad/s, σ per sample
  gyro_bias: 0.003       # rad/s
  steering_resolution: 1.0e-4  # rad of road-wheel angle (0.1° at the wheel, ratio 16)
  seed: 1
engine:
  max_power: 150 kW
  speed_at_max_power: 4500 rpm
  max_speed: 6500 rpm
  inertia: 0.2           # kg·m²
  initial_speed: 500 rpm
torque_converter: true   # Fig. 4-5; false couples the engine directly
gearbox:                 # awd_plant/physics/gearbox.py: ZF 6HP26 gearset, clutch-to-clutch shifts
  type: automatic
  final_ratio: 2.83      # chosen: gearbox output : propeller shafts (6th = top-speed gear)
  efficiency: 0.97       # chosen: gearset, bearings and pump
  upshift: {closed_throttle: 1800 rpm, full_throttle: 6200 rpm}
  downshift: {closed_throttle: 1100 rpm, full_throttle: 3000 rpm}
  kickdown_speed: 4300 rpm
  lockup_speed: 8 m/s    # the lock-up clutch closes above it in 2nd and up
brakes: {front: 1500, rear: 800}   # N·m per wheel at full pedal (chosen)
clutch_thermal:          # every clutch pack of the layout (awd_plant/physics/clutch_thermal.py)
  heat_capacity: 4000    # J/K, chosen: plates, oil film and drum of a hang-on pack
  conductance: 20        # W/K to the housing and oil, chosen: a 200 s time constant
  ambient: 40            # °C, the oil at the start
  reference: 40          # °C at which the layout files' friction coefficients hold
  mu_coefficient: -0.0015  # 1/K, chosen: wet paper-based packs lose ~10-20 % of μ by 150 °C
  factor_min: 0.6
  factor_max: 1.1
