// The recorder: one DataReader per teleop topic; each listener only stamps the receive time and
// copies the sample into its topic's SPSC queue. One writer thread pops the queues, serializes
// each sample with its PubSubType exactly as on the wire (CDR with the encapsulation header) and
// appends it to the MCAP file, writing a chunk out at least every flush interval.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <sys/stat.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "record.hpp"
#include "teleop.h"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/shutdown_watchdog.hpp"
#include "teleop/dds/spsc_queue.hpp"
#include "teleop/mcap/writer.hpp"
#include "teleop/runtime/clock.hpp"
#include "teleop/runtime/stop_signal.hpp"
#include "teleopPubSubTypes.h"
#include "teleop_idl_text.hpp"

namespace teleop::record {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

/// MCAP log time: the receive time on CLOCK_REALTIME (ns since the Unix epoch).
std::uint64_t receiveTimeNs() {
  return static_cast<std::uint64_t>(teleop::runtime::clockNs(CLOCK_REALTIME));
}
using teleop::runtime::g_stop;
using teleop::runtime::installStopHandlers;
using teleop::runtime::monotonicNs;

std::uint64_t nonNegative(std::int64_t v) { return v < 0 ? 0 : static_cast<std::uint64_t>(v); }

std::string_view idlText() {
  return {reinterpret_cast<const char*>(generated::kIdlBytes), generated::kIdlSize};
}

const char* reliabilityName(fdds::ReliabilityQosPolicyKind k) {
  return k == fdds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT";
}
const char* durabilityName(fdds::DurabilityQosPolicyKind k) {
  switch (k) {
    case fdds::VOLATILE_DURABILITY_QOS:
      return "VOLATILE";
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS:
      return "TRANSIENT_LOCAL";
    case fdds::TRANSIENT_DURABILITY_QOS:
      return "TRANSIENT";
    case fdds::PERSISTENT_DURABILITY_QOS:
      return "PERSISTENT";
  }
  return "UNKNOWN";
}
const char* historyName(fdds::HistoryQosPolicyKind k) {
  return k == fdds::KEEP_ALL_HISTORY_QOS ? "KEEP_ALL" : "KEEP_LAST";
}

/// What the writer thread keeps per topic (its thread only).
struct Counts {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;                            ///< CDR payload bytes
  std::map<std::uint32_t, std::uint64_t> by_session;  ///< messages per sender session
};

/// A node's last finished Status (mode STOPPED, finished = true).
struct NodeFinal {
  bool seen = false;
  std::uint32_t session = 0;
  std::uint64_t state_published = 0;
  std::uint64_t telemetry_published = 0;
};

/// One recorded topic, type-erased for the writer thread.
class Topic {
 public:
  Topic(std::string name, std::string profile)
      : name_(std::move(name)), profile_(std::move(profile)) {}
  virtual ~Topic() = default;
  Topic(const Topic&) = delete;
  Topic& operator=(const Topic&) = delete;

  /// Writer thread: pops, serializes and writes at most `max` samples; returns how many.
  virtual std::size_t drain(mcap::Writer& writer, std::size_t max) = 0;
  /// Deletes the DataReader: no callback runs after this returns.
  virtual void stopReading() = 0;
  /// The reader's actual QoS, as channel metadata.
  [[nodiscard]] virtual std::map<std::string, std::string> qosMetadata() const = 0;
  [[nodiscard]] virtual const char* typeName() const = 0;
  /// Whether this topic's reader has matched a writer of the participant `peer`.
  [[nodiscard]] virtual bool matchedParticipant(const dds::ParticipantKey& peer) const = 0;
  /// Status topics: the participant and session of the last Status received.
  [[nodiscard]] virtual bool lastSender(dds::ParticipantKey& /*key*/,
                                        std::uint32_t& /*session*/) const {
    return false;
  }

  /// False for a batch topic: its ticks go to the per-tick topic's channel and counts.
  [[nodiscard]] virtual bool ownChannel() const { return true; }
  /// Samples dropped as malformed (batch topics: a bad tick count).
  [[nodiscard]] virtual std::uint64_t malformed() const { return 0; }

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const Counts& counts() const { return counts_; }
  [[nodiscard]] std::uint64_t overflow() const { return overflow_.load(); }
  void setChannel(std::uint16_t id) { channel_ = id; }
  [[nodiscard]] std::uint16_t channel() const { return channel_; }
  /// Writer thread: one message of `session` written on this topic's channel.
  void noteWritten(std::uint64_t bytes, std::uint32_t session) {
    ++counts_.messages;
    counts_.bytes += bytes;
    ++counts_.by_session[session];
  }

