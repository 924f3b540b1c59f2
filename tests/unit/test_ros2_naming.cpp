// SPDX-License-Identifier: Apache-2.0
// --dds-naming ros2 (teleop/config/dds_naming.hpp, topics.hpp, ros2_types.hpp): the names, the
// pair-as-namespace rule, and the ROS 2 wire layouts, byte by byte where they differ from ours.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "teleop.h"
#include "teleop/config/dds_naming.hpp"
#include "teleop/dds/ros2_types.hpp"
#include "teleop/dds/topics.hpp"
#include "teleopPubSubTypes.h"

namespace {

namespace cfg = teleop::config;
namespace topics = teleop::dds::topics;
namespace msg = teleop::msg;
using eprosima::fastrtps::rtps::SerializedPayload_t;

TEST(DdsNaming, ParsesTheTwoNamingsAndNamesAnythingElse) {
  EXPECT_EQ(cfg::parseDdsNaming("native"), cfg::DdsNaming::kNative);
  EXPECT_EQ(cfg::parseDdsNaming("ros2"), cfg::DdsNaming::kRos2);
  EXPECT_FALSE(cfg::parseDdsNaming("ROS2").has_value());
  EXPECT_FALSE(cfg::parseDdsNaming("").has_value());
  EXPECT_EQ(cfg::ddsNamingProblem("ros2"), "");
  EXPECT_EQ(cfg::ddsNamingProblem("ros1"), "expected native or ros2, got 'ros1'");
  EXPECT_STREQ(cfg::ddsNamingName(cfg::DdsNaming::kRos2), "ros2");
}

TEST(DdsNaming, APairMustBeARos2NamespaceToken) {
  for (const char* ok : {"default", "arm1", "left_arm", "A", "_x"}) {
    EXPECT_EQ(cfg::ros2PairProblem(ok), "") << ok;
  }
  for (const char* bad : {"left-arm", "1arm", "9", "-"}) {
    EXPECT_NE(cfg::ros2PairProblem(bad).find("cannot be a ROS 2 namespace"), std::string::npos)
        << bad;
  }
}

TEST(DdsNaming, WireTopicNames) {
  EXPECT_EQ(topics::wireTopic(cfg::DdsNaming::kNative, "arm1", topics::kMasterState),
            "teleop/master_state");
  EXPECT_EQ(topics::wireTopic(cfg::DdsNaming::kRos2, "default", topics::kMasterState),
            "rt/teleop/master_state");
  EXPECT_EQ(topics::wireTopic(cfg::DdsNaming::kRos2, "", topics::kSlaveStatus),
            "rt/teleop/slave_status");
  EXPECT_EQ(topics::wireTopic(cfg::DdsNaming::kRos2, "arm1", topics::kMasterTelemetryBatch),
            "rt/arm1/teleop/master_telemetry_batch");
  EXPECT_EQ(topics::ros2TopicName("default", topics::kSlaveState), "/teleop/slave_state");
  EXPECT_EQ(topics::ros2TopicName("arm1", topics::kSlaveState), "/arm1/teleop/slave_state");
}

TEST(DdsNaming, ThePairOfARos2TopicInvertsWireTopic) {
  for (const char* topic : topics::kAll) {
    for (const char* pair : {"default", "arm1", "x_2"}) {
      const std::string wire = topics::wireTopic(cfg::DdsNaming::kRos2, pair, topic);
      EXPECT_EQ(topics::pairOfRos2Topic(wire), std::string(pair)) << wire;
    }
  }
  for (const char* other :
       {"teleop/master_state", "rt/teleop/other", "rt/x/y", "rt//teleop/master_state",
        "rt/a-b/teleop/master_state", "rt/1a/teleop/master_state", "rt/a/b/teleop/master_state",
        "rt/teleop/master_stateX", "rt/xteleop/master_state", "rt/", ""}) {
    EXPECT_FALSE(topics::pairOfRos2Topic(other).has_value()) << other;
  }
  const std::string too_long = "rt/" + std::string(300, 'a') + "/teleop/master_state";
  EXPECT_FALSE(topics::pairOfRos2Topic(too_long).has_value());
}

TEST(DdsNaming, Ros2InterfaceNames) {
  EXPECT_EQ(topics::ros2InterfaceName("teleop_msgs::msg::dds_::MasterState_"),
            "teleop_msgs/msg/MasterState");
  EXPECT_EQ(topics::ros2InterfaceName("teleop::msg::MasterState"), "teleop::msg::MasterState");
}

/// Serializes `sample` with type support `type` into a payload; returns its length.
template <class Type, class Sample>
std::uint32_t serialize(Type& type, const Sample& sample, SerializedPayload_t& payload) {
  payload.length = 0;
  payload.pos = 0;
  EXPECT_TRUE(type.serialize(const_cast<Sample*>(&sample), &payload));
  return payload.length;
}

msg::Telemetry telemetry() {
  msg::Telemetry t;
  t.seq(1234);
  t.stamp_ns(-5);
  t.session(0xabcdef01U);
  t.role(msg::Role::SLAVE);
  t.mode(msg::Mode::SAFE);
  t.axes(2);
  t.truth_known(true);
  t.position_hat_m()[1] = 0.25;
  t.sliding_variable()[0] = -3.5;
  t.peer_valid(true);
  t.peer_seq(77);
  t.actuator_saturations(9);
  t.cartesian_known(true);
  t.ee_position_m()[2] = 0.125;
  t.ee_force_N()[0] = -7.5;
  t.energy_margin_J()[1] = -0.375;
  t.clock_offset_ns(-1234);
  return t;
}

TEST(Ros2Types, TelemetryIsLaidOutAsTheMsgSays) {
  teleop::dds::Ros2Type<msg::TelemetryPubSubType> type;
  EXPECT_STREQ(type.getName(), "teleop_msgs::msg::dds_::Telemetry_");
  SerializedPayload_t payload(type.m_typeSize);
  const msg::Telemetry t = telemetry();
  // XCDR1 after the 4-byte header: seq 0, stamp 8, session 16, role 20, mode 21, axes 22,
  // truth_known 23, 11 arrays of 6 doubles from 24, peer_valid 552, peer_seq 560 ... the last
  // uint64 ends at 616, cartesian_known 616, ee_position_m 624, ee_force_n 648 .. 672, then
  // energy_in_j 672, energy_out_j 720, energy_margin_j 768, then round_trip_ns 816,
  // clock_offset_ns 824, delay_in_ns 832, delay_out_ns 840 .. 848, task_space 848,
  // tool_position_m 856, tool_target_m 880, tool_rotation_error_rad 904, tool_force_n 912,
  // tool_torque_nm 936, clutch 960, follow_state 961, follow_reason 962, tool_orientation_wxyz
  // 968 .. 1000. In ours, role and mode are 4 bytes each.
  ASSERT_EQ(serialize(type, t, payload), 4U + 1000U);
  EXPECT_EQ(type.getSerializedSizeProvider(nullptr)(), 4U + 1000U);
  const std::uint8_t* b = payload.data;
  EXPECT_EQ(b[1], 0x01);    // CDR_LE
  EXPECT_EQ(b[4 + 20], 1);  // ROLE_SLAVE
  EXPECT_EQ(b[4 + 21], 3);  // MODE_SAFE
  EXPECT_EQ(b[4 + 22], 2);
  EXPECT_EQ(b[4 + 23], 1);
  double d = 0.0;
  std::memcpy(&d, b + 4 + 24 + 4 * 48 + 8, 8);  // position_hat_m[1]: the 5th array
  EXPECT_EQ(d, 0.25);
  std::uint64_t u = 0;
  std::memcpy(&u, b + 4 + 560, 8);
  EXPECT_EQ(u, 77U);
  std::memcpy(&u, b + 4 + 608, 8);
  EXPECT_EQ(u, 9U);
  EXPECT_EQ(b[4 + 616], 1);
  std::memcpy(&d, b + 4 + 624 + 16, 8);
  EXPECT_EQ(d, 0.125);
  std::memcpy(&d, b + 4 + 648, 8);
  EXPECT_EQ(d, -7.5);
  std::memcpy(&d, b + 4 + 768 + 8, 8);
  EXPECT_EQ(d, -0.375);
  std::int64_t i = 0;
  std::memcpy(&i, b + 4 + 824, 8);
  EXPECT_EQ(i, -1234);

  msg::Telemetry back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back, t);
}

