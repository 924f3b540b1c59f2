// SPDX-License-Identifier: Apache-2.0
// The recorder's per-topic part: one DataReader per teleop topic, whose listener only stamps the
// receive time and copies the sample into the topic's SPSC queue, and the writer thread's side
// of it (drain: serialize exactly as on the wire, append to the MCAP file, count per session).
// recorder.cpp owns the topics, the run and the loss check.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>

#include "live_feed.hpp"
#include "teleop.h"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/spsc_queue.hpp"
#include "teleop/mcap/writer.hpp"
#include "teleop/runtime/clock.hpp"
#include "tool_frames.hpp"

namespace teleop::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

/// MCAP log time: the receive time on CLOCK_REALTIME (ns since the Unix epoch).
inline std::uint64_t receiveTimeNs() {
  return static_cast<std::uint64_t>(teleop::runtime::clockNs(CLOCK_REALTIME));
}

inline std::uint64_t nonNegative(std::int64_t v) {
  return v < 0 ? 0 : static_cast<std::uint64_t>(v);
}

inline const char* reliabilityName(fdds::ReliabilityQosPolicyKind k) {
  return k == fdds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT";
}
inline const char* durabilityName(fdds::DurabilityQosPolicyKind k) {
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
inline const char* historyName(fdds::HistoryQosPolicyKind k) {
  return k == fdds::KEEP_ALL_HISTORY_QOS ? "KEEP_ALL" : "KEEP_LAST";
}

/// What the writer thread keeps per topic (its thread only).
struct Counts {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;                            ///< CDR payload bytes
  std::map<std::uint32_t, std::uint64_t> by_session;  ///< messages per sender session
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
  /// The largest serialized sample of this topic's channel, in bytes.
  [[nodiscard]] virtual std::size_t maxPayload() const { return 0; }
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
  /// The live view's channel of this topic (--serve); without, nothing is offered.
  void setLive(live::LiveFeed* feed, std::uint32_t channel) {
    live_ = feed;
    live_channel_ = channel;
  }
  /// Telemetry topics: the pair's tool frames each written sample feeds (null: none).
  void setFrames(ToolFrames* frames) { frames_ = frames; }
  [[nodiscard]] ToolFrames* frames() const { return frames_; }
  /// Writer thread: a written message, offered to the live view (never blocks).
  void offerLive(std::uint64_t log_time_ns, const std::uint8_t* data, std::size_t size) {
    if (live_ != nullptr) {
      // Rate-limited on the receive time: the time a viewer plots the samples at.
      live_->offer(live_channel_, log_time_ns, static_cast<std::int64_t>(log_time_ns), data, size);
    }
  }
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
  live::LiveFeed* live_ = nullptr;
  std::uint32_t live_channel_ = 0;
  ToolFrames* frames_ = nullptr;
  Counts counts_;
  std::atomic<std::uint64_t> overflow_{0};
};

template <class PubSub>
class TypedTopic final : public Topic {
 public:
  using Sample = typename PubSub::type;
  using OnStatus = std::function<void(const Topic&, const Sample&)>;

  /// A reader on `subscriber` (one of participant's: the pair's partition).
  TypedTopic(dds::Participant& participant, fdds::Subscriber* subscriber, const std::string& name,
             const std::string& profile, std::size_t capacity, OnStatus on_written = {})
      : Topic(name, profile),
        type_(dds::makeWireType<PubSub>(participant.naming())),
        queue_(capacity),
        payload_(type_->m_typeSize),
        on_written_(std::move(on_written)) {
    reader_ = std::make_unique<dds::Reader<PubSub>>(
        participant, subscriber, name, profile,
        [this](const Sample& s, const fdds::SampleInfo& info) { onSample(s, info); });
    data_reader_ = reader_->get();
  }
  ~TypedTopic() override { TypedTopic::stopReading(); }
  TypedTopic(const TypedTopic&) = delete;
  TypedTopic& operator=(const TypedTopic&) = delete;

  std::size_t drain(mcap::Writer& writer, std::size_t max) override {
    std::size_t n = 0;
    while (n < max && queue_.pop(out_)) {
      payload_.length = 0;
      payload_.pos = 0;
      if (!type_->serialize(&out_.sample, &payload_)) {
        throw std::runtime_error("cannot serialize a sample of " + name_);
      }
      writer.write(channel_, out_.sequence, out_.log_time_ns, out_.publish_time_ns, payload_.data,
                   payload_.length);
      noteWritten(payload_.length, out_.sample.session());
      offerLive(out_.log_time_ns, payload_.data, payload_.length);
      if constexpr (std::is_same_v<Sample, msg::Telemetry>) {
        if (frames_ != nullptr) frames_->write(writer, out_.sample, out_.log_time_ns);
      }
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
        {"dds_type", type_->getName()},
        {"qos_profile", profile_},
        {"reliability", reliabilityName(qos.reliability().kind)},
        {"durability", durabilityName(qos.durability().kind)},
        {"history", historyName(qos.history().kind)},
        {"history_depth", std::to_string(qos.history().depth)},
        {"max_samples", std::to_string(qos.resource_limits().max_samples)},
    };
  }
  [[nodiscard]] const char* typeName() const override { return type_->getName(); }
  [[nodiscard]] std::size_t maxPayload() const override { return type_->m_typeSize; }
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

  // Serialization on the writer thread (not the instance the participant holds), in the
  // participant's naming: the payload is recorded as it was on the wire.
  std::unique_ptr<fdds::TopicDataType> type_;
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

  BatchTopic(dds::Participant& participant, fdds::Subscriber* subscriber, const std::string& name,
             const std::string& profile, std::size_t capacity, Topic& ticks_topic)
      : Topic(name, profile),
        ticks_topic_(ticks_topic),
        batch_type_(dds::makeWireType<BatchPubSub>(participant.naming())),
        tick_type_(dds::makeWireType<TickPubSub>(participant.naming())),
        queue_(capacity),
        payload_(tick_type_->m_typeSize) {
    reader_ = std::make_unique<dds::Reader<BatchPubSub>>(
        participant, subscriber, name, profile,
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
        if (!tick_type_->serialize(&tick, &payload_)) {
          throw std::runtime_error("cannot serialize a tick of " + name_);
        }
        writer.write(ticks_topic_.channel(), static_cast<std::uint32_t>(tick.seq() + 1),
                     out_.log_time_ns, nonNegative(tick.stamp_ns()), payload_.data,
                     payload_.length);
        ticks_topic_.noteWritten(payload_.length, tick.session());
        ticks_topic_.offerLive(out_.log_time_ns, payload_.data, payload_.length);
        if constexpr (std::is_same_v<typename TickPubSub::type, msg::Telemetry>) {
          if (ToolFrames* f = ticks_topic_.frames()) f->write(writer, tick, out_.log_time_ns);
        }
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
  [[nodiscard]] const char* typeName() const override { return batch_type_->getName(); }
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
  std::unique_ptr<fdds::TopicDataType> batch_type_;
  std::unique_ptr<fdds::TopicDataType> tick_type_;  // the ticks as the per-tick topic's
  dds::SpscQueue<Item> queue_;
  Item in_;
  Item out_;
  SerializedPayload_t payload_;
  std::uint64_t malformed_ = 0;
  std::atomic<bool> stopping_{false};
  std::unique_ptr<dds::Reader<BatchPubSub>> reader_;
};

}  // namespace teleop::record
