# SPDX-License-Identifier: Apache-2.0
# config/arm2.yaml's two 2-link planar arms under gravity (MuJoCo devices, 50 ms each way), with
# the slave on the task-space path and the contact law (docs/task_space.md, docs/stiff_contact.md
# "Manipulators"): the master's hand pulls its tip 8 cm down and 10 cm back and forth along x;
# the slave's tool (arm2_table.xml: the same table and MuJoCo contact as config/arm2.yaml's)
# presses on the table with about 7.5 N and slides along it, friction 0.3. The tool's rows are x
# and z (the arm is planar); its target is the master's tool, relative to where both started.
# Under config/arm2.yaml's joint-space law the tool bounces on this table (out of contact for
# about 40 % of its press); here it stays on it. Measure with
#   scripts/task_space_metrics.py RUN.csv --config config/arm2_contact.yaml --check-contact
axes: 2
scheme: contact                # the task-space contact law in the tool's rows

task_space:
  master:
    site: tip
    # The handle's damper: the force the slave's 300 N/m target spring sends back comes round
    # a 100 ms loop; with 10 N s/m (desk_to_arm6's) the press force wobbled at 1.6 Hz (its
    # 100 ms averages 1.2 N RMS about the mean), with 30 it is 0.4 N.
    damping_Ns_per_m: [30.0, 30.0, 30.0]
  slave:
    site: tip
    rows: [x, z]
    mass: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]             # kg (the rotation rows are off the task)
    damping: [40.0, 40.0, 40.0, 1.0, 1.0, 1.0]       # N s/m
    stiffness: [300.0, 300.0, 300.0, 1.0, 1.0, 1.0]  # N/m
    gain_Kg: 5.0
    boundary_layer_eps: 0.05
    # b_c: a light contact damper. The tool's effective mass is about 0.5 kg, and a damper to
    # ground past about m / dt (500 N s/m here) is unstable at the 1 ms period: 300 already
    # chatters on this table.
    contact: { damping_Ns_per_m: 30.0 }
  mapping:
    orientation: relative
    cannot_follow_m: 0.06      # the target is about 3 cm into the table in the press: contact
    max_force_N: 20.0

timing:
  control_period_s: 0.001
  observer_substep_s: 1.0e-5
  plant_substep_s: 1.0e-4
  duration_s: 10.0

link:
  delay_master_to_slave_s: 0.05
  delay_slave_to_master_s: 0.05

master:
  device:
    driver: mujoco
    model: mujoco/arm2.xml
    end_effector: tip
    compensate_bias: false
    operator:
      type: hand
      direction: [1.0, 0.0, 0.0]
      offset_m: [0.0, 0.0, -0.08]   # 8 cm down: a firm press (a light one skips as it slides)
      amplitude_m: 0.1
      frequency_rad_per_s: 1.0
      stiffness_N_per_m: 200.0
      damping_Ns_per_m: 10.0
  plant:       { mass_kg: [0.75, 0.03], damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.5, 0.1], damping_Ns_per_m: [20.0, 4.0], stiffness_N_per_m: [2.0, 0.5] }
  dynamics:    { model: rigid_body, mjcf: mujoco/arm2.xml }
  observer:
    mode: improved
    lambda1_m_per_s: 10.0      # rad/s
    lambda2_m_per_s2: 200.0    # rad/s^2
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
    initial_position_m: [-0.3, 0.8]   # rad: the observer starts on the arm
  initial_position_m: [-0.3, 0.8]   # rad: the tip at (0.813, -0.199) m
  command_limit_N: 50.0             # N m per joint

slave:
  device:
    driver: mujoco
    model: mujoco/arm2_table.xml
    end_effector: tip
    compensate_bias: false
  plant:       { mass_kg: [0.75, 0.03], damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.5, 0.1], damping_Ns_per_m: [40.0, 8.0], stiffness_N_per_m: [40.0, 10.0] }
  dynamics:    { model: rigid_body, mjcf: mujoco/arm2.xml }   # the robot, not its world
  observer:
    mode: improved
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 200.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
    initial_position_m: [-0.3, 0.8]
  initial_position_m: [-0.3, 0.8]
  command_limit_N: 50.0
  controller:
    gain_Kg: 5.0
    boundary_layer_eps: 0.2
    sigma: 1
