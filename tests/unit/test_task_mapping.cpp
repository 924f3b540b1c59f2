// SPDX-License-Identifier: Apache-2.0
// Task-space mapping (core::TaskSpaceMapping, issue 21): registration and scale in closed form,
// no jump at clutch-in or at a scale change, the follow state machine's transitions and
// reasons, the workspace box felt at the master, direction-keeping force saturation and its
// ramp, no hemisphere flips, relative orientation, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "teleop/core/task_mapping.hpp"

namespace {

using teleop::core::TaskSpaceMapping;
using Q = Eigen::Quaterniond;
using V = Eigen::Vector3d;
using State = TaskSpaceMapping::State;
using Reason = TaskSpaceMapping::Reason;

constexpr double kPi = 3.14159265358979323846;

Q about(const V& axis, double angle_rad) { return Q(Eigen::AngleAxisd(angle_rad, axis)); }

TaskSpaceMapping::Config config() {
  TaskSpaceMapping::Config c;
  c.registration_rotation = about(V::UnitZ(), kPi / 2);  // master x is slave y
  c.registration_offset_m = V(0.3, -0.2, 0.1);
  c.force_ramp_s = 0.0;
  return c;
}

/// Inputs with the master aligned to the slave (R q_m = q_s), both still.
TaskSpaceMapping::Inputs aligned(const TaskSpaceMapping::Config& c) {
  TaskSpaceMapping::Inputs in;
  in.enabled = true;
  in.slave.position_m = V(0.5, 0.1, 0.2);
  in.slave.orientation = about(V::UnitX(), 0.3);
  in.master.position_m = V(0.01, 0.02, 0.03);
  in.master.orientation = c.registration_rotation.conjugate() * in.slave.orientation;
  return in;
}

TEST(TaskSpaceMapping, ARegisteredScaledMotionLandsWhereTheAlgebraSays) {
  TaskSpaceMapping::Config c = config();
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  in.position_scale = 0.5;
  const auto& first = map.step(in);
  EXPECT_EQ(first.state, State::kFollowing);
  EXPECT_TRUE(first.anchored);
  EXPECT_TRUE(first.target.position_m.isApprox(in.slave.position_m, 1e-12));  // no jump
  EXPECT_NEAR(first.orientation_error_rad, 0.0, 1e-9);
  in.master.position_m += V(0.1, 0.0, 0.0);  // master +x is slave +y, halved
  const auto& moved = map.step(in);
  EXPECT_TRUE(moved.target.position_m.isApprox(V(0.5, 0.15, 0.2), 1e-12))
      << moved.target.position_m.transpose();
  // A turn of the handle about the master's z turns the tool the same in the slave's frame.
  in.master.orientation = about(V::UnitZ(), 0.2) * in.master.orientation;
  const auto& turned = map.step(in);
  const Q expected = c.registration_rotation * about(V::UnitZ(), 0.2) *
                     c.registration_rotation.conjugate() * in.slave.orientation;
  EXPECT_NEAR(std::abs(turned.target.orientation.dot(expected)), 1.0, 1e-12);
}

TEST(TaskSpaceMapping, NothingJumpsAtAClutchInOrAScaleChange) {
  TaskSpaceMapping::Config c = config();
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  map.step(in);
  in.master.position_m += V(0.0, 0.05, 0.0);
  map.step(in);
  in.slave.position_m = map.output().target.position_m + V(0.0002, 0.0, 0.0);  // tracking
  in.clutch = true;
  const auto& clutched = map.step(in);
  EXPECT_EQ(clutched.state, State::kClutched);
  EXPECT_EQ(clutched.reason, Reason::kClutchHeld);
  const V held = clutched.target.position_m;
  EXPECT_TRUE(held.isApprox(in.slave.position_m, 1e-12));
  EXPECT_TRUE(clutched.master_force_N.isZero());  // the master is free
  // The operator repositions the hand: the slave holds.
  in.master.position_m += V(0.2, -0.1, 0.05);
  in.master.orientation = about(V::UnitY(), 0.4) * in.master.orientation;
  EXPECT_TRUE(map.step(in).target.position_m.isApprox(held, 1e-12));
  // Clutch-in: re-anchored on the slave's measured pose, whatever the hand did meanwhile.
  in.clutch = false;
  in.slave.position_m += V(0.00005, 0.0, 0.0);
  const auto& engaged = map.step(in);
  EXPECT_EQ(engaged.state, State::kFollowing);
  EXPECT_TRUE(engaged.anchored);
  EXPECT_LE((engaged.target.position_m - in.slave.position_m).norm(), 1e-12);
  EXPECT_NEAR(engaged.orientation_error_rad, 0.0, 1e-9);
  // A scale change re-anchors on the current target (the tool lags it by its tracking error,
  // which must not step), and then scales.
  const V at_change = map.step(in).target.position_m;
  in.slave.position_m = at_change + V(0.0003, 0.0, -0.0002);
  in.slave.orientation = about(V::UnitX(), 0.01) * in.slave.orientation;
  const Q turned_at_change = map.output().target.orientation;
  in.position_scale = 0.25;
  const auto& rescaled = map.step(in);
  EXPECT_TRUE(rescaled.anchored);
  EXPECT_LE((rescaled.target.position_m - at_change).norm(), 1e-12);
  EXPECT_NEAR(std::abs(rescaled.target.orientation.dot(turned_at_change)), 1.0, 1e-12);
  in.master.position_m += V(0.04, 0.0, 0.0);
  EXPECT_TRUE(map.step(in).target.position_m.isApprox(at_change + V(0.0, 0.01, 0.0), 1e-12));
}

TEST(TaskSpaceMapping, TheStateMachineWaitsSaysWhyAndReportsAnUnreachableTarget) {
  TaskSpaceMapping::Config c = config();
  c.cannot_follow_m = 0.01;
  c.cannot_follow_s = 0.05;
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  in.enabled = false;
  EXPECT_EQ(map.step(in).state, State::kDisabled);
  EXPECT_EQ(map.output().reason, Reason::kNotEnabled);
  // Enabled with the handle turned 30 degrees off the tool: aligning, and why.
  in.enabled = true;
  const Q true_orientation = in.master.orientation;
  in.master.orientation = about(V::UnitX(), kPi / 6) * true_orientation;
  EXPECT_EQ(map.step(in).state, State::kAligning);
  EXPECT_EQ(map.output().reason, Reason::kOrientationMisaligned);
  EXPECT_TRUE(map.output().target.position_m.isApprox(in.slave.position_m));  // holds
  in.master.orientation = true_orientation;
  in.master_velocity_m_per_s = V(0.1, 0.0, 0.0);
  EXPECT_EQ(map.step(in).reason, Reason::kMasterMoving);
  in.master_velocity_m_per_s.setZero();
  EXPECT_EQ(map.step(in).state, State::kFollowing);
  EXPECT_STREQ(TaskSpaceMapping::reasonText(map.output().reason), "following");
  EXPECT_STREQ(TaskSpaceMapping::stateText(map.output().state), "following");
  EXPECT_STREQ(TaskSpaceMapping::stateText(State::kCannotFollow), "cannot follow");
  // The slave stays 3 cm short of its target (a wall): cannot follow after 50 ms, felt.
  in.master.position_m += V(0.0, -0.03, 0.0);  // master -y is slave +x
  const V target = map.step(in).target.position_m;
  for (int k = 0; k < 60; ++k) map.step(in);
  EXPECT_EQ(map.output().state, State::kCannotFollow);
  EXPECT_EQ(map.output().reason, Reason::kSlaveCannotReach);
  // The spring pulls the master back towards where the slave is (slave -x is master +y).
  EXPECT_GT(map.output().follow_error_force_N.y(), 5.0);
  // The slave gets there: following again.
  in.slave.position_m = target;
  EXPECT_EQ(map.step(in).state, State::kFollowing);
  EXPECT_TRUE(map.output().follow_error_force_N.isZero());
}

TEST(TaskSpaceMapping, AHoldIsLatchedWhereTheSlaveWasWhenItBegan) {
  // Disabled, then aligning: the slave pushed away meanwhile is pulled back to where it was,
  // not followed (a target re-taken from each measurement would hold nothing).
  TaskSpaceMapping::Config c = config();
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  in.enabled = false;
  const V start = in.slave.position_m;
  map.step(in);
  in.slave.position_m += V(0.0, 0.0, -0.02);
  EXPECT_TRUE(map.step(in).target.position_m.isApprox(start, 1e-12));
  in.enabled = true;
  in.master_velocity_m_per_s = V(1.0, 0.0, 0.0);  // moving: aligning
  EXPECT_EQ(map.step(in).state, State::kAligning);
  EXPECT_TRUE(map.output().target.position_m.isApprox(start, 1e-12));
  // Following re-anchors on the measured pose; the next hold (the clutch) latches anew.
  in.master_velocity_m_per_s.setZero();
  EXPECT_EQ(map.step(in).state, State::kFollowing);
  in.clutch = true;
  const V at_clutch = in.slave.position_m;
  EXPECT_EQ(map.step(in).state, State::kClutched);
  in.slave.position_m += V(0.01, 0.0, 0.0);
  EXPECT_TRUE(map.step(in).target.position_m.isApprox(at_clutch, 1e-12));
}

TEST(TaskSpaceMapping, TheWorkspaceBoxHoldsTheTargetAndIsFeltAtTheMaster) {
  TaskSpaceMapping::Config c = config();
  c.registration_rotation = Q::Identity();
  c.workspace_min_m = V(0.4, 0.0, 0.1);
  c.workspace_max_m = V(0.6, 0.2, 0.3);
  c.workspace_stiffness_N_per_m = 1000.0;
  c.max_force_N = 100.0;
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  map.step(in);
  in.master.position_m += V(0.15, 0.0, 0.0);  // the target would be at x = 0.65
  const auto& out = map.step(in);
  EXPECT_NEAR(out.target.position_m.x(), 0.6, 1e-12);
  EXPECT_NEAR(out.workspace_force_N.x(), -1000.0 * 0.05, 1e-9);
  EXPECT_NEAR(out.master_force_N.x(), -50.0, 1e-9);
  // The target's velocity is the master's, mapped, but none along the axis the box holds.
  in.master_velocity_m_per_s = V(0.1, 0.05, 0.0);
  const auto& moving = map.step(in);
  EXPECT_EQ(moving.target_velocity_m_per_s.x(), 0.0);
  EXPECT_NEAR(moving.target_velocity_m_per_s.y(), c.position_scale * 0.05, 1e-12);
}

TEST(TaskSpaceMapping, ASoftBoxSlowsTheTargetToTheFaceAndAnAnchorInItsBandDoesNotJump) {
  TaskSpaceMapping::Config c = config();
  c.registration_rotation = Q::Identity();
  c.workspace_min_m = V(0.4, 0.0, 0.1);
  c.workspace_max_m = V(0.6, 0.2, 0.3);
  c.workspace_soft_m = 0.01;
  c.workspace_stiffness_N_per_m = 1000.0;
  c.max_force_N = 100.0;
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);  // the slave at x = 0.5: 9 cm inside the band
  map.step(in);
  // Inside the band's knee (x <= 0.59): exact. Past it: towards the face, never on it.
  in.master.position_m.x() += 0.08;
  EXPECT_NEAR(map.step(in).target.position_m.x(), 0.58, 1e-12);
  double last = 0.0;
  for (const double dx : {0.095, 0.11, 0.15, 0.5}) {
    in.master.position_m.x() = aligned(c).master.position_m.x() + dx;
    const double x = map.step(in).target.position_m.x();
    const double expected = 0.6 - 0.01 * std::exp(-(0.5 + dx - 0.59) / 0.01);
    EXPECT_NEAR(x, expected, 1e-12) << dx;
    EXPECT_LE(x, 0.6);  // below it, until the approach is below a double's resolution there
    if (dx < 0.2) {
      EXPECT_LT(x, 0.6);
    }
    EXPECT_GT(x, last);
    last = x;
  }
  // Felt: what the band takes off, 1000 N/m x (0.5 + 0.5 - x).
  EXPECT_NEAR(map.output().workspace_force_N.x(), -1000.0 * (1.0 - last), 1e-9);
  // The target's velocity shrinks with the band's slope (e^-1 at 1 cm past the knee).
  in.master.position_m.x() = aligned(c).master.position_m.x() + 0.1;
  in.master_velocity_m_per_s = V(0.1, 0.0, 0.0);
  EXPECT_NEAR(map.step(in).target_velocity_m_per_s.x(), c.position_scale * 0.1 * std::exp(-1.0),
              1e-12);
  // Clutch, the slave now in the band (x = 0.595), release: the target starts on the tool.
  in.master_velocity_m_per_s.setZero();
  in.clutch = true;
  map.step(in);
  in.slave.position_m.x() = 0.595;
  in.clutch = false;
  const auto& again = map.step(in);
  EXPECT_TRUE(again.anchored);
  EXPECT_NEAR(again.target.position_m.x(), 0.595, 1e-12);
  in.master.position_m.x() += 0.001;  // and moves on from there, softly
  EXPECT_GT(map.step(in).target.position_m.x(), 0.595);
  EXPECT_LT(map.output().target.position_m.x(), 0.6);
  c.workspace_soft_m = 0.1;  // half the box's 0.2 m: refused
  EXPECT_THROW(TaskSpaceMapping{c}, std::invalid_argument);
}

