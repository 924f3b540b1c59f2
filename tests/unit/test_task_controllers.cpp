// SPDX-License-Identifier: Apache-2.0
// The slave's task-space law (core::TaskSlidingModeController) in closed form: on three slides
// whose tool is their position (J = [I; 0]), with an exact model and an exact torque estimate,
// the acceleration the command gives the plant is the reaching law's, row by row; the rows off
// the task get none; the wrench estimate is the torque; the posture task acts in the null space
// only; rotationError's conventions; bad config; no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "count_allocations.hpp"
#include "slides.hpp"
#include "teleop/core/task_controllers.hpp"

namespace tc = teleop::core;
using Law = tc::TaskSlidingModeController;

namespace {

using teleop::test::Slides;

tc::LinearDynamics::Config slides() {
  tc::LinearDynamics::Config c;
  c.dof = 3;
  c.axes[0] = {2.0, 1.5, 3.0};
  c.axes[1] = {3.0, 0.5, 0.0};
  c.axes[2] = {4.0, 2.5, 1.0};
  return c;
}

Law::Config law() {
  Law::Config c;
  c.task_rows = tc::DampedLeastSquares::kPosition;
  c.mass << 1.0, 2.0, 3.0, 1.0, 1.0, 1.0;
  c.damping << 10.0, 20.0, 30.0, 0.0, 0.0, 0.0;
  c.stiffness << 100.0, 50.0, 25.0, 0.0, 0.0, 0.0;
  c.gain_Kg = 5.0;
  c.boundary_layer_eps = 0.05;
  c.dls = {1e-6, 1e-6};  // J is the identity: no damping
  return c;
}

}  // namespace

TEST(TaskSlidingMode, TheRealisedAccelerationIsTheReachingLaws) {
  tc::LinearDynamics model(slides());
  Slides tool;
  Law ctl(law(), 3);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Law::Output out;
  for (int k = 0; k < 200; ++k) {
    tc::JointVector q(3), qd(3), tau_e(3);
    for (int i = 0; i < 3; ++i) {
      q(i) = 0.1 * u(rng);
      qd(i) = 0.2 * u(rng);
      tau_e(i) = 5.0 * u(rng);
    }
    model.update(q, qd);
    tool.update(q);
    Law::Inputs in;
    in.position_hat = q;
    in.velocity_hat = qd;
    in.env_force_hat = tau_e;
    tc::JointVector z2(3);
    model.solveM(-tau_e, z2);  // tau^_e = -M z2_s, exactly
    in.injection = z2;
    in.target.position_m = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    in.target.twist.head<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.target.acceleration.head<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const tc::Twist integral = ctl.integral();
    ctl.step(model, tool, tc::JointVector::Zero(3), in, out);
    // The plant M q'' + n + tau_e = u (the sides' convention) with the true tau_e = tau^_e.
    tc::JointVector rhs = out.command - model.bias() - model.damping() - tau_e, qdd(3);
    model.solveM(rhs, qdd);
    const Law::Config c = law();
    for (int r = 0; r < 3; ++r) {
      const double e = q(r) - in.target.position_m(r);
      const double ed = qd(r) - in.target.twist(r);
      ASSERT_NEAR(out.force_hat(r), tau_e(r), 1e-9);
      const double s = ed + integral(r);
      ASSERT_NEAR(out.sliding_variable(r), s, 1e-12);
      const double expected = in.target.acceleration(r) -
                              (c.damping(r) * ed + c.stiffness(r) * e + tau_e(r)) / c.mass(r) -
                              c.gain_Kg * std::clamp(s / c.boundary_layer_eps, -1.0, 1.0);
      ASSERT_NEAR(qdd(r), expected, 1e-9) << "tick " << k << ", row " << r;
    }
    // The rotation rows are off the task: no error, no force, no surface there.
    EXPECT_EQ(out.error.tail<3>().norm(), 0.0);
    EXPECT_EQ(out.sliding_variable.tail<3>().norm(), 0.0);
  }
}

