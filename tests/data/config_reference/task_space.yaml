# SPDX-License-Identifier: Apache-2.0
# The configuration reference's corpus (see options.yaml): the task-space keys, on the shipped
# desk device and 6-DOF arm.
axes: 6
scheme: contact
timing: { control_period_s: 0.001, observer_substep_s: 1.0e-5, duration_s: 1.0 }
link: { delay_master_to_slave_s: 0.01, delay_slave_to_master_s: 0.01 }
task_space:
  master:
    site: stylus
    actuated_joints: [0, 1, 2]
    damping_Ns_per_m: [10.0, 10.0, 10.0]
    stiffness_N_per_m: [0.0, 0.0, 0.0]
    home_m: [0.0, 0.0, 0.0]
    workspace: { min_m: [0.12, -0.08, -0.07], max_m: [0.26, 0.08, 0.05], stiffness_N_per_m: 300.0 }
  slave:
    site: tool
    rows: [x, y, z, rx, ry, rz]
    mass: [2.0, 2.0, 2.0, 0.02, 0.02, 0.02]
    damping: [80.0, 80.0, 80.0, 0.8, 0.8, 0.8]
    stiffness: [800.0, 800.0, 800.0, 8.0, 8.0, 8.0]
    gain_Kg: 10.0
    boundary_layer_eps: 0.05
    singular_threshold: 0.04
    max_damping: 0.04
    posture: [0.0, -0.3, 1.5, 0.0, 0.3708, 0.0]
    posture_stiffness: 25.0
    posture_damping: 10.0
    contact: { damping_Ns_per_m: 600.0, force_on_N: 3.0, force_off_N: 0.5, engage_s: 0.002, release_s: 0.05,
               normal_rate_rad_per_s: 1.0, slip_speed_m_per_s: 0.01 }
  mapping:
    position_scale: 2.0
    force_scale: 0.1
    orientation: relative
    registration: { rotation_wxyz: [1.0, 0.0, 0.0, 0.0], offset_m: [0.0, 0.0, 0.0] }
    align_orientation_rad: 0.1
    align_speed_m_per_s: 0.05
    workspace: { min_m: [0.3, -0.1, -0.2], max_m: [0.7, 0.1, 0.1], stiffness_N_per_m: 500.0, soft_m: 0.005 }
    max_force_N: 10.0
    force_ramp_s: 0.2
    cannot_follow_m: 0.03
    cannot_follow_s: 0.2
    follow_error_stiffness_N_per_m: 200.0
    start_enabled: true
master:
  device:
    driver: mujoco
    model: ../../../config/mujoco/desk3.xml
    end_effector: stylus
    operator:
      type: hand
      direction: [0.0, 1.0, 0.0]
      stiffness_N_per_m: 200.0
      path: [[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.01, 0.0]]
      clutch_s: [[0.5, 0.7]]
  plant: { mass_kg: 0.01, damping_Ns_per_m: 0.02, stiffness_N_per_m: 0.0 }
  impedance: { mass_kg: 0.01, damping_Ns_per_m: 0.1, stiffness_N_per_m: 0.0 }
  dynamics: { model: rigid_body, mjcf: ../../../config/mujoco/desk3.xml }
  observer: { mode: improved, lambda1_m_per_s: 10.0, lambda2_m_per_s2: 200.0, w1_rad_per_s: 628.0, w2_rad_per_s: 30.0 }
  initial_position_m: [0.0, -0.3, 1.3, 0.0, 0.0, 0.0]
  command_limit_N: 5.0
slave:
  device: { driver: mujoco, model: ../../../config/mujoco/arm6_table.xml, end_effector: tool }
  plant: { mass_kg: 1.0, damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance: { mass_kg: 1.0, damping_Ns_per_m: 10.0, stiffness_N_per_m: 10.0 }
  dynamics: { model: rigid_body, mjcf: ../../../config/mujoco/arm6.xml }
  observer: { mode: improved, lambda1_m_per_s: 10.0, lambda2_m_per_s2: 200.0, w1_rad_per_s: 628.0, w2_rad_per_s: 30.0 }
  initial_position_m: [0.0, -0.3, 1.5, 0.0, 0.3708, 0.0]
  command_limit_N: 200.0
  controller: { gain_Kg: 5.0, boundary_layer_eps: 0.2 }
