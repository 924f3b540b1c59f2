// What both Cyclone DDS interoperability programs share: the command line, the QoS that
// matches config/fastdds/qos.xml, the pair's partition and the participant.
//
// Why a separate vendor at all: these programs are built from idl/teleop.idl (or, the ROS 2
// variants, ros2/teleop_msgs_dds.idl: cyclone_types.hpp) by Cyclone's own idlc and use nothing
// of Fast DDS, so they show that what our nodes put on the wire is plain
// DDS (docs/interop.md). Topic and partition names come from teleop/dds/topics.hpp and the pair
// name rule from teleop/config/pair_name.hpp (both header-only, no Fast DDS), so a renamed
// topic breaks this test instead of silently matching nothing.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "cyclone_types.hpp"
#include "teleop/config/pair_name.hpp"
#include "teleop/dds/topics.hpp"

namespace interop {

inline std::atomic<bool> g_stop{false};

/// Bad input: one line on stderr and exit 2 (as the nodes do).
[[noreturn]] inline void usageError(const char* prog, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", prog, what.c_str());
  std::exit(2);
}

/// A DDS call that failed: one line naming it and Cyclone's reason, exit 1.
inline dds_entity_t check(const char* prog, dds_entity_t e, const char* what) {
  if (e < 0) {
    std::fprintf(stderr, "%s: %s failed: %s\n", prog, what, dds_strretcode(e));
    std::exit(1);
  }
  return e;
}

inline std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

inline void onSignal(int /*sig*/) { g_stop.store(true); }

/// SIGINT and SIGTERM end a run cleanly (the test ends what it started with SIGTERM first).
inline void installSignals() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

/// Parses a finite number in [lo, hi] or exits 2 naming the option.
inline double parseNumber(const char* prog, const char* opt, const char* text, double lo,
                          double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno != 0 || !(v >= lo && v <= hi)) {
    usageError(prog, std::string(opt) + ": expected a number in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got '" + std::string(text).substr(0, 40) + "'");
  }
  return v;
}

/// The options every program takes: the domain, the pair and how long to run.
struct CommonOptions {
  std::uint32_t domain = 0;
  std::string pair = teleop::config::kDefaultPair;
  double duration_s = 10.0;
  std::string out;  // output CSV path (or prefix)
};

/// Consumes argv[i] (and its value) if it is a common option; returns false otherwise.
inline bool parseCommon(const char* prog, int argc, char** argv, int& i, CommonOptions& o) {
  const std::string a = argv[i];
  if (a != "--domain" && a != "--pair" && a != "--duration" && a != "--out") return false;
  if (i + 1 >= argc) usageError(prog, a + ": needs a value");
  const char* v = argv[++i];
  if (a == "--domain") {
    o.domain = static_cast<std::uint32_t>(parseNumber(prog, "--domain", v, 0, 232));
  } else if (a == "--pair") {
    const std::string problem = teleop::config::pairNameProblem(v);
    if (!problem.empty()) usageError(prog, "--pair: " + problem);
    o.pair = v;
  } else if (a == "--duration") {
    o.duration_s = parseNumber(prog, "--duration", v, 0.01, 3600);
  } else {
    o.out = v;
  }
  return true;
}

/// RAII for a dds_qos_t.
class Qos {
 public:
  Qos() : q_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() { return q_; }

 private:
  dds_qos_t* q_;
};

/// Our nodes' serialized form is XCDR version 1 (Fast CDR 1.0, "CDR_LE" encapsulation); Fast
/// DDS 2.9 cannot read XCDR2 (its 8-byte members are aligned to 4 there, not 8). Cyclone 0.10
/// would pick XCDR1 for these final, optional-free types anyway; saying so makes the contract
/// explicit and a Cyclone upgrade that changes its default harmless.
inline void xcdr1(dds_qos_t* q) {
  const dds_data_representation_id_t rep[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, rep);
}

/// qos.xml "state_writer": reliable, volatile, keep last 4096.
inline void stateWriterQos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 4096);
  xcdr1(q);
}

/// qos.xml "state_reader"/"telemetry_reader": reliable, volatile, deep keep-last, so an
/// observer that takes every few milliseconds loses nothing of a 1 kHz topic.
inline void deepReaderQos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8192);
  xcdr1(q);
}

/// qos.xml "status_writer": reliable, transient-local, keep last 1 (the handshake's late
/// joiner gets the last status). The nodes' status readers ask for transient-local, so a
/// volatile writer would not match them.
inline void statusWriterQos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  xcdr1(q);
}

/// qos.xml "status_reader": reliable, transient-local, keep last 16.
inline void statusReaderQos(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 16);
  xcdr1(q);
}

/// A participant with one publisher and one subscriber in the pair's partition
/// ("teleop.pair.<name>"): our nodes create every endpoint there, and DDS matches only
/// endpoints whose publisher and subscriber share a partition. In ROS 2 naming, as a ROS 2
/// node: the default partition, and the pair in the topic names (topics::wireTopic).
struct Endpoints {
  dds_entity_t participant = 0;
  dds_entity_t publisher = 0;
  dds_entity_t subscriber = 0;
  std::string partition;

  std::string pair;

  Endpoints(const char* prog, const CommonOptions& o) : pair(o.pair) {
    if (wire::kNaming == teleop::config::DdsNaming::kNative) {
      partition = std::string(teleop::dds::topics::kPairPartitionPrefix) + o.pair;
    } else if (const std::string problem = teleop::config::ros2PairProblem(o.pair);
               !problem.empty()) {
      usageError(prog, "--pair: " + problem);
    }
    participant = check(prog, dds_create_participant(o.domain, nullptr, nullptr),
                        "dds_create_participant (is CYCLONEDDS_URI a valid config?)");
    Qos q;
    if (!partition.empty()) dds_qset_partition1(q.get(), partition.c_str());
    publisher = check(prog, dds_create_publisher(participant, q.get(), nullptr), "publisher");
    subscriber = check(prog, dds_create_subscriber(participant, q.get(), nullptr), "subscriber");
  }
  ~Endpoints() { dds_delete(participant); }
  Endpoints(const Endpoints&) = delete;
  Endpoints& operator=(const Endpoints&) = delete;

  /// The topic `name` (one of topics.hpp's) under this program's naming.
  dds_entity_t topic(const char* prog, const dds_topic_descriptor_t* desc, const char* name) {
    const std::string wire = teleop::dds::topics::wireTopic(wire::kNaming, pair, name);
    return check(prog, dds_create_topic(participant, desc, wire.c_str(), nullptr, nullptr),
                 wire.c_str());
  }
};

/// Prints `n` doubles as ",v0,v1,..." with 17 significant digits (the node CSVs' format, so a
/// value that crossed the wire unchanged prints identically).
inline void putArray(std::FILE* f, const double* v, int n) {
  for (int i = 0; i < n; ++i) std::fprintf(f, ",%.17g", v[i]);
}

}  // namespace interop