TEST(TaskSlidingMode, TheContactLawRealisesItsContactTargetWithTheTrueForce) {
  // Engaged, with an exact model (Lbar = the slides' masses) and any torque estimate: the
  // realised acceleration under the true force F_e is the contact target's, with P = n n^T,
  //   Lbar x'' = (I - P)(Lbar x_t'' + Bbar x_t') - Bbar x' - P b_c x' - Kbar (x - x_t) - F_e:
  // along n a spring to x_t damped to ground, across n the free target, whatever s^ and the
  // (lagging) estimate: no filter lag in contact. Below force_on_N it is the free law, bit for
  // bit.
  tc::LinearDynamics model(slides());
  Slides tool;
  Law::Config c = law();
  c.mass << 2.0, 3.0, 4.0, 1.0, 1.0, 1.0;  // the slides' own
  c.contact.enabled = true;
  c.contact.damping_Ns_per_m = 300.0;
  Law ctl(c, 3);
  Law free_law(law(), 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Law::Output out;
  int engaged = 0;
  for (int k = 0; k < 300; ++k) {
    tc::JointVector q(3), qd(3), tau_hat(3), tau_true(3);
    for (int i = 0; i < 3; ++i) {
      q(i) = 0.1 * u(rng);
      qd(i) = 0.2 * u(rng);
      tau_hat(i) = (i == 2 ? -10.0 : 0.0) + u(rng);  // pressing down along z, estimated
      tau_true(i) = tau_hat(i) + 3.0 * u(rng);       // ... and the truth it lags
    }
    model.update(q, qd);
    tool.update(q);
    Law::Inputs in;
    in.position_hat = q;
    in.velocity_hat = qd;
    in.env_force_hat = tau_hat;
    tc::JointVector z2(3);
    model.solveM(-tau_hat, z2);
    in.injection = z2;
    in.target.position_m = q.head<3>() + Eigen::Vector3d(0.0, 0.0, -0.01);  // inside
    in.target.twist.head<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.target.acceleration.head<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    ctl.step(model, tool, tc::JointVector::Zero(3), in, out);
    if (out.contact_engagement < 1.0) continue;
    ++engaged;
    tc::JointVector rhs = out.command - model.bias() - model.damping() - tau_true, qdd(3);
    model.solveM(rhs, qdd);
    const Eigen::Vector3d n = out.contact_normal;
    ASSERT_NEAR(n.norm(), 1.0, 1e-12);
    const Eigen::Matrix3d p = n * n.transpose();
    const Eigen::Vector3d v = qd.head<3>();
    const Eigen::Vector3d fed = c.mass.head<3>().cwiseProduct(in.target.acceleration.head<3>()) +
                                c.damping.head<3>().cwiseProduct(in.target.twist.head<3>());
    const Eigen::Vector3d force =
        (Eigen::Matrix3d::Identity() - p) * fed - c.damping.head<3>().cwiseProduct(v) -
        p * (c.contact.damping_Ns_per_m * v) -
        c.stiffness.head<3>().cwiseProduct(q.head<3>() - in.target.position_m) - tau_true.head<3>();
    for (int r = 0; r < 3; ++r) {
      const double target = force(r) / c.mass(r);
      ASSERT_NEAR(qdd(r), target, 1e-9 * (1.0 + std::abs(target))) << "tick " << k << " row " << r;
    }
    // The surface is pressed along z: n stays near it (the estimate's noise leans it a little).
    EXPECT_GT(-n.z(), 0.9) << "tick " << k;
  }
  EXPECT_GT(engaged, 250);
  // Off, or below force_on_N: the free law exactly.
  Law::Config quiet = law();
  quiet.contact.enabled = true;
  quiet.contact.force_on_N = 1e9;
  quiet.contact.force_off_N = 1.0;
  Law gated(quiet, 3);
  tc::JointVector q = tc::JointVector::Constant(3, 0.01), qd = tc::JointVector::Zero(3);
  model.update(q, qd);
  tool.update(q);
  Law::Inputs in;
  in.position_hat = q;
  in.velocity_hat = qd;
  in.env_force_hat = tc::JointVector::Constant(3, -5.0);
  in.injection = tc::JointVector::Constant(3, 1.0);
  Law::Output a, b;
  gated.step(model, tool, tc::JointVector::Zero(3), in, a);
  free_law.step(model, tool, tc::JointVector::Zero(3), in, b);
  EXPECT_EQ(a.command, b.command);
  EXPECT_EQ(a.contact_engagement, 0.0);
}

TEST(TaskSlidingMode, TheContactNormalIsTheForceLessItsFrictionAlongTheSlip) {
  // The tool presses down on a surface (z) with 10 N and slides along x, friction 0.4 along the
  // slip: the force leans by atan(0.4) = 22 degrees. At the touch n is the force's direction;
  // while sliding it turns to the surface's normal at normal_rate (1 rad/s: within 1 % after
  // 5 s). Still (below slip_speed), it keeps what it had.
  tc::LinearDynamics model(slides());
  Slides tool;
  Law::Config c = law();
  c.contact.enabled = true;
  c.contact.damping_Ns_per_m = 100.0;
  Law ctl(c, 3);
  Law::Output out;
  auto step = [&](double vx_m_per_s) {
    tc::JointVector q = tc::JointVector::Zero(3), qd = tc::JointVector::Zero(3), tau(3);
    qd(0) = vx_m_per_s;
    tau << (vx_m_per_s > 0.0 ? 4.0 : 0.0), 0.0, -10.0;  // friction on the surface along the slip
    model.update(q, qd);
    tool.update(q);
    Law::Inputs in;
    in.position_hat = q;
    in.velocity_hat = qd;
    in.env_force_hat = tau;
    in.injection = tc::JointVector::Zero(3);
    in.target.position_m = Eigen::Vector3d(0.0, 0.0, -0.01);
    ctl.step(model, tool, tc::JointVector::Zero(3), in, out);
  };
  step(0.05);  // the touch, sliding
  const Eigen::Vector3d leaning = Eigen::Vector3d(4.0, 0.0, -10.0).normalized();
  EXPECT_NEAR((out.contact_normal - leaning).norm(), 0.0, 0.01);
  for (int k = 0; k < 5000; ++k) step(0.05);
  EXPECT_NEAR((out.contact_normal - Eigen::Vector3d(0.0, 0.0, -1.0)).norm(), 0.0, 0.01 * 0.38);
  EXPECT_GT((out.contact_normal - leaning).norm(), 0.3);
  // At rest the force has no slip to be told from: n is kept.
  const Eigen::Vector3d kept = out.contact_normal;
  for (int k = 0; k < 1000; ++k) step(0.0);
  EXPECT_EQ(out.contact_normal, kept);
  // With the law's own rate at 0, n stays the touch's.
  c.contact.normal_rate_rad_per_s = 0.0;
  Law fixed(c, 3);
  std::swap(ctl, fixed);
  for (int k = 0; k < 1000; ++k) step(0.05);
  EXPECT_NEAR((out.contact_normal - leaning).norm(), 0.0, 1e-12);
}

TEST(TaskSlidingMode, ThePostureTaskActsInTheNullSpaceOnly) {
  // Only x is a task row: the posture task moves y and z towards their posture, and leaves x's
  // reaching law as it is.
  tc::LinearDynamics model(slides());
  Slides tool;
  Law::Config c = law();
  c.task_rows = tc::DampedLeastSquares::kX;
  c.posture = tc::JointVector::Constant(3, 0.2);
  Law with(c, 3);
  Law::Config x_only = law();
  x_only.task_rows = tc::DampedLeastSquares::kX;
  Law bare(x_only, 3);
  tc::JointVector q(3), qd(3), zero = tc::JointVector::Zero(3);
  q << 0.0, 0.0, 0.0;
  qd << 0.0, 0.0, 0.0;
  model.update(q, qd);
  tool.update(q);
  Law::Inputs in;
  in.position_hat = q;
  in.velocity_hat = qd;
  in.env_force_hat = zero;
  in.injection = zero;
  in.target.position_m = Eigen::Vector3d(0.01, 0.0, 0.0);
  Law::Output a, b;
  with.step(model, tool, zero, in, a);
  bare.step(model, tool, zero, in, b);
  EXPECT_NEAR(a.command(0), b.command(0), 1e-12);  // x: the task's alone
  EXPECT_EQ(b.command(1), model.bias()(1));        // without posture y and z get nothing but n
  EXPECT_GT(a.command(1), model.bias()(1));        // with it they are pushed towards 0.2
  EXPECT_GT(a.command(2), model.bias()(2));
}

TEST(TaskSlidingMode, RotationErrorIsTheShorterTurn) {
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d e = tc::rotationError(turn * b, b);
  EXPECT_LT((e - 0.3 * Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // Either sign of the same rotation is the same error.
  Eigen::Quaterniond flipped = turn * b;
  flipped.coeffs() = -flipped.coeffs();
  EXPECT_LT((tc::rotationError(flipped, b) - e).norm(), 1e-12);
  // A turn past pi is the shorter one the other way.
  const Eigen::Quaterniond far(Eigen::AngleAxisd(1.5 * M_PI, Eigen::Vector3d::UnitX()));
  EXPECT_LT((tc::rotationError(far, Eigen::Quaterniond::Identity()) +
             0.5 * M_PI * Eigen::Vector3d::UnitX())
                .norm(),
            1e-12);
  EXPECT_EQ(tc::rotationError(b, b).norm(), 0.0);
}

TEST(TaskSlidingMode, RejectsBadConfig) {
  EXPECT_THROW(Law(law(), 0), std::invalid_argument);
  Law::Config c = law();
  c.mass(1) = 0.0;
  EXPECT_THROW(Law(c, 3), std::invalid_argument);
  c = law();
  c.mass(4) = 0.0;  // an unused row is not checked
  EXPECT_NO_THROW(Law(c, 3));
  c = law();
  c.task_rows = 0;
  EXPECT_THROW(Law(c, 3), std::invalid_argument);
  c = law();
  c.posture = tc::JointVector::Zero(2);
  EXPECT_THROW(Law(c, 3), std::invalid_argument);
  c = law();
  c.boundary_layer_eps = std::nan("");
  EXPECT_THROW(Law(c, 3), std::invalid_argument);
}

TEST(TaskSlidingMode, StepDoesNotAllocate) {
  TELEOP_SKIP_UNDER_ASAN();
  tc::LinearDynamics model(slides());
  Slides tool;
  Law::Config c = law();
  c.task_rows = tc::DampedLeastSquares::kX | tc::DampedLeastSquares::kY;
  c.posture = tc::JointVector::Constant(3, 0.1);
  Law ctl(c, 3);
  Law::Inputs in;
  in.position_hat = tc::JointVector::Zero(3);
  in.velocity_hat = tc::JointVector::Zero(3);
  in.env_force_hat = tc::JointVector::Zero(3);
  in.injection = tc::JointVector::Zero(3);
  Law::Output out;
  model.update(in.position_hat, in.velocity_hat);
  tool.update(in.position_hat);
  ctl.step(model, tool, tc::JointVector::Zero(3), in, out);  // sizes the output
  teleop::test::Counting counting;
  for (int k = 0; k < 100; ++k) {
    in.position_hat(0) = 0.001 * k;
    model.update(in.position_hat, in.velocity_hat);
    tool.update(in.position_hat);
    ctl.step(model, tool, tc::JointVector::Zero(3), in, out);
  }
  EXPECT_EQ(counting.count(), 0);
}

TEST(TaskImpedanceRenderer, RendersTheForceThroughJTransposeOnTheActuatedJointsOnly) {
  tc::LinearDynamics model(slides());
  Slides tool;
  tc::TaskImpedanceRenderer::Config c;
  c.damping_Ns_per_m = Eigen::Vector3d(1.0, 2.0, 3.0);
  c.stiffness_N_per_m = Eigen::Vector3d(10.0, 20.0, 30.0);
  c.home_m = Eigen::Vector3d(0.1, 0.0, -0.1);
  c.actuated = 0b011;  // z is a sensed joint
  const tc::TaskImpedanceRenderer renderer(c, 3);
  tc::JointVector q(3), qd(3), u(3);
  q << 0.2, 0.1, 0.0;
  qd << 0.5, -0.5, 1.0;
  model.update(q, qd);
  tool.update(q);
  const Eigen::Vector3d render(3.0, -2.0, 7.0);
  renderer.command(model, tool, tc::JointVector::Zero(3), qd, render, u);
  for (int i = 0; i < 2; ++i) {
    const double expected = model.bias()(i) + model.damping()(i) + render(i) -
                            c.damping_Ns_per_m(i) * qd(i) -
                            c.stiffness_N_per_m(i) * (q(i) - c.home_m(i));
    EXPECT_NEAR(u(i), expected, 1e-12) << i;
  }
  EXPECT_EQ(u(2), 0.0);
  c.actuated = 0b1000;  // none of the three
  EXPECT_THROW(tc::TaskImpedanceRenderer(c, 3), std::invalid_argument);
  c.actuated = 0b111;
  c.damping_Ns_per_m(1) = -1.0;
  EXPECT_THROW(tc::TaskImpedanceRenderer(c, 3), std::invalid_argument);
}

TEST(TaskImpedanceRenderer, TheMastersWorkspaceBoxIsASpringOutsideItOnly) {
  tc::LinearDynamics model(slides());
  Slides tool;
  tc::TaskImpedanceRenderer::Config c;
  c.damping_Ns_per_m.setZero();
  c.workspace_min_m = Eigen::Vector3d(-0.1, -0.1, -0.1);
  c.workspace_max_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  c.workspace_stiffness_N_per_m = 400.0;
  c.actuated = 0b111;
  const tc::TaskImpedanceRenderer renderer(c, 3);
  tc::JointVector q(3), qd = tc::JointVector::Zero(3), u(3);
  auto at = [&](double x, double y, double z) {
    q << x, y, z;
    model.update(q, qd);
    tool.update(q);
    renderer.command(model, tool, tc::JointVector::Zero(3), qd, Eigen::Vector3d::Zero(), u);
    return Eigen::Vector3d(u(0) - model.bias()(0), u(1) - model.bias()(1), u(2) - model.bias()(2));
  };
  EXPECT_LT(at(0.05, -0.09, 0.0).norm(), 1e-12) << "inside: nothing";
  const Eigen::Vector3d push = at(0.12, -0.13, 0.05);  // 2 cm beyond +x, 3 cm beyond -y
  EXPECT_NEAR(push.x(), -400.0 * 0.02, 1e-9);
  EXPECT_NEAR(push.y(), 400.0 * 0.03, 1e-9);
  EXPECT_NEAR(push.z(), 0.0, 1e-12);
  c.workspace_max_m.x() = -0.2;  // max below min
  EXPECT_THROW(tc::TaskImpedanceRenderer(c, 3), std::invalid_argument);
}
