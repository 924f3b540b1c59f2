// SPDX-License-Identifier: Apache-2.0
// The rigid_body path's blocks (docs/manipulators.md): JointSpaceObserver and the joint-space
// controllers reduce to eqs. (14)-(18), (21) for the linear model; the slave's law makes the
// reaching law ds^/dt = -Kg sat(s^/eps) hold per joint with an exact model and the injections at
// their equivalents; and, where MuJoCo is built, the same on the 2-link arm, plus the measured
// cost in accuracy of evaluating M, g and c once per period instead of per sub-step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "teleop/core/dynamics.hpp"
#include "teleop/core/impedance_controller.hpp"
#include "teleop/core/joint_controllers.hpp"
#include "teleop/core/joint_observer.hpp"
#include "teleop/core/plant.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/core/sliding_mode_controller.hpp"
#include "teleop/core/sliding_mode_observer.hpp"
#if TELEOP_HAVE_MUJOCO
#include "teleop/mujoco/mujoco_dynamics.hpp"
#endif

namespace tc = teleop::core;

namespace {

constexpr tc::Impedance kPlant{5.0, 1.5, 1.0};
constexpr tc::Impedance kTarget{5.0, 50.0, 125.0};

tc::SlidingModeObserver::Config paperObserver(tc::ObserverMode mode, double x0 = 0.1) {
  tc::SlidingModeObserver::Config o;
  o.mass_kg = kPlant.mass_kg;
  o.damping_Ns_per_m = kPlant.damping_Ns_per_m;
  o.stiffness_N_per_m = kPlant.stiffness_N_per_m;
  o.lambda1_m_per_s = 10.0;
  o.lambda2_m_per_s2 = 20.0;
  o.w1_rad_per_s = 628.0;
  o.w2_rad_per_s = 30.0;
  o.substep_s = 1e-5;
  o.substeps_per_period = 100;
  o.mode = mode;
  o.initial_position_m = x0;
  return o;
}

tc::LinearDynamics::Config linearModel(const std::vector<tc::Impedance>& axes) {
  tc::LinearDynamics::Config c;
  c.dof = static_cast<int>(axes.size());
  for (std::size_t i = 0; i < axes.size(); ++i) c.axes[i] = axes[i];
  return c;
}

/// The paper's plant under its sine, observed by the scalar observer and by the joint-space one
/// on LinearDynamics. Sliding-mode switching is chaotic (a 1e-15 difference changes the
/// switching sequence and so the ripple), so what must agree is what the estimate means: the
/// RMS error of each against the true force, and their 1 s averages.
struct EstimateComparison {
  double rms_scalar_N = 0.0;
  double rms_joint_N = 0.0;
  double max_average_gap_N = 0.0;
};

EstimateComparison compareWithScalar(tc::ObserverMode mode) {
  tc::PlantSimulator plant({kPlant, 1e-4, 10, {}});
  tc::SlidingModeObserver scalar(paperObserver(mode));
  tc::LinearDynamics model(linearModel({kPlant}));
  tc::JointSpaceObserver joint({{paperObserver(mode)}, tc::ModelEvaluation::kPerPeriod, {}}, model);
  EstimateComparison c;
  double sum_s = 0.0, sum_j = 0.0, window_s = 0.0, window_j = 0.0;
  int count = 0;
  const double dt = 1e-3;
  const auto human = [](double s) { return 20.0 * std::sin(0.667 * s - 0.785); };
  for (int k = 0; k < 10000; ++k) {
    const double t = k * dt;
    const double u = -3.0 * std::sin(1.3 * t);
    const double y = plant.state().position_m;
    const double f_scalar = scalar.step(y, u).unknown_input_N;
    tc::JointVector yv(1);
    yv << y;
    tc::JointVector uv(1);
    uv << u;
    const double f_joint = joint.step(yv, uv).unknown_input(0);
    // The estimate at the end of period k is of the force over it (held at its start here).
    const double truth = human(t);
    if (t > 0.5) {
      sum_s += (f_scalar - truth) * (f_scalar - truth);
      sum_j += (f_joint - truth) * (f_joint - truth);
      window_s += f_scalar;
      window_j += f_joint;
      if (++count % 1000 == 0) {
        c.max_average_gap_N = std::max(c.max_average_gap_N, std::abs(window_s - window_j) / 1000);
        window_s = window_j = 0.0;
      }
    }
    plant.step(t, u, [&](double s, double, double) { return human(s); });
  }
  c.rms_scalar_N = std::sqrt(sum_s / count);
  c.rms_joint_N = std::sqrt(sum_j / count);
  return c;
}

}  // namespace

