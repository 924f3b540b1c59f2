// SPDX-License-Identifier: Apache-2.0
// Closed-form checks of each block of teleop::core.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "teleop/core/delay_line.hpp"
#include "teleop/core/impedance_controller.hpp"
#include "teleop/core/low_pass_filter.hpp"
#include "teleop/core/plant.hpp"
#include "teleop/core/sensor.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/core/sliding_mode_controller.hpp"
#include "teleop/core/world.hpp"

namespace tc = teleop::core;

namespace {

constexpr tc::Impedance kPaperPlant{5.0, 1.5, 1.0};
constexpr tc::Impedance kPaperTarget{5.0, 50.0, 125.0};

tc::SlidingModeController::Config controllerConfig(double sigma) {
  tc::SlidingModeController::Config c;
  c.slave_plant = {4.0, 2.0, 3.0};  // deliberately unlike the targets, so every term counts
  c.slave_desired = {6.0, 40.0, 110.0};
  c.master_desired = {5.5, 55.0, 130.0};
  c.master_mass_kg = 7.0;
  c.gain_Kg = 50.0;
  c.boundary_layer_eps = 0.05;
  c.sigma = sigma;
  c.dt_s = 1e-3;
  return c;
}

}  // namespace

TEST(LowPassFilter, StepResponseIsTheExactExponential) {
  const double w = 30.0;
  const double h = 1e-5;
  tc::LowPassFilter f({w, h});
  for (int n = 1; n <= 20000; ++n) {
    const double y = f.step(1.0);
    if (n % 5000 == 0) {
      EXPECT_NEAR(y, 1.0 - std::exp(-w * h * n), 1e-12) << "n = " << n;
    }
  }
}

TEST(LowPassFilter, ExactEvenForALargeStep) {
  // w*dt = 2: forward Euler would overshoot (alpha = 2); the exact form does not.
  tc::LowPassFilter f({2.0, 1.0});
  EXPECT_NEAR(f.step(1.0), 1.0 - std::exp(-2.0), 1e-15);
  EXPECT_LT(f.alpha(), 1.0);
}

TEST(LowPassFilter, RejectsBadConfig) {
  EXPECT_THROW(tc::LowPassFilter({0.0, 1e-3}), std::invalid_argument);
  EXPECT_THROW(tc::LowPassFilter({10.0, -1e-3}), std::invalid_argument);
  EXPECT_THROW(tc::LowPassFilter({NAN, 1e-3}), std::invalid_argument);
}

TEST(PlantSimulator, FreeResponseMatchesTheAnalyticSolution) {
  // m x'' + b x' + k x = 0 from x0 = 0.1, v0 = 0: underdamped with the paper's numbers.
  const tc::Impedance p = kPaperPlant;
  tc::PlantSimulator plant({p, 1e-4, 10, {0.1, 0.0}});
  const double wn = std::sqrt(p.stiffness_N_per_m / p.mass_kg);
  const double zeta = p.damping_Ns_per_m / (2.0 * std::sqrt(p.stiffness_N_per_m * p.mass_kg));
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const auto none = [](double, double, double) { return 0.0; };
  for (int k = 0; k < 5000; ++k) plant.step(k * 1e-3, 0.0, none);
  const double t = 5.0;
  const double x =
      std::exp(-zeta * wn * t) * (0.1 * std::cos(wd * t) + zeta * wn * 0.1 / wd * std::sin(wd * t));
  EXPECT_NEAR(plant.state().position_m, x, 1e-10);
}

TEST(PlantSimulator, ConstantForceSettlesAtForceOverStiffness) {
  tc::PlantSimulator plant({kPaperPlant, 1e-4, 10, {0.0, 0.0}});
  for (int k = 0; k < 200000; ++k) {
    plant.step(k * 1e-3, 2.0, [](double, double, double) { return 3.0; });
  }
  EXPECT_NEAR(plant.state().position_m, 5.0 / kPaperPlant.stiffness_N_per_m, 1e-6);
}

TEST(PlantSimulator, Rk4IsFourthOrder) {
  // Halving the step must cut the error by about 2^4 on a smooth forced response.
  auto run = [](double h) {
    const int per = static_cast<int>(std::lround(1e-2 / h));
    tc::PlantSimulator plant({{1.0, 0.0, 100.0}, h, per, {1.0, 0.0}});
    for (int k = 0; k < 100; ++k)
      plant.step(k * 1e-2, 0.0, [](double, double, double) { return 0.0; });
    return plant.state().position_m - std::cos(10.0 * 1.0);  // x = cos(10 t) at t = 1
  };
  const double e1 = std::abs(run(1e-2 / 4));
  const double e2 = std::abs(run(1e-2 / 8));
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
}