TEST(Ros2Types, ARoleOrModeOutOfRangeIsMalformed) {
  teleop::dds::Ros2Type<msg::StatusPubSubType> type;
  SerializedPayload_t payload(type.m_typeSize);
  msg::Status s;
  s.role(msg::Role::MASTER);
  s.mode(msg::Mode::STOPPED);
  s.tick(5);
  s.finished(true);
  // role 0, mode 1, session 4, tick 8, start_in_ns 16, state 24, telemetry 32, finished 40.
  ASSERT_EQ(serialize(type, s, payload), 4U + 41U);
  msg::Status back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back, s);
  for (const std::size_t at : {4U + 0U, 4U + 1U}) {
    const std::uint8_t saved = payload.data[at];
    payload.data[at] = at == 4U ? 2 : 5;  // ROLE_SLAVE + 1, MODE_STOPPED + 1
    const std::uint64_t before = teleop::dds::malformedOnThisThread();
    EXPECT_FALSE(type.deserialize(&payload, &back)) << at;
    EXPECT_EQ(teleop::dds::malformedOnThisThread(), before + 1);
    payload.data[at] = saved;
  }
  payload.length = 4U + 40U;  // truncated
  EXPECT_FALSE(type.deserialize(&payload, &back));
  payload.length = 4U + 41U + 4U;  // beyond the padding a writer may add
  EXPECT_FALSE(type.deserialize(&payload, &back));
}

