// What differs between the two nodes on the wire: their DDS types, topics and telemetry fields.
// The control side of the difference is control::MasterPolicy / SlavePolicy.
#pragma once

#include <cstdint>

#include "teleop.h"
#include "teleop/config/config.hpp"
#include "teleop/control/side_policy.hpp"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/topics.hpp"
#include "teleop/telemetry/csv.hpp"
#include "teleopPubSubTypes.h"

namespace teleop::runtime {

struct MasterWire {
  using Policy = control::MasterPolicy;
  using OutWire = msg::MasterState;
  using OutWirePubSub = msg::MasterStatePubSubType;
  using InWire = msg::SlaveState;
  using InWirePubSub = msg::SlaveStatePubSubType;
  using OutBatchPubSub = msg::MasterStateBatchPubSubType;
  using InBatchPubSub = msg::SlaveStateBatchPubSubType;
  static constexpr hw::Side kSide = hw::Side::kMaster;
  static constexpr msg::Role kRole = msg::Role::MASTER;
  static constexpr const char* kName = "master";
  static constexpr const char* kProcess = "master_node";
  static constexpr const char* kPeer = "slave_node";
  static constexpr dds::topics::SideTopics kOut = dds::topics::kMaster;
  static constexpr dds::topics::SideTopics kIn = dds::topics::kSlave;
  static constexpr telemetry::CsvColumns kColumns = telemetry::CsvColumns::kMaster;

  static std::uint32_t inDelayTicks(const config::SystemConfig& c) {
    return c.delaySlaveToMasterTicks();
  }
  static double inDelayS(const config::SystemConfig& c) { return c.delay_slave_to_master_s; }

  static void fillTelemetry(const Policy::Side::Telemetry& t, msg::Telemetry& m) {
    dds::put(t.position_hat_m, m.position_hat_m());
    dds::put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
    dds::put(t.human_force_hat_N, m.force_hat_N());
    dds::put(t.env_force_hat_delayed_N, m.peer_force_N());
    dds::put(t.command_N, m.command_N());
    m.sliding_variable().fill(0.0);
  }
};

struct SlaveWire {
  using Policy = control::SlavePolicy;
  using OutWire = msg::SlaveState;
  using OutWirePubSub = msg::SlaveStatePubSubType;
  using InWire = msg::MasterState;
  using InWirePubSub = msg::MasterStatePubSubType;
  using OutBatchPubSub = msg::SlaveStateBatchPubSubType;
  using InBatchPubSub = msg::MasterStateBatchPubSubType;
  static constexpr hw::Side kSide = hw::Side::kSlave;
  static constexpr msg::Role kRole = msg::Role::SLAVE;
  static constexpr const char* kName = "slave";
  static constexpr const char* kProcess = "slave_node";
  static constexpr const char* kPeer = "master_node";
  static constexpr dds::topics::SideTopics kOut = dds::topics::kSlave;
  static constexpr dds::topics::SideTopics kIn = dds::topics::kMaster;
  static constexpr telemetry::CsvColumns kColumns = telemetry::CsvColumns::kSlave;

  static std::uint32_t inDelayTicks(const config::SystemConfig& c) {
    return c.delayMasterToSlaveTicks();
  }
  static double inDelayS(const config::SystemConfig& c) { return c.delay_master_to_slave_s; }

  static void fillTelemetry(const Policy::Side::Telemetry& t, msg::Telemetry& m) {
    dds::put(t.position_hat_m, m.position_hat_m());
    dds::put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
    dds::put(t.env_force_hat_N, m.force_hat_N());
    m.peer_force_N().fill(0.0);
    dds::put(t.master_position_hat_delayed_m, m.reference_position_m());
    dds::put(t.command_N, m.command_N());
    dds::put(t.sliding_variable, m.sliding_variable());
  }
};

/// A received peer sample and when it arrived (this host's CLOCK_MONOTONIC).
template <class W>
struct Inbound {
  typename W::InWire sample;
  std::int64_t arrival_ns = 0;
};

}  // namespace teleop::runtime
