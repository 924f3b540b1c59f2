// SPDX-License-Identifier: Apache-2.0
// core::DynamicsModel: LinearDynamics against its closed forms and against today's plant
// (PlantSimulator), and, where teleop::mujoco is built (TELEOP_HAVE_MUJOCO), MujocoDynamics on
// config/mujoco: slide1.xml equals LinearDynamics with the paper's m, b, k; arm2.xml matches the
// closed-form 2-link planar arm; chain6.xml is symmetric positive definite. Nothing allocates in
// update, updateVelocity or solveM: malloc and operator new are counted (this executable
// interposes malloc, so Eigen's and MuJoCo's C allocations are seen too).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "teleop/core/dynamics.hpp"
#include "teleop/core/plant.hpp"
#include "teleop/core/sides.hpp"
#if TELEOP_HAVE_MUJOCO
#include <unistd.h>

#include <filesystem>

#include "teleop/mujoco/mujoco_dynamics.hpp"
#include "teleop/mujoco/mujoco_kinematics.hpp"
#endif

#include "count_allocations.hpp"

namespace tc = teleop::core;
using teleop::test::Counting;

namespace {

tc::JointVector vec(std::initializer_list<double> values) {
  tc::JointVector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

// The paper's plant (Section IV) on every axis, and two other axes with distinct numbers.
tc::LinearDynamics::Config threeAxes() {
  tc::LinearDynamics::Config c;
  c.dof = 3;
  c.axes[0] = {5.0, 1.5, 1.0};
  c.axes[1] = {2.0, 0.25, 40.0};
  c.axes[2] = {0.7, 3.0, 0.0};
  return c;
}

TEST(LinearDynamics, ClosedForms) {
  tc::LinearDynamics dyn(threeAxes());
  ASSERT_EQ(dyn.dof(), 3);
  const tc::JointVector q = vec({0.1, -0.2, 0.3});
  const tc::JointVector qd = vec({-1.0, 0.5, 2.0});
  dyn.update(q, qd);
  tc::JointMatrix expected_m = tc::JointMatrix::Zero(3, 3);
  expected_m.diagonal() << 5.0, 2.0, 0.7;
  EXPECT_EQ(dyn.massMatrix(), expected_m);
  EXPECT_EQ(dyn.gravity(), vec({1.0 * 0.1, 40.0 * -0.2, 0.0}));        // k q
  EXPECT_EQ(dyn.bias(), dyn.gravity());                                // c = 0
  EXPECT_EQ(dyn.damping(), vec({1.5 * -1.0, 0.25 * 0.5, 3.0 * 2.0}));  // b q'
  EXPECT_TRUE(dyn.massPositiveDefinite());
  tc::JointVector x;
  dyn.solveM(vec({10.0, -3.0, 1.4}), x);
  EXPECT_NEAR(x(0), 2.0, 1e-15);
  EXPECT_NEAR(x(1), -1.5, 1e-15);
  EXPECT_NEAR(x(2), 2.0, 1e-15);
  // Per sub-step: only the velocity terms change.
  dyn.updateVelocity(vec({2.0, 0.0, -1.0}));
  EXPECT_EQ(dyn.damping(), vec({3.0, 0.0, -3.0}));
  EXPECT_EQ(dyn.gravity(), vec({0.1, -8.0, 0.0}));
}

TEST(LinearDynamics, RefusesBadConfigs) {
  tc::LinearDynamics::Config c = threeAxes();
  c.dof = 0;
  EXPECT_THROW(tc::LinearDynamics{c}, std::invalid_argument);
  c.dof = tc::kMaxAxes + 1;
  EXPECT_THROW(tc::LinearDynamics{c}, std::invalid_argument);
  c = threeAxes();
  c.axes[2].mass_kg = 0.0;
  EXPECT_THROW(tc::LinearDynamics{c}, std::invalid_argument);
}

// x'' = M^-1 (u + F - bias - f) integrated with the same RK4 as PlantSimulator lands where the
// plant does: the model terms are today's (eqs. 8-11).
TEST(LinearDynamics, ReproducesThePlant) {
  const tc::Impedance paper{5.0, 1.5, 1.0};
  tc::PlantSimulator::Config pc;
  pc.plant = paper;
  pc.substep_s = 1e-4;
  pc.substeps_per_period = 10;
  pc.initial = {0.05, -0.3};
  tc::PlantSimulator plant(pc);
  tc::LinearDynamics::Config lc;
  lc.axes[0] = paper;
  tc::LinearDynamics dyn(lc);
  const double u = 2.5;
  auto force = [](double t, double x, double) { return 20.0 * std::sin(2.0 * t) - 150.0 * x; };
  auto accel = [&](double t, double x, double v) {
    dyn.update(vec({x}), vec({v}));
    tc::JointVector a;
    dyn.solveM(vec({u + force(t, x, v)}) - dyn.bias() - dyn.damping(), a);
    return a(0);
  };
  double x = pc.initial.position_m;
  double v = pc.initial.velocity_m_per_s;
  const double h = pc.substep_s;
  for (int period = 0; period < 50; ++period) {
    const double t0 = 0.001 * period;
    plant.step(t0, u, force);
    for (int i = 0; i < pc.substeps_per_period; ++i) {
      const double t = t0 + h * i;
      const double k1v = accel(t, x, v);
      const double k2x = v + 0.5 * h * k1v;
      const double k2v = accel(t + 0.5 * h, x + 0.5 * h * v, k2x);
      const double k3x = v + 0.5 * h * k2v;
      const double k3v = accel(t + 0.5 * h, x + 0.5 * h * k2x, k3x);
      const double k4x = v + h * k3v;
      const double k4v = accel(t + h, x + h * k3x, k4x);
      x += h / 6.0 * (v + 2.0 * k2x + 2.0 * k3x + k4x);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    ASSERT_NEAR(x, plant.state().position_m, 1e-14) << "period " << period;
    ASSERT_NEAR(v, plant.state().velocity_m_per_s, 1e-13) << "period " << period;
  }
}

/// Allocations counted over update, updateVelocity and solveM, many times.
long allocationsIn(tc::DynamicsModel& dyn) {
  const int n = dyn.dof();
  tc::JointVector q = tc::JointVector::Constant(n, 0.3);
  tc::JointVector qd = tc::JointVector::Constant(n, -0.7);
  tc::JointVector rhs = tc::JointVector::Constant(n, 1.0);
  tc::JointVector x(n);
  Counting counting;
  for (int k = 0; k < 100; ++k) {
    q(k % n) += 0.01;
    dyn.update(q, qd);
    for (int s = 0; s < 10; ++s) {
      qd(s % n) += 0.001;
      dyn.updateVelocity(qd);
      dyn.solveM(rhs, x);
      rhs = x;
    }
  }
  return counting.count();
}

TEST(NoAllocation, CounterSeesCppAndEigenAllocations) {
  TELEOP_SKIP_UNDER_ASAN();
  // The counter is live for both paths a regression would take.
  long cpp = 0;
  long eigen = 0;
  {
    Counting counting;
    std::vector<int> v(10);
    v[3] = 1;
    cpp = counting.count();
  }
  {
    Counting counting;
    Eigen::MatrixXd big = Eigen::MatrixXd::Identity(20, 20);
    big(3, 3) = 2.0;
    eigen = counting.count();
  }
  EXPECT_GE(cpp, 1);
  EXPECT_GE(eigen, 1);
}

TEST(NoAllocation, LinearDynamics) {
  TELEOP_SKIP_UNDER_ASAN();
  tc::LinearDynamics dyn(threeAxes());
  EXPECT_EQ(allocationsIn(dyn), 0);
}

#if TELEOP_HAVE_MUJOCO
namespace tm = teleop::mujoco;

std::string model(const char* name) {
  return std::string(TELEOP_SOURCE_DIR "/config/mujoco/") + name;
}

void expectNear(const tc::JointMatrix& a, const tc::JointMatrix& b, double tol, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      EXPECT_NEAR(a(i, j), b(i, j), tol) << what << "(" << i << "," << j << ")";
    }
  }
}

TEST(MujocoDynamics, Slide1EqualsLinearDynamics) {
  tm::MujocoDynamics mj({model("slide1.xml")});
  tc::LinearDynamics::Config lc;
  lc.axes[0] = {5.0, 1.5, 1.0};  // the paper's m, b, k
  tc::LinearDynamics lin(lc);
  ASSERT_EQ(mj.dof(), 1);
  for (double q : {-0.3, 0.0, 0.1, 2.5}) {
    for (double qd : {-4.0, 0.0, 0.7}) {
      mj.update(vec({q}), vec({qd}));
      lin.update(vec({q}), vec({qd}));
      expectNear(mj.massMatrix(), lin.massMatrix(), 1e-12, "M");
      expectNear(mj.bias(), lin.bias(), 1e-12, "bias");
      expectNear(mj.gravity(), lin.gravity(), 1e-12, "g");
      expectNear(mj.damping(), lin.damping(), 1e-12, "f");
      tc::JointVector a;
      tc::JointVector b;
      mj.solveM(vec({3.0}), a);
      lin.solveM(vec({3.0}), b);
      EXPECT_NEAR(a(0), b(0), 1e-12);
    }
  }
}

// The closed-form 2-link planar arm of arm2.xml (uniform rods; lc = l / 2; q1 from the
// horizontal, q2 relative; gravity g along -z):
//   M11 = m1 lc1^2 + I1 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I2
//   M12 = m2 (lc2^2 + l1 lc2 cos q2) + I2,      M22 = m2 lc2^2 + I2
//   c1 = -h (2 q1' q2' + q2'^2),  c2 = h q1'^2,  h = m2 l1 lc2 sin q2
//   g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),  g2 = m2 lc2 g cos(q1 + q2)
struct Arm2 {
  double m1 = 2.0, l1 = 0.6, I1 = 0.06, m2 = 1.0, l2 = 0.3, I2 = 0.0075, g = 9.81;
  double damping = 0.5;
  tc::JointMatrix mass(double q2) const {
    const double lc1 = l1 / 2.0;
    const double lc2 = l2 / 2.0;
    tc::JointMatrix m(2, 2);
    m(0, 0) = m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * std::cos(q2)) + I2;
    m(0, 1) = m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2;
    m(1, 0) = m(0, 1);
    m(1, 1) = m2 * lc2 * lc2 + I2;
    return m;
  }
  tc::JointVector gravity(double q1, double q2) const {
    const double lc1 = l1 / 2.0;
    const double lc2 = l2 / 2.0;
    return vec({(m1 * lc1 + m2 * l1) * g * std::cos(q1) + m2 * lc2 * g * std::cos(q1 + q2),
                m2 * lc2 * g * std::cos(q1 + q2)});
  }
  tc::JointVector coriolis(double q2, double qd1, double qd2) const {
    const double h = m2 * l1 * (l2 / 2.0) * std::sin(q2);
    return vec({-h * (2.0 * qd1 * qd2 + qd2 * qd2), h * qd1 * qd1});
  }
};