TEST(Ros2Types, StatesHaveOurLayoutUnderTheRos2Name) {
  // No enumeration in MasterState: .msg expresses our layout exactly (octet = uint8).
  teleop::dds::Ros2Type<msg::MasterStatePubSubType> ros2;
  teleop::dds::GuardedType<msg::MasterStatePubSubType> native;
  EXPECT_STREQ(ros2.getName(), "teleop_msgs::msg::dds_::MasterState_");
  EXPECT_STREQ(native.getName(), "teleop::msg::MasterState");
  msg::MasterState m;
  m.seq(42);
  m.axes(1);
  m.human_force_hat_N()[0] = 12.5;
  m.env_force_hat_echo_N()[5] = -1.0;
  m.echo_valid(true);
  SerializedPayload_t a(ros2.m_typeSize);
  SerializedPayload_t b(native.m_typeSize);
  m.energy_in_J()[2] = 3.25;
  m.echo_arrival_ns(77);
  m.wave()[1] = -0.5;
  // echo_valid at 272, energy_in_j from 280, echo_stamp_ns 328, echo_arrival_ns 336, wave from
  // 344 .. 392, tool_valid 392, tool_position_m 400, tool_orientation_wxyz 424,
  // tool_velocity_m_per_s 456, follow_enabled 480, clutch 481, position_scale 488 .. 496
  m.tool_orientation_wxyz()[0] = 1.0;
  m.position_scale(2.0);
  ASSERT_EQ(serialize(ros2, m, a), 4U + 496U);
  ASSERT_EQ(serialize(native, m, b), a.length);
  EXPECT_EQ(std::memcmp(a.data, b.data, a.length), 0);
}

/// A sample with every byte of its serialized form 0x01 (so no field is at its default: a
/// field left out of ros2_types.cpp's lists comes back zero), read with the plain generated
/// type; `fix` then makes the enumerations valid.
template <class PubSub, class Fix>
typename PubSub::type everyFieldSet(Fix fix) {
  PubSub plain;
  typename PubSub::type sample;
  SerializedPayload_t payload(plain.m_typeSize);
  EXPECT_TRUE(plain.serialize(&sample, &payload));
  std::memset(payload.data + 4, 0x01, payload.length - 4);
  EXPECT_TRUE(plain.deserialize(&payload, &sample));
  fix(sample);
  return sample;
}

template <class PubSub, class Fix>
void roundTrip(Fix fix) {
  const typename PubSub::type sample = everyFieldSet<PubSub>(fix);
  teleop::dds::Ros2Type<PubSub> type;
  SerializedPayload_t payload(type.m_typeSize);
  serialize(type, sample, payload);
  typename PubSub::type back;
  ASSERT_TRUE(type.deserialize(&payload, &back)) << type.getName();
  EXPECT_TRUE(back == sample) << type.getName() << ": a field did not survive";
}

TEST(Ros2Types, EveryFieldSurvivesTheRoundTrip) {
  const auto none = [](auto&) {};
  const auto enums = [](auto& s) {
    s.role(msg::Role::SLAVE);
    s.mode(msg::Mode::RUNNING);
  };
  roundTrip<msg::MasterStatePubSubType>(none);
  roundTrip<msg::SlaveStatePubSubType>(none);
  roundTrip<msg::TelemetryPubSubType>(enums);
  roundTrip<msg::StatusPubSubType>(enums);
}

TEST(Ros2Types, BatchesConvertEveryTick) {
  teleop::dds::Ros2Type<msg::TelemetryBatchPubSubType> type;
  SerializedPayload_t payload(type.m_typeSize);
  static msg::TelemetryBatch batch;  // large: off the stack
  batch.count(2);
  batch.ticks()[0] = telemetry();
  batch.ticks()[1] = telemetry();
  batch.ticks()[1].mode(msg::Mode::RUNNING);
  serialize(type, batch, payload);
  static msg::TelemetryBatch back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back, batch);
  // tick 1's mode (tick 0 starts at 8: count, padding; it is 1000 bytes, so tick 1 at 1008)
  payload.data[4 + 1008 + 21] = 9;
  EXPECT_FALSE(type.deserialize(&payload, &back));
}

}  // namespace
