# Calibration of the brake_yaw strategy (awd_ecu/control/brake_yaw.py) for the thesis vehicle on
# any layout: a stability controller braking one wheel at a time.
reference_understeer: 0.0038   # K_ref, rad·s²/m: a little more understeer than the car's own on
                               # dry_common (0.0033, handling.py): never more turn than it gives
friction_headroom: 0.3         # Δμ over the friction in use, for the reference's cap
deadband: 0.02                 # rad/s of yaw-rate error before it acts (chosen)
kp: 25000                      # N·m of yaw moment per rad/s beyond the deadband (chosen)
kd: 500                        # N·m per rad/s² (chosen: damps the step-steer overshoot)
max_moment: 2500               # N·m (chosen: the inner rear near its full brake torque)
beta_max: 0.1                  # rad of side slip before the guard acts
beta_gain: 20000               # N·m per rad beyond it
brake_torque_front: 1500       # N·m per wheel at the brake actuator's maximum (vehicle file)
brake_torque_rear: 800
rate_limit: 1.0e+8             # Pa/s
min_speed: 5.0                 # m/s