TEST(ImpedanceController, Eq18WithPaperNumbers) {
  tc::ImpedanceController c({kPaperPlant, kPaperTarget});
  // m = mbar: u = (k - kbar) x + (b - bbar) v - Fe^d, the human term vanishes.
  EXPECT_DOUBLE_EQ(c.command(0.01, 0.2, 7.0, 3.0), (1.0 - 125.0) * 0.01 + (1.5 - 50.0) * 0.2 - 3.0);
}

TEST(ImpedanceController, Eq18WithADifferentTargetMass) {
  tc::ImpedanceController c({kPaperPlant, {2.5, 50.0, 125.0}});  // m/mbar = 2
  EXPECT_DOUBLE_EQ(c.command(0.01, 0.2, 7.0, 3.0),
                   (1.0 - 2 * 125.0) * 0.01 + (1.5 - 2 * 50.0) * 0.2 + (2 - 1) * 7.0 - 2 * 3.0);
}

TEST(ImpedanceController, ExactEstimatesGiveTheTargetImpedanceOfEq40) {
  const tc::Impedance p{3.0, 0.7, 2.0};
  const tc::Impedance d{1.5, 20.0, 80.0};
  tc::ImpedanceController c({p, d});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const double x = u(rng) * 0.2;
    const double v = u(rng);
    const double fh = 20 * u(rng);
    const double fe = 20 * u(rng);
    const double cmd = c.command(x, v, fh, fe);
    const double plant_accel =
        (-p.stiffness_N_per_m * x - p.damping_Ns_per_m * v + cmd + fh) / p.mass_kg;
    const double target_accel =
        (-d.stiffness_N_per_m * x - d.damping_Ns_per_m * v + fh - fe) / d.mass_kg;
    EXPECT_NEAR(plant_accel, target_accel, 1e-9);
  }
}

// Differentiates eq. (20) along the observer models with ideal injections (v2 = z2) and the
// master closed by eq. (18): the corrected eq. (21) must leave ds^/dt = -Kg sat(s^/eps).
class SlidingModeLaw : public ::testing::TestWithParam<double> {};

TEST_P(SlidingModeLaw, CorrectedEq21MakesTheSurfaceDynamicsExact) {
  const double sigma = GetParam();
  const tc::SlidingModeController::Config c = controllerConfig(sigma);
  const tc::Impedance& p = c.slave_plant;
  const tc::Impedance& ds = c.slave_desired;
  const tc::Impedance& dm = c.master_desired;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    tc::SlidingModeController ctl(c);
    tc::SlidingModeController::Inputs in;
    in.slave_position_hat_m = 0.2 * u(rng);
    in.slave_velocity_hat_m_per_s = u(rng);
    in.env_force_hat_N = 10 * u(rng);
    in.slave_injection_m_per_s2 = 3 * u(rng);
    in.master_position_hat_d_m = 0.2 * u(rng);
    in.master_velocity_hat_d_m_per_s = u(rng);
    in.human_force_hat_d_N = 20 * u(rng);
    in.master_injection_d_m_per_s2 = 3 * u(rng);
    in.env_force_hat_dd_N = 10 * u(rng);
    const double master_mass = c.master_mass_kg;
    const auto out = ctl.step(in);
    // x^s2' with the slave observer model and v2 = z2:
    const double xs2_dot = (-p.stiffness_N_per_m * in.slave_position_hat_m -
                            p.damping_Ns_per_m * in.slave_velocity_hat_m_per_s + out.command_N) /
                               p.mass_kg +
                           in.slave_injection_m_per_s2;
    // x^m2' with the master observer model and eq. (18) substituted (what the slave receives
    // delayed): -kbar/mbar x - bbar/mbar v + (1/mbar - 1/m) Fh - Fe^d/mbar + z2_m.
    const double xm2_dot = -dm.stiffness_N_per_m / dm.mass_kg * in.master_position_hat_d_m -
                           dm.damping_Ns_per_m / dm.mass_kg * in.master_velocity_hat_d_m_per_s +
                           (1.0 / dm.mass_kg - 1.0 / master_mass) * in.human_force_hat_d_N -
                           in.env_force_hat_dd_N / dm.mass_kg + in.master_injection_d_m_per_s2;
    const double er1 = in.slave_position_hat_m - in.master_position_hat_d_m;
    const double er2 = in.slave_velocity_hat_m_per_s - in.master_velocity_hat_d_m_per_s;
    const double s_dot = xs2_dot - xm2_dot + ds.damping_Ns_per_m / ds.mass_kg * er2 +
                         ds.stiffness_N_per_m / ds.mass_kg * er1 +
                         sigma * in.env_force_hat_N / ds.mass_kg;  // d/dt of eq. (20)
    const double expected =
        -c.gain_Kg * std::clamp(out.sliding_variable / c.boundary_layer_eps, -1.0, 1.0);
    ASSERT_NEAR(s_dot, expected, 1e-9) << "sample " << i;
    EXPECT_DOUBLE_EQ(out.sliding_variable, er2);  // the integral starts at zero
  }
}

