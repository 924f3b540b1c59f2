// SPDX-License-Identifier: Apache-2.0
// teleop_ctl: the operator's run-time controls of a task-space pair (docs/task_space.md), over
// the DDS command topic teleop/operator_command to a running master_node, and the pair's follow
// state from the master's telemetry.
//   teleop_ctl clutch | release | hold | follow | scale S | status   [--domain N] [--pair NAME]
// A command is delivered reliably to the master running now (it waits for the master's reader,
// then for its acknowledgement); exit 1 naming the problem when no master takes it in --timeout.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "teleop/app/cli.hpp"
#include "teleop/app/data_dir.hpp"
#include "teleop/app/exit_codes.hpp"
#include "teleop/config/dds_naming.hpp"
#include "teleop/config/pair_name.hpp"
#include "teleop/core/task_mapping.hpp"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/topics.hpp"
#include "teleopPubSubTypes.h"

namespace {

namespace app = teleop::app;
namespace dds = teleop::dds;
namespace msg = teleop::msg;
using Mapping = teleop::core::TaskSpaceMapping;
/// The participant profile of recorder_loopback.xml (the default --dds-profile).
constexpr const char* kRecorderParticipant = "teleop_record_participant";
constexpr double kMaxWaitS = 3600.0;

struct Options {
  std::uint32_t domain = 0;
  std::string pair;
  std::string naming = "native";
  std::string dds_profile;
  std::string dds_qos;
  std::string participant_profile;
  double timeout_s = 5.0;
  std::string action;
  double value = 0.0;
};

bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// One participant for every command of a run: the writer and the telemetry reader are made on
/// first use and kept, so a script's commands after the first need no discovery.
class Session {
 public:
  Session(dds::Participant& p, const Options& o) : p_(p), o_(o) {}

  /// One command: an action of the command line's, or `wait` (value seconds).
  int run(const std::string& action, double value) {
    if (action == "status") return status();
    if (action == "wait") {
      std::this_thread::sleep_for(std::chrono::duration<double>(value));
      return app::kExitOk;
    }
    return send(action, value);
  }

 private:
  int send(const std::string& action, double value) {
    msg::OperatorCommand c;
    if (action == "clutch" || action == "release") {
      c.fields(dds::kCommandClutch);
      c.clutch(action == "clutch");
    } else if (action == "hold" || action == "follow") {
      c.fields(dds::kCommandFollow);
      c.follow_enabled(action == "follow");
    } else {
      c.fields(dds::kCommandScale);
      c.position_scale(value);
    }
    if (!writer_) {
      writer_.emplace(p_, dds::topics::kOperatorCommand, dds::profiles::kCommandWriter);
    }
    // The first contact can take up to one of the master's discovery announcements (3 s with
    // loopback.xml's participant).
    if (!waitFor([&] { return writer_->matched() > 0; }, o_.timeout_s)) {
      std::fprintf(stderr,
                   "teleop_ctl: no master_node of pair %s takes commands on DDS domain %u (none "
                   "found in %.3g s; a lock-step master takes none)\n",
                   o_.pair.c_str(), o_.domain, o_.timeout_s);
      return app::kExitRuntimeError;
    }
    if (!writer_->write(c)) {
      std::fprintf(stderr, "teleop_ctl: the command was not written\n");
      return app::kExitRuntimeError;
    }
    const auto timeout = std::chrono::milliseconds(static_cast<long>(o_.timeout_s * 1000.0));
    if (!writer_->waitForAcks(timeout)) {
      std::fprintf(stderr,
                   "teleop_ctl: the master_node did not acknowledge the command in %.3g s\n",
                   o_.timeout_s);
      return app::kExitRuntimeError;
    }
    std::printf("%s: sent\n", action.c_str());
    std::fflush(stdout);
    return app::kExitOk;
  }

