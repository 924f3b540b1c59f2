# SPDX-License-Identifier: Apache-2.0
# The configuration reference's corpus (tools/config_reference, test config.reference): with the
# shipped configs and rigid_body.yaml it makes the loader read every key it knows. Six linear
# axes, one operator profile and environment per axis, every optional section.
axes: 6
pair: reference
dds_naming: native
scheme: contact
timing: { control_period_s: 0.001, observer_substep_s: 1.0e-5, plant_substep_s: 1.0e-4, duration_s: 1.0 }
link:
  delay_master_to_slave_s: 0.01
  delay_slave_to_master_s: 0.01
  jitter_s: 0.001
  keep_order: false
  loss: { model: gilbert_elliott, p_good_to_bad: 0.01, p_bad_to_good: 0.3, loss_good: 0.0, loss_bad: 0.5 }
  delay_trace: delay.csv
  seed: 7
safety: { watchdog_s: 0.05, fade_s: 0.2, reengage_s: 0.5, device_error_s: 0.5 }
wave: { impedance_Ns_per_m: 50.0, filter_rad_per_s: 30.0, drift_rad_per_s: 1.0 }
passivity:
  controller: true
  horizon_s: 1.0
  max_damping_Ns_per_m: 500.0
  max_step_m: 0.001
  min_velocity_m_per_s: 0.001
  min_force_N: 0.1
  drift_return_m_per_s: 0.01
  energy_reflection: true
  tank: true
  tank_reserve_J: 0.02
master:
  device:
    driver: simulated
    encoder_resolution_m: 1.0e-6
    noise_stddev_m: 1.0e-6
    noise_seed: 3
    sample_delay_ticks: 1
    force_limit_N: 100.0
  plant:     { mass_kg: 5.0, damping_Ns_per_m: 1.5, stiffness_N_per_m: 1.0 }
  impedance: { mass_kg: 5.0, damping_Ns_per_m: 50.0, stiffness_N_per_m: 125.0 }
  dynamics:  { model: linear }
  observer:
    mode: improved
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
    e1_gate: true
    e1_gate_band_m: 5.0e-4
  command_limit_N: 100.0
  human:
    - { profile: constant, force_N: 1.0 }
    - { profile: sine, amplitude_N: 2.0, frequency_rad_per_s: 1.0, phase_rad: 0.0, offset_N: 0.0 }
    - { profile: step, time_s: 0.5, before_N: 0.0, after_N: 3.0 }
    - { profile: chirp, amplitude_N: 1.0, start_frequency_rad_per_s: 1.0, end_frequency_rad_per_s: 5.0, sweep_duration_s: 1.0, phase_rad: 0.0, offset_N: 0.0 }
    - { profile: table, file: force.csv }
    - { profile: hand, mass_kg: 1.5, damping_Ns_per_m: 10.0, stiffness_N_per_m: 400.0, offset_N: 0.0, path: [[0.0, 0.0], [1.0, 0.05]] }
slave:
  device:
    driver: plugin
    library: libreference_driver.so
    params: { port: "9000" }
  plant:     { mass_kg: 5.0, damping_Ns_per_m: 1.5, stiffness_N_per_m: 1.0 }
  impedance: { mass_kg: 5.0, damping_Ns_per_m: 50.0, stiffness_N_per_m: 125.0 }
  observer:
    mode: paper
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  command_limit_N: 500.0
  controller: { gain_Kg: 50.0, boundary_layer_eps: 0.05, sigma: 1 }
  contact: { damping_Ns_per_m: 1000.0, force_on_N: 5.0, force_off_N: 1.0, equivalent_force: true }
  environment:
    - { type: spring_wall, wall_position_m: 0.1, stiffness_N_per_m: 150.0, damping_Ns_per_m: 1.0 }
    - { type: free_space }
    - { type: free_space }
    - { type: free_space }
    - { type: free_space }
    - { type: free_space }