INSTANTIATE_TEST_SUITE_P(BothSigns, SlidingModeLaw, ::testing::Values(1.0, -1.0));

TEST(SlidingModeController, SurfaceIntegralAccumulatesEq20) {
  for (double sigma : {1.0, -1.0}) {
    const auto c = controllerConfig(sigma);
    tc::SlidingModeController ctl(c);
    tc::SlidingModeController::Inputs in;
    in.slave_position_hat_m = 0.03;
    in.slave_velocity_hat_m_per_s = 0.1;
    in.master_position_hat_d_m = 0.01;
    in.master_velocity_hat_d_m_per_s = 0.05;
    in.env_force_hat_N = 2.0;
    const int n = 250;
    tc::SlidingModeController::Output out;
    for (int k = 0; k <= n; ++k) out = ctl.step(in);
    const double er1 = 0.02;
    const double er2 = 0.05;
    const auto& d = c.slave_desired;
    const double integrand = d.damping_Ns_per_m / d.mass_kg * er2 +
                             d.stiffness_N_per_m / d.mass_kg * er1 + sigma * 2.0 / d.mass_kg;
    EXPECT_NEAR(out.sliding_variable, er2 + n * c.dt_s * integrand, 1e-12) << "sigma " << sigma;
    EXPECT_NEAR(out.position_error_m, er1, 1e-15);
    EXPECT_NEAR(out.velocity_error_m_per_s, er2, 1e-15);
  }
}

TEST(SlidingModeController, SaturatesOutsideTheBoundaryLayer) {
  auto c = controllerConfig(1.0);
  tc::SlidingModeController::Inputs in;
  in.slave_velocity_hat_m_per_s = 1.0;  // s^ = 1 >> eps
  tc::SlidingModeController a(c);
  const double u1 = a.step(in).command_N;
  in.slave_velocity_hat_m_per_s = 2.0;
  tc::SlidingModeController b(c);
  const double u2 = b.step(in).command_N;
  // Only the velocity term changes: the sat term is pinned at Kg in both.
  const double bs = c.slave_desired.damping_Ns_per_m / c.slave_desired.mass_kg;
  const double bp = c.slave_plant.damping_Ns_per_m / c.slave_plant.mass_kg;
  EXPECT_NEAR(u2 - u1, -c.slave_plant.mass_kg * (bs - bp), 1e-9);
  EXPECT_NEAR(u1, -c.slave_plant.mass_kg * ((bs - bp) * 1.0 + c.gain_Kg), 1e-9);
}

TEST(SlidingModeController, RejectsBadConfig) {
  auto c = controllerConfig(0.5);
  EXPECT_THROW(tc::SlidingModeController{c}, std::invalid_argument);
  c = controllerConfig(1.0);
  c.boundary_layer_eps = 0.0;
  EXPECT_THROW(tc::SlidingModeController{c}, std::invalid_argument);
  c = controllerConfig(1.0);
  c.slave_plant.mass_kg = -1.0;
  EXPECT_THROW(tc::SlidingModeController{c}, std::invalid_argument);
  EXPECT_DOUBLE_EQ(tc::SlidingModeController::relayThreshold(50.0, 1e-3), 0.025);
}