TEST(MujocoDynamics, Arm2MatchesTheClosedForm) {
  tm::MujocoDynamics mj({model("arm2.xml")});
  ASSERT_EQ(mj.dof(), 2);
  const Arm2 arm;
  for (double q1 : {-1.2, 0.0, 0.4, 2.0}) {
    for (double q2 : {-2.5, 0.0, 0.9, 3.0}) {
      const double qd1 = 0.8 - q1;
      const double qd2 = -1.5 + 0.5 * q2;
      mj.update(vec({q1, q2}), vec({qd1, qd2}));
      const tc::JointMatrix& m = mj.massMatrix();
      EXPECT_EQ(m(0, 1), m(1, 0));
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m.topLeftCorner<2, 2>());
      EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
      EXPECT_TRUE(mj.massPositiveDefinite());
      expectNear(m, arm.mass(q2), 1e-12, "M");
      expectNear(mj.gravity(), arm.gravity(q1, q2), 1e-12, "g");
      expectNear(mj.bias(), arm.gravity(q1, q2) + arm.coriolis(q2, qd1, qd2), 1e-12, "c + g");
      expectNear(mj.damping(), vec({arm.damping * qd1, arm.damping * qd2}), 1e-12, "f");
      // solveM inverts M.
      const tc::JointVector x = vec({0.3 - q2, 1.0 + q1});
      tc::JointVector back;
      mj.solveM(m * x, back);
      expectNear(back, x, 1e-12, "M^-1 M x");
    }
  }
}