TEST(JointSpaceObserver, ReducesToTheScalarObserverForTheLinearModel) {
  // The only model difference is the spring at y instead of x^1 (|y - x^1| stays within the
  // first sliding layer); both modes. Checked to fail with the spring dropped from
  // LinearDynamics' g (the estimates then differ by 14 N).
  for (tc::ObserverMode mode : {tc::ObserverMode::kPaper, tc::ObserverMode::kImproved}) {
    const EstimateComparison c = compareWithScalar(mode);
    const char* name = mode == tc::ObserverMode::kPaper ? "paper" : "improved";
    std::printf("%s: RMS error scalar %.4f N, joint %.4f N, 1 s averages differ <= %.4f N\n", name,
                c.rms_scalar_N, c.rms_joint_N, c.max_average_gap_N);
    EXPECT_NEAR(c.rms_joint_N, c.rms_scalar_N, 0.05 * c.rms_scalar_N + 0.01) << name;
    EXPECT_LT(c.max_average_gap_N, mode == tc::ObserverMode::kPaper ? 0.08 : 0.03) << name;
  }
}

TEST(JointSpaceObserver, RejectsMismatchedModelsAndBadBlocks) {
  tc::LinearDynamics two(linearModel({kPlant, kPlant}));
  const auto o = paperObserver(tc::ObserverMode::kPaper);
  EXPECT_THROW(tc::JointSpaceObserver({{o}, {}, {}}, two), std::invalid_argument);
  auto bad = o;
  bad.lambda1_m_per_s = 0.0;
  EXPECT_THROW(tc::JointSpaceObserver({{o, bad}, {}, {}}, two), std::invalid_argument);
  auto other_mode = o;
  other_mode.mode = tc::ObserverMode::kImproved;
  EXPECT_THROW(tc::JointSpaceObserver({{o, other_mode}, {}, {}}, two), std::invalid_argument);
  tc::JointFriction negative;
  negative.coulomb = tc::JointVector::Constant(2, -1.0);
  EXPECT_THROW(tc::JointSpaceObserver({{o, o}, {}, negative}, two), std::invalid_argument);
  EXPECT_NO_THROW(tc::JointSpaceObserver({{o, o}, {}, {}}, two));
}

TEST(JointControllers, ReduceToEquations18And21ForTheLinearModel) {
  // Term by term the same law: the joint-space master equals eq. (18) to rounding, and the
  // joint-space slave equals the corrected eq. (21) whenever F^_h^d = m_m z2_m^d, which is how
  // the master computes it (eq. 36). The integrals stay equal over many steps.
  const tc::Impedance master_plant{4.0, 2.0, 3.0};
  tc::LinearDynamics master_model(linearModel({master_plant}));
  tc::LinearDynamics slave_model(linearModel({kPlant}));
  const tc::ImpedanceController::Config mc{master_plant, {2.0, 20.0, 80.0}};
  const tc::ImpedanceController scalar_master(mc);
  const tc::JointImpedanceController joint_master({mc});
  tc::SlidingModeController::Config sc;
  sc.slave_plant = kPlant;
  sc.slave_desired = kTarget;
  sc.master_desired = mc.desired;
  sc.master_mass_kg = master_plant.mass_kg;
  sc.gain_Kg = 50.0;
  sc.boundary_layer_eps = 0.05;
  sc.dt_s = 1e-3;
  tc::SlidingModeController scalar_slave(sc);
  tc::JointSlidingModeController joint_slave({sc});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const auto v1 = [&](double scale) {
    tc::JointVector v(1);
    v << scale * d(rng);
    return v;
  };
  for (int k = 0; k < 500; ++k) {
    const tc::JointVector x1 = v1(0.2), x2 = v1(1.0), fh = v1(20.0), fe = v1(30.0);
    master_model.update(x1, x2);
    tc::JointVector u(1);
    joint_master.command(master_model, tc::JointVector::Zero(1), x1, x2, fh, fe, u);
    const double expected = scalar_master.command(x1(0), x2(0), fh(0), fe(0));
    ASSERT_NEAR(u(0), expected, 1e-12 * (1.0 + std::abs(expected))) << "master, step " << k;

    tc::JointSlidingModeController::Inputs in;
    in.slave_position_hat = v1(0.2);
    in.slave_velocity_hat = v1(1.0);
    in.env_force_hat = v1(30.0);
    in.slave_injection = v1(5.0);
    in.master_position_hat_d = v1(0.2);
    in.master_velocity_hat_d = v1(1.0);
    const tc::JointVector z2m = v1(5.0);
    in.human_force_hat_d = master_plant.mass_kg * z2m;  // eq. (36) at the master
    in.env_force_hat_dd = v1(30.0);
    slave_model.update(in.slave_position_hat, in.slave_velocity_hat);
    tc::JointSlidingModeController::Output out;
    joint_slave.step(slave_model, tc::JointVector::Zero(1), in, out);
    tc::SlidingModeController::Inputs s;
    s.slave_position_hat_m = in.slave_position_hat(0);
    s.slave_velocity_hat_m_per_s = in.slave_velocity_hat(0);
    s.env_force_hat_N = in.env_force_hat(0);
    s.slave_injection_m_per_s2 = in.slave_injection(0);
    s.master_position_hat_d_m = in.master_position_hat_d(0);
    s.master_velocity_hat_d_m_per_s = in.master_velocity_hat_d(0);
    s.human_force_hat_d_N = in.human_force_hat_d(0);
    s.master_injection_d_m_per_s2 = z2m(0);
    s.env_force_hat_dd_N = in.env_force_hat_dd(0);
    const tc::SlidingModeController::Output ref = scalar_slave.step(s);
    ASSERT_NEAR(out.command(0), ref.command_N, 1e-9 * (1.0 + std::abs(ref.command_N)))
        << "slave, step " << k;
    ASSERT_NEAR(out.sliding_variable(0), ref.sliding_variable, 1e-12) << "slave, step " << k;
    ASSERT_NEAR(joint_slave.integral()(0), scalar_slave.state().integral_m_per_s, 1e-12);
  }
}

