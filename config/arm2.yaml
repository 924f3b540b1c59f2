# Joint-space teleoperation of two identical 2-link planar arms under gravity (MuJoCo devices):
# the master (config/mujoco/arm2.xml) is pulled by a spring-damper "hand" at its tip that
# presses 4 cm down and slides 10 cm back and forth along x; the slave (arm2_table.xml) follows
# the master's joints and its tool meets a table 2 cm below its start, presses on it and slides
# along it with friction (MuJoCo's own contact). One axis per joint: positions in rad, Fe,
# Fe_hat in N m. Both devices run gravity-compensated torque mode (compensate_bias: the arm's own
# controller adds gravity and Coriolis), because today's observers and controllers are the
# per-axis linear ones: the plant below is each joint's diagonal inertia at the start
# (M11 = 0.75, M22 = 0.03 kg m^2) and its damping. The joint-space (rigid_body) dynamics path
# replaces that. docs/manipulators.md "The MuJoCo device".
axes: 2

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
    compensate_bias: true
    operator:
      type: hand
      direction: [1.0, 0.0, 0.0]
      offset_m: [0.0, 0.0, -0.1]
      amplitude_m: 0.1
      frequency_rad_per_s: 1.0
      stiffness_N_per_m: 200.0
      damping_Ns_per_m: 10.0
  plant:       { mass_kg: [0.75, 0.03], damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.75, 0.03], damping_Ns_per_m: [8.0, 0.5], stiffness_N_per_m: [10.0, 0.5] }
  observer:
    mode: paper
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  initial_position_m: [-0.3, 0.8]   # rad: the tip at (0.813, -0.199) m
  command_limit_N: 50.0             # N m per joint

slave:
  device:
    driver: mujoco
    model: mujoco/arm2_table.xml
    end_effector: tip
    compensate_bias: true
  plant:       { mass_kg: [0.75, 0.03], damping_Ns_per_m: 0.5, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.75, 0.03], damping_Ns_per_m: [8.0, 0.5], stiffness_N_per_m: [10.0, 0.5] }
  observer:
    mode: paper
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  initial_position_m: [-0.3, 0.8]
  command_limit_N: 50.0
  controller:
    gain_Kg: 5.0
    boundary_layer_eps: 0.05
    sigma: 1