TEST(TaskSpaceMapping, TheFeltForceIsSaturatedAlongItsDirectionAndRampedIn) {
  TaskSpaceMapping::Config c = config();
  c.registration_rotation = Q::Identity();
  c.max_force_N = 20.0;
  c.force_ramp_s = 0.1;
  c.force_scale = 2.0;
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  in.slave_force_N = V(30.0, 0.0, 40.0);  // 50 N on the environment: felt as -2 x that
  for (int k = 0; k < 50; ++k) map.step(in);
  const V half = map.output().master_force_N;
  EXPECT_NEAR(half.norm(), 20.0 * 0.5, 1e-9);  // 50 ms into a 100 ms ramp, at the limit
  for (int k = 0; k < 100; ++k) map.step(in);
  const V full = map.output().master_force_N;
  EXPECT_NEAR(full.norm(), 20.0, 1e-9);
  EXPECT_TRUE(full.normalized().isApprox(V(-0.6, 0.0, -0.8), 1e-12));
}

TEST(TaskSpaceMapping, TheTargetQuaternionNeverFlipsHemisphere) {
  TaskSpaceMapping::Config c = config();
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  Q last = map.step(in).target.orientation;
  for (int k = 0; k < 200; ++k) {
    // A handle turning through pi and beyond, its quaternion given with either sign.
    Q q = about(V::UnitZ(), 0.02 * k) * aligned(c).master.orientation;
    if (k % 3 == 0) q.coeffs() *= -1.0;
    in.master.orientation = q;
    const Q now = map.step(in).target.orientation;
    EXPECT_GE(now.dot(last), 0.0) << k;
    last = now;
  }
}

