# A calibration study (`awd calibrate config/studies/haldex_launch_calibration.yaml`): the haldex
# coupling's controller (config/ecu/haldex.yaml, awd_ecu/control/hang_on.py) tuned for the
# full-throttle start of mu_transition, checked on starts it was not tuned on.
name: haldex_launch_calibration
description: "haldex: minimise time to 100 km/h plus a clutch slip-energy penalty on mu_transition (ice and snow starts), no fault codes, no more wind-up in tight_turn; held out: the wet start and the dry launch"
layout: haldex
ecu: haldex               # its calibration: config/ecu/haldex.yaml, the shipped one (trial 0)
# 100 km/h comes at 13.3 s with the shipped calibration on the ice start (9.2 s on snow): 16 s
# of the scenario's 20 leaves room for a slower calibration and saves a fifth of the time
duration: 16
trials: 40                # chosen: TPE's 10 random start-up trials, then 30 guided ones
seed: 1
# the coupling's controller: what pulls the car away (launch_torque below launch_speed), how
# hard it follows the front-over-rear slip (kp, ki beyond the deadband), its ceiling and its
# slew rate; each range contains the shipped value, and the ECU's reader checks both ends
parameters:
  calibration.kp: {low: 10, high: 300, log: true}          # N·m per rad/s (shipped 60)
  calibration.ki: {low: 30, high: 3000, log: true}         # N·m per rad (shipped 300)
  calibration.deadband: [0.1, 5.0]                          # rad/s (shipped 1.0)
  calibration.max_torque: [300, 2500]                       # N·m (shipped 1200)
  calibration.launch_speed: [0.5, 10.0]                     # m/s (shipped 3.0)
  calibration.launch_torque: [0, 1500]                      # N·m (shipped 300)
  calibration.rate_limit: {low: 2000, high: 100000, log: true}  # N·m/s (shipped 20000)
# what the trials are scored on: the thesis's ice start as shipped, and the same track from a
# snow start (a second surface, so the calibration does not fit one μ alone)
scenarios:
  - {scenario: mu_transition, name: mu_transition_ice}
  - {scenario: mu_transition, set: {road.default: snow}, name: mu_transition_snow}
  # a guard, not scored (weight 0): the walking-pace full-lock turn, where a coupling that
  # locks sooner winds the driveline up. Unguarded, the best launch calibration raised its
  # slip energy 1.25 → 1.86 kJ and its peak coupling torque 67 → 117 N·m; the bounds allow the
  # shipped calibration's figures (1.25 kJ, 67 N·m) plus 20 % (chosen)
  - scenario: tight_turn
    name: tight_turn_guard
    duration: 15                            # s: the whole scenario
    weight: 0
    constraints:
      clutch_slip_energy_kJ: {max: 1.5}       # kJ
      peak_coupling_torque_Nm: {max: 80}      # N·m
# never optimised on: the same track from a wet start, and the dry 0-100 km/h launch (its own
# scenario, 10 s): the check that the result generalises beyond the two training surfaces
held_out:
  - {scenario: mu_transition, set: {road.default: wet}, name: mu_transition_wet}
  - {scenario: launch, duration: 10, name: launch_dry}
# J = Σ_case w_case · (time_0_100_kmh_s + 0.05 · clutch_slip_energy_kJ), minimised (the guard
# weighs 0)
objective:
  # s; a run that never reaches 100 km/h counts 30 s (chosen: more than any run's duration,
  # so it is always worse than one that gets there)
  time_0_100_kmh_s: {weight: 1.0, missing: 30}
  # kJ dissipated in the coupling (∫|T·Δω|dt): 1 kJ weighs as 50 ms (chosen: the shipped
  # calibration slips 5-7 kJ on these starts, so the penalty matters against the tenths of a
  # second that the time can gain, without buying a slower car with a cooler clutch)
  clutch_slip_energy_kJ: 0.05
constraints:
  ecu_fault_codes: none                     # no ECU fault code in any case
  # the plant's pack temperature (°C): the ECU's recover temperature, well below its derate
  # (150 °C): a launch calibration must not cook the coupling
  peak_pack_temperature_C: {max: 120}
