# SPDX-License-Identifier: Apache-2.0
# Task-space teleoperation between dissimilar devices (docs/task_space.md): a desk haptic device
# (config/mujoco/desk3.xml: three actuated joints, a sensed gimbal) drives a 6-DOF arm
# (arm6_table.xml: arm6.xml with a tool and a table 5 mm below the tool) in Cartesian space,
# scaled 2:1 into the arm's workspace, over 10 ms each way. Each side runs its joint-space
# observers (no force sensor); the master renders a Cartesian impedance through J^T, the slave
# runs the task-space sliding-mode law with the contact law in its translation rows.
#
# The operator's hand (a spring-damper at the stylus) traces a script:
#   0.5-2.5 s  free motion: the stylus +-2 cm in y (the tool +-4 cm), turning +-0.2 rad in yaw;
#   2.5-5.0 s  a press: the stylus 1 cm down (the tool's target 2 cm, 1.5 cm into the table);
#   5.5-7.0 s  the clutch held: the hand moves the stylus 2 cm in +x, the arm holds;
#   7.0 s      clutch-in: re-anchored on the tool's measured pose, nothing jumps;
#   7.5-8.5 s  the stylus back to x = 0: the tool 4 cm in -x from where it was held;
#   8.5-10 s   free motion in y again.
axes: 6
scheme: contact   # the task-space contact law on the table

timing:
  control_period_s: 0.001
  observer_substep_s: 1.0e-5
  plant_substep_s: 1.0e-4
  duration_s: 10.5

link:
  delay_master_to_slave_s: 0.01
  delay_slave_to_master_s: 0.01

task_space:
  master:
    site: stylus
    actuated_joints: [0, 1, 2]      # the gimbal is sensed, not driven
    damping_Ns_per_m: [10.0, 10.0, 10.0]
    # The device's range about its home (the stylus at (0.194, 0, -0.011) m), felt as a spring.
    workspace: { min_m: [0.12, -0.08, -0.07], max_m: [0.26, 0.08, 0.05], stiffness_N_per_m: 300.0 }
  slave:
    site: tool
    rows: [x, y, z, rx, ry, rz]
    mass: [2.0, 2.0, 2.0, 0.02, 0.02, 0.02]         # kg, kg m^2
    damping: [80.0, 80.0, 80.0, 0.8, 0.8, 0.8]      # N s/m, N m s/rad
    stiffness: [800.0, 800.0, 800.0, 8.0, 8.0, 8.0]  # N/m, N m/rad
    gain_Kg: 10.0
    boundary_layer_eps: 0.05
    contact: { damping_Ns_per_m: 600.0 }
  mapping:
    position_scale: 2.0             # the tool moves twice the stylus
    force_scale: 0.1                # the operator feels a tenth of the tool's force
    orientation: relative
    align_speed_m_per_s: 0.05
    workspace: { min_m: [0.3, -0.03, -0.2], max_m: [0.7, 0.03, 0.1], stiffness_N_per_m: 500.0,
                 soft_m: 0.005 }   # the target slows over the last 5 mm: the tool stays inside
    max_force_N: 10.0
    force_ramp_s: 0.2
    cannot_follow_m: 0.03           # 1.5 cm into the table is contact, not a failure to follow

master:
  device:
    driver: mujoco
    model: mujoco/desk3.xml
    end_effector: stylus
    operator:
      type: hand
      direction: [0.0, 1.0, 0.0]
      stiffness_N_per_m: 200.0
      damping_Ns_per_m: 5.0
      turn: { stiffness_Nm_per_rad: 0.5, damping_Nms_per_rad: 0.01, axis: [0.0, 0.0, 1.0],
              amplitude_rad: 0.2, frequency_rad_per_s: 1.0 }
      # [t_s, x, y, z]: the hand's target offset from the stylus' start, linear between
      path: [[0.5, 0.0, 0.0, 0.0], [1.25, 0.0, 0.02, 0.0], [2.0, 0.0, -0.02, 0.0],
             [2.5, 0.0, 0.0, 0.0], [3.0, 0.0, 0.0, -0.01], [4.5, 0.0, 0.0, -0.01],
             [5.0, 0.0, 0.0, 0.0], [5.75, 0.0, 0.0, 0.0], [6.5, 0.02, 0.0, 0.0],
             [7.5, 0.02, 0.0, 0.0], [8.5, 0.0, 0.0, 0.0], [9.0, 0.0, 0.02, 0.0],
             [10.0, 0.0, -0.01, 0.0]]
      clutch_s: [[5.5, 7.0]]
  # Per-joint blocks the joint-space path reads; the task-space path uses only the observer's.
  plant:       { mass_kg: 0.01, damping_Ns_per_m: 0.02, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: 0.01, damping_Ns_per_m: 0.1, stiffness_N_per_m: 0.0 }
  dynamics:    { model: rigid_body, mjcf: mujoco/desk3.xml }
  observer:
    mode: improved
    lambda1_m_per_s: 10.0          # rad/s
    lambda2_m_per_s2: 200.0        # rad/s^2
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
    initial_position_m: [0.0, -0.3, 1.3, 0.0, 0.0, 0.0]   # the observer starts on the device
  initial_position_m: [0.0, -0.3, 1.3, 0.0, 0.0, 0.0]     # rad: desk3.xml's home
  command_limit_N: 5.0             # N m per joint

slave:
  device:
    driver: mujoco
    model: mujoco/arm6_table.xml
    end_effector: tool
  plant:       { mass_kg: 1.0, damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: 1.0, damping_Ns_per_m: 10.0, stiffness_N_per_m: 10.0 }
  dynamics:    { model: rigid_body, mjcf: mujoco/arm6.xml }   # the robot, not its world
  observer:
    mode: improved
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 200.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
    initial_position_m: [0.0, -0.3, 1.5, 0.0, 0.3708, 0.0]
  initial_position_m: [0.0, -0.3, 1.5, 0.0, 0.3708, 0.0]   # rad: arm6.xml's home
  command_limit_N: 200.0           # N m per joint
  controller:
    gain_Kg: 5.0
    boundary_layer_eps: 0.2
