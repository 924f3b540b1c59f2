// SPDX-License-Identifier: Apache-2.0
// The DDS contract in one place: topic names and the QoS profile names of config/fastdds/qos.xml,
// used by the nodes, teleop_record and the test tools alike. No Fast DDS headers: a constant
// here is a string, and nothing else depends on the middleware.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "teleop/config/dds_naming.hpp"
#include "teleop/config/pair_name.hpp"

namespace teleop::dds::topics {

// Per tick in real time (one sample per control period).
inline constexpr const char* kMasterState = "teleop/master_state";
inline constexpr const char* kSlaveState = "teleop/slave_state";
inline constexpr const char* kMasterTelemetry = "teleop/master_telemetry";
inline constexpr const char* kSlaveTelemetry = "teleop/slave_telemetry";
// On change (and at 10 Hz while running): mode, session, counts, the start time.
inline constexpr const char* kMasterStatus = "teleop/master_status";
inline constexpr const char* kSlaveStatus = "teleop/slave_status";
inline constexpr const char* kRecorderStatus = "teleop/recorder_status";
// The operator's run-time controls of a task-space pair (teleop_ctl -> master_node).
inline constexpr const char* kOperatorCommand = "teleop/operator_command";
/// Lock-step carries up to kMaxBatchTicks ticks per sample on "<per-tick topic>_batch".
inline constexpr const char* kBatchSuffix = "_batch";
inline constexpr const char* kMasterStateBatch = "teleop/master_state_batch";
inline constexpr const char* kSlaveStateBatch = "teleop/slave_state_batch";
inline constexpr const char* kMasterTelemetryBatch = "teleop/master_telemetry_batch";
inline constexpr const char* kSlaveTelemetryBatch = "teleop/slave_telemetry_batch";

/// A pair's topics are published and subscribed in the DDS partition kPairPartitionPrefix +
/// its name (teleop/config/pair_name.hpp), so pairs sharing a domain never match each other's
/// endpoints; DDS Security permissions grant exactly this partition. A recorder of every pair
/// subscribes in kAllPairsPartition (a DDS partition wildcard).
inline constexpr const char* kPairPartitionPrefix = "teleop.pair.";
inline constexpr const char* kAllPairsPartition = "teleop.pair.*";

/// The topics of one side, for code that is written once for both.
struct SideTopics {
  const char* state;
  const char* state_batch;
  const char* telemetry;
  const char* telemetry_batch;
  const char* status;
};
inline constexpr SideTopics kMaster{kMasterState, kMasterStateBatch, kMasterTelemetry,
                                    kMasterTelemetryBatch, kMasterStatus};
inline constexpr SideTopics kSlave{kSlaveState, kSlaveStateBatch, kSlaveTelemetry,
                                   kSlaveTelemetryBatch, kSlaveStatus};

/// Every topic above, for code that must recognise one by name.
inline constexpr const char* kAll[] = {
    kMasterState,     kSlaveState,           kMasterTelemetry,     kSlaveTelemetry,
    kMasterStatus,    kSlaveStatus,          kRecorderStatus,      kMasterStateBatch,
    kSlaveStateBatch, kMasterTelemetryBatch, kSlaveTelemetryBatch, kOperatorCommand};

/// ROS 2 naming (teleop/config/dds_naming.hpp). rmw_fastrtps and rmw_cyclonedds put a ROS
/// topic "/a/b" on the DDS topic "rt/a/b" and use no partitions; the pair becomes a namespace
/// instead, left out for the default pair so its topics are the plain /teleop/master_state.
inline constexpr const char* kRos2TopicPrefix = "rt/";

/// The ROS 2 name of `topic` for `pair`: "/teleop/master_state", "/<pair>/teleop/master_state".
[[nodiscard]] inline std::string ros2TopicName(const std::string& pair, const char* topic) {
  const bool ns = !pair.empty() && pair != config::kDefaultPair;
  return "/" + (ns ? pair + "/" : std::string()) + topic;
}

/// The DDS topic name of `topic` (one of the above) for `pair` in naming `n`: `topic` itself
/// (native; the pair is the partition), or "rt" + ros2TopicName (ROS 2).
[[nodiscard]] inline std::string wireTopic(config::DdsNaming n, const std::string& pair,
                                           const char* topic) {
  if (n == config::DdsNaming::kNative) return topic;
  return std::string(kRos2TopicPrefix) + ros2TopicName(pair, topic).substr(1);
}

/// The pair of a ROS 2-named DDS topic of ours ("rt/teleop/master_state": the default pair,
/// "rt/<pair>/teleop/master_state": <pair>); nothing for any other name (a foreign topic, a
/// name that is no valid pair). What a recorder of every pair learns from discovery.
[[nodiscard]] inline std::optional<std::string> pairOfRos2Topic(std::string_view wire) {
  const std::string_view prefix = kRos2TopicPrefix;
  if (wire.size() > 256 || wire.substr(0, prefix.size()) != prefix) return std::nullopt;
  wire.remove_prefix(prefix.size());
  for (const char* t : kAll) {
    const std::string_view topic = t;
    if (wire == topic) return std::string(config::kDefaultPair);
    if (wire.size() < topic.size() + 2 || wire.substr(wire.size() - topic.size()) != topic ||
        wire[wire.size() - topic.size() - 1] != '/') {
      continue;
    }
    const std::string pair(wire.substr(0, wire.size() - topic.size() - 1));
    if (!config::validPairName(pair) || !config::ros2PairProblem(pair).empty()) return std::nullopt;
    return pair;
  }
  return std::nullopt;
}

/// The ROS 2 interface name of a ROS 2 DDS type name, as ROS 2 tools, MCAP's ros2 profile and
/// Foxglove write it: "teleop_msgs::msg::dds_::MasterState_" -> "teleop_msgs/msg/MasterState".
/// Any other name is returned unchanged.
[[nodiscard]] inline std::string ros2InterfaceName(std::string_view dds_type) {
  const std::string_view mid = "::msg::dds_::";
  const std::size_t at = dds_type.find(mid);
  if (at == std::string_view::npos || dds_type.empty() || dds_type.back() != '_') {
    return std::string(dds_type);
  }
  const std::string_view name =
      dds_type.substr(at + mid.size(), dds_type.size() - at - mid.size() - 1);
  return std::string(dds_type.substr(0, at)) + "/msg/" + std::string(name);
}

}  // namespace teleop::dds::topics

namespace teleop::dds::profiles {

// data_writer / data_reader profiles in config/fastdds/qos.xml.
inline constexpr const char* kStateWriter = "state_writer";
inline constexpr const char* kStateReader = "state_reader";
inline constexpr const char* kStateReaderRealtime = "state_reader_realtime";
inline constexpr const char* kStateBatchWriter = "state_batch_writer";
inline constexpr const char* kStateBatchReader = "state_batch_reader";
inline constexpr const char* kTelemetryWriter = "telemetry_writer";
inline constexpr const char* kTelemetryReader = "telemetry_reader";
inline constexpr const char* kTelemetryReaderLatest = "telemetry_reader_latest";
inline constexpr const char* kTelemetryBatchWriter = "telemetry_batch_writer";
inline constexpr const char* kTelemetryBatchReader = "telemetry_batch_reader";
inline constexpr const char* kStatusWriter = "status_writer";
inline constexpr const char* kStatusReader = "status_reader";
inline constexpr const char* kCommandWriter = "command_writer";
inline constexpr const char* kCommandReader = "command_reader";
/// The participant profile every transport file (loopback.xml, lan.xml, ...) defines.
inline constexpr const char* kParticipant = "teleop_participant";

}  // namespace teleop::dds::profiles
