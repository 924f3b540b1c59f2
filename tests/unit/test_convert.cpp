// SPDX-License-Identifier: Apache-2.0
// Validation of received state samples (teleop::dds::check): what a listener rejects and
// counts before anything reaches the loop.
#include <gtest/gtest.h>

#include <limits>

#include "teleop.h"
#include "teleop/dds/convert.hpp"

namespace {

using teleop::dds::check;
using teleop::dds::kMaxWireMagnitude;
using teleop::dds::SampleCheck;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

teleop::msg::MasterState master(int axes) {
  teleop::msg::MasterState s;
  s.axes(static_cast<std::uint8_t>(axes));
  for (std::size_t i = 0; i < 6; ++i) {
    s.position_hat_m()[i] = 0.1;
    s.velocity_hat_m_per_s()[i] = -0.2;
    s.human_force_hat_N()[i] = 20.0;
    s.injection_m_per_s2()[i] = 3.0;
    s.env_force_hat_echo_N()[i] = -4.0;
  }
  return s;
}

teleop::msg::SlaveState slave(int axes) {
  teleop::msg::SlaveState s;
  s.axes(static_cast<std::uint8_t>(axes));
  for (std::size_t i = 0; i < 6; ++i) {
    s.env_force_hat_N()[i] = 2.5;
    s.position_hat_m()[i] = 0.1;
    s.velocity_hat_m_per_s()[i] = 0.3;
  }
  return s;
}

// Every array, every used axis: NaN, infinity and a huge finite value are each caught.
template <class Sample, class... Fields>
void expectEachValueChecked(Sample (*make)(int), int axes, Fields... fields) {
  for (auto field : {fields...}) {
    for (int a = 0; a < axes; ++a) {
      const auto at = static_cast<std::size_t>(a);
      for (const auto& [value, expected] :
           {std::pair{kNaN, SampleCheck::kNonFinite}, std::pair{-kInf, SampleCheck::kNonFinite},
            std::pair{1e300, SampleCheck::kOutOfRange},
            std::pair{-2.0 * kMaxWireMagnitude, SampleCheck::kOutOfRange},
            std::pair{kMaxWireMagnitude, SampleCheck::kOk}}) {
        Sample s = make(axes);
        (s.*field)()[at] = value;
        EXPECT_EQ(check(s, axes), expected) << "axis " << a << " value " << value;
      }
    }
  }
}

TEST(SampleCheck, WellFormedSamplesPass) {
  for (int axes = 1; axes <= 6; ++axes) {
    EXPECT_EQ(check(master(axes), axes), SampleCheck::kOk);
    EXPECT_EQ(check(slave(axes), axes), SampleCheck::kOk);
  }
}

TEST(SampleCheck, AnAxisCountOtherThanOursIsRejected) {
  EXPECT_EQ(check(master(2), 1), SampleCheck::kWrongAxes);
  EXPECT_EQ(check(master(7), 1), SampleCheck::kWrongAxes);
  EXPECT_EQ(check(master(0), 1), SampleCheck::kWrongAxes);
  EXPECT_EQ(check(slave(1), 3), SampleCheck::kWrongAxes);
  EXPECT_EQ(check(slave(255), 6), SampleCheck::kWrongAxes);
}

TEST(SampleCheck, NonFiniteAndOutOfRangeValuesAreRejectedInEveryField) {
  using M = teleop::msg::MasterState;
  using S = teleop::msg::SlaveState;
  using MField = std::array<double, 6>& (M::*)();
  using SField = std::array<double, 6>& (S::*)();
  for (int axes : {1, 3, 6}) {
    expectEachValueChecked(
        &master, axes, static_cast<MField>(&M::position_hat_m),
        static_cast<MField>(&M::velocity_hat_m_per_s), static_cast<MField>(&M::human_force_hat_N),
        static_cast<MField>(&M::injection_m_per_s2), static_cast<MField>(&M::env_force_hat_echo_N));
    expectEachValueChecked(&slave, axes, static_cast<SField>(&S::env_force_hat_N),
                           static_cast<SField>(&S::position_hat_m),
                           static_cast<SField>(&S::velocity_hat_m_per_s));
  }
}

TEST(SampleCheck, NonFiniteWinsOverOutOfRange) {
  auto s = master(2);
  s.position_hat_m()[0] = 1e300;
  s.env_force_hat_echo_N()[1] = kNaN;
  EXPECT_EQ(check(s, 2), SampleCheck::kNonFinite);
}

TEST(SampleCheck, SlotsBeyondTheAxisCountAreIgnored) {
  auto m = master(2);
  auto s = slave(2);
  for (std::size_t i = 2; i < 6; ++i) {
    m.position_hat_m()[i] = kNaN;
    s.velocity_hat_m_per_s()[i] = 1e300;
  }
  EXPECT_EQ(check(m, 2), SampleCheck::kOk);
  EXPECT_EQ(check(s, 2), SampleCheck::kOk);
}

TEST(BatchCount, OnlyOneToMaxBatchTicksIsValid) {
  using teleop::dds::kMaxBatchTicks;
  using teleop::dds::validCount;
  teleop::msg::MasterStateBatch mb;
  teleop::msg::SlaveStateBatch sb;
  teleop::msg::TelemetryBatch tb;
  for (int n = 0; n <= 255; ++n) {
    mb.count(static_cast<std::uint8_t>(n));
    sb.count(static_cast<std::uint8_t>(n));
    tb.count(static_cast<std::uint8_t>(n));
    const bool valid = n >= 1 && n <= kMaxBatchTicks;
    EXPECT_EQ(validCount(mb), valid) << n;
    EXPECT_EQ(validCount(sb), valid) << n;
    EXPECT_EQ(validCount(tb), valid) << n;
  }
  EXPECT_EQ(static_cast<int>(mb.ticks().size()), kMaxBatchTicks);
}

}  // namespace

