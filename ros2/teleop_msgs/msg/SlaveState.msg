# SPDX-License-Identifier: Apache-2.0
# Slave -> master, once per control period (topic /teleop/slave_state). teleop::msg::SlaveState
# of idl/teleop.idl, field for field.
uint64 seq
int64 stamp_ns
uint32 session
uint8 axes
float64[6] env_force_hat_n      # F^_e
float64[6] position_hat_m       # x^s1, for display
float64[6] velocity_hat_m_per_s # x^s2, for display
float64[6] energy_in_j          # the slave port's cumulative input energy, J (passivity observer)
uint64 echo_seq                # the clock exchange: the master sample this one echoes
bool echo_valid
int64 echo_stamp_ns            # its stamp
int64 echo_arrival_ns          # and its network arrival here (0: lock-step)
float64[6] wave                # scheme wave: the wave v_s, sqrt(W); 0 otherwise
bool tool_valid                # the task-space path:
float64[3] render_force_n      # the force the master is to render, its frame
uint8 follow_state             # 0 disabled, 1 aligning, 2 following, 3 clutched, 4 cannot follow
uint8 follow_reason            # why (docs/task_space.md)
float64[3] tool_position_m     # the slave's measured tool, its base frame
float64[4] tool_orientation_wxyz
float64[3] tool_target_m       # the mapped target
float64[6] wrench_hat          # the tool's wrench estimate, N and N m
