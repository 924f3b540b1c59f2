// The DDS contract in one place: topic names and the QoS profile names of config/fastdds/qos.xml,
// used by the nodes, teleop_record and the test tools alike. No Fast DDS headers: a constant
// here is a string, and nothing else depends on the middleware.
#pragma once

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
inline constexpr const char* kTelemetryBatchWriter = "telemetry_batch_writer";
inline constexpr const char* kTelemetryBatchReader = "telemetry_batch_reader";
inline constexpr const char* kStatusWriter = "status_writer";
inline constexpr const char* kStatusReader = "status_reader";
/// The participant profile every transport file (loopback.xml, lan.xml, ...) defines.
inline constexpr const char* kParticipant = "teleop_participant";

}  // namespace teleop::dds::profiles