TEST(HumanForce, Profiles) {
  const tc::HumanForce sine(tc::HumanForce::paperSine());
  EXPECT_NEAR(sine.force_N(0.0), 20.0 * std::sin(-M_PI / 4), 1e-12);
  EXPECT_NEAR(sine.force_N(3.0), 20.0 * std::sin(2.0 - M_PI / 4), 1e-12);

  tc::HumanForce::Config step;
  step.profile = tc::HumanForce::Profile::kStep;
  step.step_time_s = 1.0;
  step.before_N = -1.0;
  step.after_N = 5.0;
  const tc::HumanForce s(step);
  EXPECT_EQ(s.force_N(0.999), -1.0);
  EXPECT_EQ(s.force_N(1.0), 5.0);

  tc::HumanForce::Config chirp;
  chirp.profile = tc::HumanForce::Profile::kChirp;
  chirp.amplitude_N = 2.0;
  chirp.frequency_rad_per_s = 1.0;
  chirp.end_frequency_rad_per_s = 11.0;
  chirp.sweep_duration_s = 10.0;
  const tc::HumanForce c(chirp);
  // phase(t) = t + t^2/2 up to 10 s, then 11 rad/s.
  EXPECT_NEAR(c.force_N(4.0), 2.0 * std::sin(4.0 + 8.0), 1e-12);
  EXPECT_NEAR(c.force_N(12.0), 2.0 * std::sin(10.0 + 50.0 + 22.0), 1e-9);

  tc::HumanForce::Config table;
  table.profile = tc::HumanForce::Profile::kTable;
  table.table_time_s = {0.0, 1.0, 3.0};
  table.table_force_N = {0.0, 10.0, -10.0};
  const tc::HumanForce t(table);
  EXPECT_EQ(t.force_N(-1.0), 0.0);
  EXPECT_NEAR(t.force_N(0.5), 5.0, 1e-12);
  EXPECT_NEAR(t.force_N(2.0), 0.0, 1e-12);
  EXPECT_EQ(t.force_N(9.0), -10.0);
  table.table_time_s = {0.0, 1.0, 1.0};
  EXPECT_THROW(tc::HumanForce{table}, std::invalid_argument);
}

TEST(Environment, SpringWallPushesOnlyWhenPenetrated) {
  const tc::Environment free_space({tc::Environment::Kind::kFreeSpace, 0.1, 150.0, 0.0});
  EXPECT_EQ(free_space.force_N(0.5, 1.0), 0.0);
  const tc::Environment wall({tc::Environment::Kind::kSpringWall, 0.1, 150.0, 10.0});
  EXPECT_EQ(wall.force_N(0.09, 1.0), 0.0);
  EXPECT_NEAR(wall.force_N(0.12, 0.0), 3.0, 1e-12);
  EXPECT_NEAR(wall.force_N(0.12, 0.1), 4.0, 1e-12);
  EXPECT_EQ(wall.force_N(0.101, -1.0), 0.0);  // a damped wall never pulls
}

TEST(DelayLine, ReturnsWhatWasPushedDelayTicksAgo) {
  tc::DelayLine<int> line(3, -1);
  std::vector<int> seen;
  for (int k = 0; k < 7; ++k) {
    seen.push_back(line.oldest());
    line.push(k);
  }
  EXPECT_EQ(seen, (std::vector<int>{-1, -1, -1, 0, 1, 2, 3}));
  EXPECT_THROW(tc::DelayLine<int>(0, 0), std::invalid_argument);
}

TEST(MasterSide, RejectsABadMeasurementWithoutThrowing) {
  tc::MasterSide::AxisConfig a;
  a.observer = {5.0,   1.5,  1.0, 10.0, 20.0, 628.0, 30.0, 1e-5, 100, tc::ObserverMode::kPaper,
                false, 5e-4, 0.1, 0.0};
  a.controller = {kPaperPlant, kPaperTarget};
  tc::MasterSide side({1, 1e-3, {a}, {}, {}, {}, {}, {}, {}});
  tc::MasterSide::Result out;
  tc::AxisVector y = tc::zeroAxes(1);
  EXPECT_EQ(side.step(0, y, tc::SlaveToMaster{}, out), tc::StepStatus::kOk);
  EXPECT_NE(out.command_N[0], 0.0);  // the observer's 0.1 m initial error drives a command
  y[0] = NAN;
  EXPECT_EQ(side.step(1, y, tc::SlaveToMaster{}, out), tc::StepStatus::kRejectedMeasurement);
  EXPECT_EQ(out.command_N[0], 0.0);
  EXPECT_EQ(side.step(2, tc::zeroAxes(2), tc::SlaveToMaster{}, out),
            tc::StepStatus::kRejectedMeasurement);
  EXPECT_EQ(side.step(3, tc::zeroAxes(1), tc::SlaveToMaster{}, out), tc::StepStatus::kOk);
}

