# SPDX-License-Identifier: Apache-2.0
# Master -> slave, once per control period (topic /teleop/master_state, DDS rt/teleop/master_state).
# The same fields, in the same order, as teleop::msg::MasterState in idl/teleop.idl; arrays hold
# 6 values (MAX_AXES), of which the first `axes` are valid. Field names are the IDL's in lower
# case (.msg allows no capitals: human_force_hat_N is human_force_hat_n); the wire does not
# carry them.

uint64 seq                      # the master's tick
int64 stamp_ns                  # sender clock: CLOCK_MONOTONIC (real time) or tick * period
uint32 session                  # random per master start; a new value is a new session
uint8 axes
float64[6] position_hat_m       # x^m1
float64[6] velocity_hat_m_per_s # x^m2
float64[6] human_force_hat_n    # F^_h
float64[6] injection_m_per_s2   # z2_m
float64[6] env_force_hat_echo_n # the F^_e the master used (-> F^_e^dd at the slave)
uint64 echo_seq                 # seq of that slave sample
bool echo_valid
float64[6] energy_in_j          # the master port's cumulative input energy, J (passivity observer)
int64 echo_stamp_ns            # the clock exchange: the echoed slave sample's stamp
int64 echo_arrival_ns          # and its network arrival here, this node's clock (0: lock-step)
float64[6] wave                # scheme wave: the wave u_m, sqrt(W); 0 otherwise
bool tool_valid                # the task-space path: the master's tool, its base frame (at q^)
float64[3] tool_position_m
float64[4] tool_orientation_wxyz
float64[3] tool_velocity_m_per_s
bool follow_enabled            # the operator wants the slave to follow (false: hold)
bool clutch                    # held: the slave holds, the master is free
float64 position_scale         # slave motion per master motion, in [1e-3, 1e3]
