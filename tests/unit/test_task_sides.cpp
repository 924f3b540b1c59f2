// SPDX-License-Identifier: Apache-2.0
// MasterSide and SlaveSide on the task-space path (docs/task_space.md), closed form on a
// Cartesian robot (three slides: the tool is q, J = [I; 0]) with no device in the loop: what the
// master sends (its tool, the operator's controls), what it renders (the slave's force through
// J^T), what the slave's mapping makes of it (hold, follow, clutch) and what it sends back, and
// the construction errors.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "slides.hpp"
#include "teleop/core/sides.hpp"

namespace tc = teleop::core;

namespace {

using teleop::test::Slides;

const tc::JointVector kStart = (tc::JointVector(3) << 0.1, -0.2, 0.3).finished();

tc::SlidingModeObserver::Config observer(double q0) {
  tc::SlidingModeObserver::Config o;
  o.mass_kg = 1.0;
  o.lambda1_m_per_s = 1.0;
  o.lambda2_m_per_s2 = 10.0;
  o.w1_rad_per_s = 628.0;
  o.w2_rad_per_s = 30.0;
  o.substep_s = 1e-5;
  o.substeps_per_period = 100;
  o.mode = tc::ObserverMode::kImproved;
  o.initial_position_m = q0;
  return o;
}

std::unique_ptr<tc::DynamicsModel> unitMasses() {
  tc::LinearDynamics::Config c;
  c.dof = 3;
  for (int i = 0; i < 3; ++i) c.axes[i] = {1.0, 0.0, 0.0};
  return std::make_unique<tc::LinearDynamics>(c);
}

tc::MasterSide::Config masterConfig() {
  tc::MasterSide::Config c;
  c.axes = 3;
  c.control_period_s = 0.001;
  c.command_limit_N.assign(3, 1e3);
  for (int i = 0; i < 3; ++i) {
    tc::MasterSide::AxisConfig a;
    a.observer = observer(kStart[i]);
    a.controller.plant = {1.0, 0.0, 0.0};
    a.controller.desired = {1.0, 1.0, 0.0};
    c.axis.push_back(a);
  }
  c.make_dynamics = unitMasses;
  c.task_space.make_kinematics = [] { return std::make_unique<Slides>(); };
  c.task_space.renderer.damping_Ns_per_m.setZero();
  c.task_space.renderer.actuated = 0b111;
  c.task_space.position_scale = 2.0;
  return c;
}

tc::SlaveSide::Config slaveConfig() {
  tc::SlaveSide::Config c;
  c.axes = 3;
  c.control_period_s = 0.001;
  c.command_limit_N.assign(3, 1e3);
  for (int i = 0; i < 3; ++i) {
    tc::SlaveSide::AxisConfig a;
    a.observer = observer(kStart[i]);
    a.controller.slave_plant = {1.0, 0.0, 0.0};
    a.controller.slave_desired = {1.0, 10.0, 100.0};
    a.controller.master_desired = {1.0, 1.0, 0.0};
    a.controller.master_mass_kg = 1.0;
    a.controller.gain_Kg = 1.0;
    a.controller.boundary_layer_eps = 0.1;
    a.controller.dt_s = 0.001;
    c.axis.push_back(a);
  }
  c.make_dynamics = unitMasses;
  c.task_space.make_kinematics = [] { return std::make_unique<Slides>(); };
  tc::TaskSlidingModeController::Config& law = c.task_space.law;
  law.task_rows = tc::DampedLeastSquares::kPosition;
  law.dls = {1e-6, 1e-6};
  c.task_space.mapping.position_scale = 2.0;
  c.task_space.mapping.orientation = tc::TaskSpaceMapping::OrientationMode::kRelative;
  return c;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

using State = tc::TaskSpaceMapping::State;

}  // namespace

TEST(TaskSides, TheMasterSendsItsToolAndControlsAndRendersTheSlavesForce) {
  tc::MasterSide master(masterConfig());
  ASSERT_TRUE(master.taskSpace());
  tc::MasterSide::Result out = tc::MasterSide::Result::zeros(3);
  tc::SlaveToMaster from = tc::SlaveToMaster::zeros(3);
  from.valid = true;
  from.tool.valid = true;
  from.tool.render_force_N = Eigen::Vector3d(1.5, -2.0, 0.25);
  from.tool.follow_state = static_cast<std::uint8_t>(State::kFollowing);
  master.setControls({true, true, 3.0});
  master.setControls({true, true, -1.0});  // a bad scale is ignored, the rest applied
  ASSERT_EQ(master.step(0, kStart, from, out), tc::StepStatus::kOk);
  const tc::MasterTool& m = out.to_slave.tool;
  EXPECT_TRUE(m.valid);
  EXPECT_TRUE(m.enabled);
  EXPECT_TRUE(m.clutch);
  EXPECT_EQ(m.position_scale, 3.0);
  EXPECT_LT((m.position_m - kStart.head<3>()).norm(), 1e-9);  // the observer starts at rest there
  // At rest, no gravity, no spring or damper: the command is J^T F = F.
  EXPECT_LT((out.command_N.head<3>() - from.tool.render_force_N).norm(), 1e-6);
  EXPECT_TRUE(out.telemetry.task_space);
  EXPECT_TRUE(out.telemetry.clutch);
  EXPECT_EQ(out.telemetry.follow_state, static_cast<std::uint8_t>(State::kFollowing));
  EXPECT_EQ(out.telemetry.render_force_N, from.tool.render_force_N);
  // No peer sample: nothing rendered.
  tc::SlaveToMaster none = tc::SlaveToMaster::zeros(3);
  ASSERT_EQ(master.step(1, kStart, none, out), tc::StepStatus::kOk);
  EXPECT_LT(out.command_N.norm(), 1e-6);
  EXPECT_EQ(out.telemetry.follow_state, 0);
}

TEST(TaskSides, TheSlaveHoldsFollowsScaledAndClutches) {
  tc::SlaveSide slave(slaveConfig());
  ASSERT_TRUE(slave.taskSpace());
  tc::SlaveSide::Result out = tc::SlaveSide::Result::zeros(3);
  tc::MasterToSlave from = tc::MasterToSlave::zeros(3);
  // Nothing from the master yet: disabled, the target on the measured tool.
  ASSERT_EQ(slave.step(0, kStart, from, out), tc::StepStatus::kOk);
  EXPECT_EQ(out.to_master.tool.follow_state, static_cast<std::uint8_t>(State::kDisabled));
  EXPECT_EQ(out.telemetry.tool_target_m, Eigen::Vector3d(kStart.head<3>()));
  // The master's tool at p0, enabled, still: following, anchored there.
  const Eigen::Vector3d p0(0.5, 0.5, 0.5);
  from.valid = true;
  from.position_hat_m = kStart;
  from.tool.valid = true;
  from.tool.enabled = true;
  from.tool.position_m = p0;
  from.tool.position_scale = 2.0;
  ASSERT_EQ(slave.step(1, kStart, from, out), tc::StepStatus::kOk);
  EXPECT_EQ(out.telemetry.follow_state, static_cast<std::uint8_t>(State::kFollowing));
  // The master moves by d: the target by 2 d from the slave's tool at the anchor.
  const Eigen::Vector3d d(0.01, -0.02, 0.005);
  from.tool.position_m = p0 + d;
  ASSERT_EQ(slave.step(2, kStart, from, out), tc::StepStatus::kOk);
  EXPECT_LT((out.telemetry.tool_target_m - (kStart.head<3>() + 2.0 * d)).norm(), 1e-12);
  EXPECT_EQ(out.to_master.tool.target_m, out.telemetry.tool_target_m);
  EXPECT_EQ(out.to_master.tool.position_m, Eigen::Vector3d(kStart.head<3>()));
  // The law pulls the tool towards it: the command points along d (at rest, unit masses).
  EXPECT_GT(out.command_N.head<3>().normalized().dot(d.normalized()), 0.99);
  // Clutched: the target holds the measured tool, whatever the master does.
  from.tool.clutch = true;
  from.tool.position_m = p0 + 5.0 * d;
  const tc::JointVector moved = kStart + (tc::JointVector(3) << 0.001, 0.0, 0.0).finished();
  ASSERT_EQ(slave.step(3, moved, from, out), tc::StepStatus::kOk);
  EXPECT_EQ(out.telemetry.follow_state, static_cast<std::uint8_t>(State::kClutched));
  EXPECT_TRUE(out.telemetry.clutch);
  EXPECT_EQ(out.telemetry.tool_target_m, Eigen::Vector3d(moved.head<3>()));
  // Released: re-anchored on the measured tool, so the target starts from it.
  from.tool.clutch = false;
  ASSERT_EQ(slave.step(4, moved, from, out), tc::StepStatus::kOk);
  EXPECT_EQ(out.telemetry.follow_state, static_cast<std::uint8_t>(State::kFollowing));
  EXPECT_LT((out.telemetry.tool_target_m - moved.head<3>()).norm(), 1e-12);
  // Not enabled (the operator's hold): disabled, holding.
  from.tool.enabled = false;
  ASSERT_EQ(slave.step(5, moved, from, out), tc::StepStatus::kOk);
  EXPECT_EQ(out.telemetry.follow_state, static_cast<std::uint8_t>(State::kDisabled));
  EXPECT_EQ(out.telemetry.reason,
            static_cast<std::uint8_t>(tc::TaskSpaceMapping::Reason::kNotEnabled));
}

TEST(TaskSides, ConstructionErrorsNameTheProblem) {
  tc::MasterSide::Config no_model = masterConfig();
  no_model.make_dynamics = nullptr;
  EXPECT_NE(errorOf([&] { tc::MasterSide m(no_model); }).find("needs the rigid_body dynamics"),
            std::string::npos);
  tc::SlaveSide::Config wrong = slaveConfig();
  wrong.task_space.make_kinematics = [] { return std::unique_ptr<tc::KinematicsModel>(); };
  EXPECT_NE(errorOf([&] { tc::SlaveSide s(wrong); }).find("the kinematics model has 0 joints"),
            std::string::npos);
  tc::MasterSide::Config scale = masterConfig();
  scale.task_space.position_scale = 0.0;
  EXPECT_NE(errorOf([&] { tc::MasterSide m(scale); }).find("position_scale"), std::string::npos);
  tc::SlaveSide::Config wave = slaveConfig();
  for (auto& a : wave.axis) a.wave.enabled = true;
  EXPECT_NE(errorOf([&] { tc::SlaveSide s(wave); }).find("no wave scheme"), std::string::npos);
  tc::SlaveSide::Config bad_map = slaveConfig();
  bad_map.task_space.mapping.force_scale = -1.0;
  EXPECT_NE(errorOf([&] { tc::SlaveSide s(bad_map); }).find("force_scale"), std::string::npos);
  // Without make_kinematics: the joint-space path, as before.
  tc::MasterSide::Config joint = masterConfig();
  joint.task_space.make_kinematics = nullptr;
  EXPECT_FALSE(tc::MasterSide(joint).taskSpace());
}