// --------------------------------------------------------------------------------------------
// Side-level command limits (master.command_limit_N / slave.command_limit_N) and the observer
// restart of a node that joins a running peer.

namespace {

tc::SlidingModeObserver::Config paperObserver() {
  return {5.0,   1.5,  1.0, 10.0, 20.0, 628.0, 30.0, 1e-5, 100, tc::ObserverMode::kPaper,
          false, 5e-4, 0.1, 0.0};
}

tc::MasterSide::Config masterConfig(std::vector<double> limit_N) {
  tc::MasterSide::AxisConfig a;
  a.observer = paperObserver();
  a.controller = {kPaperPlant, kPaperTarget};
  return {1, 1e-3, {a}, std::move(limit_N), {}, {}, {}, {}, {}};
}

tc::SlaveSide::Config slaveConfig(std::vector<double> limit_N) {
  tc::SlaveSide::AxisConfig a;
  a.observer = paperObserver();
  a.controller.slave_plant = kPaperPlant;
  a.controller.slave_desired = kPaperTarget;
  a.controller.master_desired = kPaperTarget;
  a.controller.master_mass_kg = 5.0;
  a.controller.gain_Kg = 50.0;
  a.controller.boundary_layer_eps = 0.05;
  a.controller.sigma = 1.0;
  a.controller.dt_s = 1e-3;
  return {1, 1e-3, {a}, std::move(limit_N), {}, {}, {}, {}, {}};
}

/// A measured position that moves (so the commands are large at first, then small).
double trajectory_m(int k) { return 0.05 * std::sin(2.0 * static_cast<double>(k) * 1e-3); }

}  // namespace

TEST(CommandLimit, MasterClipsCountsAndItsObserverIntegratesTheClippedCommand) {
  const double limit_N = 5.0;
  tc::MasterSide side(masterConfig({limit_N}));
  tc::SlidingModeObserver twin(paperObserver());  // fed what the device was actually sent
  tc::MasterSide::Result out;
  tc::AxisVector y = tc::zeroAxes(1);
  double sent_N = 0.0;
  std::uint64_t clipped = 0;
  for (int k = 0; k < 2000; ++k) {
    y[0] = trajectory_m(k);
    ASSERT_EQ(side.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, out),
              tc::StepStatus::kOk);
    const tc::SlidingModeObserver::Output est = twin.step(y[0], sent_N);
    ASSERT_EQ(out.telemetry.position_hat_m[0], est.position_m) << "tick " << k;
    ASSERT_LE(std::abs(out.command_N[0]), limit_N);
    ASSERT_EQ(out.telemetry.command_N[0], out.command_N[0]);
    if (std::abs(out.command_N[0]) == limit_N) ++clipped;
    sent_N = out.command_N[0];
  }
  EXPECT_GT(clipped, 10U);  // the 0.1 m initial observer error saturates the first commands
  EXPECT_EQ(side.saturations(), clipped);
}

TEST(CommandLimit, SlaveClipsAndCounts) {
  const double limit_N = 20.0;
  tc::SlaveSide side(slaveConfig({limit_N}));
  tc::SlaveSide::Result out;
  tc::AxisVector y = tc::zeroAxes(1);
  std::uint64_t clipped = 0;
  for (int k = 0; k < 2000; ++k) {
    y[0] = trajectory_m(k);
    ASSERT_EQ(side.step(static_cast<std::uint64_t>(k), y, tc::MasterToSlave{}, out),
              tc::StepStatus::kOk);
    ASSERT_LE(std::abs(out.command_N[0]), limit_N);
    if (std::abs(out.command_N[0]) == limit_N) ++clipped;
  }
  EXPECT_GT(clipped, 0U);
  EXPECT_EQ(side.saturations(), clipped);
}

