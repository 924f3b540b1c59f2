// SPDX-License-Identifier: Apache-2.0
// config/desk_to_arm6.yaml through the product's own path (docs/task_space.md): the config
// loader, control::Simulation (the ControlTicks the nodes run, the devices from the factory) and
// the task-space sides, as teleop_sim runs it. The operator's script (free motion with a turn, a
// press on the table, a clutch-out, a repositioning of the hand, a clutch-in) checked against
// issue 21's bounds: tracking to 2 mm RMS and 2 degrees while following in free motion; at the
// clutch-in the target moves at most 0.1 mm in the tick of re-engage and the master's rendered
// force at most 0.5 N; clutched, the tool moves less than 1 mm; in contact the tool-force
// estimate (50 ms averages) within 15 % RMS of the true contact force, rendered at the master
// times the force scale; the tool never leaves its workspace box, and the master feels it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "teleop/config/config.hpp"
#include "teleop/control/simulation.hpp"
#include "teleop/telemetry/csv.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kDelayTicks = 10;  // the config's 10 ms

struct Trace {
  std::vector<double> t, rot_err_rad;
  std::vector<int> state;
  std::vector<bool> clutch;
  std::vector<Eigen::Vector3d> tool, target, force, force_hat, rendered;
  teleop::config::SystemConfig cfg;
};

Trace runConfig(const std::vector<std::string>& overrides = {}) {
  Trace r;
  r.cfg = teleop::config::loadConfig(TELEOP_SOURCE_DIR "/config/desk_to_arm6.yaml", overrides);
  teleop::control::Simulation sim(r.cfg);
  while (!sim.done()) {
    const teleop::telemetry::TelemetryRow& row = sim.step();
    EXPECT_TRUE(row.master_task && row.slave_task);
    r.t.push_back(row.t_s);
    r.state.push_back(static_cast<int>(row.follow_state));
    r.clutch.push_back(row.clutch != 0.0);
    r.tool.push_back(row.xs_ee);
    r.target.push_back(row.xs_ee_ref);
    r.force.push_back(row.fe_ee);
    r.force_hat.push_back(row.fe_ee_hat);
    r.rendered.push_back(row.fm_render);
    r.rot_err_rad.push_back(row.ee_rot_err_rad);
  }
  return r;
}

const Trace& shipped() {
  static const Trace r = runConfig();
  return r;
}

constexpr int kFollowing = 2, kClutched = 3;

}  // namespace

TEST(DeskToArm6, TheCsvHasTheTaskSpaceColumns) {
  const teleop::telemetry::RowLayout layout{true, true, true, true};
  const std::vector<std::string> h = teleop::telemetry::analysisColumns(6, layout);
  for (const char* c : {"xs_ee_ref_x", "xs_ee_ref_z", "xs_ee_x", "ee_rot_err_rad", "clutch",
                        "follow_state", "Fe_ee_hat_z", "Fm_render_z"}) {
    EXPECT_NE(std::find(h.begin(), h.end(), c), h.end()) << c;
  }
}

TEST(DeskToArm6, FollowsInFreeMotionToTwoMillimetresAndTwoDegrees) {
  const Trace& r = shipped();
  double sum2 = 0.0, rot2 = 0.0, sweep = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    // Free motion: following, and no contact within 0.2 s either side.
    bool near_contact = false;
    for (std::size_t j = i > 200 ? i - 200 : 0; j < std::min(r.t.size(), i + 200); j += 10) {
      near_contact = near_contact || r.force[j].norm() > 0.0;
    }
    if (r.t[i] < 0.6 || r.state[i] != kFollowing || near_contact) continue;
    sum2 += (r.tool[i] - r.target[i]).squaredNorm();
    rot2 += r.rot_err_rad[i] * r.rot_err_rad[i];
    sweep = std::max(sweep, std::abs(r.tool[i].y() - r.tool.front().y()));
    ++n;
  }
  ASSERT_GT(n, 3000) << "too little free motion while following";
  const double track = std::sqrt(sum2 / n), rot = std::sqrt(rot2 / n);
  std::printf(
      "desk_to_arm6: free-motion tracking %.3f mm, %.3f deg RMS over %d ticks; sweep %.1f mm\n",
      1e3 * track, rot * 180.0 / kPi, n, 1e3 * sweep);
  EXPECT_LT(track, 0.002);
  EXPECT_LT(rot, 2.0 * kPi / 180.0);
  EXPECT_GT(sweep, 0.025) << "the tool did not follow the hand's sweep";
}