TEST(MujocoDynamics, UpdateVelocityKeepsThePositionTerms) {
  tm::MujocoDynamics a({model("arm2.xml")});
  tm::MujocoDynamics b({model("arm2.xml")});
  a.update(vec({0.4, 0.9}), vec({0.0, 0.0}));
  a.updateVelocity(vec({1.3, -2.0}));
  b.update(vec({0.4, 0.9}), vec({1.3, -2.0}));
  expectNear(a.massMatrix(), b.massMatrix(), 0.0, "M");
  expectNear(a.gravity(), b.gravity(), 0.0, "g");
  expectNear(a.bias(), b.bias(), 1e-13, "bias");
  expectNear(a.damping(), b.damping(), 1e-13, "f");
  // c(q, q') is really there, and is the closed form's.
  const tc::JointVector c = a.bias() - a.gravity();
  EXPECT_GT(c.norm(), 0.05);
  expectNear(c, Arm2{}.coriolis(0.9, 1.3, -2.0), 1e-12, "c");
}

TEST(MujocoDynamics, Chain6IsSymmetricPositiveDefinite) {
  tm::MujocoDynamics mj({model("chain6.xml")});
  ASSERT_EQ(mj.dof(), 6);
  const tc::JointVector q = vec({0.3, -0.6, 1.1, 0.2, -0.4, 0.9});
  mj.update(q, vec({0.5, -0.2, 0.1, 1.0, -0.7, 0.3}));
  const tc::JointMatrix& m = mj.massMatrix();
  expectNear(m, m.transpose(), 0.0, "M - M^T");
  EXPECT_TRUE(mj.massPositiveDefinite());
  EXPECT_EQ(m.llt().info(), Eigen::Success);
  const tc::JointVector x = vec({1.0, -2.0, 0.5, 0.25, 3.0, -1.0});
  tc::JointVector back;
  mj.solveM(m * x, back);
  expectNear(back, x, 1e-10, "M^-1 M x");
  EXPECT_GE(m.diagonal().minCoeff(), 0.01);  // the armature is in M
  tc::JointVector g = mj.gravity();
  mj.update(q, tc::JointVector::Zero(6));
  expectNear(mj.bias(), g, 1e-14, "bias at q' = 0");
  expectNear(mj.damping(), tc::JointVector::Zero(6), 0.0, "f at q' = 0");
}