TEST(CommandLimit, ZeroOrAboveEveryCommandChangesNothing) {
  tc::MasterSide free(masterConfig({}));
  tc::MasterSide zero(masterConfig({0.0}));
  tc::MasterSide high(masterConfig({1e9}));
  tc::MasterSide::Result a;
  tc::MasterSide::Result b;
  tc::MasterSide::Result c;
  tc::AxisVector y = tc::zeroAxes(1);
  for (int k = 0; k < 500; ++k) {
    y[0] = trajectory_m(k);
    ASSERT_EQ(free.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, a),
              tc::StepStatus::kOk);
    ASSERT_EQ(zero.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, b),
              tc::StepStatus::kOk);
    ASSERT_EQ(high.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, c),
              tc::StepStatus::kOk);
    ASSERT_EQ(a.command_N[0], b.command_N[0]);
    ASSERT_EQ(a.command_N[0], c.command_N[0]);
  }
  EXPECT_EQ(zero.saturations() + high.saturations(), 0U);
  EXPECT_THROW(tc::MasterSide(masterConfig({-1.0})), std::invalid_argument);
  EXPECT_THROW(tc::SlaveSide(slaveConfig({1.0, 2.0})), std::invalid_argument);
}

// The energy tank: the master's target damper goes through the channel's port. The command is
// the same as without it (eq. 18 with bbar_m = 0 plus bbar_m x^m2 in the rendered force), what
// is published and echoed is the environment's part alone, and the port books the operator's
// work against the damper as the channel's input. (The controllers off here, so that nothing
// but the relabelling differs: with them on, a period in which the observer's velocity and the
// displacement disagree in sign makes the damper an output, which the controller may cut.)
TEST(EnergyTank, TheMastersDamperGoesThroughTheChannelWithTheSameCommand) {
  tc::MasterSide::Config tank_config = masterConfig({});
  tank_config.passivity.tank = true;
  tank_config.passivity.tank_reserve_J = 1e9;  // keep it here: no dissipation at the reserve
  const tc::MasterSide::Config plain_config = masterConfig({});
  tc::MasterSide tank(tank_config);
  tc::MasterSide plain(plain_config);
  tc::MasterSide::Result a;
  tc::MasterSide::Result b;
  tc::AxisVector y = tc::zeroAxes(1);
  double booked_in_J = 0.0;
  double booked_out_J = 0.0;
  double last_x = 0.0;
  double last_damper_N = 0.0;
  for (int k = 0; k < 2000; ++k) {
    y[0] = trajectory_m(k);
    ASSERT_EQ(tank.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, a),
              tc::StepStatus::kOk);
    ASSERT_EQ(plain.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, b),
              tc::StepStatus::kOk);
    ASSERT_NEAR(a.command_N[0], b.command_N[0], 1e-9 * (1.0 + std::abs(b.command_N[0])))
        << "tick " << k;
    ASSERT_EQ(a.telemetry.env_force_hat_delayed_N[0], 0.0) << "no environment: nothing else";
    ASSERT_EQ(a.to_slave.env_force_hat_echo_N[0], 0.0);
    const double work_J = k > 0 ? last_damper_N * (y[0] - last_x) : 0.0;
    (work_J > 0.0 ? booked_in_J : booked_out_J) += std::abs(work_J);
    last_x = y[0];
    last_damper_N = kPaperTarget.damping_Ns_per_m * a.telemetry.velocity_hat_m_per_s[0];
  }
  // The damper's work, booked from the force held over each period, is the port's input (and
  // the periods in which the observer's velocity disagrees with the displacement its output).
  EXPECT_GT(booked_in_J, 10.0 * booked_out_J);  // the observer's start: 0.1 m off
  EXPECT_NEAR(a.telemetry.energy_in_J[0], booked_in_J, 1e-9);
  EXPECT_NEAR(a.telemetry.energy_out_J[0], booked_out_J, 1e-9);
  EXPECT_EQ(b.telemetry.energy_in_J[0], 0.0);
}

// A non-finite command never leaves the limit, whatever the limit (0 = unlimited included):
// NaN and +-inf become 0 N and are counted, as a saturation and as non-finite.
TEST(CommandLimit, NonFiniteCommandsBecomeZeroAndAreCounted) {
  for (const double limit_N : {0.0, 20.0}) {
    tc::ActuatorLimit limit({limit_N}, 1);
    EXPECT_EQ(limit.apply(0, std::numeric_limits<double>::quiet_NaN()), 0.0) << limit_N;
    EXPECT_EQ(limit.apply(0, std::numeric_limits<double>::infinity()), 0.0) << limit_N;
    EXPECT_EQ(limit.apply(0, -std::numeric_limits<double>::infinity()), 0.0) << limit_N;
    EXPECT_EQ(limit.apply(0, 3.0), 3.0) << limit_N;
    EXPECT_EQ(limit.nonFinite(), 3U) << limit_N;
    EXPECT_EQ(limit.saturations(), 3U) << limit_N;
  }
}

