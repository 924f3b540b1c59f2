# SPDX-License-Identifier: Apache-2.0
# Stiff contact over a wide-area network (docs/stiff_contact.md): config/stiff_wall.yaml (the
# paper's pair, a 20 kN/m wall, a hand pressing twice, scheme: contact) over a link whose delay
# varies slowly between 20 and 200 ms each way (links/wan_varying.csv, added to 20 ms), with
# 1 ms of jitter and 5 % bursty loss (Gilbert-Elliott: bursts of 5 samples on average).
axes: 1
scheme: contact                # paper | contact (docs/stiff_contact.md "Schemes")
# The passivity layer with the energy tank (docs/stiff_contact.md "The energy tank"): the
# channel's energy stays above -1 mJ, the master's target damper (rendered through the channel)
# paying for the touch before the operator has felt it.
passivity:
  controller: true
  tank: true

timing:
  control_period_s: 0.001
  observer_substep_s: 1.0e-5
  plant_substep_s: 1.0e-4      # RK4 of the plants: 1e-4 s resolves the 63 rad/s contact mode
  duration_s: 13.0

link:
  delay_master_to_slave_s: 0.02
  delay_slave_to_master_s: 0.02
  delay_trace: links/wan_varying.csv   # extra delay per direction, 0-180 ms (scripts/make_link_trace.py)
  jitter_s: 0.001
  keep_order: true
  loss:                                # 5 % of the samples, in bursts of 1/0.19 = 5.3 on average
    model: gilbert_elliott
    p_good_to_bad: 0.01
    p_bad_to_good: 0.19
    loss_good: 0.0
    loss_bad: 1.0
  seed: 7

master:
  plant:       { mass_kg: 5.0, damping_Ns_per_m: 1.5, stiffness_N_per_m: 1.0 }
  impedance:   { mass_kg: 5.0, damping_Ns_per_m: 50.0, stiffness_N_per_m: 125.0 }
  observer:
    mode: improved             # the paper mode meets the bounds but for one (docs/configuration.md "Observer modes")
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  command_limit_N: 100.0
  human:
    profile: hand
    mass_kg: 1.5
    damping_Ns_per_m: 10.0
    stiffness_N_per_m: 400.0
    path:                      # [time_s, intended position_m], linear between points
      - [0.0, 0.0]
      - [0.5, 0.0]
      - [1.5, 0.22]            # press 1
      - [4.5, 0.22]
      - [5.5, 0.0]             # free motion
      - [6.5, 0.0]
      - [7.5, 0.22]            # press 2
      - [10.5, 0.22]
      - [11.5, 0.0]

slave:
  plant:       { mass_kg: 5.0, damping_Ns_per_m: 1.5, stiffness_N_per_m: 1.0 }
  impedance:   { mass_kg: 5.0, damping_Ns_per_m: 50.0, stiffness_N_per_m: 125.0 }
  observer:
    mode: improved             # the paper mode meets the bounds but for one (docs/configuration.md "Observer modes")
    lambda1_m_per_s: 10.0
    lambda2_m_per_s2: 20.0
    w1_rad_per_s: 628.0
    w2_rad_per_s: 30.0
  command_limit_N: 500.0
  controller:
    gain_Kg: 50.0
    boundary_layer_eps: 0.05
    sigma: 1
  contact:                     # scheme: contact only
    damping_Ns_per_m: 1000.0   # b_c: the contact mode is overdamped up to 40 kN/m
    force_on_N: 5.0            # engaged when F^_e exceeds this (above the observer's ripple)
    force_off_N: 1.0           # released below it, once the delayed master has withdrawn
  environment:
    type: spring_wall
    wall_position_m: 0.1
    stiffness_N_per_m: 20000.0
    damping_Ns_per_m: 0.0
