# SPDX-License-Identifier: Apache-2.0
# Stiff contact (docs/stiff_contact.md): the paper's 1-DOF pair (Section IV's plants, target
# impedances, observers and sliding gain) against a 20 kN/m wall at the paper's position, pushed
# by an operator with a hand instead of a force source, under the contact-stabilised scheme.
# The hand (1.5 kg, 10 N s/m, 400 N/m) aims at 0.22 m, 12 cm past the wall: the master's own
# target spring (125 N/m) and the reflected force pull the handle back, so the master rests
# about 5 cm inside the wall. Two presses, each held for 3 s, with free motion between them.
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
  delay_master_to_slave_s: 0.25
  delay_slave_to_master_s: 0.25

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
