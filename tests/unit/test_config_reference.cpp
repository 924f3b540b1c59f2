// SPDX-License-Identifier: Apache-2.0
// The configuration reference's one source: the loader records how it reads every key, and the
// key table must document exactly those keys (docs/config_reference.md, test config.reference).
#include <gtest/gtest.h>

#include <string>

#include "teleop/config/config.hpp"
#include "teleop/config/key_reference.hpp"

namespace {

using teleop::config::ConfigError;
using teleop::config::KeyLog;
using teleop::config::recordKeys;
using teleop::config::referenceMarkdown;

const std::string kSrc = TELEOP_SOURCE_DIR;

KeyLog corpus() {
  KeyLog log;
  for (const char* f :
       {"/config/paper.yaml", "/config/arm2.yaml", "/config/stiff_wall_wan.yaml",
        "/tests/data/config_reference/options.yaml", "/tests/data/config_reference/rigid_body.yaml",
        "/tests/data/config_reference/master_plugin.yaml",
        "/tests/data/config_reference/task_space.yaml"}) {
    recordKeys(kSrc + f, log);
  }
  return log;
}

std::string errorOf(const KeyLog& log) {
  try {
    (void)referenceMarkdown(log);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigReference, RecordsHowTheLoaderReadsEachKey) {
  KeyLog log;
  recordKeys(kSrc + "/config/paper.yaml", log);
  ASSERT_EQ(log.count("timing.control_period_s"), 1u);
  EXPECT_EQ(log.at("timing.control_period_s").kind, "number > 0");
  EXPECT_TRUE(log.at("timing.control_period_s").required);
  EXPECT_EQ(log.at("timing.duration_s").defaults, std::set<std::string>{"20"});
  EXPECT_FALSE(log.at("timing.duration_s").required);
  EXPECT_EQ(log.at("master.observer.mode").kind, "one of paper, improved");
  EXPECT_EQ(log.at("slave.command_limit_N").kind, "number >= 0, per axis");
  // A per-axis list of maps: the index is dropped from the path.
  KeyLog three;
  recordKeys(kSrc + "/config/three_axis.yaml", three);
  EXPECT_EQ(three.count("slave.environment.type"), 1u);
  for (const auto& kv : three) EXPECT_EQ(kv.first.find('['), std::string::npos) << kv.first;
}

TEST(ConfigReference, TheKeyTableDocumentsExactlyTheKeysTheLoaderReads) {
  const KeyLog log = corpus();
  const std::string md = referenceMarkdown(log);
  EXPECT_NE(md.find("| `link.delay_trace` | file name (CSV) | - |"), std::string::npos);
  EXPECT_NE(md.find("| `<side>.observer.e1_gate_band_m` | number > 0, per axis | `0.0005` |"),
            std::string::npos);
}

TEST(ConfigReference, AKeyWithoutAMeaningOrAMeaningWithoutAKeyIsAnError) {
  KeyLog extra = corpus();
  extra["timing.new_key_s"].kind = "number";
  EXPECT_NE(errorOf(extra).find("timing.new_key_s (no meaning)"), std::string::npos)
      << errorOf(extra);
  KeyLog missing = corpus();
  missing.erase("link.seed");
  EXPECT_NE(errorOf(missing).find("link.seed (read by nothing)"), std::string::npos)
      << errorOf(missing);
  // `<side>.x` needs both sides.
  KeyLog one_side = corpus();
  one_side.erase("slave.observer.mode");
  EXPECT_NE(errorOf(one_side).find("slave.observer.mode (read by nothing)"), std::string::npos);
}

TEST(ConfigReference, ABadConfigIsTheLoadersError) {
  KeyLog log;
  EXPECT_THROW(recordKeys(kSrc + "/tests/data/config_reference/no_such.yaml", log), ConfigError);
}

}  // namespace
