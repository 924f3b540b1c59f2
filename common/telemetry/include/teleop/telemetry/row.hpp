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

  /// Every vector sized to `axes` and zeroed.
  static TelemetryRow zeros(int axes) {
    TelemetryRow r;
    for (core::AxisVector* v :
         {&r.xm, &r.xm_hat, &r.vm, &r.vm_hat, &r.xs, &r.xs_hat, &r.vs, &r.vs_hat, &r.fh, &r.fh_hat,
          &r.fe, &r.fe_hat, &r.um, &r.us, &r.s_hat}) {
      *v = core::zeroAxes(axes);
    }
    return r;
  }
};

}  // namespace teleop::telemetry