// A NaN in the peer's sample (a forged or corrupted sample that got past the wire checks) makes
// the controllers' output NaN; what the sides command is 0 N, and the observer integrates that.
TEST(CommandLimit, ANanPeerSampleGivesTheSidesAZeroCommand) {
  tc::SlaveSide slave(slaveConfig({0.0}));  // even without a limit
  tc::SlaveSide::Result s_out;
  tc::MasterToSlave from_master = tc::MasterToSlave::zeros(1);
  from_master.valid = true;
  from_master.human_force_hat_N[0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(slave.step(0, tc::zeroAxes(1), from_master, s_out), tc::StepStatus::kOk);
  EXPECT_EQ(s_out.command_N[0], 0.0);
  EXPECT_EQ(s_out.telemetry.command_N[0], 0.0);
  EXPECT_EQ(slave.saturations(), 1U);

  tc::MasterSide master(masterConfig({50.0}));
  tc::MasterSide::Result m_out;
  tc::SlaveToMaster from_slave = tc::SlaveToMaster::zeros(1);
  from_slave.valid = true;
  from_slave.env_force_hat_N[0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(master.step(0, tc::zeroAxes(1), from_slave, m_out), tc::StepStatus::kOk);
  EXPECT_EQ(m_out.command_N[0], 0.0);
  EXPECT_EQ(master.saturations(), 1U);
  // The next tick's observer step integrated 0 N, not NaN: its estimate is still finite.
  ASSERT_EQ(master.step(1, tc::zeroAxes(1), tc::SlaveToMaster{}, m_out), tc::StepStatus::kOk);
  EXPECT_TRUE(std::isfinite(m_out.telemetry.position_hat_m[0]));
  EXPECT_TRUE(std::isfinite(m_out.command_N[0]));
}

TEST(RestartObservers, AJoiningNodeStartsAtItsMeasurementWithoutTheStartTransient) {
  // The configured observer starts 0.1 m off (the paper's demonstration of convergence); a node
  // joining a running peer restarts it on its first measurement instead, at rest.
  tc::MasterSide configured(masterConfig({}));
  tc::MasterSide restarted(masterConfig({}));
  // At rest at 0: nothing pushes, so every force estimated is the start transient.
  tc::AxisVector y = tc::zeroAxes(1);
  restarted.restartObserversAt(tc::AxisVector::Constant(1, 0.03));
  EXPECT_EQ(restarted.observer(0).output().position_m, 0.03);
  restarted.restartObserversAt(y);
  EXPECT_EQ(restarted.observer(0).output().position_m, 0.0);
  EXPECT_EQ(restarted.observer(0).output().velocity_m_per_s, 0.0);
  tc::MasterSide::Result a;
  tc::MasterSide::Result b;
  double peak_configured_N = 0.0;
  double peak_restarted_N = 0.0;
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(configured.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, a),
              tc::StepStatus::kOk);
    ASSERT_EQ(restarted.step(static_cast<std::uint64_t>(k), y, tc::SlaveToMaster{}, b),
              tc::StepStatus::kOk);
    peak_configured_N = std::max(peak_configured_N, std::abs(a.telemetry.human_force_hat_N[0]));
    peak_restarted_N = std::max(peak_restarted_N, std::abs(b.telemetry.human_force_hat_N[0]));
  }
  EXPECT_GT(peak_configured_N, 10.0);
  EXPECT_LT(peak_restarted_N, 0.5);
  EXPECT_NEAR(b.telemetry.position_hat_m[0], 0.0, 1e-4);
  tc::SlaveSide slave(slaveConfig({}));
  slave.restartObserversAt(tc::AxisVector::Constant(1, 0.03));
  EXPECT_EQ(slave.observer(0).output().position_m, 0.03);
  slave.restartObserversAt(tc::AxisVector::Constant(1, NAN));  // ignored, not absorbed
  EXPECT_EQ(slave.observer(0).output().position_m, 0.03);
}