 protected:
  std::string name_;
  std::string profile_;
  std::uint16_t channel_ = 0;
  Counts counts_;
  std::atomic<std::uint64_t> overflow_{0};
};

template <class PubSub>
class TypedTopic final : public Topic {
 public:
  using Sample = typename PubSub::type;
  using OnStatus = std::function<void(const Topic&, const Sample&)>;

  TypedTopic(dds::Participant& participant, const std::string& name, const std::string& profile,
             std::size_t capacity, OnStatus on_written = {})
      : Topic(name, profile),
        queue_(capacity),
        payload_(type_.m_typeSize),
        on_written_(std::move(on_written)) {
    reader_ = std::make_unique<dds::Reader<PubSub>>(
        participant, name, profile,
        [this](const Sample& s, const fdds::SampleInfo& info) { onSample(s, info); });
    // dds::Reader keeps its DataReader to itself; the subscriber finds it by topic name.
    data_reader_ = participant.subscriber()->lookup_datareader(name);
    if (data_reader_ == nullptr) throw dds::DdsError("cannot find the reader of '" + name + "'");
  }
  ~TypedTopic() override { TypedTopic::stopReading(); }
  TypedTopic(const TypedTopic&) = delete;
  TypedTopic& operator=(const TypedTopic&) = delete;

  std::size_t drain(mcap::Writer& writer, std::size_t max) override {
    std::size_t n = 0;
    while (n < max && queue_.pop(out_)) {
      payload_.length = 0;
      payload_.pos = 0;
      if (!type_.serialize(&out_.sample, &payload_)) {
        throw std::runtime_error("cannot serialize a sample of " + name_);
      }
      writer.write(channel_, out_.sequence, out_.log_time_ns, out_.publish_time_ns, payload_.data,
                   payload_.length);
      noteWritten(payload_.length, out_.sample.session());
      if (on_written_) on_written_(*this, out_.sample);
      ++n;
    }
    return n;
  }

  void stopReading() override {
    reader_.reset();
    data_reader_ = nullptr;
  }

  [[nodiscard]] std::map<std::string, std::string> qosMetadata() const override {
    const fdds::DataReaderQos qos = data_reader_->get_qos();
    return {
        {"dds_type", type_.getName()},
        {"qos_profile", profile_},
        {"reliability", reliabilityName(qos.reliability().kind)},
        {"durability", durabilityName(qos.durability().kind)},
        {"history", historyName(qos.history().kind)},
        {"history_depth", std::to_string(qos.history().depth)},
        {"max_samples", std::to_string(qos.resource_limits().max_samples)},
    };
  }
  [[nodiscard]] const char* typeName() const override { return type_.getName(); }
  [[nodiscard]] bool matchedParticipant(const dds::ParticipantKey& peer) const override {
    return reader_ != nullptr && reader_->matchedParticipant(peer);
  }
  [[nodiscard]] bool lastSender(dds::ParticipantKey& key, std::uint32_t& session) const override {
    const std::lock_guard<std::mutex> lock(sender_mutex_);
    key = sender_key_;
    session = sender_session_;
    return sender_known_;
  }

 private:
  struct Item {
    Sample sample;
    std::uint64_t log_time_ns = 0;
    std::uint64_t publish_time_ns = 0;
    std::uint32_t sequence = 0;
  };

  // Middleware thread: stamp, copy, hand over. Nothing else.
  void onSample(const Sample& s, const fdds::SampleInfo& info) {
    in_.log_time_ns = receiveTimeNs();
    if constexpr (std::is_same_v<Sample, msg::Status>) {
      in_.publish_time_ns = nonNegative(info.source_timestamp.to_ns());  // Status has no stamp
    } else {
      in_.publish_time_ns = nonNegative(s.stamp_ns());
    }
    in_.sequence = info.sample_identity.sequence_number().low;  // the DDS writer's counter
    if constexpr (std::is_same_v<Sample, msg::Status>) {
      const std::lock_guard<std::mutex> lock(sender_mutex_);  // status rate: a few per second
      sender_key_ = dds::participantOf(info.publication_handle);
      sender_session_ = s.session();
      sender_known_ = true;
    }
    in_.sample = s;
    if (!queue_.push(in_)) overflow_.fetch_add(1, std::memory_order_relaxed);
  }