namespace {

teleop::msg::MasterState masterWithTool() {
  teleop::msg::MasterState s = master(6);
  s.tool_valid(true);
  s.tool_position_m() = {0.2, 0.0, -0.01};
  s.tool_orientation_wxyz() = {1.0, 0.0, 0.0, 0.0};
  s.tool_velocity_m_per_s() = {0.01, 0.0, 0.0};
  s.follow_enabled(true);
  s.position_scale(2.0);
  return s;
}

teleop::msg::SlaveState slaveWithTool() {
  teleop::msg::SlaveState s = slave(6);
  s.tool_valid(true);
  s.render_force_N() = {0.0, 0.0, 0.5};
  s.follow_state(2);
  s.follow_reason(3);
  s.tool_position_m() = {0.45, 0.0, -0.12};
  s.tool_orientation_wxyz() = {0.0, 0.0, 1.0, 0.0};
  s.wrench_hat() = {0.0, 0.0, -5.0, 0.0, 0.0, 0.0};
  return s;
}

}  // namespace

TEST(SampleCheck, TheTaskSpaceFieldsAreChecked) {
  EXPECT_EQ(check(masterWithTool(), 6), SampleCheck::kOk);
  EXPECT_EQ(check(slaveWithTool(), 6), SampleCheck::kOk);
  auto expect = [](auto s, SampleCheck want, const char* what) {
    EXPECT_EQ(check(s, 6), want) << what;
  };
  auto m = masterWithTool();
  m.tool_position_m()[1] = kNaN;
  expect(m, SampleCheck::kNonFinite, "master tool position NaN");
  m = masterWithTool();
  m.tool_velocity_m_per_s()[2] = 1e300;
  expect(m, SampleCheck::kOutOfRange, "master tool velocity huge");
  m = masterWithTool();
  m.tool_orientation_wxyz() = {0.0, 0.0, 0.0, 0.0};
  expect(m, SampleCheck::kOutOfRange, "a zero quaternion");
  m.tool_orientation_wxyz() = {3.0, 0.0, 0.0, 0.0};
  expect(m, SampleCheck::kOutOfRange, "a quaternion of norm 3");
  m = masterWithTool();
  for (const double scale : {0.0, 1e-4, 1e4, -2.0}) {
    m.position_scale(scale);
    expect(m, SampleCheck::kOutOfRange, "a position scale outside [1e-3, 1e3]");
  }
  m.position_scale(kInf);
  expect(m, SampleCheck::kNonFinite, "an infinite scale");
  // Not valid: its fields are not used, but garbage in them is still refused, never copied.
  m = masterWithTool();
  m.tool_valid(false);
  m.tool_orientation_wxyz() = {0.0, 0.0, 0.0, 0.0};
  m.position_scale(0.0);
  expect(m, SampleCheck::kOk, "an unused tool of zeros");
  m.tool_position_m()[0] = kNaN;
  expect(m, SampleCheck::kNonFinite, "an unused tool with a NaN");

  auto s = slaveWithTool();
  s.render_force_N()[0] = kNaN;
  expect(s, SampleCheck::kNonFinite, "render force NaN");
  s = slaveWithTool();
  s.wrench_hat()[5] = -1e300;
  expect(s, SampleCheck::kOutOfRange, "wrench huge");
  s = slaveWithTool();
  s.tool_target_m()[1] = kInf;
  expect(s, SampleCheck::kNonFinite, "target infinite");
  s = slaveWithTool();
  s.follow_state(5);
  expect(s, SampleCheck::kOutOfRange, "follow state 5");
  s = slaveWithTool();
  s.follow_reason(6);
  expect(s, SampleCheck::kOutOfRange, "follow reason 6");
}

