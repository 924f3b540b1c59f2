// SPDX-License-Identifier: Apache-2.0
// One row of the analysis contract (the teleop_sim CSV): true and estimated states, forces,
// commands and the slave sliding variable at one tick, per axis.
#pragma once

#include "teleop/core/axes.hpp"

namespace teleop::telemetry {

struct TelemetryRow {
  double t_s = 0.0;
  core::AxisVector xm, xm_hat, vm, vm_hat;
  core::AxisVector xs, xs_hat, vs, vs_hat;
  core::AxisVector fh, fh_hat, fe, fe_hat;
  core::AxisVector um, us, s_hat;
  /// The environment force the master renders (F^_e^d, after any passivity controller) and the
  /// master position the slave tracks (x^m1^d): what each side received over the link.
  core::AxisVector fe_rendered, xm_d;
  /// Each port's passivity observer, J: W_m = the slave's input energy as received less the
  /// master port's output energy; W_s the same at the slave port (core::PassivityPort).
  core::AxisVector w_m, w_s;
  /// Cartesian truth, when a side's device knows its end effector (hw::Reading): the CSV then
  /// has the columns xm_ee_{x,y,z}, Fh_ee_{x,y,z} (master) and xs_ee_{x,y,z}, Fe_ee_{x,y,z}
  /// (slave) after the per-axis ones. World frame, m and N; Fe_ee is the force the slave exerts
  /// on its environment.
  bool master_cartesian = false;
  bool slave_cartesian = false;
  Eigen::Vector3d xm_ee = Eigen::Vector3d::Zero();
  Eigen::Vector3d fh_ee = Eigen::Vector3d::Zero();
  Eigen::Vector3d xs_ee = Eigen::Vector3d::Zero();
  Eigen::Vector3d fe_ee = Eigen::Vector3d::Zero();
  /// The task-space path (docs/task_space.md), when a side runs it: the CSV then has, after the
  /// Cartesian columns, the master's clutch, Fm_render_{x,y,z} (the force it rendered, its
  /// frame) and the slave's xs_ee_ref_{x,y,z} (the mapped target, its base frame),
  /// ee_rot_err_rad, Fe_ee_hat_{x,y,z} (the tool-force estimate) and follow_state (0 disabled,
  /// 1 aligning, 2 following, 3 clutched, 4 cannot follow).
  bool master_task = false;
  bool slave_task = false;
  double clutch = 0.0;  ///< 1 while the master's clutch is held
  Eigen::Vector3d fm_render = Eigen::Vector3d::Zero();
  Eigen::Vector3d xs_ee_ref = Eigen::Vector3d::Zero();
  double ee_rot_err_rad = 0.0;
  Eigen::Vector3d fe_ee_hat = Eigen::Vector3d::Zero();
  double follow_state = 0.0;

  /// Every vector sized to `axes` and zeroed.
  static TelemetryRow zeros(int axes) {
    TelemetryRow r;
    for (core::AxisVector* v :
         {&r.xm, &r.xm_hat, &r.vm, &r.vm_hat, &r.xs, &r.xs_hat, &r.vs, &r.vs_hat, &r.fh, &r.fh_hat,
          &r.fe, &r.fe_hat, &r.um, &r.us, &r.s_hat, &r.fe_rendered, &r.xm_d, &r.w_m, &r.w_s}) {
      *v = core::zeroAxes(axes);
    }
    return r;
  }
};

}  // namespace teleop::telemetry
