# SPDX-License-Identifier: Apache-2.0
# One per node per control period (topics /teleop/master_telemetry, /teleop/slave_telemetry):
# everything the node knows at that tick. teleop::msg::Telemetry of idl/teleop.idl, field for
# field, except that the IDL's enumerations Role and Mode are uint8 here (.msg has no enums).
uint8 ROLE_MASTER=0
uint8 ROLE_SLAVE=1
uint8 MODE_WAITING_FOR_PEER=0
uint8 MODE_READY=1
uint8 MODE_RUNNING=2
uint8 MODE_SAFE=3
uint8 MODE_STOPPED=4

uint64 seq                        # tick
int64 stamp_ns
uint32 session
uint8 role                        # ROLE_*
uint8 mode                        # MODE_*
uint8 axes
bool truth_known                  # the device reports ground truth (simulation)
float64[6] measured_position_m    # what the device read
float64[6] true_position_m
float64[6] true_velocity_m_per_s
float64[6] true_force_n           # F_h at the master, F_e at the slave
float64[6] position_hat_m
float64[6] velocity_hat_m_per_s
float64[6] force_hat_n            # F^_h at the master, F^_e at the slave
float64[6] peer_force_n           # master: F^_e^d (reflected); slave: F^_h^d
float64[6] reference_position_m   # slave: x^m1^d; master: x^s1 received
float64[6] command_n
float64[6] sliding_variable       # slave s^; 0 at the master
bool peer_valid                   # a peer sample has been received
uint64 peer_seq                   # seq of the peer sample used at this tick
int64 peer_age_ns                 # now - that sample's arrival (real time), 0 lock-step
uint64 samples_received
uint64 samples_lost               # sequence gaps plus injected loss
uint64 samples_rejected           # malformed or non-finite
uint64 overruns                   # real-time deadline misses so far
uint64 actuator_saturations       # commands clipped at the device's force limit so far
bool cartesian_known              # the device reports its end effector (zeros otherwise)
float64[3] ee_position_m          # world frame
float64[3] ee_force_n             # master: the operator's force; slave: the force on the environment
float64[6] energy_in_j          # this port's cumulative input energy, J (passivity observer)
float64[6] energy_out_j         # and output energy
float64[6] energy_margin_j      # W = the peer's input energy as received less this port's output
int64 round_trip_ns            # the clock exchange's estimate (real time; 0 until the first)
int64 clock_offset_ns          # the peer's clock minus this node's
int64 delay_in_ns              # one-way network delay peer -> here
int64 delay_out_ns             # and here -> peer
bool task_space                # the task-space path (docs/task_space.md); false and zeros otherwise
float64[3] tool_position_m     # master: its tool (at q^); slave: its measured tool
float64[3] tool_target_m       # slave: the mapped target
float64 tool_rotation_error_rad
float64[3] tool_force_n        # master: the force it rendered; slave: the tool-force estimate
float64[3] tool_torque_nm      # slave: the tool-torque estimate
bool clutch
uint8 follow_state
uint8 follow_reason
float64[4] tool_orientation_wxyz  # the tool's orientation (master: at q^; slave: measured)
