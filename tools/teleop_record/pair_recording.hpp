// SPDX-License-Identifier: Apache-2.0
// One pair's part of a recording: its readers, all on one subscriber in the pair's DDS
// partition (so every sample they take is known to be this pair's: SampleInfo does not carry
// the partition), its READY writer in the same partition (so only this pair's nodes hear it),
// the nodes' finished counts for its loss check, and its MCAP channels (metadata `pair`). In
// ROS 2 naming the pair is the namespace of the topics instead, which tells the pairs apart
// just as well, and the channels are ROS 2's (schemas.hpp).
// recorder.cpp owns the pairs, the run and the summary.
#pragma once

#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "record.hpp"
#include "recorder_topic.hpp"
#include "schemas.hpp"
#include "teleop.h"
#include "teleop/config/pair_name.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/topics.hpp"
#include "teleop/mcap/writer.hpp"
#include "teleopPubSubTypes.h"
#include "tool_frames.hpp"

namespace teleop::record {

/// A node's last finished Status (mode STOPPED, finished = true).
struct NodeFinal {
  bool seen = false;
  std::uint32_t session = 0;
  std::uint64_t state_published = 0;
  std::uint64_t telemetry_published = 0;
};

const char* modeName(msg::Mode m);

class PairRecording {
 public:
  /// Topic indexes: master/slave state, telemetry, status, then the batch topics (if any) in
  /// the order of the first four.
  static constexpr std::size_t kFirstBatchTopic = 6;
  static constexpr std::size_t kBatchQueue = 64;  // batches: 2048 ticks per topic