  PubSub type_;  // serialization on the writer thread (not the instance the participant holds)
  dds::SpscQueue<Item> queue_;
  Item in_;   // listener scratch
  Item out_;  // writer scratch
  SerializedPayload_t payload_;
  OnStatus on_written_;
  std::unique_ptr<dds::Reader<PubSub>> reader_;
  fdds::DataReader* data_reader_ = nullptr;
  mutable std::mutex sender_mutex_;
  dds::ParticipantKey sender_key_{};
  std::uint32_t sender_session_ = 0;
  bool sender_known_ = false;
};

/// A lock-step batch topic (teleop/<side>_state_batch, _telemetry_batch; idl/teleop.idl): each
/// batch is unpacked and its ticks recorded as MasterState/SlaveState/Telemetry messages on the
/// per-tick topic's channel, so a recording reads the same whichever clock the nodes ran on.
/// Per tick: log_time = the batch's receive time, publish_time = the tick's stamp_ns, sequence
/// = its seq + 1 (low 32 bits; a per-tick writer's first sample is 1 too). A batch with a bad
/// tick count is dropped and counted (`malformed`).
/// Unlike the per-tick topics, a full queue makes the listener wait: the reader then stops
/// acknowledging, the nodes' KEEP_ALL writers wait, and lock-step slows down to what the
/// recorder can write instead of losing samples (real time cannot wait, lock-step can).
template <class BatchPubSub, class TickPubSub>
class BatchTopic final : public Topic {
 public:
  using Batch = typename BatchPubSub::type;

  BatchTopic(dds::Participant& participant, const std::string& name, const std::string& profile,
             std::size_t capacity, Topic& ticks_topic)
      : Topic(name, profile),
        ticks_topic_(ticks_topic),
        queue_(capacity),
        payload_(tick_type_.m_typeSize) {
    reader_ = std::make_unique<dds::Reader<BatchPubSub>>(
        participant, name, profile,
        [this](const Batch& b, const fdds::SampleInfo&) { onBatch(b); });
  }
  ~BatchTopic() override { BatchTopic::stopReading(); }
  BatchTopic(const BatchTopic&) = delete;
  BatchTopic& operator=(const BatchTopic&) = delete;

  [[nodiscard]] bool ownChannel() const override { return false; }

  std::size_t drain(mcap::Writer& writer, std::size_t max) override {
    std::size_t n = 0;
    while (n < max && queue_.pop(out_)) {
      if (!dds::validCount(out_.batch)) {
        ++malformed_;
        continue;
      }
      for (std::size_t i = 0; i < out_.batch.count(); ++i) {
        auto& tick = out_.batch.ticks()[i];
        payload_.length = 0;
        payload_.pos = 0;
        if (!tick_type_.serialize(&tick, &payload_)) {
          throw std::runtime_error("cannot serialize a tick of " + name_);
        }
        writer.write(ticks_topic_.channel(), static_cast<std::uint32_t>(tick.seq() + 1),
                     out_.log_time_ns, nonNegative(tick.stamp_ns()), payload_.data,
                     payload_.length);
        ticks_topic_.noteWritten(payload_.length, tick.session());
      }
      ++n;
    }
    return n;
  }

  void stopReading() override {
    stopping_.store(true);
    reader_.reset();
  }
  [[nodiscard]] std::map<std::string, std::string> qosMetadata() const override { return {}; }
  [[nodiscard]] const char* typeName() const override { return batch_type_.getName(); }
  [[nodiscard]] bool matchedParticipant(const dds::ParticipantKey& peer) const override {
    return reader_ != nullptr && reader_->matchedParticipant(peer);
  }
  [[nodiscard]] std::uint64_t malformed() const override { return malformed_; }

 private:
  struct Item {
    Batch batch;
    std::uint64_t log_time_ns = 0;
  };

