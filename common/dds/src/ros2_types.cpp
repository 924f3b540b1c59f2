// SPDX-License-Identifier: Apache-2.0
// Field by field between idl/teleop.idl's types and ros2/teleop_msgs_dds.idl's. Each type's
// fields are listed once (ours, theirs: .msg names are lower case, so human_force_hat_N is
// human_force_hat_n), and both directions are made from that list, so they cannot disagree.
#include "teleop/dds/ros2_types.hpp"

#include <cstddef>
#include <cstdint>

namespace teleop::dds {
namespace {

// X(ours, theirs) for every field that is copied as it is, one per line (clang-format would
// reflow them differently on each run).
// clang-format off
#define TELEOP_MASTER_STATE_FIELDS(X) \
  X(seq, seq) \
  X(stamp_ns, stamp_ns) \
  X(session, session) \
  X(axes, axes) \
  X(position_hat_m, position_hat_m) \
  X(velocity_hat_m_per_s, velocity_hat_m_per_s) \
  X(human_force_hat_N, human_force_hat_n) \
  X(injection_m_per_s2, injection_m_per_s2) \
  X(env_force_hat_echo_N, env_force_hat_echo_n) \
  X(echo_seq, echo_seq) \
  X(echo_valid, echo_valid) \
  X(energy_in_J, energy_in_j) \
  X(echo_stamp_ns, echo_stamp_ns) \
  X(echo_arrival_ns, echo_arrival_ns) \
  X(wave, wave) \
  X(tool_valid, tool_valid) \
  X(tool_position_m, tool_position_m) \
  X(tool_orientation_wxyz, tool_orientation_wxyz) \
  X(tool_velocity_m_per_s, tool_velocity_m_per_s) \
  X(follow_enabled, follow_enabled) \
  X(clutch, clutch) \
  X(position_scale, position_scale)

#define TELEOP_SLAVE_STATE_FIELDS(X) \
  X(seq, seq) \
  X(stamp_ns, stamp_ns) \
  X(session, session) \
  X(axes, axes) \
  X(env_force_hat_N, env_force_hat_n) \
  X(position_hat_m, position_hat_m) \
  X(velocity_hat_m_per_s, velocity_hat_m_per_s) \
  X(energy_in_J, energy_in_j) \
  X(echo_seq, echo_seq) \
  X(echo_valid, echo_valid) \
  X(echo_stamp_ns, echo_stamp_ns) \
  X(echo_arrival_ns, echo_arrival_ns) \
  X(wave, wave) \
  X(tool_valid, tool_valid) \
  X(render_force_N, render_force_n) \
  X(follow_state, follow_state) \
  X(follow_reason, follow_reason) \
  X(tool_position_m, tool_position_m) \
  X(tool_orientation_wxyz, tool_orientation_wxyz) \
  X(tool_target_m, tool_target_m) \
  X(wrench_hat, wrench_hat)

// Telemetry's fields but role and mode.
#define TELEOP_TELEMETRY_FIELDS(X) \
  X(seq, seq) \
  X(stamp_ns, stamp_ns) \
  X(session, session) \
  X(axes, axes) \
  X(truth_known, truth_known) \
  X(measured_position_m, measured_position_m) \
  X(true_position_m, true_position_m) \
  X(true_velocity_m_per_s, true_velocity_m_per_s) \
  X(true_force_N, true_force_n) \
  X(position_hat_m, position_hat_m) \
  X(velocity_hat_m_per_s, velocity_hat_m_per_s) \
  X(force_hat_N, force_hat_n) \
  X(peer_force_N, peer_force_n) \
  X(reference_position_m, reference_position_m) \
  X(command_N, command_n) \
  X(sliding_variable, sliding_variable) \
  X(peer_valid, peer_valid) \
  X(peer_seq, peer_seq) \
  X(peer_age_ns, peer_age_ns) \
  X(samples_received, samples_received) \
  X(samples_lost, samples_lost) \
  X(samples_rejected, samples_rejected) \
  X(overruns, overruns) \
  X(actuator_saturations, actuator_saturations) \
  X(cartesian_known, cartesian_known) \
  X(ee_position_m, ee_position_m) \
  X(ee_force_N, ee_force_n) \
  X(energy_in_J, energy_in_j) \
  X(energy_out_J, energy_out_j) \
  X(energy_margin_J, energy_margin_j) \
  X(round_trip_ns, round_trip_ns) \
  X(clock_offset_ns, clock_offset_ns) \
  X(delay_in_ns, delay_in_ns) \
  X(delay_out_ns, delay_out_ns) \
  X(task_space, task_space) \
  X(tool_position_m, tool_position_m) \
  X(tool_target_m, tool_target_m) \
  X(tool_rotation_error_rad, tool_rotation_error_rad) \
  X(tool_force_N, tool_force_n) \
  X(tool_torque_Nm, tool_torque_nm) \
  X(clutch, clutch) \
  X(follow_state, follow_state) \
  X(follow_reason, follow_reason) \
  X(tool_orientation_wxyz, tool_orientation_wxyz)

// Status's fields but role and mode.
#define TELEOP_STATUS_FIELDS(X) \
  X(session, session) \
  X(tick, tick) \
  X(start_in_ns, start_in_ns) \
  X(state_published, state_published) \
  X(telemetry_published, telemetry_published) \
  X(finished, finished)

#define TELEOP_OPERATOR_COMMAND_FIELDS(X) \
  X(fields, fields) \
  X(follow_enabled, follow_enabled) \
  X(clutch, clutch) \
  X(position_scale, position_scale)

// clang-format on

#define TELEOP_TO_ROS2(ours, theirs) out.theirs##_() = in.ours();
#define TELEOP_FROM_ROS2(ours, theirs) out.ours() = in.theirs##_();

// The uint8 constants of Telemetry.msg and Status.msg are the IDL enumerators' values.
static_assert(ros2::Telemetry_Constants::ROLE_MASTER_ == static_cast<int>(msg::Role::MASTER) &&
                  ros2::Telemetry_Constants::ROLE_SLAVE_ == static_cast<int>(msg::Role::SLAVE) &&
                  ros2::Status_Constants::ROLE_SLAVE_ == static_cast<int>(msg::Role::SLAVE),
              "Role constants");
static_assert(ros2::Telemetry_Constants::MODE_WAITING_FOR_PEER_ ==
                      static_cast<int>(msg::Mode::WAITING_FOR_PEER) &&
                  ros2::Telemetry_Constants::MODE_READY_ == static_cast<int>(msg::Mode::READY) &&
                  ros2::Telemetry_Constants::MODE_RUNNING_ ==
                      static_cast<int>(msg::Mode::RUNNING) &&
                  ros2::Telemetry_Constants::MODE_SAFE_ == static_cast<int>(msg::Mode::SAFE) &&
                  ros2::Telemetry_Constants::MODE_STOPPED_ ==
                      static_cast<int>(msg::Mode::STOPPED) &&
                  ros2::Status_Constants::MODE_STOPPED_ == static_cast<int>(msg::Mode::STOPPED),
              "Mode constants");

std::uint8_t roleByte(msg::Role r) { return static_cast<std::uint8_t>(r); }
std::uint8_t modeByte(msg::Mode m) { return static_cast<std::uint8_t>(m); }

bool roleOf(std::uint8_t b, msg::Role& out) {
  if (b > ros2::Telemetry_Constants::ROLE_SLAVE_) return false;
  out = static_cast<msg::Role>(b);
  return true;
}
bool modeOf(std::uint8_t b, msg::Mode& out) {
  if (b > ros2::Telemetry_Constants::MODE_STOPPED_) return false;
  out = static_cast<msg::Mode>(b);
  return true;
}

/// A batch tick by tick: the whole array, so a sender's unused ticks (zero) stay zero.
template <class In, class Out>
void batchToRos2(const In& in, Out& out) {
  out.count_() = in.count();
  for (std::size_t i = 0; i < in.ticks().size(); ++i) toRos2(in.ticks()[i], out.ticks_()[i]);
}
template <class In, class Out>
bool batchFromRos2(const In& in, Out& out) {
  out.count() = in.count_();
  bool ok = true;
  for (std::size_t i = 0; i < in.ticks_().size(); ++i) {
    ok = fromRos2(in.ticks_()[i], out.ticks()[i]) && ok;
  }
  return ok;
}

}  // namespace

void toRos2(const msg::MasterState& in, ros2::MasterState_& out) {
  TELEOP_MASTER_STATE_FIELDS(TELEOP_TO_ROS2)
}
void toRos2(const msg::SlaveState& in, ros2::SlaveState_& out) {
  TELEOP_SLAVE_STATE_FIELDS(TELEOP_TO_ROS2)
}
void toRos2(const msg::Telemetry& in, ros2::Telemetry_& out) {
  TELEOP_TELEMETRY_FIELDS(TELEOP_TO_ROS2)
  out.role_() = roleByte(in.role());
  out.mode_() = modeByte(in.mode());
}
void toRos2(const msg::Status& in, ros2::Status_& out) {
  TELEOP_STATUS_FIELDS(TELEOP_TO_ROS2)
  out.role_() = roleByte(in.role());
  out.mode_() = modeByte(in.mode());
}
void toRos2(const msg::OperatorCommand& in, ros2::OperatorCommand_& out) {
  TELEOP_OPERATOR_COMMAND_FIELDS(TELEOP_TO_ROS2)
}
void toRos2(const msg::MasterStateBatch& in, ros2::MasterStateBatch_& out) { batchToRos2(in, out); }
void toRos2(const msg::SlaveStateBatch& in, ros2::SlaveStateBatch_& out) { batchToRos2(in, out); }
void toRos2(const msg::TelemetryBatch& in, ros2::TelemetryBatch_& out) { batchToRos2(in, out); }

bool fromRos2(const ros2::OperatorCommand_& in, msg::OperatorCommand& out) {
  TELEOP_OPERATOR_COMMAND_FIELDS(TELEOP_FROM_ROS2)
  return true;
}
bool fromRos2(const ros2::MasterState_& in, msg::MasterState& out) {
  TELEOP_MASTER_STATE_FIELDS(TELEOP_FROM_ROS2)
  return true;
}
bool fromRos2(const ros2::SlaveState_& in, msg::SlaveState& out) {
  TELEOP_SLAVE_STATE_FIELDS(TELEOP_FROM_ROS2)
  return true;
}
bool fromRos2(const ros2::Telemetry_& in, msg::Telemetry& out) {
  TELEOP_TELEMETRY_FIELDS(TELEOP_FROM_ROS2)
  return roleOf(in.role_(), out.role()) && modeOf(in.mode_(), out.mode());
}
bool fromRos2(const ros2::Status_& in, msg::Status& out) {
  TELEOP_STATUS_FIELDS(TELEOP_FROM_ROS2)
  return roleOf(in.role_(), out.role()) && modeOf(in.mode_(), out.mode());
}
bool fromRos2(const ros2::MasterStateBatch_& in, msg::MasterStateBatch& out) {
  return batchFromRos2(in, out);
}
bool fromRos2(const ros2::SlaveStateBatch_& in, msg::SlaveStateBatch& out) {
  return batchFromRos2(in, out);
}
bool fromRos2(const ros2::TelemetryBatch_& in, msg::TelemetryBatch& out) {
  return batchFromRos2(in, out);
}

#undef TELEOP_TO_ROS2
#undef TELEOP_FROM_ROS2
#undef TELEOP_MASTER_STATE_FIELDS
#undef TELEOP_SLAVE_STATE_FIELDS
#undef TELEOP_TELEMETRY_FIELDS
#undef TELEOP_STATUS_FIELDS

}  // namespace teleop::dds