namespace {

/// With exact models, the observers at their equivalents (x^ = x, z2 = M^-1 tau_ext) and the
/// master under its own joint-space law, the slave's law must give ds^/dt = -Kg sat(s^/eps) for
/// every joint: checked at random states, with the delayed master taken at the same instant
/// (the delay does not enter this algebra).
void expectReachingLaw(tc::DynamicsModel& master_model, tc::DynamicsModel& slave_model,
                       double position_scale) {
  const int n = slave_model.dof();
  std::vector<tc::ImpedanceController::Config> mblocks;
  std::vector<tc::SlidingModeController::Config> sblocks;
  for (int i = 0; i < n; ++i) {
    mblocks.push_back({kPlant, {2.0 + i, 20.0 + 3 * i, 80.0 + 10 * i}});
    tc::SlidingModeController::Config sc;
    sc.slave_plant = kPlant;
    sc.slave_desired = {3.0 + 0.5 * i, 40.0 + i, 120.0 - 5 * i};
    sc.master_desired = mblocks.back().desired;
    sc.master_mass_kg = kPlant.mass_kg;
    sc.gain_Kg = 50.0 + 10 * i;
    sc.boundary_layer_eps = 0.05;
    sc.dt_s = 1e-3;
    sblocks.push_back(sc);
  }
  const tc::JointImpedanceController master(mblocks);
  tc::JointSlidingModeController slave(sblocks);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const auto rand = [&](double scale) {
    tc::JointVector v(n);
    for (int i = 0; i < n; ++i) v(i) = scale * d(rng);
    return v;
  };
  const tc::JointVector none = tc::JointVector::Zero(n);
  for (int k = 0; k < 200; ++k) {
    const tc::JointVector qm = rand(position_scale), qdm = rand(1.0), tau_h = rand(10.0);
    const tc::JointVector tau_e_dd = rand(10.0);
    const tc::JointVector qs = rand(position_scale), qds = rand(1.0), tau_e = rand(10.0);
    // The master: its law at the true state, then its true acceleration with the operator.
    master_model.update(qm, qdm);
    tc::JointVector um(n);
    master.command(master_model, none, qm, qdm, tau_h, tau_e_dd, um);
    tc::JointVector qddm(n);
    master_model.solveM(um - master_model.bias() - master_model.damping() + tau_h, qddm);
    // The slave's observer equivalents: z2_s = M_s^-1 (-tau_e) (the environment pushes back).
    slave_model.update(qs, qds);
    tc::JointVector z2s(n);
    slave_model.solveM(-tau_e, z2s);
    tc::JointSlidingModeController::Inputs in{qs, qds, tau_e, z2s, qm, qdm, tau_h, tau_e_dd};
    const tc::JointVector integral_before = slave.integral();
    tc::JointSlidingModeController::Output out;
    slave.step(slave_model, none, in, out);
    tc::JointVector qdds(n);
    slave_model.solveM(out.command - slave_model.bias() - slave_model.damping() - tau_e, qdds);
    // ds/dt = e'' + Mbar_s^-1 (Bbar_s e' + Kbar_s e + sigma tau_e), eq. (20) differentiated.
    const tc::JointVector integrand = (slave.integral() - integral_before) / 1e-3;
    for (int i = 0; i < n; ++i) {
      const double s_dot = qdds(i) - qddm(i) + integrand(i);
      const double s = out.sliding_variable(i);
      const auto& c = sblocks[static_cast<std::size_t>(i)];
      const double expected = -c.gain_Kg * std::clamp(s / c.boundary_layer_eps, -1.0, 1.0);
      ASSERT_NEAR(s_dot, expected, 1e-8 * (1.0 + std::abs(expected)))
          << "joint " << i << ", step " << k;
    }
  }
}

}  // namespace

