// SPDX-License-Identifier: Apache-2.0
// What differs between the master's and the slave's tick, as pure policies: which side runs, what
// it receives and sends, what it holds in safe mode and how it comes back. No DDS, no threads, no
// clocks: ControlTick<Policy> is the whole tick, and these are its two variants.
#pragma once

#include <algorithm>
#include <cstdio>

#include "teleop/config/config.hpp"
#include "teleop/control/supervisor.hpp"
#include "teleop/core/messages.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/hw/device.hpp"
#include "teleop/hw/side.hpp"
#include "teleop/telemetry/row.hpp"

namespace teleop::control {

/// Quintic smootherstep 10x^3 - 15x^4 + 6x^5 and its slope: 0 -> 1 with zero first and second
/// derivatives at both ends.
inline double smootherstep(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
inline double smootherstepSlope(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }

struct MasterPolicy {
  using Side = core::MasterSide;
  using InCore = core::SlaveToMaster;   ///< what the peer sends
  using OutCore = core::MasterToSlave;  ///< what this side sends
  static constexpr hw::Side kSide = hw::Side::kMaster;

  static const Side::Config& sideConfig(const config::SystemConfig& c) { return c.master; }
  static const Side::Config& sideConfig(const core::SimulationConfig& c) { return c.master; }
  static const OutCore& outgoing(const Side::Result& r) { return r.to_slave; }

  /// The master holds nothing: safe mode only fades the reflected force.
  struct Hold {};
  static void initHold(int /*axes*/, Hold& /*hold*/) {}

  /// Safe mode at the master: the reflected force is faded with the engagement (never cut);
  /// the impedance controller keeps the device stable on its own.
  static void applySafety(const Supervisor::Output& o, const InCore& live, double /*period_s*/,
                          double /*fade_s*/, Hold& /*hold*/, InCore& used) {
    used = live;
    if (o.engagement < 1.0) {
      used.env_force_hat_N *= o.engagement;
      used.tool.render_force_N *= o.engagement;
    }
  }

  /// The operator's controls on the task-space path: what the command topic set (or the
  /// config's start), with the device's clutch button held as a clutch too.
  using Commands = core::MasterSide::Controls;
  static Commands initCommands(const Side::Config& c) {
    return {c.task_space.start_enabled, false, c.task_space.position_scale};
  }
  static void applyCommands(const hw::Reading& rd, const Commands& commanded, Side& side) {
    if (!side.taskSpace()) return;
    Commands c = commanded;
    c.clutch = c.clutch || (rd.buttons & hw::kButtonClutch) != 0;
    side.setControls(c);
  }
  /// Joining a running slave: the master has no reference to hold (the force ramps in).
  static void holdAt(const core::AxisVector& /*position_m*/, Hold& /*hold*/) {}
  static void reseatHold(const core::AxisVector& /*position_m*/,
                         const core::AxisVector& /*velocity_m_per_s*/, Hold& /*hold*/) {}

  /// This side's columns of the analysis row.
  static void fillRow(const hw::Reading& rd, const Side::Telemetry& t,
                      telemetry::TelemetryRow& row) {
    row.xm = rd.true_position_m;
    row.vm = rd.true_velocity_m_per_s;
    row.fh = rd.true_force_N;
    row.xm_hat = t.position_hat_m;
    row.vm_hat = t.velocity_hat_m_per_s;
    row.fh_hat = t.human_force_hat_N;
    row.um = t.command_N;
    row.fe_rendered = t.env_force_hat_delayed_N;
    row.w_m = t.energy_margin_J;
    row.master_cartesian = rd.cartesian_known;
    row.xm_ee = rd.end_effector_m;
    row.fh_ee = rd.cartesian_force_N;
    row.master_task = t.task_space;
    row.clutch = t.clutch ? 1.0 : 0.0;
    row.fm_render = t.render_force_N;
  }

  /// Live status: the operator force estimate, the reflected force, the command.
  static void status(const Side::Telemetry& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "Fh^ %+7.2f N  Fe^d %+7.2f N  um %+8.2f N", t.human_force_hat_N[0],
                  t.env_force_hat_delayed_N[0], t.command_N[0]);
  }
};

struct SlavePolicy {
  using Side = core::SlaveSide;
  using InCore = core::MasterToSlave;
  using OutCore = core::SlaveToMaster;
  static constexpr hw::Side kSide = hw::Side::kSlave;

  static const Side::Config& sideConfig(const config::SystemConfig& c) { return c.slave; }
  static const Side::Config& sideConfig(const core::SimulationConfig& c) { return c.slave; }
  static const OutCore& outgoing(const Side::Result& r) { return r.to_master; }

  /// The slave takes no operator commands (they reach it in the master's samples).
  struct Commands {};
  static Commands initCommands(const Side::Config& /*c*/) { return {}; }
  static void applyCommands(const hw::Reading& /*rd*/, const Commands& /*c*/, Side& /*side*/) {}

  /// What the slave holds when it is not following the master: the reference it was using at
  /// the fault, coming to rest, then at rest.
  struct Hold {
    InCore ref;             ///< the held reference (its position moves on while it stops)
    InCore at_fault;        ///< the reference in use at the fault: its velocity, its forces
    double stopping = 0.0;  ///< 1 at the fault .. 0 once at rest, over safety.fade_s
  };
  static void initHold(int axes, Hold& hold) {
    hold.ref = InCore::zeros(axes);  // before the first sample: zeros, as teleop_sim
    hold.at_fault = InCore::zeros(axes);
  }