TEST(DeskToArm6, TheClutchHoldsTheToolAndReengagesWithoutAJump) {
  const Trace& r = shipped();
  std::size_t out = 0, in = 0;
  for (std::size_t i = 1; i < r.t.size(); ++i) {
    if (r.state[i] == kClutched && r.state[i - 1] != kClutched) out = i;
    if (r.state[i] == kFollowing && r.state[i - 1] == kClutched) in = i;
  }
  ASSERT_GT(out, 0u) << "never clutched";
  ASSERT_GT(in, out) << "never re-engaged";
  // The scripted clutch is held over [5.5, 7.0) s; the slave sees it one delay later.
  EXPECT_NEAR(r.t[out], 5.5 + 0.001 * kDelayTicks, 0.0015);
  EXPECT_NEAR(r.t[in], 7.0 + 0.001 * kDelayTicks, 0.0015);
  EXPECT_TRUE(r.clutch[out - kDelayTicks]);
  double span = 0.0;
  for (std::size_t i = out; i < in; ++i) span = std::max(span, (r.tool[i] - r.tool[out]).norm());
  const double jump = (r.target[in] - r.target[in - 1]).norm();
  double step = 0.0;  // the master feels the re-engage one delay later
  for (std::size_t i = in + kDelayTicks - 2; i < in + kDelayTicks + 3; ++i) {
    step = std::max(step, (r.rendered[i] - r.rendered[i - 1]).norm());
  }
  // The hand moved 2 cm while clutched: after the re-engage the tool moves from where it was
  // held, not to where the hand's motion would have taken it.
  const double moved_after = (r.tool[in + 1500] - r.tool[in]).x();
  std::printf(
      "desk_to_arm6: clutched span %.3f mm; re-engage: target %.4f mm, rendered %.4f N; "
      "then x %+.1f mm\n",
      1e3 * span, 1e3 * jump, step, 1e3 * moved_after);
  EXPECT_LT(span, 0.001);
  EXPECT_LE(jump, 1e-4);
  EXPECT_LE(step, 0.5);
  EXPECT_LT(moved_after, -0.03) << "the hand's return after the clutch should move the tool -4 cm";
}

TEST(DeskToArm6, ThePressIsEstimatedAndRenderedTimesTheForceScale) {
  const Trace& r = shipped();
  const double force_scale = r.cfg.slave.task_space.mapping.force_scale;
  double err2 = 0.0, ref2 = 0.0, rendered = 0.0, expected = 0.0, mean = 0.0;
  int blocks = 0, out = 0, ticks = 0;
  for (std::size_t i = 0; i + 50 <= r.t.size(); i += 50) {
    if (r.t[i] < 3.2 || r.t[i] >= 4.5) continue;  // the held press
    double f = 0.0, fh = 0.0, fm = 0.0, fx = 0.0;
    for (std::size_t j = i; j < i + 50; ++j) {
      f += r.force[j].z() / 50.0;
      fh += r.force_hat[j].z() / 50.0;
      fm += r.rendered[j + kDelayTicks].z() / 50.0;
      fx += -force_scale * r.force_hat[j].z() / 50.0;
      out += r.force[j].norm() == 0.0 ? 1 : 0;
      ++ticks;
    }
    err2 += (fh - f) * (fh - f);
    ref2 += f * f;
    rendered += fm;
    expected += fx;
    mean += f;
    ++blocks;
  }
  ASSERT_GT(blocks, 20);
  const double error = std::sqrt(err2 / ref2);
  std::printf(
      "desk_to_arm6 press: Fz %.2f N, out of contact %.2f %%, estimate %.1f %% RMS, "
      "rendered %.3f N (expected %.3f N)\n",
      mean / blocks, 100.0 * out / ticks, 100 * error, rendered / blocks, expected / blocks);
  EXPECT_LT(mean / blocks, -2.0) << "not pressing on the table";
  EXPECT_LE(static_cast<double>(out) / ticks, 0.02);
  EXPECT_LT(error, 0.15);
  EXPECT_NEAR(rendered / blocks, expected / blocks, 0.05 * std::abs(expected / blocks));
  EXPECT_GT(rendered / blocks, 0.0) << "the operator is pushed up, against the press";
}

TEST(DeskToArm6, TheToolStaysInItsWorkspaceBoxAndTheMasterFeelsIt) {
  const Trace& r = shipped();
  const auto& map = r.cfg.slave.task_space.mapping;
  double outside = 0.0, felt = 0.0;
  int clamped = 0;
  for (std::size_t i = 0; i + kDelayTicks < r.t.size(); ++i) {
    const Eigen::Vector3d below = map.workspace_min_m - r.tool[i];
    const Eigen::Vector3d above = r.tool[i] - map.workspace_max_m;
    outside = std::max({outside, below.maxCoeff(), above.maxCoeff()});
    // On a y face, or in its soft band (the target slowing to it).
    const double band = std::max(map.workspace_soft_m, 1e-12);
    if (r.state[i] == kFollowing && std::abs(r.target[i].y()) >= map.workspace_max_m.y() - band) {
      ++clamped;
      felt = std::max(felt, -std::copysign(1.0, r.target[i].y()) * r.rendered[i + kDelayTicks].y());
    }
  }
  std::printf("desk_to_arm6 box: %d ticks clamped, outside by at most %.2f mm, felt %.2f N\n",
              clamped, 1e3 * outside, felt);
  EXPECT_GT(clamped, 50) << "the script never reached the box";
  // The target never leaves the box, and with the soft band the tool, which follows it to a
  // tenth of a millimetre, does not either.
  EXPECT_LE(outside, 0.0);
  EXPECT_GT(felt, 0.5);
}
