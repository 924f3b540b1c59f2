// The recorder: one Topic per teleop topic (recorder_topic.hpp: the listeners and their queues),
// one writer thread that pops the queues and appends each sample to the MCAP file, writing a
// chunk out at least every flush interval; then the loss check against the nodes' counts.
#include <sys/stat.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "record.hpp"
#include "recorder_topic.hpp"
#include "teleop.h"
#include "teleop/app/data_dir.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/shutdown_watchdog.hpp"
#include "teleop/dds/topics.hpp"
#include "teleop/mcap/writer.hpp"
#include "teleop/runtime/clock.hpp"
#include "teleop/runtime/stop_signal.hpp"
#include "teleopPubSubTypes.h"
#include "teleop_idl_text.hpp"

namespace teleop::record {
namespace {

namespace topics = dds::topics;
namespace profiles = dds::profiles;
/// The participant profile of recorder_loopback.xml, the default transport file.
constexpr const char* kRecorderParticipant = "teleop_record_participant";

using teleop::runtime::g_stop;
using teleop::runtime::installStopHandlers;
using teleop::runtime::monotonicNs;

std::string_view idlText() {
  return {reinterpret_cast<const char*>(generated::kIdlBytes), generated::kIdlSize};
}

/// A node's last finished Status (mode STOPPED, finished = true).
struct NodeFinal {
  bool seen = false;
  std::uint32_t session = 0;
  std::uint64_t state_published = 0;
  std::uint64_t telemetry_published = 0;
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
        ready_writer_(participant, topics::kRecorderStatus, profiles::kStatusWriter) {
    const std::size_t cap = o.queue_capacity;
    auto on_status = [this](const Topic& t, const msg::Status& s) { onStatus(t, s); };
    topics_.push_back(std::make_unique<TypedTopic<msg::MasterStatePubSubType>>(
        participant, topics::kMasterState, profiles::kStateReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::SlaveStatePubSubType>>(
        participant, topics::kSlaveState, profiles::kStateReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, topics::kMasterTelemetry, profiles::kTelemetryReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::TelemetryPubSubType>>(
        participant, topics::kSlaveTelemetry, profiles::kTelemetryReader, cap));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, topics::kMasterStatus, profiles::kStatusReader, 1024, on_status));
    topics_.push_back(std::make_unique<TypedTopic<msg::StatusPubSubType>>(
        participant, topics::kSlaveStatus, profiles::kStatusReader, 1024, on_status));
    // Lock-step's batches of up to 32 ticks, recorded tick by tick on the channels above. A QoS
    // file from before the batch profiles (--dds-qos) still records real-time runs.
    if (batchProfiles(participant)) {
      topics_.push_back(
          std::make_unique<BatchTopic<msg::MasterStateBatchPubSubType, msg::MasterStatePubSubType>>(
              participant, topics::kMasterStateBatch, profiles::kStateBatchReader, kBatchQueue,
              *topics_[0]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::SlaveStateBatchPubSubType, msg::SlaveStatePubSubType>>(
              participant, topics::kSlaveStateBatch, profiles::kStateBatchReader, kBatchQueue,
              *topics_[1]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
              participant, topics::kMasterTelemetryBatch, profiles::kTelemetryBatchReader,
              kBatchQueue, *topics_[2]));
      topics_.push_back(
          std::make_unique<BatchTopic<msg::TelemetryBatchPubSubType, msg::TelemetryPubSubType>>(
              participant, topics::kSlaveTelemetryBatch, profiles::kTelemetryBatchReader,
              kBatchQueue, *topics_[3]));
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
      if (t->name() != topics::kMasterStatus && t->name() != topics::kSlaveStatus) {
        // lock-step's ticks come from there
        metadata["lockstep_topic"] = t->name() + topics::kBatchSuffix;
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
      const char* names[2] = {role == 0 ? topics::kMasterState : topics::kSlaveState,
                              role == 0 ? topics::kMasterTelemetry : topics::kSlaveTelemetry};
      if (!f.seen) {
        std::fprintf(stderr, "teleop_record:   %-24s not checked: no finished Status from %s\n",
                     names[0], node);
        std::fprintf(stderr, "teleop_record:   %-24s not checked: no finished Status from %s\n",
                     names[1], node);
        continue;
      }
      const std::uint64_t expected[2] = {f.state_published, f.telemetry_published};
      for (int k = 0; k < 2; ++k) {
        const std::uint64_t got = recorded(names[k], f.session);
        const bool ok = got == expected[k];
        loss = loss || !ok;
        checked = true;
        std::fprintf(stderr,
                     "teleop_record:   %-24s expected %8" PRIu64 " recorded %8" PRIu64
                     " (session %08x)  %s\n",
                     names[k], expected[k], got, f.session, ok ? "ok" : "LOSS");
      }
    }
    if (loss) {
      std::fprintf(stderr, "teleop_record: loss check FAILED\n");
      return kExitRuntimeError;
    }
    std::fprintf(stderr, checked ? "teleop_record: loss check passed: nothing lost\n"
                                 : "teleop_record: loss check not possible (no finished Status)\n");
    return kExitOk;
  }

 private:
  static bool batchProfiles(const dds::Participant& participant) {
    return participant.hasReaderProfile(profiles::kStateBatchReader) &&
           participant.hasReaderProfile(profiles::kTelemetryBatchReader);
  }

  static std::size_t roleOf(const Topic& t) { return t.name() == topics::kMasterStatus ? 0 : 1; }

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
      if (recorded(role == 0 ? topics::kMasterState : topics::kSlaveState, f.session) !=
              f.state_published ||
          recorded(role == 0 ? topics::kMasterTelemetry : topics::kSlaveTelemetry, f.session) !=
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
    dds::loadProfiles(o.dds_qos.empty() ? app::dataFile(app::kQosProfileFile) : o.dds_qos);
    // Default: loopback.xml's transport, announced every 100 ms (recorder_loopback.xml).
    dds::loadProfiles(o.dds_profile.empty() ? app::dataFile(app::kRecorderProfileFile)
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
                                : o.dds_profile.empty()        ? kRecorderParticipant
                                                               : profiles::kParticipant;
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
    return kExitRuntimeError;
  }
  const int rc = recorder->report(fileSize(o.out_path));
  dds::armShutdownWatchdog("teleop_record", rc);  // the file is closed and the result said
  recorder.reset();
  participant.reset();
  return rc;
}

}  // namespace teleop::record
