# config/arm2.yaml's scenario on two identical 3-link planar arms (config/mujoco/arm3.xml,
# arm3_table.xml): the hand presses the master's tip 10 cm down and slides it along x, the
# slave's tool meets its table (top at z = -0.45 m, 0.6 cm below the tool at the start) and slides on it.
# Gravity-compensated devices and today's per-joint linear observers and controllers, as in
# arm2.yaml; the plant is each joint's diagonal inertia at the start.
axes: 3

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
    model: mujoco/arm3.xml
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
  plant:       { mass_kg: [0.67, 0.11, 0.0067], damping_Ns_per_m: 0.3, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.67, 0.11, 0.0067], damping_Ns_per_m: [6.0, 1.0, 0.1], stiffness_N_per_m: [10.0, 3.0, 0.3] }
  observer:
    mode: paper
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  initial_position_m: [-0.3, -0.3, -0.3]   # rad: the tip at (0.754, -0.444) m
  command_limit_N: 50.0             # N m per joint

slave:
  device:
    driver: mujoco
    model: mujoco/arm3_table.xml
    end_effector: tip
    compensate_bias: true
  plant:       { mass_kg: [0.67, 0.11, 0.0067], damping_Ns_per_m: 0.3, stiffness_N_per_m: 0.0 }
  impedance:   { mass_kg: [0.67, 0.11, 0.0067], damping_Ns_per_m: [6.0, 1.0, 0.1], stiffness_N_per_m: [10.0, 3.0, 0.3] }
  observer:
    mode: paper
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  initial_position_m: [-0.3, -0.3, -0.3]
  command_limit_N: 50.0
  controller:
    gain_Kg: 5.0
    boundary_layer_eps: 0.05
    sigma: 1