std::string writeModel(const std::string& name, const std::string& xml) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("teleop_dyn_" + std::to_string(::getpid()) + "_" + name + ".xml");
  std::ofstream(path) << xml;
  return path.string();
}

TEST(MujocoDynamics, RefusesWhatItDoesNotModel) {
  EXPECT_THROW(tm::MujocoDynamics({model("no_such_model.xml")}), std::runtime_error);
  const std::string body =
      "<mujoco><worldbody><body><inertial pos='0 0 0' mass='1' "
      "diaginertia='1 1 1'/>";
  const std::string ball =
      writeModel("ball", body + "<joint type='ball'/></body></worldbody></mujoco>");
  const std::string dry = writeModel(
      "dry", body + "<joint type='slide' frictionloss='0.3'/></body></worldbody></mujoco>");
  std::string seven = "<mujoco><worldbody>";
  for (int i = 0; i < 7; ++i) {
    seven +=
        "<body pos='0 0 0.1'><joint type='hinge' axis='0 1 0'/><inertial pos='0.1 0 0' "
        "mass='1' diaginertia='0.1 0.1 0.1'/>";
  }
  for (int i = 0; i < 7; ++i) seven += "</body>";
  seven = writeModel("seven", seven + "</worldbody></mujoco>");
  EXPECT_THROW(tm::MujocoDynamics({ball}), std::invalid_argument);
  EXPECT_THROW(tm::MujocoDynamics({dry}), std::invalid_argument);
  EXPECT_THROW(tm::MujocoDynamics({seven}), std::invalid_argument);
  for (const auto& p : {ball, dry, seven}) std::filesystem::remove(p);
}