TEST(JointControllers, ReachingLawHoldsPerJointForLinearAxes) {
  tc::LinearDynamics master(linearModel({{4.0, 2.0, 3.0}, {2.0, 0.5, 0.0}, {6.0, 1.0, 10.0}}));
  tc::LinearDynamics slave(linearModel({kPlant, {1.0, 0.2, 2.0}, {8.0, 3.0, 0.0}}));
  expectReachingLaw(master, slave, 0.2);
}

TEST(JointSide, RigidBodyPathOnLinearDynamicsTracksTheScalarSide) {
  // A whole MasterSide with make_dynamics = LinearDynamics of its own plant against the same
  // side on the scalar path, closing the loop on one plant each: the commands' 1 s averages
  // agree (the switching itself is chaotic, see compareWithScalar).
  tc::MasterSide::AxisConfig a;
  a.observer = paperObserver(tc::ObserverMode::kImproved);
  a.controller = {kPlant, kTarget};
  tc::MasterSide::Config scalar_cfg{1, 1e-3, {a}, {}, {}, {}, {}, {}, {}};
  tc::MasterSide::Config joint_cfg = scalar_cfg;
  joint_cfg.make_dynamics = [] {
    return std::make_unique<tc::LinearDynamics>(linearModel({kPlant}));
  };
  tc::MasterSide scalar(scalar_cfg);
  tc::MasterSide joint(joint_cfg);
  ASSERT_EQ(scalar.jointObserver(), nullptr);
  ASSERT_NE(joint.jointObserver(), nullptr);
  tc::PlantSimulator scalar_plant({kPlant, 1e-4, 10, {}});
  tc::PlantSimulator joint_plant({kPlant, 1e-4, 10, {}});
  tc::MasterSide::Result rs, rj;
  tc::SlaveToMaster from_slave = tc::SlaveToMaster::zeros(1);
  const auto human = [](double s, double, double) { return 20.0 * std::sin(0.667 * s - 0.785); };
  double gap = 0.0, window = 0.0, peak = 0.0;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    tc::AxisVector ys(1), yj(1);
    ys << scalar_plant.state().position_m;
    yj << joint_plant.state().position_m;
    ASSERT_EQ(scalar.step(k, ys, from_slave, rs), tc::StepStatus::kOk);
    ASSERT_EQ(joint.step(k, yj, from_slave, rj), tc::StepStatus::kOk);
    window += rs.command_N(0) - rj.command_N(0);
    peak = std::max(peak, std::abs(rs.command_N(0)));
    if ((k + 1) % 1000 == 0) {
      if (t > 1.0) gap = std::max(gap, std::abs(window) / 1000.0);
      window = 0.0;
    }
    scalar_plant.step(t, rs.command_N(0), human);
    joint_plant.step(t, rj.command_N(0), human);
  }
  std::printf("commands: peak %.3f N, 1 s averages differ <= %.4f N\n", peak, gap);
  EXPECT_LT(gap, 0.05);
  EXPECT_GT(peak, 1.0);
  EXPECT_NEAR(joint_plant.state().position_m, scalar_plant.state().position_m, 1e-3);
}

#if TELEOP_HAVE_MUJOCO
namespace {
std::string model(const char* name) {
  return std::string(TELEOP_SOURCE_DIR) + "/config/mujoco/" + name;
}
}  // namespace

TEST(JointControllers, ReachingLawHoldsOnTheTwoLinkArm) {
  teleop::mujoco::MujocoDynamics master({model("arm2.xml")});
  teleop::mujoco::MujocoDynamics slave({model("arm2.xml")});
  expectReachingLaw(master, slave, 1.5);
}

TEST(JointControllers, ReachingLawHoldsOnTheSixJointChain) {
  teleop::mujoco::MujocoDynamics master({model("chain6.xml")});
  teleop::mujoco::MujocoDynamics slave({model("chain6.xml")});
  expectReachingLaw(master, slave, 1.0);
}

