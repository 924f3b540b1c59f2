// SPDX-License-Identifier: Apache-2.0
// The recorder's tool frames (tools/teleop_record/tool_frames.hpp): a task-space node's telemetry
// as foxglove.FrameTransforms JSON (the frames, the pose, the timestamp, bounded), nothing for a
// joint-space node or a non-finite pose, and the channels added to a recording with the first
// task-space sample only.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include "teleop.h"
#include "teleop/mcap/reader.hpp"
#include "teleop/mcap/writer.hpp"
#include "tool_frames.hpp"

namespace tr = teleop::record;
namespace msg = teleop::msg;

namespace {

msg::Telemetry slaveSample() {
  msg::Telemetry t;
  t.role(msg::Role::SLAVE);
  t.task_space(true);
  t.tool_position_m() = {0.45, -0.02, -0.12};
  t.tool_target_m() = {0.46, -0.02, -0.13};
  t.tool_orientation_wxyz() = {0.0, 0.0, 1.0, 0.0};  // half a turn about y
  return t;
}

nlohmann::json frames(const msg::Telemetry& t, std::uint64_t ns) {
  char buf[tr::kMaxToolFramesBytes];
  const std::size_t n = tr::toolFramesJson(t, ns, buf, sizeof buf);
  EXPECT_GT(n, 0u);
  return nlohmann::json::parse(std::string(buf, n));
}

}  // namespace

TEST(ToolFrames, ASlaveSampleIsItsBaseToolAndTarget) {
  const nlohmann::json j = frames(slaveSample(), 1'500'000'123ULL);
  ASSERT_EQ(j["transforms"].size(), 3u);
  std::map<std::string, nlohmann::json> by_child;
  for (const auto& x : j["transforms"]) by_child[x["child_frame_id"]] = x;
  EXPECT_EQ(by_child.at("slave_base")["parent_frame_id"], "world");
  EXPECT_EQ(by_child.at("slave_base")["translation"]["y"], 0.0);
  const auto& tool = by_child.at("slave_tool");
  EXPECT_EQ(tool["parent_frame_id"], "slave_base");
  EXPECT_DOUBLE_EQ(tool["translation"]["x"].get<double>(), 0.45);
  EXPECT_DOUBLE_EQ(tool["translation"]["z"].get<double>(), -0.12);
  // Foxglove's quaternion is (x, y, z, w); the wire's (w, x, y, z).
  EXPECT_DOUBLE_EQ(tool["rotation"]["y"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(tool["rotation"]["w"].get<double>(), 0.0);
  EXPECT_EQ(tool["timestamp"]["sec"], 1);
  EXPECT_EQ(tool["timestamp"]["nsec"], 500'000'123);
  EXPECT_DOUBLE_EQ(by_child.at("slave_target")["translation"]["z"].get<double>(), -0.13);
}

TEST(ToolFrames, TheMasterIsDrawnBesideTheSlave) {
  msg::Telemetry t = slaveSample();
  t.role(msg::Role::MASTER);
  const nlohmann::json j = frames(t, 0);
  ASSERT_EQ(j["transforms"].size(), 2u);
  EXPECT_EQ(j["transforms"][0]["child_frame_id"], "master_base");
  EXPECT_DOUBLE_EQ(j["transforms"][0]["translation"]["y"].get<double>(),
                   tr::kMasterDisplayOffsetY_m);
  EXPECT_EQ(j["transforms"][1]["child_frame_id"], "master_tool");
}

TEST(ToolFrames, NothingForAJointSpaceNodeABadPoseOrASmallBuffer) {
  char buf[tr::kMaxToolFramesBytes];
  msg::Telemetry joint = slaveSample();
  joint.task_space(false);
  EXPECT_EQ(tr::toolFramesJson(joint, 0, buf, sizeof buf), 0u);
  msg::Telemetry nan = slaveSample();
  nan.tool_position_m()[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tr::toolFramesJson(nan, 0, buf, sizeof buf), 0u);
  msg::Telemetry huge = slaveSample();
  huge.tool_target_m()[0] = 1e300;
  EXPECT_EQ(tr::toolFramesJson(huge, 0, buf, sizeof buf), 0u);
  EXPECT_EQ(tr::toolFramesJson(slaveSample(), 0, buf, 100), 0u);  // does not fit: nothing
  // A zero quaternion (never on the wire, checked there) is drawn as the identity.
  msg::Telemetry zero = slaveSample();
  zero.tool_orientation_wxyz() = {0.0, 0.0, 0.0, 0.0};
  EXPECT_EQ(frames(zero, 0)["transforms"][1]["rotation"]["w"], 1.0);
  // The largest numbers the wire admits fit the buffer.
  msg::Telemetry big = slaveSample();
  big.tool_position_m() = {-1e6, -1e6, -1e6};
  big.tool_target_m() = {-1e6, -1e6, -1e6};
  big.tool_orientation_wxyz() = {-0.123456789, -0.123456789, -0.123456789, -0.123456789};
  EXPECT_GT(tr::toolFramesJson(big, ~0ULL, buf, sizeof buf), 0u);
}

TEST(ToolFrames, TheChannelsComeWithTheFirstTaskSpaceSample) {
  const std::string path = ::testing::TempDir() + "/tool_frames.mcap";
  {
    teleop::mcap::Writer w;
    w.open(path);
    std::map<std::string, std::uint16_t> schema_ids;
    tr::ToolFrames f;
    f.prepare(&schema_ids, nullptr, {"teleop/master_tool_frames", "teleop/slave_tool_frames"},
              {"", ""}, {{"pair", "default"}});
    msg::Telemetry joint = slaveSample();
    joint.task_space(false);
    f.write(w, joint, 1);
    f.write(w, slaveSample(), 2);
    f.write(w, slaveSample(), 3);
    w.close();
  }
  teleop::mcap::Reader r(path);
  ASSERT_EQ(r.channels().size(), 1u);  // the slave's only: no master sample came
  const teleop::mcap::Channel& c = r.channels().begin()->second;
  EXPECT_EQ(c.topic, "teleop/slave_tool_frames");
  EXPECT_EQ(c.message_encoding, "json");
  EXPECT_EQ(c.metadata.at("teleop_topic"), "teleop/slave_tool_frames");
  EXPECT_EQ(r.schemas().at(c.schema_id).name, "foxglove.FrameTransforms");
  teleop::mcap::Message m;
  int n = 0;
  while (r.next(m)) ++n;
  EXPECT_EQ(n, 2);
  std::remove(path.c_str());
}
