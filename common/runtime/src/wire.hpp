// SPDX-License-Identifier: Apache-2.0
// What differs between the two nodes on the wire: their DDS types, topics and telemetry fields.
// The control side of the difference is control::MasterPolicy / SlavePolicy.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "teleop.h"
#include "teleop/config/config.hpp"
#include "teleop/control/side_policy.hpp"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/topics.hpp"
#include "teleop/telemetry/csv.hpp"
#include "teleopPubSubTypes.h"

namespace teleop::runtime {

/// Each side's telemetry fields (what differs between the two telemetry samples).
inline void fillTelemetry(const core::MasterSide::Telemetry& t, msg::Telemetry& m) {
  dds::put(t.position_hat_m, m.position_hat_m());
  dds::put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
  dds::put(t.human_force_hat_N, m.force_hat_N());
  dds::put(t.env_force_hat_delayed_N, m.peer_force_N());
  dds::put(t.command_N, m.command_N());
  m.sliding_variable().fill(0.0);
  dds::put(t.energy_in_J, m.energy_in_J());
  dds::put(t.energy_out_J, m.energy_out_J());
  dds::put(t.energy_margin_J, m.energy_margin_J());
  m.task_space(t.task_space);
  dds::put3(t.tool_position_m, m.tool_position_m());
  m.tool_target_m().fill(0.0);
  m.tool_rotation_error_rad(0.0);
  dds::put3(t.render_force_N, m.tool_force_N());
  m.tool_torque_Nm().fill(0.0);
  m.clutch(t.clutch);
  m.follow_state(t.follow_state);
  m.follow_reason(t.follow_reason);
  dds::putQuaternion(t.tool_orientation, m.tool_orientation_wxyz());
}
inline void fillTelemetry(const core::SlaveSide::Telemetry& t, msg::Telemetry& m) {
  dds::put(t.position_hat_m, m.position_hat_m());
  dds::put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
  dds::put(t.env_force_hat_N, m.force_hat_N());
  m.peer_force_N().fill(0.0);
  dds::put(t.master_position_hat_delayed_m, m.reference_position_m());
  dds::put(t.command_N, m.command_N());
  dds::put(t.sliding_variable, m.sliding_variable());
  dds::put(t.energy_in_J, m.energy_in_J());
  dds::put(t.energy_out_J, m.energy_out_J());
  dds::put(t.energy_margin_J, m.energy_margin_J());
  m.task_space(t.task_space);
  dds::put3(t.tool_position_m, m.tool_position_m());
  dds::put3(t.tool_target_m, m.tool_target_m());
  m.tool_rotation_error_rad(t.tool_rotation_error_rad);
  dds::put3(t.wrench_hat.head<3>(), m.tool_force_N());
  dds::put3(t.wrench_hat.tail<3>(), m.tool_torque_Nm());
  m.clutch(t.clutch);
  m.follow_state(t.follow_state);
  m.follow_reason(t.reason);
  dds::putQuaternion(t.tool_orientation, m.tool_orientation_wxyz());
}

/// A node's side on the wire: what it sends is its own state, what it receives its peer's.
template <hw::Side S>
struct Wire {
  static constexpr hw::Side kSide = S;
  static constexpr bool kMaster = S == hw::Side::kMaster;
  /// `M` for the master, `Sl` for the slave.
  template <class M, class Sl>
  using Pick = std::conditional_t<kMaster, M, Sl>;

  using Policy = Pick<control::MasterPolicy, control::SlavePolicy>;
  using OutWire = Pick<msg::MasterState, msg::SlaveState>;
  using OutWirePubSub = Pick<msg::MasterStatePubSubType, msg::SlaveStatePubSubType>;
  using OutBatchPubSub = Pick<msg::MasterStateBatchPubSubType, msg::SlaveStateBatchPubSubType>;
  using InWire = Pick<msg::SlaveState, msg::MasterState>;
  using InWirePubSub = Pick<msg::SlaveStatePubSubType, msg::MasterStatePubSubType>;
  using InBatchPubSub = Pick<msg::SlaveStateBatchPubSubType, msg::MasterStateBatchPubSubType>;
  static constexpr msg::Role kRole = kMaster ? msg::Role::MASTER : msg::Role::SLAVE;
  static constexpr telemetry::CsvColumns kColumns =
      kMaster ? telemetry::CsvColumns::kMaster : telemetry::CsvColumns::kSlave;
  static constexpr const char* kName = hw::toString(S);
  static constexpr const char* kProcess = kMaster ? "master_node" : "slave_node";
  static constexpr const char* kPeer = kMaster ? "slave_node" : "master_node";
  static constexpr dds::topics::SideTopics kOut =
      kMaster ? dds::topics::kMaster : dds::topics::kSlave;
  static constexpr dds::topics::SideTopics kIn =
      kMaster ? dds::topics::kSlave : dds::topics::kMaster;

  static void fillTelemetry(const typename Policy::Side::Telemetry& t, msg::Telemetry& m) {
    runtime::fillTelemetry(t, m);
  }
  /// The delay of what this side receives.
  static std::uint32_t inDelayTicks(const config::SystemConfig& c) {
    return kMaster ? c.delaySlaveToMasterTicks() : c.delayMasterToSlaveTicks();
  }
  static double inDelayS(const config::SystemConfig& c) {
    return kMaster ? c.delay_slave_to_master_s : c.delay_master_to_slave_s;
  }
};

using MasterWire = Wire<hw::Side::kMaster>;
using SlaveWire = Wire<hw::Side::kSlave>;

/// A received peer sample and when it arrived (this host's CLOCK_MONOTONIC).
template <class W>
struct Inbound {
  typename W::InWire sample;
  std::int64_t arrival_ns = 0;
};

}  // namespace teleop::runtime