TEST(NoAllocation, MujocoDynamics) {
  TELEOP_SKIP_UNDER_ASAN();
  long loading = 0;
  {
    Counting counting;  // MuJoCo's own C allocations (mj_loadXML, mj_makeData) are seen
    tm::MujocoDynamics probe({model("slide1.xml")});
    loading = counting.count();
  }
  EXPECT_GE(loading, 1);
  tm::MujocoDynamics arm({model("arm2.xml")});
  tm::MujocoDynamics chain({model("chain6.xml")});
  EXPECT_EQ(allocationsIn(arm), 0);
  EXPECT_EQ(allocationsIn(chain), 0);
}

/// A side on the rigid_body path, one axis block per joint of `file`.
template <class Side>
typename Side::Config rigidConfig(const std::string& file, int dof, tc::ObserverMode mode) {
  typename Side::AxisConfig a;
  a.observer.mass_kg = 1.0;
  a.observer.lambda1_m_per_s = 10.0;
  a.observer.lambda2_m_per_s2 = 200.0;
  a.observer.w1_rad_per_s = 628.0;
  a.observer.w2_rad_per_s = 30.0;
  a.observer.substep_s = 1e-5;
  a.observer.substeps_per_period = 100;
  a.observer.mode = mode;
  if constexpr (std::is_same_v<Side, tc::MasterSide>) {
    a.controller = {{1.0, 1.0, 1.0}, {1.0, 10.0, 50.0}};
  } else {
    a.controller.slave_plant = {1.0, 1.0, 1.0};
    a.controller.slave_desired = {1.0, 10.0, 50.0};
    a.controller.master_desired = {1.0, 10.0, 50.0};
    a.controller.master_mass_kg = 1.0;
    a.controller.gain_Kg = 20.0;
    a.controller.boundary_layer_eps = 0.05;
    a.controller.dt_s = 1e-3;
  }
  typename Side::Config c{
      dof, 1e-3, std::vector<typename Side::AxisConfig>(static_cast<std::size_t>(dof), a),
      {},  {},   {},
      {},  {},   {}};
  c.make_dynamics = [file] {
    return std::make_unique<tm::MujocoDynamics>(tm::MujocoDynamics::Config{model(file.c_str())});
  };
  c.model_friction.coulomb = tc::JointVector::Constant(dof, 0.1);
  return c;
}

template <class Side>
Side rigidSide(const std::string& file, int dof, tc::ObserverMode mode) {
  return Side(rigidConfig<Side>(file, dof, mode));
}

