# Golden KPIs of the shipped ECU strategies (passive, fixed, haldex, active_torque_bias,
# torque_vectoring, brake_yaw) on their scenarios (the README's "Strategy comparison"), at the
# scenarios' full durations: `awd check config/golden/strategies.yaml` (run by `make test`)
# fails naming the KPI, its value, the golden value and the tolerance when a run moves.
#
# The values are written by `awd check config/golden/strategies.yaml --update` (after a change
# meant to move them: review the printed changes) — never by hand. --update keeps this header
# and every tolerance; other comments are not kept.
#
# Tolerances (chosen): the direct transport is deterministic on one machine, but another numpy
# or numba version or CPU (fused multiply-add, vector width) can change the last bits of the
# floating-point results. The run summary rounds every KPI to a fixed resolution
# (awd_plant/runner/series.py kpi_summary: e.g. 4 decimals for slips, 5 for the yaw-rate errors,
# 3 for speeds, distances and the energy ledger in kJ), so a last-bit change leaves a KPI as it
# is, or moves it by one step of that resolution when it sits on a rounding boundary: the
# tolerance is that one step, per KPI. Times that are read off the 100 Hz frames (0-100 km/h,
# the step-steer response time) are quantised to the 10 ms frame: their tolerance is one frame,
# 0.01 s. Yes/no KPIs (finite), counts (refused_commands), KPIs a run does not have (null) and
# the ECU's fault codes are compared exactly. A calibration change that matters moves a KPI by
# many steps. Do not widen a tolerance to make a run pass: update the values, or find the bug.
cases:
  - name: passive_step_steer_tv_rear
    scenario: step_steer
    layout: tv_rear
    ecu: passive
    kpis:
      yaw_rate_rms_error_rps: {value: 0.09888, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.01634, tolerance: 1.0e-05}
      yaw_overshoot: {value: 0.0513, tolerance: 0.0001}
      yaw_peak_overshoot_understeer: {value: 0.023, tolerance: 0.0001}
      yaw_response_time_s: {value: 0.19, tolerance: 0.01}
      peak_rear_slip: {value: 0.011, tolerance: 0.0001}
      lateral_accel_gain_mps2_per_rad: {value: 102.925, tolerance: 0.001}
      peak_sideslip_rad: {value: 0.00935, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.159, tolerance: 0.001}
      energy.brakes_kJ: {value: 0.0, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: torque_vectoring_step_steer_tv_rear
    scenario: step_steer
    layout: tv_rear
    ecu: torque_vectoring
    kpis:
      yaw_rate_rms_error_rps: {value: 0.06185, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.03531, tolerance: 1.0e-05}
      yaw_overshoot: {value: 0.4367, tolerance: 0.0001}
      yaw_peak_overshoot_understeer: {value: 0.6834, tolerance: 0.0001}
      yaw_response_time_s: {value: 0.07, tolerance: 0.01}
      peak_rear_slip: {value: 0.1297, tolerance: 0.0001}
      lateral_accel_gain_mps2_per_rad: {value: 123.8, tolerance: 0.001}
      peak_sideslip_rad: {value: 0.02376, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.151, tolerance: 0.001}
      energy.brakes_kJ: {value: 0.0, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: brake_yaw_step_steer_tv_rear
    scenario: step_steer
    layout: tv_rear
    ecu: brake_yaw
    kpis:
      yaw_rate_rms_error_rps: {value: 0.097, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.01218, tolerance: 1.0e-05}
      yaw_overshoot: {value: 0.0478, tolerance: 0.0001}
      yaw_peak_overshoot_understeer: {value: 0.0194, tolerance: 0.0001}
      yaw_response_time_s: {value: 0.12, tolerance: 0.01}
      peak_rear_slip: {value: 0.0376, tolerance: 0.0001}
      lateral_accel_gain_mps2_per_rad: {value: 103.034, tolerance: 0.001}
      peak_sideslip_rad: {value: 0.00939, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.177, tolerance: 0.001}
      energy.brakes_kJ: {value: 4.294, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: torque_vectoring_step_steer_tv_tc
    scenario: step_steer
    layout: tv_tc
    ecu: torque_vectoring
    kpis:
      yaw_rate_rms_error_rps: {value: 0.09719, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.0168, tolerance: 1.0e-05}
      yaw_overshoot: {value: 0.0411, tolerance: 0.0001}
      yaw_peak_overshoot_understeer: {value: 0.0264, tolerance: 0.0001}
      yaw_response_time_s: {value: 0.21, tolerance: 0.01}
      peak_rear_slip: {value: 0.056, tolerance: 0.0001}
      lateral_accel_gain_mps2_per_rad: {value: 104.284, tolerance: 0.001}
      peak_sideslip_rad: {value: 0.01387, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.155, tolerance: 0.001}
      energy.brakes_kJ: {value: 0.0, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: torque_vectoring_double_lane_change_tv_rear
    scenario: double_lane_change
    layout: tv_rear
    ecu: torque_vectoring
    kpis:
      yaw_rate_rms_error_rps: {value: 0.02896, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.01999, tolerance: 1.0e-05}
      yaw_peak_overshoot_understeer: {value: 0.2768, tolerance: 0.0001}
      peak_rear_slip: {value: 0.042, tolerance: 0.0001}
      peak_sideslip_rad: {value: 0.01635, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.233, tolerance: 0.001}
      energy.brakes_kJ: {value: 0.0, tolerance: 0.001}
      energy.engine_work_kJ: {value: 96.071, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: brake_yaw_double_lane_change_tv_rear
    scenario: double_lane_change
    layout: tv_rear
    ecu: brake_yaw
    kpis:
      yaw_rate_rms_error_rps: {value: 0.06658, tolerance: 1.0e-05}
      yaw_rate_rms_error_understeer_rps: {value: 0.01645, tolerance: 1.0e-05}
      yaw_peak_overshoot_understeer: {value: -0.029, tolerance: 0.0001}
      peak_rear_slip: {value: 0.0126, tolerance: 0.0001}
      peak_sideslip_rad: {value: 0.01181, tolerance: 1.0e-05}
      final_speed_mps: {value: 22.286, tolerance: 0.001}
      energy.brakes_kJ: {value: 14.011, tolerance: 0.001}
      energy.engine_work_kJ: {value: 113.058, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: passive_mu_transition_fwd
    scenario: mu_transition
    layout: fwd
    ecu: passive
    kpis:
      peak_front_slip: {value: 3.7648, tolerance: 0.0001}
      peak_rear_slip: {value: 0.027, tolerance: 0.0001}
      mean_accel_mps2: {value: 1.3564, tolerance: 0.0001}
      time_0_100_kmh_s: {value: null, tolerance: 0.01}
      distance_m: {value: 153.082, tolerance: 0.001}
      peak_coupling_torque_Nm: {value: 0.0, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: haldex_mu_transition
    scenario: mu_transition
    layout: haldex
    ecu: haldex
    kpis:
      clutch_slip_energy_kJ: {value: 5.053, tolerance: 0.001}
      peak_pack_temperature_C: {value: 41.25, tolerance: 0.01}
      peak_front_slip: {value: 2.9616, tolerance: 0.0001}
      peak_rear_slip: {value: 2.918, tolerance: 0.0001}
      mean_accel_mps2: {value: 2.0933, tolerance: 0.0001}
      time_0_100_kmh_s: {value: 13.26, tolerance: 0.01}
      distance_m: {value: 357.54, tolerance: 0.001}
      peak_coupling_torque_Nm: {value: 1163.25, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: haldex_launch
    scenario: launch
    layout: haldex
    ecu: haldex
    kpis:
      clutch_slip_energy_kJ: {value: 6.621, tolerance: 0.001}
      peak_pack_temperature_C: {value: 41.6, tolerance: 0.01}
      time_0_50_kmh_s: {value: 2.15, tolerance: 0.01}
      time_0_100_kmh_s: {value: 5.17, tolerance: 0.01}
      mean_accel_mps2: {value: 3.9129, tolerance: 0.0001}
      peak_front_slip: {value: 1.0142, tolerance: 0.0001}
      peak_coupling_torque_Nm: {value: 1200.7, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: active_torque_bias_split_mu_launch
    scenario: split_mu_launch
    layout: active_torque_bias
    ecu: active_torque_bias
    kpis:
      clutch_slip_energy_kJ: {value: 0.0, tolerance: 0.001}
      peak_pack_temperature_C: {value: 40.0, tolerance: 0.01}
      peak_front_slip: {value: 5.2659, tolerance: 0.0001}
      peak_rear_slip: {value: 5.2644, tolerance: 0.0001}
      mean_accel_mps2: {value: 0.7573, tolerance: 0.0001}
      time_0_100_kmh_s: {value: null, tolerance: 0.01}
      distance_m: {value: 41.51, tolerance: 0.001}
      peak_coupling_torque_Nm: {value: 123.978, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: haldex_tight_turn
    scenario: tight_turn
    layout: haldex
    ecu: haldex
    kpis:
      clutch_slip_energy_kJ: {value: 1.251, tolerance: 0.001}
      peak_pack_temperature_C: {value: 40.3, tolerance: 0.01}
      peak_coupling_torque_Nm: {value: 66.698, tolerance: 0.001}
      turn_scrub: {value: 0.00933, tolerance: 1.0e-05}
      peak_front_slip: {value: 4.4933, tolerance: 0.0001}
      peak_rear_slip: {value: 0.0392, tolerance: 0.0001}
      final_speed_mps: {value: 2.0, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
  - name: fixed_3MPa_tight_turn
    scenario: tight_turn
    layout: haldex
    ecu: fixed
    commands: {haldex: "3 MPa"}
    kpis:
      clutch_slip_energy_kJ: {value: 0.326, tolerance: 0.001}
      peak_pack_temperature_C: {value: 40.03, tolerance: 0.01}
      peak_coupling_torque_Nm: {value: 1209.216, tolerance: 0.001}
      turn_scrub: {value: 0.07886, tolerance: 1.0e-05}
      peak_front_slip: {value: 1.1448, tolerance: 0.0001}
      peak_rear_slip: {value: 1.5124, tolerance: 0.0001}
      final_speed_mps: {value: 1.999, tolerance: 0.001}
      finite: {value: true}
      refused_commands: {value: 0}
      ecu_fault_codes: {value: []}
