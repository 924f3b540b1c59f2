// SPDX-License-Identifier: Apache-2.0
// mujoco::MujocoDevice (driver: mujoco) on the models of config/mujoco and on small models
// written here: the explicit wall law equals core::Environment's, the slide equals the linear
// plant, the operator's joint forces are J^T F in closed form, the solver's table contact is
// consistent (Fe = J^T F at the contact, inside the friction cone), dry joint friction holds and
// slips and is not external, every bad model and command
// gets its one-line error or status, and nothing allocates in read/write after configure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "count_allocations.hpp"
#include "teleop/core/plant.hpp"
#include "teleop/core/world.hpp"
#include "teleop/mujoco/mujoco_device.hpp"

namespace tc = teleop::core;
namespace th = teleop::hw;
using teleop::mujoco::MujocoDevice;
using teleop::test::Counting;

namespace {

const std::string kModels = TELEOP_SOURCE_DIR "/config/mujoco/";

tc::HumanForce::Config sine() { return tc::HumanForce::paperSine(); }

MujocoDevice::Config slideMaster() {
  MujocoDevice::Config c;
  c.side = th::Side::kMaster;
  c.model_path = kModels + "slide1.xml";
  c.end_effector_site = "tip";
  c.op.human = {sine()};
  return c;
}

MujocoDevice::Config wallSlave(double x0_m, double v0_m_per_s, double damping_Ns_per_m = 0.0) {
  MujocoDevice::Config c;
  c.side = th::Side::kSlave;
  c.model_path = kModels + "slide1_wall.xml";
  c.end_effector_site = "tip";
  c.initial_position = {x0_m};
  c.initial_velocity = {v0_m_per_s};
  c.compliant = {{"wall", 150.0, damping_Ns_per_m}};
  return c;
}

MujocoDevice::Config arm2Master(double q1, double q2) {
  MujocoDevice::Config c;
  c.side = th::Side::kMaster;
  c.model_path = kModels + "arm2.xml";
  c.axes = 2;
  c.end_effector_site = "tip";
  c.initial_position = {q1, q2};
  c.op.human = {sine(), sine()};
  return c;
}

/// arm2_table.xml's arm, its tool 2 cm above the table.
MujocoDevice::Config arm2TableSlave() {
  MujocoDevice::Config c;
  c.side = th::Side::kSlave;
  c.model_path = kModels + "arm2_table.xml";
  c.axes = 2;
  c.end_effector_site = "tip";
  c.initial_position = {-0.3, 0.8};
  return c;
}

/// The arm2 tip and its position Jacobian (x, z rows) in closed form: hinges about -y, q1 from
/// +x, q2 relative, l1 = 0.6, l2 = 0.3 (docs/manipulators.md).
struct Arm2 {
  double x, z;
  double jx1, jx2, jz1, jz2;
};
Arm2 arm2At(double q1, double q2, double reach2_m = 0.3) {
  const double c1 = std::cos(q1), s1 = std::sin(q1);
  const double c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
  return {0.6 * c1 + reach2_m * c12, 0.6 * s1 + reach2_m * s12, -(0.6 * s1 + reach2_m * s12),
          -reach2_m * s12,           0.6 * c1 + reach2_m * c12, reach2_m * c12};
}

std::unique_ptr<MujocoDevice> started(MujocoDevice::Config c) {
  auto d = std::make_unique<MujocoDevice>(std::move(c));
  EXPECT_TRUE(d->configure().ok());
  EXPECT_TRUE(d->activate().ok());
  return d;
}

/// A model file in the test's temporary directory.
std::string writeModel(const std::string& name, const std::string& xml) {
  const std::string path = ::testing::TempDir() + "/" + name + std::to_string(::getpid()) + ".xml";
  std::ofstream(path) << xml;
  return path;
}

std::string constructionError(const MujocoDevice::Config& c) {
  try {
    MujocoDevice d(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MujocoDevice, TheWallIsTheLinearSpringDamperOfThePenetration) {
  const tc::Environment linear(
      {tc::Environment::Kind::kSpringWall, 0.1, 150.0, 20.0});  // the same law, on x
  for (const double x : {0.05, 0.0999, 0.1, 0.1001, 0.11, 0.124, 0.2}) {
    for (const double v : {-0.3, 0.0, 0.2}) {
      auto d = started(wallSlave(x, v, 20.0));
      th::Reading r;
      ASSERT_TRUE(d->read(0.0, 1e-3, r).ok());
      const double expected_N = linear.force_N(x, v);
      EXPECT_NEAR(r.true_force_N[0], expected_N, 1e-9) << "x " << x << " v " << v;
      EXPECT_NEAR(r.cartesian_force_N.x(), expected_N, 1e-9);  // the robot pushes the wall +x
      EXPECT_NEAR(r.end_effector_m.x(), x, 1e-15);
      EXPECT_TRUE(r.cartesian_known);
    }
  }
}

TEST(MujocoDevice, TheSlideMovesAsTheLinearPlantUnderTheOperatorAndTheCommand) {
  // The paper's plant (RK4 at 0.1 ms) against MuJoCo's semi-implicit Euler at 0.1 ms over 2 s
  // of the operator's sine and a command: equal within the integrators' difference.
  auto d = started(slideMaster());
  tc::PlantSimulator::Config pc;
  pc.plant = {5.0, 1.5, 1.0};
  pc.substep_s = 1e-4;
  pc.substeps_per_period = 10;
  tc::PlantSimulator plant(pc);
  const tc::HumanForce human(sine());
  th::Reading r;
  double worst_m = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    ASSERT_TRUE(d->read(t, 1e-3, r).ok());
    ASSERT_NEAR(r.true_force_N[0], human.force_N(t), 1e-12);  // F_h on the joint, as today
    worst_m = std::max(worst_m, std::abs(r.position_m[0] - plant.state().position_m));
    const double u = 5.0 * std::cos(3.0 * t);
    tc::AxisVector cmd = tc::AxisVector::Constant(1, u);
    ASSERT_TRUE(d->write(t, 1e-3, cmd).ok());
    plant.step(t, u, [&human](double ts, double, double) { return human.force_N(ts); });
  }
  EXPECT_GT(std::abs(plant.state().position_m), 0.05);  // it moved
  EXPECT_LT(worst_m, 2e-4);
}

TEST(MujocoDevice, TheOperatorsForceOnTheArmIsJTransposeF) {
  const double q1 = -0.4, q2 = 0.8;
  const Arm2 a = arm2At(q1, q2);
  // A Cartesian force along (1, 0, -1)/sqrt(2) of the sine's magnitude at the tip.
  MujocoDevice::Config c = arm2Master(q1, q2);
  c.op.kind = MujocoDevice::Operator::Kind::kForce;
  c.op.direction = Eigen::Vector3d(1.0, 0.0, -1.0);
  auto d = started(c);
  th::Reading r;
  const double t = 0.7;
  ASSERT_TRUE(d->read(t, 1e-3, r).ok());
  const double f = tc::HumanForce(sine()).force_N(t) / std::sqrt(2.0);
  EXPECT_NEAR(r.end_effector_m.x(), a.x, 1e-12);
  EXPECT_NEAR(r.end_effector_m.z(), a.z, 1e-12);
  EXPECT_NEAR(r.cartesian_force_N.x(), f, 1e-12);
  EXPECT_NEAR(r.cartesian_force_N.z(), -f, 1e-12);
  EXPECT_NEAR(r.true_force_N[0], a.jx1 * f - a.jz1 * f, 1e-12);
  EXPECT_NEAR(r.true_force_N[1], a.jx2 * f - a.jz2 * f, 1e-12);

  // The hand: K (target - p) - B p', the target 5 cm below the start: at rest, F = (0, 0, -K 0.05).
  c.op.kind = MujocoDevice::Operator::Kind::kHand;
  c.op.stiffness_N_per_m = 200.0;
  c.op.damping_Ns_per_m = 10.0;
  c.op.offset_m = Eigen::Vector3d(0.0, 0.0, -0.05);
  auto h = started(c);
  ASSERT_TRUE(h->read(0.0, 1e-3, r).ok());
  EXPECT_NEAR(r.cartesian_force_N.z(), -10.0, 1e-12);
  EXPECT_NEAR(r.true_force_N[0], a.jz1 * -10.0, 1e-12);
  EXPECT_NEAR(r.true_force_N[1], a.jz2 * -10.0, 1e-12);
  // Once it moves, the damper acts against the tip's velocity.
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(h->write(k * 1e-3, 1e-3, tc::zeroAxes(2)).ok());
  ASSERT_TRUE(h->read(0.05, 1e-3, r).ok());
  const Eigen::Vector3d p = r.end_effector_m;
  const Arm2 now = arm2At(r.true_position_m[0], r.true_position_m[1]);
  const double vz = now.jz1 * r.true_velocity_m_per_s[0] + now.jz2 * r.true_velocity_m_per_s[1];
  EXPECT_LT(vz, -0.01);  // falling towards the target
  EXPECT_NEAR(r.cartesian_force_N.z(), 200.0 * (a.z - 0.05 - p.z()) - 10.0 * vz, 1e-9);
}

TEST(MujocoDevice, TheTableContactIsSolvedByMujocoAndReportedConsistently) {
  // arm2_table.xml's tool pressed onto the table and dragged along it: the solver's contact
  // force is F_e = J^T F at the contact point, the robot pushes down, friction is in its cone
  // (mu = 0.3) and the tool slides.
  auto d = started(arm2TableSlave());
  th::Reading r;
  int in_contact = 0;
  double x_first = 0.0;
  double x_last = 0.0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    ASSERT_TRUE(d->read(t, 1e-3, r).ok());
    const Eigen::Vector3d f = r.cartesian_force_N;
    if (f.z() < -0.5) {
      if (in_contact++ == 0) x_first = r.end_effector_m.x();
      x_last = r.end_effector_m.x();
      EXPECT_LE(std::abs(f.x()), 0.3 * std::abs(f.z()) * (1.0 + 1e-6)) << "tick " << k;
      // The contact is at the sphere's bottom (r = 1 cm) below the tip, within its depth.
      const double q1 = r.true_position_m[0];
      const double q2 = r.true_position_m[1];
      const Arm2 a = arm2At(q1, q2);
      const double px = a.x;
      const double pz = a.z - 0.01;
      const double j1x = -pz, j1z = px;
      const double ex = 0.6 * std::cos(q1), ez = 0.6 * std::sin(q1);
      const double j2x = -(pz - ez), j2z = px - ex;
      const double tol = 2e-3 * f.norm();  // the contact point is known to the depth
      EXPECT_NEAR(r.true_force_N[0], j1x * f.x() + j1z * f.z(), tol) << "tick " << k;
      EXPECT_NEAR(r.true_force_N[1], j2x * f.x() + j2z * f.z(), tol) << "tick " << k;
    }
    // Down onto the table (shoulder), then along +x (elbow opens): joint torques.
    tc::AxisVector u(2);
    u << -4.0, t > 0.5 ? -1.5 : 0.0;
    ASSERT_TRUE(d->write(t, 1e-3, u).ok());
  }
  EXPECT_GT(in_contact, 500);
  EXPECT_GT(std::abs(x_last - x_first), 0.02) << "the tool slides along the table";
}

TEST(MujocoDevice, TheSolverContactTruthIsThePeriodsMeanForce) {
  // The same tool pressed and dragged along the table by two devices: one steps 1 ms periods
  // of ten 0.1 ms sub-steps, the other one 0.1 ms period at a time under the same commands. The
  // first's contact force over a period is the mean of the second's ten (the impulse over the
  // period), not its last sub-step's: a sliding contact makes and breaks within a period.
  MujocoDevice::Config fine_config = arm2TableSlave();
  fine_config.control_period_s = 1e-4;
  auto coarse = started(arm2TableSlave());
  auto fine = started(fine_config);
  th::Reading r;
  int periods_differing_from_the_last_substep = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    tc::AxisVector u(2);
    u << -4.0, t > 0.5 ? -1.5 : 0.0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    tc::AxisVector mean_joint = tc::AxisVector::Zero(2);
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (int s = 0; s < 10; ++s) {
      ASSERT_TRUE(fine->write(t + s * 1e-4, 1e-4, u).ok());
      ASSERT_TRUE(fine->read(t + (s + 1) * 1e-4, 1e-4, r).ok());
      last = r.cartesian_force_N;
      mean += r.cartesian_force_N / 10.0;
      mean_joint += r.true_force_N / 10.0;
    }
    ASSERT_TRUE(coarse->write(t, 1e-3, u).ok());
    ASSERT_TRUE(coarse->read(t + 1e-3, 1e-3, r).ok());
    ASSERT_NEAR((r.cartesian_force_N - mean).norm(), 0.0, 1e-9 * (1.0 + mean.norm()))
        << "period " << k;
    ASSERT_NEAR((r.true_force_N - mean_joint).norm(), 0.0, 1e-9 * (1.0 + mean_joint.norm()))
        << "period " << k;
    if ((last - mean).norm() > 0.05) ++periods_differing_from_the_last_substep;
  }
  // The case matters: in many periods the last sub-step's force is not the period's.
  EXPECT_GT(periods_differing_from_the_last_substep, 50);
}
TEST(MujocoDevice, NothingAllocatesInReadOrWriteAfterConfigure) {
  TELEOP_SKIP_UNDER_ASAN();
  const MujocoDevice::Config table = arm2TableSlave();
  MujocoDevice::Config hand = arm2Master(-0.3, 0.8);
  hand.op.kind = MujocoDevice::Operator::Kind::kHand;
  hand.op.stiffness_N_per_m = 200.0;
  hand.op.offset_m = Eigen::Vector3d(0.0, 0.0, -0.1);
  MujocoDevice::Config noisy = wallSlave(0.09, 0.2, 5.0);
  noisy.noise_stddev_m = {1e-5};
  noisy.encoder_resolution_m = {1e-5};
  noisy.sample_delay_ticks = 3;
  noisy.force_limit_N = {10.0};
  for (const MujocoDevice::Config& c : {wallSlave(0.09, 0.2, 5.0), noisy, table, hand}) {
    auto d = started(c);
    th::Reading r;
    tc::AxisVector u = tc::AxisVector::Constant(d->axes(), -2.0);
    ASSERT_TRUE(d->read(0.0, 1e-3, r).ok());  // sizes the reading
    const Counting counting;
    for (int k = 0; k < 300; ++k) {
      const double t = k * 1e-3;
      ASSERT_TRUE(d->read(t, 1e-3, r).ok());
      ASSERT_TRUE(d->write(t, 1e-3, u).ok());
    }
    EXPECT_EQ(counting.count(), 0) << c.model_path;
  }
}

