// SPDX-License-Identifier: Apache-2.0
// Wave variables (core::WavePort): the transformation's algebra in closed form, the channel's
// passivity over a delay with and without the received-wave filter (seeded random motion and
// forces: the energy the channel has given out never exceeds what it took in), and the drift
// correction.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>

#include "teleop/core/wave.hpp"

namespace {

using teleop::core::WavePort;

WavePort::Config config(double filter_rad_per_s = 0.0, double drift_rad_per_s = 0.0) {
  WavePort::Config c;
  c.enabled = true;
  c.dt_s = 0.001;
  c.impedance_Ns_per_m = 40.0;
  c.filter_rad_per_s = filter_rad_per_s;
  c.drift_rad_per_s = drift_rad_per_s;
  return c;
}

TEST(WavePort, TheWavesAreTheTransformationOfThePowerVariables) {
  const double b = 40.0, root = std::sqrt(2.0 * b);
  WavePort master(config());
  const WavePort::MasterOutput m = master.masterStep(0.2, 0.3, true);
  // v (received) and u (sent) are the transformation of (x', F_m) at the master.
  EXPECT_NEAR((b * 0.2 - m.force_N) / root, 0.3, 1e-12);
  EXPECT_NEAR((b * 0.2 + m.force_N) / root, m.wave, 1e-12);
  // The slave's coupling (kbar 125, bbar 50) to its reference, x_sd = 0 at the start, with the
  // slave 4 cm behind moving at 0.1 m/s: F_s = kbar (x_sd - x^s1) + bbar (x' - x^s2).
  WavePort slave(config());
  const WavePort::SlaveOutput s = slave.slaveStep(0.7, true, -0.04, 0.1, 0.0, {125.0, 50.0});
  EXPECT_NEAR(s.force_N, 125.0 * 0.04 + 50.0 * (s.wave_velocity_m_per_s - 0.1), 1e-12);
  EXPECT_NEAR((b * s.wave_velocity_m_per_s + s.force_N) / root, 0.7, 1e-12);
  EXPECT_NEAR((b * s.wave_velocity_m_per_s - s.force_N) / root, s.wave, 1e-12);
  // Before the first sample the channel is silent: the master feels the damper b.
  WavePort lone(config());
  EXPECT_NEAR(lone.masterStep(0.1, 123.0, false).force_N, b * 0.1, 1e-12);
}

/// The master and the slave port over `delay` ticks each way, driven by seeded random master
/// velocities; the slave a 5 kg mass coupled to the reference (125 N/m, 50 N s/m) against a
/// stiff wall; returns the least channel energy seen, J: the work done on the channel at the
/// master less the work it did at the slave.
double leastChannelEnergy(WavePort::Config c, int delay, unsigned seed) {
  WavePort master(c);
  WavePort slave(c);
  std::deque<double> to_slave(static_cast<std::size_t>(delay), 0.0);
  std::deque<double> to_master(static_cast<std::size_t>(delay), 0.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double velocity = 0.0, x = 0.0, v = 0.0, energy = 0.0, least = 0.0;
  for (int k = 0; k < 20000; ++k) {
    velocity = 0.995 * velocity + 0.02 * noise(rng);
    const bool started = k >= delay;
    const WavePort::MasterOutput m = master.masterStep(velocity, to_master.front(), started);
    to_master.pop_front();
    to_slave.push_back(m.wave);
    const WavePort::SlaveOutput s =
        slave.slaveStep(to_slave.front(), started, x, v, 0.0, {125.0, 50.0});
    to_slave.pop_front();
    to_master.push_back(s.wave);
    const double wall_N = x > 0.01 ? 20000.0 * (x - 0.01) : 0.0;
    v += c.dt_s * (s.force_N - wall_N) / 5.0;  // semi-implicit Euler
    x += c.dt_s * v;
    energy += c.dt_s * (m.force_N * velocity - s.force_N * s.wave_velocity_m_per_s);
    least = std::min(least, energy);
  }
  return least;
}

TEST(WavePort, ACouplingGivenPerStepIsTheOneTheForceIsSolvedWith) {
  // The contact law changes the coupling as it engages (scheme wave_contact): given per step,
  // F_s is solved with it.
  const WavePort::Config c = config();
  WavePort engaged(c);
  // Fully engaged: the damper went to ground, F_s is the spring's alone and the wave velocity
  // follows from u: x' = (sqrt(2b) u - F_s) / b.
  const double b_ns = 40.0, root = std::sqrt(2.0 * b_ns);
  const WavePort::SlaveOutput e = engaged.slaveStep(0.7, true, -0.04, 0.1, 0.0, {125.0, 0.0});
  EXPECT_NEAR(e.force_N, 125.0 * 0.04, 1e-12);
  EXPECT_NEAR(e.wave_velocity_m_per_s, (root * 0.7 - e.force_N) / b_ns, 1e-12);
  // A negative or non-finite gain is taken as 0 (the solve divides by b + b_c).
  WavePort bad(c);
  const WavePort::SlaveOutput n = bad.slaveStep(0.7, true, -0.04, 0.1, 0.0, {std::nan(""), -1e9});
  EXPECT_TRUE(std::isfinite(n.force_N));
  EXPECT_EQ(n.force_N, 0.0);
}

TEST(WavePort, TheChannelIsPassiveOverAnyConstantDelay) {
  for (const int delay : {1, 10, 50, 250}) {
    for (const unsigned seed : {1u, 2u, 3u}) {
      EXPECT_GE(leastChannelEnergy(config(), delay, seed), -1e-9)
          << delay << " ticks, seed " << seed;
      // The received-wave filter passes no more wave energy than it gets.
      EXPECT_GE(leastChannelEnergy(config(30.0), delay, seed), -1e-9)
          << delay << " ticks, filtered, seed " << seed;
    }
  }
}

TEST(WavePort, TheDriftCorrectionBringsTheSlaveToTheDelayedMaster) {
  // No wave (the master still) and the slave held 0.1 m behind by a stiff coupling... without
  // one: a pure damper coupling (bbar 40 N s/m) to a slave moving at -0.2 m/s: F_s = bbar (x' +
  // 0.2) and x' = -F_s / b solve to x' = -0.1 m/s. x_sd drifts at that without the correction,
  // and settles where the correction balances it with it.
  WavePort::Config c = config(0.0, 0.0);
  WavePort drifting(c);
  c.drift_rad_per_s = 2.0;
  WavePort corrected(c);
  WavePort::SlaveOutput a, b;
  const WavePort::Coupling damper{0.0, 40.0};
  for (int k = 0; k < 5000; ++k) {
    a = drifting.slaveStep(0.0, true, 0.0, -0.2, 0.05, damper);
    b = corrected.slaveStep(0.0, true, 0.0, -0.2, 0.05, damper);
  }
  EXPECT_NEAR(a.wave_velocity_m_per_s, -0.1, 1e-12);
  EXPECT_NEAR(a.position_m, 0.05 - 0.1 * 4.999, 1e-9);  // started at x^m1^d
  EXPECT_NEAR(b.position_m, 0.05 - 0.1 / 2.0, 1e-4);    // x' = -0.1 + 2 (x_d - x_sd)
  EXPECT_NEAR(b.velocity_m_per_s, 0.0, 1e-5);           // e^-10 of the start
}

TEST(WavePort, RejectsBadConfig) {
  auto bad = [](auto change) {
    WavePort::Config c = config();
    change(c);
    EXPECT_THROW(WavePort{c}, std::invalid_argument);
  };
  bad([](WavePort::Config& c) { c.impedance_Ns_per_m = 0.0; });
  bad([](WavePort::Config& c) { c.impedance_Ns_per_m = NAN; });
  bad([](WavePort::Config& c) { c.filter_rad_per_s = -1.0; });
  bad([](WavePort::Config& c) { c.drift_rad_per_s = 1000.0; });
  bad([](WavePort::Config& c) { c.dt_s = 0.0; });
}

}  // namespace