  int status() {
    if (!reader_) {
      // Best effort where the profiles have it (a reliable reader leaving can hang the master's
      // writer on Fast DDS 2.9.1, docs/safety.md); a --dds-qos file without it: the reliable one.
      const char* profile = p_.hasReaderProfile(dds::profiles::kTelemetryReaderLatest)
                                ? dds::profiles::kTelemetryReaderLatest
                                : dds::profiles::kTelemetryReader;
      reader_.emplace(p_, dds::topics::kMasterTelemetry, profile,
                      [this](const msg::Telemetry& t, const dds::fdds::SampleInfo&) {
                        if (t.role() != msg::Role::MASTER ||
                            t.follow_state() > dds::kMaxFollowState ||
                            t.follow_reason() > dds::kMaxFollowReason) {
                          return;
                        }
                        state_.store(t.follow_state());
                        reason_.store(t.follow_reason());
                        task_.store(t.task_space() ? 1U : 0U);
                        clutch_.store(t.clutch() ? 1U : 0U);
                        samples_.fetch_add(1);
                      });
    }
    const std::uint64_t before = samples_.load();
    if (!waitFor([&] { return samples_.load() > before; }, o_.timeout_s)) {
      std::fprintf(stderr,
                   "teleop_ctl: no telemetry from a real-time master_node of pair %s on DDS "
                   "domain %u in %.3g s\n",
                   o_.pair.c_str(), o_.domain, o_.timeout_s);
      return app::kExitRuntimeError;
    }
    if (task_.load() == 0) {
      std::printf("the pair runs in joint space: no task-space follow state\n");
    } else {
      std::printf("follow state: %s (%u): %s%s\n",
                  Mapping::stateText(static_cast<Mapping::State>(state_.load())), state_.load(),
                  Mapping::reasonText(static_cast<Mapping::Reason>(reason_.load())),
                  clutch_.load() ? "; the clutch is held" : "");
    }
    std::fflush(stdout);
    return app::kExitOk;
  }