TEST(MujocoDevice, BadCommandsAreStatusesNotCrashes) {
  auto d = started(wallSlave(0.0, 0.0));
  th::Reading r;
  EXPECT_EQ(d->write(0.0, 1e-3, tc::zeroAxes(2)).status, th::Status::kError);  // 2 for 1 axis
  tc::AxisVector nan = tc::AxisVector::Constant(1, std::nan(""));
  const th::Result bad = d->write(0.0, 1e-3, nan);
  EXPECT_EQ(bad.status, th::Status::kError);
  EXPECT_NE(std::string(bad.message).find("not finite"), std::string::npos);
  ASSERT_TRUE(d->read(1e-3, 1e-3, r).ok());
  EXPECT_TRUE(r.position_m.allFinite());  // 0 was applied: the state stayed finite
  EXPECT_EQ(d->saturationCount(), 1U);
  // A command so large that MuJoCo's acceleration check resets the simulation: reported.
  const th::Result reset = d->write(1e-3, 1e-3, tc::AxisVector::Constant(1, 1e200));
  EXPECT_EQ(reset.status, th::Status::kError);
  EXPECT_NE(std::string(reset.message).find("MuJoCo reset"), std::string::npos);
}

TEST(MujocoDevice, BadModelsAndConfigsAreOneLineErrors) {
  auto withModel = [](const std::string& path) {
    MujocoDevice::Config c = slideMaster();
    c.model_path = path;
    return c;
  };
  const std::string slide_body =
      R"(<body name="b"><joint name="x" type="slide"/><inertial pos="0 0 0" mass="1"
         diaginertia="1 1 1"/><site name="tip"/></body>)";
  auto model = [&](const std::string& option, const std::string& bodies) {
    return "<mujoco><option " + option + "/><worldbody>" + bodies + "</worldbody></mujoco>";
  };
  struct Case {
    const char* what;
    MujocoDevice::Config config;
    const char* message;
  };
  MujocoDevice::Config two_axes = slideMaster();
  two_axes.axes = 2;
  two_axes.op.human = {sine(), sine()};
  MujocoDevice::Config no_site = slideMaster();
  no_site.end_effector_site = "handle";
  MujocoDevice::Config force_without_site = slideMaster();
  force_without_site.end_effector_site.clear();
  force_without_site.op.kind = MujocoDevice::Operator::Kind::kForce;
  MujocoDevice::Config zero_direction = slideMaster();
  zero_direction.op.kind = MujocoDevice::Operator::Kind::kForce;
  zero_direction.op.direction = Eigen::Vector3d::Zero();
  MujocoDevice::Config bad_turn = slideMaster();
  bad_turn.op.kind = MujocoDevice::Operator::Kind::kHand;
  bad_turn.op.turn_stiffness_Nm_per_rad = 1.0;
  bad_turn.op.turn_axis = Eigen::Vector3d::Zero();
  MujocoDevice::Config no_geom = wallSlave(0.0, 0.0);
  no_geom.compliant = {{"floor", 1.0, 0.0}};
  MujocoDevice::Config odd_period = slideMaster();
  odd_period.control_period_s = 1.05e-3;
  const Case cases[] = {
      {"missing file", withModel("/nonexistent/model.xml"), "cannot open the file"},
      {"a directory", withModel("/tmp"), "is not a regular file"},
      {"not XML", withModel(writeModel("garbage", "<mujoco><worldbody><body")), "does not load"},
      {"a free joint",
       withModel(writeModel("free", model("", R"(<body><freejoint/><geom size="0.1"/></body>)"))),
       "only hinge and slide joints"},
      {"a ball joint",
       withModel(writeModel("ball", model("", R"(<body><joint type="ball"/><geom size="0.1"/>
                                                   </body>)"))),
       "only hinge and slide joints"},
      {"more joints than axes", two_axes, "has 1 joints, the config's axes is 2"},
      {"a period that is no whole number of timesteps", odd_period,
       "must be a whole number (1..100000) of the model's timestep"},
      {"RK4", withModel(writeModel("rk4", model(R"(integrator="RK4")", slide_body))),
       "integrator RK4 is not supported"},
      {"a timestep longer than the period",
       withModel(writeModel("slow", model(R"(timestep="0.002")", slide_body))),
       "must be a whole number"},
      {"an unknown site", no_site, "has no site 'handle'"},
      {"a force operator without a site", force_without_site, "give end_effector"},
      {"a hand turning about no axis", bad_turn, "the hand's turn needs a finite, non-zero axis"},
      {"a zero direction", zero_direction, "finite, non-zero vector"},
      {"an unknown compliant geom", no_geom, "has no geom 'floor'"},
  };
  for (const Case& c : cases) {
    const std::string e = constructionError(c.config);
    EXPECT_NE(e.find(c.message), std::string::npos) << c.what << ": '" << e << "'";
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.what << ": not one line: " << e;
    EXPECT_EQ(e.rfind("MuJoCo device: model '", 0), 0U) << c.what << ": " << e;
  }
}

TEST(MujocoDevice, DryJointFrictionHoldsAndSlipsAndIsNoExternalForce) {
  // A 1 kg slide with frictionloss 2 N (MuJoCo's dry-friction constraint): 1 N does not move
  // it, 5 N accelerates it at about (5 - 2) / 1 m/s^2; either way F_e stays 0 (friction is the
  // robot's own, not its environment's).
  const std::string path = writeModel("friction", R"(<mujoco><option timestep="1e-4"/><worldbody>
      <body><joint name="x" type="slide" axis="1 0 0" frictionloss="2"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>)");
  for (const double push_N : {1.0, 5.0}) {
    MujocoDevice::Config c;
    c.side = th::Side::kSlave;
    c.model_path = path;
    auto d = started(c);
    th::Reading r;
    for (int k = 0; k < 500; ++k) {
      ASSERT_TRUE(d->read(k * 1e-3, 1e-3, r).ok());
      ASSERT_EQ(r.true_force_N[0], 0.0);
      ASSERT_TRUE(d->write(k * 1e-3, 1e-3, tc::AxisVector::Constant(1, push_N)).ok());
    }
    ASSERT_TRUE(d->read(0.5, 1e-3, r).ok());
    if (push_N < 2.0) {
      EXPECT_LT(std::abs(r.true_velocity_m_per_s[0]), 0.02) << "held by friction";
    } else {
      EXPECT_NEAR(r.true_velocity_m_per_s[0], 3.0 * 0.5, 0.15) << "slips at (5 - 2) / m";
    }
  }
}

// MuJoCo's fatal errors (mju_error: by default print, wait for Enter, exit) are the device's
// statuses: this model loads, and its 30 boxes overflow MuJoCo's stack once they touch the
// floor, from inside mj_step.
TEST(MujocoDevice, AFatalMujocoErrorInTheLoopIsAStatusNotAnExit) {
  MujocoDevice::Config c;
  c.side = th::Side::kSlave;
  c.model_path = TELEOP_SOURCE_DIR "/tests/data/mujoco_stack_overflow.xml";
  const auto d = started(c);
  th::Reading r;
  const tc::AxisVector zero = tc::zeroAxes(1);
  th::Result failed;
  int ticks = 0;
  for (; ticks < 2000 && failed.ok(); ++ticks) {
    failed = d->read(ticks * 1e-3, 1e-3, r);
    if (failed.ok()) failed = d->write(ticks * 1e-3, 1e-3, zero);
  }
  ASSERT_FALSE(failed.ok()) << "the boxes never touched the floor";
  EXPECT_GT(ticks, 10);  // it fell first: the error is the contact's, not the load's
  EXPECT_EQ(failed.status, th::Status::kError);
  EXPECT_NE(std::string(failed.message).find("MuJoCo error in "), std::string::npos)
      << failed.message;
  EXPECT_NE(std::string(failed.message).find("Stack overflow"), std::string::npos)
      << failed.message;
  EXPECT_EQ(std::string(failed.message).find('\n'), std::string::npos);
  // Failed from then on, with the same message; configure() starts it afresh.
  EXPECT_FALSE(d->read(3.0, 1e-3, r).ok());
  EXPECT_FALSE(d->write(3.0, 1e-3, zero).ok());
  EXPECT_TRUE(d->configure().ok());
  EXPECT_TRUE(d->read(0.0, 1e-3, r).ok());
}

// Every file a model names is bounded before MuJoCo reads it, as the model is.
TEST(MujocoDevice, EveryFileAModelNamesIsABoundedRegularFile) {
  MujocoDevice::Config c = slideMaster();
  c.model_path = writeModel("include_dev_zero", R"(<mujoco><include file="/dev/zero"/></mujoco>)");
  EXPECT_NE(constructionError(c).find("names '/dev/zero', which is not a regular file"),
            std::string::npos)
      << constructionError(c);
  const std::string inner = writeModel("inner", R"(<mujoco><include file="/dev/null"/></mujoco>)");
  c.model_path = writeModel("outer", "<mujoco><include file=\"" + inner + "\"/></mujoco>");
  EXPECT_NE(constructionError(c).find("names '/dev/null', which is not a regular file"),
            std::string::npos)
      << constructionError(c);
  // A cycle of includes ends at the depth bound, not in a loop.
  const std::string self = ::testing::TempDir() + "/self" + std::to_string(::getpid()) + ".xml";
  std::ofstream(self) << "<mujoco><include file=\"" << self << "\"/></mujoco>";
  c.model_path = self;
  EXPECT_NE(constructionError(c).find("nests <include> more than 8 levels deep"), std::string::npos)
      << constructionError(c);
}