  // Middleware thread: stamp, copy, hand over; wait while the writer thread catches up.
  void onBatch(const Batch& b) {
    in_.log_time_ns = receiveTimeNs();
    in_.batch = b;
    while (!queue_.push(in_)) {
      if (stopping_.load()) {  // the ticks are lost, not the one sample
        overflow_.fetch_add(dds::validCount(b) ? b.count() : 1U, std::memory_order_relaxed);
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  Topic& ticks_topic_;
  BatchPubSub batch_type_;
  TickPubSub tick_type_;
  dds::SpscQueue<Item> queue_;
  Item in_;
  Item out_;
  SerializedPayload_t payload_;
  std::uint64_t malformed_ = 0;
  std::atomic<bool> stopping_{false};
  std::unique_ptr<dds::Reader<BatchPubSub>> reader_;
};

const char* modeName(msg::Mode m) {
  switch (m) {
    case msg::Mode::WAITING_FOR_PEER:
      return "WAITING_FOR_PEER";
    case msg::Mode::READY:
      return "READY";
    case msg::Mode::RUNNING:
      return "RUNNING";
    case msg::Mode::SAFE:
      return "SAFE";
    case msg::Mode::STOPPED:
      return "STOPPED";
  }
  return "?";
}

std::string megabytes(std::uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

class Recorder {
 public:
  Recorder(const RecordOptions& o, dds::Participant& participant, mcap::Writer& writer)
      : opt_(o),
        writer_(writer),
        ready_writer_(participant, "teleop/recorder_status", "status_writer") {
    const std::size_t cap = o.queue_capacity;
    auto on_status = [this](const Topic& t, const msg::Status& s) { onStatus(t, s); };
    topics_.push_back(std::make_unique<TypedTopic<msg::MasterStatePubSubType>>(
        participant, kMasterState, "state_reader", cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::SlaveStatePubSubType>>(
        participant, kSlaveState, "state_reader", cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, kMasterTelemetry, "telemetry_reader", cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, kSlaveTelemetry, "telemetry_reader", cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, kMasterStatus, "status_reader", 1024, on_status));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, kSlaveStatus, "status_reader", 1024, on_status));
    // Lock-step's batches of up to 32 ticks, recorded tick by tick on the channels above. A QoS
    // file from before the batch profiles (--dds-qos) still records real-time runs.
    if (batchProfiles(participant)) {
      topics_.push_back(
          std::make_unique<BatchTopic<msg::MasterStateBatchPubSubType, msg::MasterStatePubSubType>>(
              participant, kMasterStateBatch, "state_batch_reader", kBatchQueue, *topics_[0]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::SlaveStateBatchPubSubType, msg::SlaveStatePubSubType>>(
              participant, kSlaveStateBatch, "state_batch_reader", kBatchQueue, *topics_[1]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
              participant, kMasterTelemetryBatch, "telemetry_batch_reader", kBatchQueue,
              *topics_[2]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
              participant, kSlaveTelemetryBatch, "telemetry_batch_reader", kBatchQueue,
              *topics_[3]));
    } else {
      std::fprintf(stderr,
                   "teleop_record: warning: the QoS profiles have no data_reader "
                   "'state_batch_reader' or 'telemetry_batch_reader': lock-step runs are not "
                   "recorded (copy them from config/fastdds/qos.xml)\n");
    }

    // "omgidl" schemas: the fully qualified type name, the whole IDL text as data.
    std::map<std::string, std::uint16_t> schema_ids;
    for (auto& t : topics_) {
      if (!t->ownChannel()) continue;
      auto it = schema_ids.find(t->typeName());
      if (it == schema_ids.end()) {
        it =
            schema_ids.emplace(t->typeName(), writer_.addSchema(t->typeName(), "omgidl", idlText()))
                .first;
      }
      std::map<std::string, std::string> metadata = t->qosMetadata();
      if (t->name().find("_status") == std::string::npos) {
        metadata["lockstep_topic"] = t->name() + "_batch";  // lock-step's ticks come from there
      }
      t->setChannel(writer_.addChannel(it->second, t->name(), "cdr", metadata));
    }
  }

  [[nodiscard]] std::size_t topicCount() const { return topics_.size(); }

  /// Runs until a stop condition; returns after the last sample is written (file not closed).
  void run() {
    const std::int64_t start = monotonicNs();
    std::thread thread([this] { writerThread(); });
    const std::int64_t limit =
        opt_.duration_s > 0.0 ? start + std::llround(opt_.duration_s * 1e9) : INT64_MAX;
    std::int64_t next_announce = start;
    while (!g_stop.load() && !done_.load() && monotonicNs() < limit) {
      if (monotonicNs() >= next_announce) {
        announceReady();
        next_announce = monotonicNs() + 50'000'000;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (g_stop.load()) {
      reason_ = "stopped by signal";
    } else if (done_.load()) {
      reason_ = failed_.load() ? "stopped by an error" : done_reason_;
    } else {
      reason_ = "duration reached";
    }
    // No callback after this; then the writer thread writes what is queued and exits.
    for (auto& t : topics_) t->stopReading();
    finish_.store(true);
    thread.join();
    elapsed_s_ = static_cast<double>(monotonicNs() - start) * 1e-9;
    if (failed_.load()) throw std::runtime_error(error_);
  }

  /// The loss check and the summary; returns the exit code.
  int report(std::uint64_t file_bytes) const {
    std::uint64_t messages = 0;
    std::uint64_t bytes = 0;
    for (const auto& t : topics_) {
      messages += t->counts().messages;
      bytes += t->counts().bytes;
    }
    std::fprintf(stderr,
                 "teleop_record: %s after %.1f s: %" PRIu64
                 " messages, %s of CDR payload, %s file %s\n",
                 reason_.c_str(), elapsed_s_, messages, megabytes(bytes).c_str(),
                 megabytes(file_bytes).c_str(), opt_.out_path.c_str());
    for (const auto& t : topics_) {
      if (!t->ownChannel()) continue;
      std::fprintf(stderr, "teleop_record:   %-24s %8" PRIu64 " messages %10" PRIu64 " bytes\n",
                   t->name().c_str(), t->counts().messages, t->counts().bytes);
    }
    bool loss = false;
    std::uint64_t overflow = 0;
    for (const auto& t : topics_) overflow += t->overflow();
    if (overflow > 0) {
      loss = true;
      std::fprintf(stderr, "teleop_record: LOSS: %" PRIu64 " samples dropped by full queues\n",
                   overflow);
    }
    for (const auto& t : topics_) {
      if (t->malformed() > 0) {
        std::fprintf(stderr,
                     "teleop_record: warning: %" PRIu64
                     " batches on %s with a bad tick count, not recorded\n",
                     t->malformed(), t->name().c_str());
      }
    }
    std::fprintf(
        stderr,
        "teleop_record: loss check (expected: the counts in each node's finished Status):\n");
    bool checked = false;
    for (std::size_t role = 0; role < 2; ++role) {
      const NodeFinal& f = finals_[role];
      const char* node = role == 0 ? "master_node" : "slave_node";
      const char* topics[2] = {role == 0 ? kMasterState : kSlaveState,
                               role == 0 ? kMasterTelemetry : kSlaveTelemetry};
      if (!f.seen) {
        std::fprintf(stderr, "teleop_record:   %-24s not checked: no finished Status from %s\n",
                     topics[0], node);
        std::fprintf(stderr, "teleop_record:   %-24s not checked: no finished Status from %s\n",
                     topics[1], node);
        continue;
      }
      const std::uint64_t expected[2] = {f.state_published, f.telemetry_published};
      for (int k = 0; k < 2; ++k) {
        const std::uint64_t got = recorded(topics[k], f.session);
        const bool ok = got == expected[k];
        loss = loss || !ok;
        checked = true;
        std::fprintf(stderr,
                     "teleop_record:   %-24s expected %8" PRIu64 " recorded %8" PRIu64
                     " (session %08x)  %s\n",
                     topics[k], expected[k], got, f.session, ok ? "ok" : "LOSS");
      }
    }
    if (loss) {
      std::fprintf(stderr, "teleop_record: loss check FAILED\n");
      return kExitFailure;
    }
    std::fprintf(stderr, checked ? "teleop_record: loss check passed: nothing lost\n"
                                 : "teleop_record: loss check not possible (no finished Status)\n");
    return kExitOk;
  }

 private:
  static bool batchProfiles(const dds::Participant& participant) {
    return participant.hasReaderProfile("state_batch_reader") &&
           participant.hasReaderProfile("telemetry_batch_reader");
  }

  static std::size_t roleOf(const Topic& t) { return t.name() == kMasterStatus ? 0 : 1; }

  /// For each node whose state and telemetry writers our readers have matched (known from its
  /// Status's sender), says READY for its session on teleop/recorder_status: a node started
  /// with --wait-for-recorder holds tick 0 until then. Repeated, since the topic keeps one.
  void announceReady() {
    for (std::size_t role = 0; role < 2; ++role) {
      dds::ParticipantKey key{};
      std::uint32_t session = 0;
      if (!topics_[4 + role]->lastSender(key, session)) continue;
      // A node writes per tick (real time) or in batches (lock-step): either.
      const auto matched = [&](std::size_t i) {
        return topics_[i]->matchedParticipant(key) ||
               (topics_.size() > kFirstBatchTopic + i &&
                topics_[kFirstBatchTopic + i]->matchedParticipant(key));
      };
      if (!matched(role) || !matched(2 + role)) continue;
      msg::Status ready;
      ready.role(role == 0 ? msg::Role::MASTER : msg::Role::SLAVE);
      ready.mode(msg::Mode::READY);
      ready.session(session);
      ready_writer_.write(ready);
    }
  }

  // Writer thread (called from TypedTopic::drain).
  void onStatus(const Topic& t, const msg::Status& s) {
    const std::size_t role = roleOf(t);
    if (seen_session_[role] != s.session()) {
      // A new node session. Its per-tick writers and our readers may still be matching:
      // announceReady() tells a node started with --wait-for-recorder when they have.
      seen_session_[role] = s.session();
      std::fprintf(stderr, "%steleop_record: %s seen: session %08x, mode %s\n",
                   status_printed_ ? "\n" : "", role == 0 ? "master_node" : "slave_node",
                   s.session(), modeName(s.mode()));
    }
    if (s.mode() != msg::Mode::STOPPED || !s.finished()) return;
    NodeFinal& f = finals_[role];
    f.seen = true;
    f.session = s.session();
    f.state_published = s.state_published();
    f.telemetry_published = s.telemetry_published();
  }

  [[nodiscard]] std::uint64_t recorded(const char* topic, std::uint32_t session) const {
    for (const auto& t : topics_) {
      if (t->name() != topic) continue;
      const auto it = t->counts().by_session.find(session);
      return it == t->counts().by_session.end() ? 0 : it->second;
    }
    return 0;
  }

  /// Both nodes finished and every sample they counted is in the file.
  [[nodiscard]] bool allReceived() const {
    if (!finals_[0].seen || !finals_[1].seen) return false;
    for (std::size_t role = 0; role < 2; ++role) {
      const NodeFinal& f = finals_[role];
      if (recorded(role == 0 ? kMasterState : kSlaveState, f.session) != f.state_published ||
          recorded(role == 0 ? kMasterTelemetry : kSlaveTelemetry, f.session) !=
              f.telemetry_published) {
        return false;
      }
    }
    return true;
  }

  void statusLine(double t_s) {
    std::uint64_t bytes = 0;
    for (const auto& tp : topics_) bytes += tp->counts().bytes;
    const auto n = [&](std::size_t i) { return topics_[i]->counts().messages; };
    std::fprintf(stderr,
                 "\rteleop_record: t %6.1f s  master/slave: state %" PRIu64 "/%" PRIu64
                 "  telemetry %" PRIu64 "/%" PRIu64 "  status %" PRIu64 "/%" PRIu64 "  %s   ",
                 t_s, n(0), n(1), n(2), n(3), n(4), n(5), megabytes(bytes).c_str());
    status_printed_ = true;
  }

  void writerThread() {
    try {
      const std::int64_t start = monotonicNs();
      const std::int64_t flush_every = std::llround(opt_.flush_interval_s * 1e9);
      const std::int64_t status_every = std::llround(opt_.status_interval_s * 1e9);
      const std::int64_t settle = std::llround(opt_.settle_s * 1e9);
      std::int64_t next_flush = start + flush_every;
      std::int64_t next_status = start + status_every;
      std::int64_t last_sample = start;
      while (true) {
        // finish_ is read before draining: once set, no callback pushes any more, so a drain
        // that then finds every queue empty has written everything.
        const bool finishing = finish_.load();
        std::size_t n = 0;
        for (auto& t : topics_) n += t->drain(writer_, 256);
        const std::int64_t now = monotonicNs();
        if (n > 0) last_sample = now;
        if (now >= next_flush) {
          writer_.flushChunk();  // bounds what a killed recorder loses to one interval
          next_flush = now + flush_every;
        }
        if (!opt_.quiet && now >= next_status) {
          statusLine(static_cast<double>(now - start) * 1e-9);
          next_status = now + status_every;
        }
        if (n > 0) continue;
        if (finishing) break;
        if (!done_.load() && finals_[0].seen && finals_[1].seen) {
          if (allReceived()) {
            done_reason_ = "both nodes finished, everything they published recorded";
            done_.store(true);
          } else if (now - last_sample > settle) {
            done_reason_ = "both nodes finished, nothing more arrived";
            done_.store(true);
          }
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      if (!opt_.quiet) statusLine(static_cast<double>(monotonicNs() - start) * 1e-9);
    } catch (const std::exception& e) {
      error_ = e.what();
      failed_.store(true);
      done_.store(true);
    }
    if (status_printed_) std::fputc('\n', stderr);
  }

  const RecordOptions& opt_;
  mcap::Writer& writer_;
  dds::Writer<msg::StatusPubSubType> ready_writer_;  // teleop/recorder_status
  // master/slave: state, telemetry, status, state batches (kFirstBatchTopic)
  std::vector<std::unique_ptr<Topic>> topics_;
  static constexpr std::size_t kFirstBatchTopic = 6;  // then in the order of topics 0..3
  static constexpr std::size_t kBatchQueue = 64;      // batches: 2048 ticks per topic
  std::array<NodeFinal, 2> finals_{};
  std::array<std::uint32_t, 2> seen_session_{};  // writer thread; read by report() after the join
  std::atomic<bool> done_{false};
  std::atomic<bool> finish_{false};
  std::atomic<bool> failed_{false};
  std::string done_reason_;
  std::string error_;
  std::string reason_;
  double elapsed_s_ = 0.0;
  bool status_printed_ = false;
};

std::uint64_t fileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
}

}  // namespace

int runRecorder(const RecordOptions& o) {
  installStopHandlers();
  try {
    dds::configureMiddlewareLog();
    dds::loadProfiles(o.dds_qos.empty() ? TELEOP_DDS_CONFIG_DIR "/qos.xml" : o.dds_qos);
    // Default: loopback.xml's transport, announced every 100 ms (recorder_loopback.xml).
    dds::loadProfiles(o.dds_profile.empty() ? TELEOP_RECORD_DIR "/recorder_loopback.xml"
                                            : o.dds_profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_record: %s\n", e.what());
    return kExitBadInput;
  }

  mcap::Writer writer;
  try {
    mcap::WriterOptions wo;
    wo.library = "teleop_record (teleop-mcap)";
    wo.compression = o.compression;
    wo.chunk_size = o.chunk_size;
    writer.open(o.out_path, wo);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_record: %s\n", e.what());
    return kExitBadInput;
  }

  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<dds::Participant> participant;
  try {
    const std::string profile = !o.participant_profile.empty() ? o.participant_profile
                                : o.dds_profile.empty()        ? "teleop_record_participant"
                                                               : "teleop_participant";
    participant = std::make_unique<dds::Participant>(o.domain, profile, "teleop_record");
    recorder = std::make_unique<Recorder>(o, *participant, writer);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_record: %s\n", e.what());
    recorder.reset();
    participant.reset();
    try {
      writer.close();
    } catch (const std::exception&) {  // the DDS problem is the one to report
    }
    std::remove(o.out_path.c_str());  // nothing was recorded
    return kExitBadInput;
  }
  // Tests and scripts wait for this line before starting the nodes.
  std::fprintf(stderr, "teleop_record: ready: recording %zu topics on DDS domain %u to %s\n",
               recorder->topicCount(), o.domain, o.out_path.c_str());
  try {
    recorder->run();
    writer.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_record: %s\n", e.what());
    return kExitFailure;
  }
  const int rc = recorder->report(fileSize(o.out_path));
  dds::armShutdownWatchdog("teleop_record", rc);  // the file is closed and the result said
  recorder.reset();
  participant.reset();
  return rc;
}

}  // namespace teleop::record
