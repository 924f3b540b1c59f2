// SPDX-License-Identifier: Apache-2.0
// core::PassivityPort: the passivity observer's bookkeeping in closed form, the peer's energy
// kept monotone, and each controller holding its port's energy at zero against an active
// channel (a delayed spring), which the observer alone shows going negative.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "teleop/core/passivity.hpp"

namespace tc = teleop::core;

namespace {

constexpr double kDt = 0.001;

tc::PassivityPort::Config config(bool controller) {
  tc::PassivityPort::Config c;
  c.controller = controller;
  c.dt_s = kDt;
  c.max_damping_Ns_per_m = 1e6;  // unbounded in effect: the guarantee is then exact
  c.max_step_m = 1.0;
  return c;
}

}  // namespace

TEST(PassivityPort, TheMasterPortBooksTheHeldForceOverTheDisplacement) {
  tc::PassivityPort port(config(false));
  // Forces rendered 2, -3, 4 N over displacements of +1, +2, -1 mm after the first tick.
  EXPECT_EQ(port.masterStep(0.000, 0.0, 2.0), 2.0);
  EXPECT_EQ(port.masterStep(0.001, 1.0, -3.0), -3.0);  // 2 N x 1 mm in
  EXPECT_EQ(port.masterStep(0.003, 2.0, 4.0), 4.0);    // -3 N x 2 mm out
  (void)port.masterStep(0.002, -1.0, 0.0);             // 4 N x -1 mm out
  const auto& e = port.energies();
  EXPECT_NEAR(e.in_J, 0.002, 1e-15);
  EXPECT_NEAR(e.out_J, 0.006 + 0.004, 1e-15);
  EXPECT_NEAR(e.margin_J, -0.010, 1e-15);
  port.receivePeer(0.025);
  port.receivePeer(0.020);  // older or reordered: under-states, ignored
  port.receivePeer(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NEAR(port.energies().peer_in_J, 0.025, 1e-15);
  EXPECT_NEAR(port.energies().margin_J, 0.015, 1e-15);
  EXPECT_EQ(port.energies().dissipated_J, 0.0);
}

TEST(PassivityPort, TheSlavePortBooksTheForceOverTheReferencesStep) {
  tc::PassivityPort port(config(false));
  const auto r0 = port.slaveStep(0.100, 0.0, 5.0);
  EXPECT_EQ(r0.position_m, 0.100);
  const auto r1 = port.slaveStep(0.102, 2.0, 5.0);  // pushes 2 mm into a 5 N force: out
  EXPECT_EQ(r1.position_m, 0.102);
  EXPECT_EQ(r1.velocity_m_per_s, 2.0);
  (void)port.slaveStep(0.101, -1.0, 4.0);  // gives 1 mm back against 4 N: in
  EXPECT_NEAR(port.energies().out_J, 0.010, 1e-15);
  EXPECT_NEAR(port.energies().in_J, 0.004, 1e-15);
  EXPECT_EQ(port.drift_m(), 0.0);
}

namespace {

/// A master moving x(t) = A sin(w t) against the channel's force: a spring k to where the
/// master was a round trip ago (an active channel: it feeds energy to the operator). The slave
/// side's input energy reaches the master a delay late (here: it never comes, the worst case).
double leastMasterMargin(bool controller) {
  tc::PassivityPort port(config(controller));
  const double k = 125.0;
  const double a = 0.02;
  const double w = 2.0;
  const int round_trip = 500;
  std::deque<double> past(static_cast<std::size_t>(round_trip), 0.0);
  double least = 0.0;
  for (int n = 0; n < 10000; ++n) {
    const double t = n * kDt;
    const double x = a * std::sin(w * t);
    const double f = k * past.front();  // the delayed spring
    past.pop_front();
    past.push_back(x);
    (void)port.masterStep(x, a * w * std::cos(w * t), f);
    least = std::min(least, port.energies().margin_J);
  }
  return least;
}

}  // namespace

TEST(PassivityPort, TheImpedanceControllerStopsADelayedSpringFeedingTheOperator) {
  EXPECT_LT(leastMasterMargin(false), -0.05) << "the delayed spring is active";
  // With the controller the port's output stays within what the margin had: the deficit is at
  // most one period's work (the zero-order hold predicts the next displacement from the last).
  EXPECT_GT(leastMasterMargin(true), -1e-4);
}

TEST(PassivityPort, TheAdmittanceControllerHoldsTheReferenceBackAndGivesTheDriftBack) {
  tc::PassivityPort port(config(true));
  (void)port.slaveStep(0.10, 0.0, 10.0);
  // The reference pushes 1 mm per tick into a 10 N force with no energy from the master.
  double least = 0.0;
  double r = 0.10;
  for (int n = 0; n < 50; ++n) {
    r += 0.001;
    const auto ref = port.slaveStep(r, 1.0, 10.0);
    least = std::min(least, port.energies().margin_J);
    EXPECT_NEAR(ref.position_m, 0.10, 1e-12) << "held at where the energy ran out, tick " << n;
  }
  EXPECT_GE(least, -1e-12);
  EXPECT_NEAR(port.drift_m(), 0.05, 1e-12);
  EXPECT_NEAR(port.energies().dissipated_J, 10.0 * 0.05, 1e-9);
  // Energy from the master arrives: the drift is given back at drift_return while it lasts.
  port.receivePeer(0.1);  // 100 mJ: 10 N x 10 mm
  for (int n = 0; n < 1000; ++n) (void)port.slaveStep(r, 0.0, 10.0);
  EXPECT_NEAR(port.drift_m(), 0.05 - 0.010, 1e-9);
  EXPECT_GE(port.energies().margin_J, -1e-12);
}

TEST(PassivityPort, EnergyReflectionPaysTheDeficitWithTheEnergyComingBackAndCountsItOnce) {
  // The slave port delivers 50 mJ it was never sent (a reference pressing a 10 N force 5 mm),
  // then the environment gives 80 mJ back (the same force pushing the reference back 8 mm).
  // Without reflection the 80 mJ all go to the master and this port stays 50 mJ short; with it,
  // the first 50 mJ pay the deficit and only 30 mJ are sent: the total is the same.
  for (const bool reflect : {false, true}) {
    tc::PassivityPort::Config c = config(false);
    c.energy_reflection = reflect;
    tc::PassivityPort port(c);
    double r = 0.10;
    (void)port.slaveStep(r, 0.0, 10.0);
    for (int n = 0; n < 5; ++n) (void)port.slaveStep(r += 0.001, 1.0, 10.0);
    EXPECT_NEAR(port.energies().margin_J, -0.05, 1e-12);
    for (int n = 0; n < 8; ++n) (void)port.slaveStep(r -= 0.001, -1.0, 10.0);
    const tc::PassivityPort::Energies& e = port.energies();
    // What the whole channel sees is the same: this port's margin plus what it sent.
    EXPECT_NEAR(e.margin_J + e.in_J, 0.08 - 0.05, 1e-12) << reflect;
    if (reflect) {
      EXPECT_NEAR(e.margin_J, 0.0, 1e-12);
      EXPECT_NEAR(e.reflected_J, 0.05, 1e-12);
      EXPECT_NEAR(e.in_J, 0.03, 1e-12);
    } else {
      EXPECT_NEAR(e.margin_J, -0.05, 1e-12);
      EXPECT_EQ(e.reflected_J, 0.0);
      EXPECT_NEAR(e.in_J, 0.08, 1e-12);
    }
  }
}

TEST(PassivityPort, TheTankSendsTheMarginAboveItsReserveToThePeerCountedOnce) {
  // 100 mJ arrive from the peer; the port keeps 20 mJ and sends the other 80 back as input.
  tc::PassivityPort::Config c = config(true);
  c.tank = true;
  c.tank_reserve_J = 0.02;
  tc::PassivityPort port(c);
  (void)port.slaveStep(0.10, 0.0, 0.0);
  port.receivePeer(0.1);
  (void)port.slaveStep(0.10, 0.0, 0.0);
  const tc::PassivityPort::Energies& e = port.energies();
  EXPECT_NEAR(e.margin_J, 0.02, 1e-15);
  EXPECT_NEAR(e.in_J, 0.08, 1e-15);
  EXPECT_NEAR(e.shared_J, 0.08, 1e-15);
  // Counted once: this port's margin plus what it sent is what it was given.
  EXPECT_NEAR(e.margin_J + e.in_J, 0.1, 1e-15);
  // Below the reserve nothing moves.
  (void)port.slaveStep(0.10, 0.0, 0.0);
  EXPECT_NEAR(port.energies().in_J, 0.08, 1e-15);
}

TEST(PassivityPort, TheTanksMasterPortDissipatesWhatItHoldsAboveItsReserve) {
  // The master port is where the damper's work enters: above the reserve it is dissipated, not
  // sent back, so the energy the layer holds stays bounded.
  tc::PassivityPort::Config c = config(true);
  c.tank = true;
  c.tank_reserve_J = 0.02;
  tc::PassivityPort port(c);
  (void)port.masterStep(0.0, 0.0, 0.0);
  port.receivePeer(0.1);
  (void)port.masterStep(0.0, 0.0, 0.0);
  const tc::PassivityPort::Energies& e = port.energies();
  EXPECT_NEAR(e.margin_J, 0.02, 1e-15);
  EXPECT_EQ(e.in_J, 0.0) << "nothing sent on";
  EXPECT_NEAR(e.dissipated_J, 0.08, 1e-15);
  EXPECT_EQ(e.shared_J, 0.0);
}

TEST(PassivityPort, TheTanksMasterControllerCancelsTheForceASlowMasterWouldTakeOut) {
  // The master creeps out of a 10 N rendered force at 1 mm/s with no margin: the bounded damper
  // (50 N s/m: 0.05 N) cannot stop its output; under the tank the damper may cancel the force
  // (never reverse it), so nothing is taken out after the first period.
  for (const bool tank : {false, true}) {
    tc::PassivityPort::Config c = config(true);
    c.max_damping_Ns_per_m = 50.0;
    c.tank = tank;
    c.tank_reserve_J = 1e9;
    tc::PassivityPort port(c);
    double x = 0.1;
    double least = 0.0;
    double f = port.masterStep(x, 0.0, 10.0);
    for (int n = 0; n < 1000; ++n) {
      x -= 1e-6;
      f = port.masterStep(x, -1e-3, 10.0);
      EXPECT_GE(f, 0.0) << "never reversed";
      least = std::min(least, port.energies().margin_J);
    }
    if (tank) {
      EXPECT_NEAR(f, 0.0, 1e-9);
      EXPECT_GT(least, -10.0 * 1e-6 - 1e-12) << "one period's work at most";
    } else {
      EXPECT_NEAR(f, 10.0 - 0.05, 1e-9);
      EXPECT_LT(least, -5e-3) << "the bounded damper leaves the output";
    }
  }
}

TEST(PassivityPort, WithoutTheControllerNothingChanges) {
  tc::PassivityPort port(config(false));
  (void)port.slaveStep(0.10, 0.0, 10.0);
  for (int n = 1; n < 20; ++n) {
    const auto ref = port.slaveStep(0.10 + n * 0.001, 1.0, 10.0);
    EXPECT_EQ(ref.position_m, 0.10 + n * 0.001);
    EXPECT_EQ(ref.velocity_m_per_s, 1.0);
    EXPECT_EQ(port.masterStep(0.0, 0.0, 3.5), 3.5);
  }
  EXPECT_LT(port.energies().margin_J, -0.1);
}

TEST(PassivityPort, RejectsBadParameters) {
  for (auto edit : {+[](tc::PassivityPort::Config& c) { c.dt_s = 0.0; },
                    +[](tc::PassivityPort::Config& c) { c.horizon_s = -1.0; },
                    +[](tc::PassivityPort::Config& c) { c.max_damping_Ns_per_m = 0.0; },
                    +[](tc::PassivityPort::Config& c) { c.min_force_N = std::nan(""); },
                    +[](tc::PassivityPort::Config& c) { c.drift_return_m_per_s = -1.0; },
                    +[](tc::PassivityPort::Config& c) { c.tank_reserve_J = std::nan(""); }}) {
    tc::PassivityPort::Config c = config(true);
    edit(c);
    EXPECT_THROW(tc::PassivityPort{c}, std::invalid_argument);
  }
}