  /// Safe mode at the slave: the reference it was following at the fault (the live one, or a
  /// blend if the fault came during a re-engagement) is brought to rest: its velocity and the
  /// master's forces fade out along a smootherstep over safety.fade_s while its position
  /// follows that velocity, so the slave stops v0 fade_s / 2 further on, with no step in the
  /// reference (nor in the command). On re-engagement the held reference is blended back to
  /// the live one.
  static void applySafety(const Supervisor::Output& o, const InCore& live, double period_s,
                          double fade_s, Hold& hold, InCore& used) {
    if (o.fault_edge) {
      hold.ref = used;  // `used` still holds the previous tick's reference
      hold.at_fault = used;
      hold.stopping = 1.0;
    }
    if (hold.stopping > 0.0) {
      hold.stopping = std::max(0.0, hold.stopping - period_s / fade_s);
      const double g = smootherstep(hold.stopping);
      hold.ref.velocity_hat_m_per_s = g * hold.at_fault.velocity_hat_m_per_s;
      hold.ref.position_hat_m += period_s * hold.ref.velocity_hat_m_per_s;
      hold.ref.human_force_hat_N = g * hold.at_fault.human_force_hat_N;
      hold.ref.injection_m_per_s2 = g * hold.at_fault.injection_m_per_s2;
      hold.ref.env_force_hat_echo_N = g * hold.at_fault.env_force_hat_echo_N;
    }
    if (o.mode != Supervisor::Mode::kRunning) {
      used = hold.ref;
      // Task space: the mapping is not enabled, so it holds the tool's measured pose and
      // re-anchors on it when following resumes (nothing jumps).
      used.tool.enabled = false;
      return;
    }
    used = live;
    if (o.engagement >= 1.0) return;
    // Blend held -> live with b = smootherstep(engagement): the reference's velocity and
    // acceleration are continuous at both ends (with a cubic smoothstep the acceleration steps
    // to 6 gap / reengage_s^2 at the start, and the command with it). position = held +
    // b (live - held), velocity = (1 - b) v_held + b v_live + b' (live - held), consistent, so
    // the sliding surface sees no phantom error. Peak reference speed: 1.875 gap / reengage_s
    // on top of the master's own.
    const double e = o.engagement;
    const double b = smootherstep(e);
    const double b_rate = smootherstepSlope(e) * o.engagement_rate_per_s;
    const InCore& h = hold.ref;
    used.valid = live.valid || h.valid;
    used.position_hat_m = h.position_hat_m + b * (live.position_hat_m - h.position_hat_m);
    used.velocity_hat_m_per_s = (1.0 - b) * h.velocity_hat_m_per_s + b * live.velocity_hat_m_per_s +
                                b_rate * (live.position_hat_m - h.position_hat_m);
    used.human_force_hat_N = (1.0 - b) * h.human_force_hat_N + b * live.human_force_hat_N;
    used.injection_m_per_s2 = (1.0 - b) * h.injection_m_per_s2 + b * live.injection_m_per_s2;
    used.env_force_hat_echo_N = (1.0 - b) * h.env_force_hat_echo_N + b * live.env_force_hat_echo_N;
  }
  /// Joining a running master: the slave holds where it is (its first measurement, at rest)
  /// until the master's samples come, then blends to them as on a re-engagement.
  static void holdAt(const core::AxisVector& position_m, Hold& hold) {
    hold.ref.valid = true;
    hold.ref.position_hat_m = position_m;
    hold.ref.velocity_hat_m_per_s.setZero();
    hold.ref.human_force_hat_N.setZero();
    hold.ref.injection_m_per_s2.setZero();
    hold.ref.env_force_hat_echo_N.setZero();
    hold.ref.echo_valid = false;
    hold.stopping = 0.0;
  }
  /// Back from a gap in the measurements (device read errors): what was held no longer matches
  /// where the device is, so the held reference is re-seated at the device, moving as it
  /// moves, and brought to rest from there as after a fault.
  static void reseatHold(const core::AxisVector& position_m,
                         const core::AxisVector& velocity_m_per_s, Hold& hold) {
    holdAt(position_m, hold);
    hold.ref.velocity_hat_m_per_s = velocity_m_per_s;
    hold.at_fault = hold.ref;
    hold.stopping = 1.0;
  }

  static void fillRow(const hw::Reading& rd, const Side::Telemetry& t,
                      telemetry::TelemetryRow& row) {
    row.xs = rd.true_position_m;
    row.vs = rd.true_velocity_m_per_s;
    row.fe = rd.true_force_N;
    row.xs_hat = t.position_hat_m;
    row.vs_hat = t.velocity_hat_m_per_s;
    row.fe_hat = t.env_force_hat_N;
    row.us = t.command_N;
    row.s_hat = t.sliding_variable;
    row.xm_d = t.master_position_hat_delayed_m;
    row.w_s = t.energy_margin_J;
    row.slave_cartesian = rd.cartesian_known;
    row.xs_ee = rd.end_effector_m;
    row.fe_ee = rd.cartesian_force_N;
    row.slave_task = t.task_space;
    row.xs_ee_ref = t.tool_target_m;
    row.ee_rot_err_rad = t.tool_rotation_error_rad;
    row.fe_ee_hat = t.wrench_hat.head<3>();
    row.follow_state = t.follow_state;
  }

  /// Live status: tracking error against the delayed master, the environment force estimate.
  static void status(const Side::Telemetry& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "e %+8.4f m  Fe^ %+7.2f N  s^ %+7.4f  us %+8.2f N", t.position_error_m[0],
                  t.env_force_hat_N[0], t.sliding_variable[0], t.command_N[0]);
  }
};

}  // namespace teleop::control