TEST(TaskSpaceMapping, RelativeOrientationNeedsNoAlignmentAndTurnsTheToolInItsOwnFrame) {
  TaskSpaceMapping::Config c = config();
  c.orientation = TaskSpaceMapping::OrientationMode::kRelative;
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  in.master.orientation = about(V::UnitY(), 1.0);  // far from the tool: no matter
  EXPECT_EQ(map.step(in).state, State::kFollowing);
  EXPECT_NEAR(map.output().orientation_error_rad, 0.0, 1e-9);
  const Q q0 = in.master.orientation;
  in.master.orientation = q0 * about(V::UnitX(), 0.5);  // about the handle's own x
  const Q expected = in.slave.orientation * about(V::UnitX(), 0.5);
  EXPECT_NEAR(std::abs(map.step(in).target.orientation.dot(expected)), 1.0, 1e-12);
}

TEST(TaskSpaceMapping, BadConfigThrowsAndBadInputHolds) {
  auto bad = [](auto change) {
    TaskSpaceMapping::Config c = config();
    change(c);
    EXPECT_THROW(TaskSpaceMapping{c}, std::invalid_argument);
  };
  bad([](TaskSpaceMapping::Config& c) { c.position_scale = 0.0; });
  bad([](TaskSpaceMapping::Config& c) { c.workspace_min_m = c.workspace_max_m; });
  bad([](TaskSpaceMapping::Config& c) { c.registration_offset_m.x() = NAN; });
  bad([](TaskSpaceMapping::Config& c) { c.max_force_N = -1.0; });
  TaskSpaceMapping::Config c = config();
  TaskSpaceMapping map(c);
  TaskSpaceMapping::Inputs in = aligned(c);
  const V target = map.step(in).target.position_m;
  in.master.position_m.x() = NAN;
  EXPECT_TRUE(map.step(in).target.position_m.isApprox(target));
  in.master.position_m.x() = 0.0;
  in.position_scale = 0.0;
  EXPECT_EQ(map.step(in).state, State::kFollowing);  // held, not re-anchored at scale 0
}

}  // namespace