TEST(NoAllocation, RigidBodySides) {
  // Both sides' whole step on the rigid_body path (observer, model, controller, limits), both
  // observer modes, with a Coulomb term: nothing allocates.
  TELEOP_SKIP_UNDER_ASAN();
  for (tc::ObserverMode mode : {tc::ObserverMode::kPaper, tc::ObserverMode::kImproved}) {
    auto master = rigidSide<tc::MasterSide>("chain6.xml", 6, mode);
    auto slave = rigidSide<tc::SlaveSide>("chain6.xml", 6, mode);
    tc::MasterSide::Result mr = tc::MasterSide::Result::zeros(6);
    tc::SlaveSide::Result sr = tc::SlaveSide::Result::zeros(6);
    tc::JointVector q = tc::JointVector::Constant(6, 0.1);
    ASSERT_EQ(master.step(0, q, sr.to_master, mr), tc::StepStatus::kOk);
    ASSERT_EQ(slave.step(0, q, mr.to_slave, sr), tc::StepStatus::kOk);
    Counting counting;
    for (std::uint64_t k = 1; k < 50; ++k) {
      q(0) += 1e-4;
      if (master.step(k, q, sr.to_master, mr) != tc::StepStatus::kOk) break;
      if (slave.step(k, q, mr.to_slave, sr) != tc::StepStatus::kOk) break;
    }
    master.restartObserversAt(q);
    EXPECT_EQ(counting.count(), 0);
    EXPECT_TRUE(mr.command_N.allFinite() && sr.command_N.allFinite());
  }
}

TEST(NoAllocation, TaskSpaceSides) {
  // The task-space path (docs/task_space.md): desk3 -> arm6, the kinematics from MuJoCo, the
  // mapping following, clutching and re-anchoring, the law with its contact law: nothing
  // allocates.
  TELEOP_SKIP_UNDER_ASAN();
  auto config = [](auto c, const char* file, const char* site) {
    const std::string path = model(file);
    c.task_space.make_kinematics = [path, site] {
      return std::make_unique<tm::MujocoKinematics>(tm::MujocoKinematics::Config{path, site});
    };
    c.task_space.renderer.actuated = 0b000111;
    c.task_space.law.contact.enabled = true;
    c.task_space.law.contact.damping_Ns_per_m = 600.0;
    c.task_space.mapping.orientation = tc::TaskSpaceMapping::OrientationMode::kRelative;
    return c;
  };
  const auto improved = tc::ObserverMode::kImproved;
  tc::MasterSide master(
      config(rigidConfig<tc::MasterSide>("desk3.xml", 6, improved), "desk3.xml", "stylus"));
  tc::SlaveSide slave(
      config(rigidConfig<tc::SlaveSide>("arm6.xml", 6, improved), "arm6.xml", "tool"));
  ASSERT_TRUE(master.taskSpace() && slave.taskSpace());
  tc::MasterSide::Result mr = tc::MasterSide::Result::zeros(6);
  tc::SlaveSide::Result sr = tc::SlaveSide::Result::zeros(6);
  tc::JointVector qm = (tc::JointVector(6) << 0.0, -0.3, 1.3, 0.0, 0.0, 0.0).finished();
  tc::JointVector qs = (tc::JointVector(6) << 0.0, -0.3, 1.5, 0.0, 0.3708, 0.0).finished();
  ASSERT_EQ(master.step(0, qm, sr.to_master, mr), tc::StepStatus::kOk);
  ASSERT_EQ(slave.step(0, qs, mr.to_slave, sr), tc::StepStatus::kOk);
  Counting counting;
  for (std::uint64_t k = 1; k < 60; ++k) {
    qm(0) += 1e-4;
    master.setControls({true, k >= 20 && k < 40, k < 50 ? 1.0 : 2.0});
    if (master.step(k, qm, sr.to_master, mr) != tc::StepStatus::kOk) break;
    if (slave.step(k, qs, mr.to_slave, sr) != tc::StepStatus::kOk) break;
  }
  EXPECT_EQ(counting.count(), 0);
  EXPECT_TRUE(mr.command_N.allFinite() && sr.command_N.allFinite());
  EXPECT_EQ(sr.telemetry.follow_state,
            static_cast<std::uint8_t>(tc::TaskSpaceMapping::State::kFollowing));
}
#endif

}  // namespace
