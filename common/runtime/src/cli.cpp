// The node command line, shared by master_node and slave_node.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

#include "teleop/runtime/node.hpp"

namespace teleop::runtime {
namespace {

/// CLI11's PositiveNumber prints its whole double range in the message; this says what it means.
const CLI::Validator kPositiveSeconds(
    [](const std::string& text) -> std::string {
      try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used == text.size() && v > 0.0 && v < 1e9) return {};
      } catch (const std::exception&) {
      }
      return "expected a positive number of seconds, got '" + text + "'";
    },
    "SECONDS");

}  // namespace

int nodeMain(hw::Side side, int argc, char** argv) {
  const char* name = side == hw::Side::kMaster ? "master_node" : "slave_node";
  CLI::App app{side == hw::Side::kMaster
                   ? "master_node: the operator's side (observer + impedance controller, eq. 18)"
                   : "slave_node: the robot's side (observer + sliding-mode controller, eq. 21)"};
  NodeOptions o;
  o.side = side;
  std::string clock = "realtime";
  app.add_option("--config", o.config_path, "YAML configuration (e.g. config/paper.yaml)")
      ->required();
  app.add_option("--clock", clock,
                 "realtime (1 kHz on CLOCK_MONOTONIC) or lockstep (simulated "
                 "time, deterministic)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--duration", o.duration_s, "run length in seconds (default: timing.duration_s)")
      ->check(kPositiveSeconds);
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-profile", o.dds_profile,
                 "Fast DDS transport/participant XML (default: config/fastdds/loopback.xml; "
                 "two hosts: a copy of lan.xml)");
  app.add_option("--dds-qos", o.dds_qos,
                 "Fast DDS QoS XML, writer/reader profiles (default: config/fastdds/qos.xml)");
  app.add_option("--participant-profile", o.participant_profile,
                 "participant profile name in that file");
  app.add_option("--csv", o.csv_path, "write this node's telemetry (teleop_sim's columns)");
  app.add_option("--set", o.overrides, "override a config key: key.path=value (repeatable)");
  app.add_option("--peer-timeout", o.peer_timeout_s, "seconds to wait for the peer")
      ->check(kPositiveSeconds);
  app.add_option("--rt-priority", o.rt_priority,
                 "SCHED_FIFO priority (1-99) and mlockall; a warning if not permitted")
      ->check(CLI::Range(0, 99));
  app.add_flag("--quiet", o.quiet, "no live status line");
  app.add_flag("--wait-for-recorder", o.wait_for_recorder,
               "start only once a recorder (teleop_record) also reads this node's state and "
               "telemetry, so the recording holds tick 0 on (bounded by --peer-timeout)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", name, e.what());
    return kExitBadInput;
  }
  o.clock = clock == "lockstep" ? ClockMode::kLockstep : ClockMode::kRealtime;
  return runNode(o);
}

}  // namespace teleop::runtime