TEST(Convert, TheToolCrossesTheWireUnchanged) {
  teleop::core::MasterToSlave m = teleop::core::MasterToSlave::zeros(6);
  m.tool.valid = true;
  m.tool.position_m = {0.1, -0.2, 0.3};
  m.tool.orientation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  m.tool.velocity_m_per_s = {1e-3, 2e-3, -3e-3};
  m.tool.enabled = true;
  m.tool.clutch = true;
  m.tool.position_scale = 0.25;
  teleop::msg::MasterState wire;
  teleop::dds::toWire(m, 0, 1, wire);
  ASSERT_EQ(check(wire, 6), SampleCheck::kOk);
  teleop::core::MasterToSlave back = teleop::core::MasterToSlave::zeros(6);
  teleop::dds::fromWire(wire, 6, back);
  EXPECT_TRUE(back.tool.valid && back.tool.enabled && back.tool.clutch);
  EXPECT_EQ(back.tool.position_m, m.tool.position_m);
  EXPECT_EQ(back.tool.orientation.coeffs(), m.tool.orientation.coeffs());
  EXPECT_EQ(back.tool.velocity_m_per_s, m.tool.velocity_m_per_s);
  EXPECT_EQ(back.tool.position_scale, 0.25);

  teleop::core::SlaveToMaster s = teleop::core::SlaveToMaster::zeros(6);
  s.tool.valid = true;
  s.tool.render_force_N = {0.1, 0.2, 0.3};
  s.tool.follow_state = 3;
  s.tool.reason = 4;
  s.tool.position_m = {0.4, 0.5, 0.6};
  s.tool.orientation = Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
  s.tool.target_m = {0.7, 0.8, 0.9};
  s.tool.wrench_hat << 1, 2, 3, 4, 5, 6;
  teleop::msg::SlaveState sw;
  teleop::dds::toWire(s, 0, 1, sw);
  ASSERT_EQ(check(sw, 6), SampleCheck::kOk);
  teleop::core::SlaveToMaster sb = teleop::core::SlaveToMaster::zeros(6);
  teleop::dds::fromWire(sw, 6, sb);
  EXPECT_TRUE(sb.tool.valid);
  EXPECT_EQ(sb.tool.render_force_N, s.tool.render_force_N);
  EXPECT_EQ(sb.tool.follow_state, 3);
  EXPECT_EQ(sb.tool.reason, 4);
  EXPECT_EQ(sb.tool.position_m, s.tool.position_m);
  EXPECT_EQ(sb.tool.orientation.coeffs(), s.tool.orientation.coeffs());
  EXPECT_EQ(sb.tool.target_m, s.tool.target_m);
  EXPECT_EQ(sb.tool.wrench_hat, s.tool.wrench_hat);
}

TEST(OperatorCommand, OnlyKnownFieldsAndAScaleInRangeAreValid) {
  using teleop::dds::validCommand;
  teleop::msg::OperatorCommand c;
  EXPECT_FALSE(validCommand(c)) << "no field set";
  c.fields(teleop::dds::kCommandClutch);
  EXPECT_TRUE(validCommand(c));
  c.fields(teleop::dds::kCommandFollow | teleop::dds::kCommandClutch);
  EXPECT_TRUE(validCommand(c));
  c.fields(8);
  EXPECT_FALSE(validCommand(c)) << "an unknown bit";
  c.fields(teleop::dds::kCommandScale);
  for (const double bad : {0.0, -1.0, 1e-4, 1e4, kNaN, kInf}) {
    c.position_scale(bad);
    EXPECT_FALSE(validCommand(c)) << bad;
  }
  for (const double good : {1e-3, 0.5, 2.0, 1e3}) {
    c.position_scale(good);
    EXPECT_TRUE(validCommand(c)) << good;
  }
  // A scale not asked for is not read.
  c.fields(teleop::dds::kCommandClutch);
  c.position_scale(kNaN);
  EXPECT_TRUE(validCommand(c));
}