  dds::Participant& p_;
  const Options& o_;
  std::optional<dds::Writer<msg::OperatorCommandPubSubType>> writer_;
  std::atomic<std::uint64_t> samples_{0};
  std::atomic<unsigned> state_{0}, reason_{0}, task_{0}, clutch_{0};
  std::optional<dds::Reader<msg::TelemetryPubSubType>>
      reader_;  // last: its callback uses the above
};

/// Why `action value` is not a command ("" if it is one). `value_given`: a value was written.
std::string problemOf(const std::string& action, bool value_given, double value) {
  static const char* const kActions[] = {"clutch", "release", "hold", "follow",
                                         "scale",  "status",  "wait"};
  bool known = false;
  for (const char* a : kActions) known = known || action == a;
  if (!known) return "unknown command '" + action + "'";
  const bool takes_value = action == "scale" || action == "wait";
  if (takes_value != value_given) {
    return action + (takes_value ? " needs a value" : " takes no value");
  }
  if (action == "scale" && !(value >= dds::kMinPositionScale && value <= dds::kMaxPositionScale)) {
    return "scale needs a value in [0.001, 1000]";
  }
  if (action == "wait" && !(value >= 0.0 && value <= kMaxWaitS)) {
    return "wait needs a number of seconds in [0, 3600]";
  }
  return {};
}

/// `script`: commands from stdin, one per line (`#` starts a comment); each line checked before
/// any is sent, then run in order over one participant.
int runScript(Session& session) {
  constexpr std::size_t kMaxLines = 10000;
  constexpr std::size_t kMaxLineBytes = 256;
  std::vector<std::pair<std::string, double>> commands;
  std::string line;
  std::size_t number = 0;
  while (std::getline(std::cin, line)) {
    ++number;
    if (number > kMaxLines || line.size() > kMaxLineBytes) {
      std::fprintf(stderr, "teleop_ctl: stdin: line %zu: %s\n", number,
                   number > kMaxLines ? "more than 10000 lines" : "longer than 256 bytes");
      return app::kExitBadInput;
    }
    const std::string text = line.substr(0, line.find('#'));
    std::istringstream words(text);
    std::string action, value_text, extra;
    if (!(words >> action)) continue;  // blank or a comment
    const bool value_given = static_cast<bool>(words >> value_text);
    double value = 0.0;
    std::string problem;
    if (value_given) {
      char* end = nullptr;
      value = std::strtod(value_text.c_str(), &end);
      if (end == value_text.c_str() || *end != '\0' || !std::isfinite(value)) {
        problem = "'" + value_text + "' is not a number";
      }
    }
    if (problem.empty() && words >> extra) problem = "one command and at most one value per line";
    if (problem.empty()) problem = problemOf(action, value_given, value);
    if (!problem.empty()) {
      std::fprintf(stderr, "teleop_ctl: stdin: line %zu: %s\n", number, problem.c_str());
      return app::kExitBadInput;
    }
    commands.emplace_back(action, value);
  }
  for (const auto& [action, value] : commands) {
    const int rc = session.run(action, value);
    if (rc != app::kExitOk) return rc;
  }
  return app::kExitOk;
}

int run(int argc, char** argv) {
  CLI::App cli{
      "teleop_ctl: the operator's run-time controls of a task-space pair (docs/task_space.md)\n"
      "  teleop_ctl clutch     the slave holds its pose, the master is free\n"
      "  teleop_ctl release    re-anchored on the slave's pose: it follows again, nothing jumps\n"
      "  teleop_ctl hold       the slave stops following and holds (until `follow`)\n"
      "  teleop_ctl follow     the slave follows again (aligning first)\n"
      "  teleop_ctl scale S    slave motion per master motion, in [0.001, 1000], re-anchored\n"
      "  teleop_ctl status     the follow state, from the master's telemetry\n"
      "  teleop_ctl script     the commands on stdin, one per line (and `wait SECONDS`), over\n"
      "                        one participant: no discovery between them\n"
      "Commands go to a real-time master_node (lock-step takes none)."};
  Options o;
  cli.add_option("action", o.action, "clutch, release, hold, follow, scale, status or script")
      ->required()
      ->check(CLI::IsMember({"clutch", "release", "hold", "follow", "scale", "status", "script"}));
  CLI::Option* value = cli.add_option("value", o.value, "the scale, for `scale`");
  app::addDomain(cli, o.domain);
  app::addPair(cli, o.pair, "the pair to control (default: the default pair)");
  app::addDdsNaming(cli, o.naming, "the nodes' --dds-naming: native (default) or ros2");
  app::addDdsProfile(cli, o.dds_profile,
                     "Fast DDS transport/participant XML (default: recorder_loopback.xml in the "
                     "data directory, share/teleop/config/fastdds: loopback.xml's transport with "
                     "100 ms announcements, so the running nodes learn of this short-lived "
                     "participant at once)");
  app::addDdsQos(cli, o.dds_qos, "Fast DDS QoS XML (default: qos.xml beside it)");
  app::addParticipantProfile(cli, o.participant_profile,
                             "participant profile name in that file (default: "
                             "teleop_record_participant in the default file, teleop_participant "
                             "in another)");
  cli.add_option("--timeout", o.timeout_s, "seconds to wait for the master (default 5)")
      ->check(app::positiveSeconds());
  if (const auto rc = app::parse(cli, argc, argv, "teleop_ctl")) return *rc;
  if (o.action == "script" && value->count() > 0) {
    std::fprintf(stderr, "teleop_ctl: script takes no value: its commands come on stdin\n");
    return app::kExitBadInput;
  }
  if (o.action != "script") {
    const std::string problem = problemOf(o.action, value->count() > 0, o.value);
    if (!problem.empty()) {
      std::fprintf(stderr, "teleop_ctl: %s (see --help)\n", problem.c_str());
      return app::kExitBadInput;
    }
  }
  if (o.pair.empty()) o.pair = teleop::config::kDefaultPair;
  const teleop::config::DdsNaming naming = *teleop::config::parseDdsNaming(o.naming);
  try {
    dds::configureMiddlewareLog();
    dds::loadProfiles(o.dds_qos.empty() ? app::dataFile(app::kQosProfileFile) : o.dds_qos);
    dds::loadProfiles(o.dds_profile.empty() ? app::dataFile(app::kRecorderProfileFile)
                                            : o.dds_profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_ctl: %s\n", e.what());
    return app::kExitBadInput;
  }
  if (o.participant_profile.empty()) {
    o.participant_profile =
        o.dds_profile.empty() ? kRecorderParticipant : dds::profiles::kParticipant;
  }
  dds::Participant p(o.domain, o.participant_profile, "teleop_ctl", dds::PairScope{naming, o.pair});
  Session session(p, o);
  return o.action == "script" ? runScript(session) : session.run(o.action, o.value);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_ctl: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "teleop_ctl: unexpected error\n");
  }
  return app::kExitRuntimeError;
}