namespace {

/// RK4 of M(q) q'' + bias + f = u + tau_ext on the model itself: the plant the observers see.
struct ModelPlant {
  tc::DynamicsModel& m;
  tc::JointVector q, qd;
  void step(const tc::JointVector& u, const tc::JointVector& tau, double h) {
    auto accel = [&](const tc::JointVector& x, const tc::JointVector& v) {
      m.update(x, v);
      tc::JointVector a(x.size());
      m.solveM(u + tau - m.bias() - m.damping(), a);
      return a;
    };
    const tc::JointVector a1 = accel(q, qd);
    const tc::JointVector a2 = accel(q + 0.5 * h * qd, qd + 0.5 * h * a1);
    const tc::JointVector a3 = accel(q + 0.5 * h * (qd + 0.5 * h * a1), qd + 0.5 * h * a2);
    const tc::JointVector a4 = accel(q + h * (qd + 0.5 * h * a2), qd + h * a3);
    q += h * qd + h * h / 6.0 * (a1 + a2 + a3);
    qd += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
};

/// RMS error of the external-torque estimate against the truth over 4 s (after 0.5 s) on arm2
/// swinging under gravity with a gravity-compensating command and a sine torque on each joint.
/// Both raw and averaged over 20 ms (the switching ripple of the paper-mode observer is the
/// larger part of the raw figure).
struct TorqueError {
  double raw_rms_Nm = 0.0;
  double averaged_rms_Nm = 0.0;
};

TorqueError torqueEstimateError(tc::ModelEvaluation evaluation) {
  teleop::mujoco::MujocoDynamics plant_model({model("arm2.xml")});
  teleop::mujoco::MujocoDynamics observer_model({model("arm2.xml")});
  auto o = paperObserver(tc::ObserverMode::kImproved, 0.0);
  o.lambda1_m_per_s = 10.0;
  o.lambda2_m_per_s2 = 200.0;
  tc::JointSpaceObserver observer({{o, o}, evaluation, {}}, observer_model);
  ModelPlant plant{plant_model, tc::JointVector::Zero(2), tc::JointVector::Zero(2)};
  TorqueError e;
  int count = 0, windows = 0;
  tc::JointVector window = tc::JointVector::Zero(2);
  for (int k = 0; k < 4500; ++k) {
    const double t = k * 1e-3;
    tc::JointVector tau(2);
    tau << 2.0 * std::sin(2.0 * t), 1.0 * std::sin(3.0 * t + 0.5);
    plant_model.update(plant.q, tc::JointVector::Zero(2));
    const tc::JointVector u = plant_model.gravity() + tc::JointVector::Constant(2, 0.3);
    const tc::JointSpaceObserver::Output& est = observer.step(plant.q, u);
    if (t > 0.5) {
      e.raw_rms_Nm += (est.unknown_input - tau).squaredNorm();
      ++count;
      window += est.unknown_input - tau;
      if (count % 20 == 0) {
        e.averaged_rms_Nm += (window / 20.0).squaredNorm();
        ++windows;
        window.setZero();
      }
    }
    for (int i = 0; i < 10; ++i) plant.step(u, tau, 1e-4);
  }
  e.raw_rms_Nm = std::sqrt(e.raw_rms_Nm / count);
  e.averaged_rms_Nm = std::sqrt(e.averaged_rms_Nm / windows);
  return e;
}

}  // namespace

TEST(JointSpaceObserver, PerPeriodModelEvaluationCostsLittleAccuracyOnTheArm) {
  // The runtime's choice (M, g, c at y once per period) against every term at every sub-step:
  // both estimate the true joint torques (2 and 1 N m sines), and holding the terms adds less
  // than 0.05 N m RMS. The figures go to docs/manipulators.md.
  const TorqueError per_period = torqueEstimateError(tc::ModelEvaluation::kPerPeriod);
  const TorqueError per_substep = torqueEstimateError(tc::ModelEvaluation::kPerSubstep);
  std::printf(
      "torque estimate RMS error (raw / 20 ms averages): per period %.4f / %.4f N m, "
      "per sub-step %.4f / %.4f N m\n",
      per_period.raw_rms_Nm, per_period.averaged_rms_Nm, per_substep.raw_rms_Nm,
      per_substep.averaged_rms_Nm);
  EXPECT_LT(per_substep.averaged_rms_Nm, 0.3);
  EXPECT_LT(per_period.averaged_rms_Nm, 0.3);
  EXPECT_LT(std::abs(per_period.averaged_rms_Nm - per_substep.averaged_rms_Nm), 0.05);
}
#endif