  PairRecording(const RecordOptions& o, dds::Participant& participant, std::string name,
                bool batches, bool& status_printed)
      : name_(std::move(name)),
        naming_(participant.naming()),
        partition_(naming_ == config::DdsNaming::kNative ? dds::pairPartition(name_) : ""),
        subscriber_(participant.makePairSubscriber(name_)),
        ready_writer_(participant, participant.makePairPublisher(name_),
                      dds::topics::kRecorderStatus, dds::profiles::kStatusWriter),
        status_printed_(status_printed) {
    namespace topics = dds::topics;
    namespace profiles = dds::profiles;
    const std::size_t cap = o.queue_capacity;
    auto on_status = [this](const Topic& t, const msg::Status& s) { onStatus(t, s); };
    auto* sub = subscriber_;
    topics_.push_back(std::make_unique<TypedTopic<msg::MasterStatePubSubType>>(
        participant, sub, topics::kMasterState, profiles::kStateReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::SlaveStatePubSubType>>(
        participant, sub, topics::kSlaveState, profiles::kStateReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, sub, topics::kMasterTelemetry, profiles::kTelemetryReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, sub, topics::kSlaveTelemetry, profiles::kTelemetryReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, sub, topics::kMasterStatus, profiles::kStatusReader, 1024, on_status));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, sub, topics::kSlaveStatus, profiles::kStatusReader, 1024, on_status));
    if (!batches) return;
    // Lock-step's batches of up to 32 ticks, recorded tick by tick on the channels above.
    topics_.push_back(
        std::make_unique<BatchTopic<msg::MasterStateBatchPubSubType, msg::MasterStatePubSubType>>(
            participant, sub, topics::kMasterStateBatch, profiles::kStateBatchReader, kBatchQueue,
            *topics_[0]));
    topics_.push_back(
        std::make_unique<BatchTopic<msg::SlaveStateBatchPubSubType, msg::SlaveStatePubSubType>>(
            participant, sub, topics::kSlaveStateBatch, profiles::kStateBatchReader, kBatchQueue,
            *topics_[1]));
    topics_.push_back(
        std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
            participant, sub, topics::kMasterTelemetryBatch, profiles::kTelemetryBatchReader,
            kBatchQueue, *topics_[2]));
    topics_.push_back(
        std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
            participant, sub, topics::kSlaveTelemetryBatch, profiles::kTelemetryBatchReader,
            kBatchQueue, *topics_[3]));
  }

  [[nodiscard]] const std::string& name() const { return name_; }
  /// Where the pair is on the wire, for messages: "DDS partition teleop.pair.x" or
  /// "ROS 2 topics /x/teleop/*".
  [[nodiscard]] std::string where() const {
    if (naming_ == config::DdsNaming::kNative) return "DDS partition " + partition_;
    return "ROS 2 topics " + dds::topics::ros2TopicName(name_, "teleop/*");
  }
  [[nodiscard]] std::size_t topicCount() const { return topics_.size(); }
  [[nodiscard]] const Topic& topic(std::size_t i) const { return *topics_[i]; }

  /// Writer thread, before the pair's first drain: its channels, the schemas shared by name;
  /// and with a live view (`live`), the same channels there (live/live_feed.hpp) with the same
  /// schema. Channel topics: ours (native), or the ROS 2 names ("/teleop/master_state",
  /// "/<pair>/teleop/..."); metadata `teleop_topic` is ours either way (what export looks for).
  void addChannels(mcap::Writer& writer, std::map<std::string, std::uint16_t>& schema_ids,
                   live::LiveFeed* live) {
    const bool ros2 = naming_ == config::DdsNaming::kRos2;
    for (auto& t : topics_) {
      if (!t->ownChannel()) continue;
      auto it = schema_ids.find(t->typeName());
      if (it == schema_ids.end()) {
        const ChannelSchema s = channelSchema(naming_, t->typeName());
        it = schema_ids.emplace(t->typeName(), writer.addSchema(s.name, s.encoding, s.data)).first;
      }
      const auto topicName = [&](const std::string& ours) {
        return ros2 ? dds::topics::ros2TopicName(name_, ours.c_str()) : ours;
      };
      std::map<std::string, std::string> metadata = t->qosMetadata();
      if (t->name() != dds::topics::kMasterStatus && t->name() != dds::topics::kSlaveStatus) {
        metadata["lockstep_topic"] = topicName(t->name() + dds::topics::kBatchSuffix);  // its ticks
      }
      metadata["pair"] = name_;
      metadata["teleop_topic"] = t->name();
      metadata["dds_naming"] = config::ddsNamingName(naming_);
      metadata["dds_topic"] = dds::topics::wireTopic(naming_, name_, t->name().c_str());
      if (!ros2) metadata["dds_partition"] = partition_;
      t->setChannel(writer.addChannel(it->second, topicName(t->name()), "cdr", metadata));
      if (live != nullptr) {
        const ChannelSchema schema = channelSchema(naming_, t->typeName());
        live::ChannelInfo info;
        info.topic = ros2 ? topicName(t->name()) : liveTopic(t->name());
        info.schema_name = schema.name;
        info.schema = std::string(schema.data);
        info.schema_encoding = schema.encoding;
        t->setLive(live, live->addChannel(info, t->maxPayload()));
      }
    }
    // The tools of a task-space pair as frame transforms, from both telemetry topics.
    std::map<std::string, std::string> metadata{{"pair", name_},
                                                {"dds_naming", config::ddsNamingName(naming_)}};
    const std::array<std::string, 2> topics = {std::string(kMasterToolFramesTopic),
                                               std::string(kSlaveToolFramesTopic)};
    std::array<std::string, 2> recorded = topics, live_topics = topics;
    for (std::size_t i = 0; i < 2; ++i) {
      if (ros2) recorded[i] = dds::topics::ros2TopicName(name_, topics[i].c_str());
      live_topics[i] = ros2 ? recorded[i] : liveTopic(topics[i]);
    }
    frames_.prepare(&schema_ids, live, recorded, live_topics, std::move(metadata));
    topics_[2]->setFrames(&frames_);
    topics_[3]->setFrames(&frames_);
  }

  /// A topic's name in the live view: as in the MCAP file for the default pair (so one layout
  /// opens both), "NAME/<topic>" for another pair (a viewer keys channels by topic name).
  [[nodiscard]] std::string liveTopic(const std::string& topic) const {
    return name_ == config::kDefaultPair ? topic : name_ + "/" + topic;
  }

  /// Writer thread: writes at most `max` samples per topic; returns how many were popped.
  std::size_t drain(mcap::Writer& writer, std::size_t max) {
    std::size_t n = 0;
    for (auto& t : topics_) n += t->drain(writer, max);
    return n;
  }

  /// Main thread: no callback of this pair runs after it returns.
  void stopReading() {
    for (auto& t : topics_) t->stopReading();
  }

  /// Main thread. For each node of this pair whose state and telemetry writers our readers have
  /// matched (known from its Status's sender), says READY for its session on
  /// teleop/recorder_status in the pair's partition: a node started with --wait-for-recorder
  /// holds tick 0 until then. Repeated, since the topic keeps one.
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

  /// Writer thread: both nodes published a finished Status.
  [[nodiscard]] bool bothFinished() const { return finals_[0].seen && finals_[1].seen; }

  /// Writer thread: both nodes finished and every sample they counted is in the file.
  [[nodiscard]] bool allReceived() const {
    if (!bothFinished()) return false;
    for (std::size_t role = 0; role < 2; ++role) {
      const NodeFinal& f = finals_[role];
      if (recorded(role, f.session) != f.state_published ||
          recorded(2 + role, f.session) != f.telemetry_published) {
        return false;
      }
    }
    return true;
  }

  /// After the writer thread ended: this pair's counts and loss check on stderr. Adds to
  /// `checked` whether anything could be checked; returns false on a loss.
  bool report(bool& checked) const {
    std::fprintf(stderr, "teleop_record: pair %s (%s):\n", name_.c_str(), where().c_str());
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
      std::fprintf(stderr,
                   "teleop_record: LOSS: %" PRIu64 " samples of pair %s dropped by full queues\n",
                   overflow, name_.c_str());
    }
    for (const auto& t : topics_) {
      if (t->malformed() > 0) {
        std::fprintf(stderr,
                     "teleop_record: warning: %" PRIu64
                     " batches on %s with a bad tick count, not recorded\n",
                     t->malformed(), t->name().c_str());
      }
    }
    std::fprintf(stderr,
                 "teleop_record: loss check of pair %s (expected: the counts in each node's "
                 "finished Status):\n",
                 name_.c_str());
    bool pair_checked = false;
    for (std::size_t role = 0; role < 2; ++role) {
      const NodeFinal& f = finals_[role];
      const char* node = role == 0 ? "master_node" : "slave_node";
      for (const std::size_t k : {role, 2 + role}) {
        const char* topic = topics_[k]->name().c_str();
        if (!f.seen) {
          std::fprintf(stderr, "teleop_record:   %-24s not checked: no finished Status from %s\n",
                       topic, node);
          continue;
        }
        const std::uint64_t expected = k < 2 ? f.state_published : f.telemetry_published;
        const std::uint64_t got = recorded(k, f.session);
        const bool ok = got == expected;
        loss = loss || !ok;
        pair_checked = true;
        std::fprintf(stderr,
                     "teleop_record:   %-24s expected %8" PRIu64 " recorded %8" PRIu64
                     " (session %08x)  %s\n",
                     topic, expected, got, f.session, ok ? "ok" : "LOSS");
      }
    }
    std::fprintf(stderr, "teleop_record: pair %s: %s\n", name_.c_str(),
                 loss           ? "loss check FAILED"
                 : pair_checked ? "loss check passed"
                                : "loss check not possible (no finished Status)");
    checked = checked || pair_checked;
    return !loss;
  }

 private:
  // Writer thread (called from TypedTopic::drain).
  void onStatus(const Topic& t, const msg::Status& s) {
    const std::size_t role = t.name() == dds::topics::kMasterStatus ? 0 : 1;
    if (seen_session_[role] != s.session()) {
      // A new node session. Its per-tick writers and our readers may still be matching:
      // announceReady() tells a node started with --wait-for-recorder when they have.
      seen_session_[role] = s.session();
      std::fprintf(stderr, "%steleop_record: %s seen: session %08x, mode %s, pair %s\n",
                   status_printed_ ? "\n" : "", role == 0 ? "master_node" : "slave_node",
                   s.session(), modeName(s.mode()), name_.c_str());
    }
    if (s.mode() != msg::Mode::STOPPED || !s.finished()) return;
    NodeFinal& f = finals_[role];
    f.seen = true;
    f.session = s.session();
    f.state_published = s.state_published();
    f.telemetry_published = s.telemetry_published();
  }

  [[nodiscard]] std::uint64_t recorded(std::size_t topic, std::uint32_t session) const {
    const auto& by_session = topics_[topic]->counts().by_session;
    const auto it = by_session.find(session);
    return it == by_session.end() ? 0 : it->second;
  }

  std::string name_;
  config::DdsNaming naming_;
  std::string partition_;                            // native naming; empty in ROS 2 naming
  fdds::Subscriber* subscriber_;                     // owned by the participant
  dds::Writer<msg::StatusPubSubType> ready_writer_;  // teleop/recorder_status, this partition
  ToolFrames frames_;                                // before the topics, which point at it
  std::vector<std::unique_ptr<Topic>> topics_;
  std::array<NodeFinal, 2> finals_{};            // writer thread; report() after the join
  std::array<std::uint32_t, 2> seen_session_{};  // writer thread
  bool& status_printed_;                         // the recorder's, writer thread
};

}  // namespace teleop::record
