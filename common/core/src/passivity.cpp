// SPDX-License-Identifier: Apache-2.0
#include "teleop/core/passivity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {
namespace {

void requirePositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("PassivityPort: ") + name +
                                " must be finite and > 0, got " + std::to_string(v));
  }
}

}  // namespace

PassivityPort::PassivityPort(const Config& config) : config_(config) {
  requirePositive(config.dt_s, "dt_s");
  requirePositive(config.horizon_s, "horizon_s");
  requirePositive(config.max_damping_Ns_per_m, "max_damping_Ns_per_m");
  requirePositive(config.max_step_m, "max_step_m");
  requirePositive(config.min_velocity_m_per_s, "min_velocity_m_per_s");
  requirePositive(config.min_force_N, "min_force_N");
  if (!std::isfinite(config.drift_return_m_per_s) || config.drift_return_m_per_s < 0.0) {
    throw std::invalid_argument("PassivityPort: drift_return_m_per_s must be finite and >= 0");
  }
  if (!std::isfinite(config.tank_reserve_J) || config.tank_reserve_J < 0.0) {
    throw std::invalid_argument("PassivityPort: tank_reserve_J must be finite and >= 0");
  }
}

void PassivityPort::receivePeer(double peer_in_J) {
  // A late, lost or reordered sample can only under-state what the peer has taken in.
  if (std::isfinite(peer_in_J) && peer_in_J > e_.peer_in_J) e_.peer_in_J = peer_in_J;
  updateMargin();
}

void PassivityPort::share(bool send) {
  // Tank: what this port holds above its reserve is booked out here and, at the slave port,
  // goes on to the peer as input (counted once); at the master port, where the damper's work
  // enters, it is dissipated, so the energy in the layer stays bounded.
  const double surplus_J = e_.margin_J - config_.tank_reserve_J;
  if (!config_.tank || !(surplus_J > 0.0)) return;
  e_.out_J += surplus_J;
  if (send) {
    e_.in_J += surplus_J;
    e_.shared_J += surplus_J;
  } else {
    e_.dissipated_J += surplus_J;
  }
  updateMargin();
}

void PassivityPort::book(double work_J) {
  if (work_J > 0.0) {
    if (config_.energy_reflection && e_.margin_J < 0.0) {
      // Energy reflection: what this side gives back pays this port's deficit first; only the
      // rest is sent (counted once, at one port).
      const double keep = std::min(work_J, -e_.margin_J);
      e_.reflected_J += keep;
      work_J -= keep;
    }
    e_.in_J += work_J;
  } else {
    e_.out_J -= work_J;
  }
  updateMargin();
}

double PassivityPort::masterStep(double position_m, double velocity_m_per_s, double rendered_N) {
  // The displacement over the period that just ended predicts the next one's (the same
  // zero-order hold the work is booked from); the velocity estimate stands in at the start.
  double v = velocity_m_per_s;
  if (started_) {
    // The operator's work on the channel over the period that just ended: the force rendered
    // over it times the displacement.
    const double step_m = position_m - last_position_m_;
    book(last_rendered_N_ * step_m);
    v = step_m / config_.dt_s;
  }
  started_ = true;
  last_position_m_ = position_m;
  double out = rendered_N;
  // The margin at the next period's end if the channel's force is rendered as it is (the work
  // is booked from the zero-order hold, so the controller acts on what is coming). Only this
  // port's output lowers its margin: what it takes in goes to the peer's, and a deficit already
  // there is made up only by the peer's energy arriving, so the controller keeps the output
  // within what the margin still has.
  const double predicted_J =
      std::max(e_.margin_J, 0.0) + std::min(0.0, rendered_N * v * config_.dt_s);
  if (config_.controller && predicted_J < 0.0 && std::abs(v) >= config_.min_velocity_m_per_s) {
    // Impedance-type controller: a damper that takes the deficit back over the horizon.
    const double horizon_s = std::max(config_.horizon_s, config_.dt_s);
    // Tank: the damper may cancel the rendered force, never reverse it (bounded by it; a
    // non-finite force keeps the bounded damper).
    const double cancel = std::abs(rendered_N / v);
    const double cap = config_.tank && std::isfinite(cancel)
                           ? std::max(config_.max_damping_Ns_per_m, cancel)
                           : config_.max_damping_Ns_per_m;
    const double alpha = std::min(-predicted_J / (horizon_s * v * v), cap);
    out += alpha * v;
    e_.dissipated_J += alpha * v * v * config_.dt_s;
  }
  last_rendered_N_ = out;
  share(false);
  return out;
}

PassivityPort::Reference PassivityPort::slaveStep(double reference_m,
                                                  double reference_velocity_m_per_s,
                                                  double force_N) {
  const double drift_before_m = drift_m_;
  if (!started_) {
    started_ = true;
    last_position_m_ = reference_m - drift_m_;
    return Reference{last_position_m_, reference_velocity_m_per_s};
  }
  double step = reference_m - drift_m_ - last_position_m_;
  const double work = -force_N * step;  // into the channel here (< 0: delivered to the slave)
  const bool can_act = config_.controller && std::abs(force_N) >= config_.min_force_N;
  const double budget_J = std::max(e_.margin_J, 0.0);
  if (can_act && work < 0.0 && budget_J + work < 0.0) {
    // Admittance-type controller: hold the reference back so that this step delivers no more
    // than the margin has (over the horizon: all of the excess in this period for a
    // one-period horizon).
    const double share = config_.dt_s / std::max(config_.horizon_s, config_.dt_s);
    const double hold =
        std::clamp(-(budget_J + work) * share / force_N, -config_.max_step_m, config_.max_step_m);
    step -= hold;
    drift_m_ += hold;
    e_.dissipated_J += force_N * hold;
  } else if (can_act && drift_m_ != 0.0) {
    // Give the drift back while there is energy to spare for it.
    double give = std::copysign(
        std::min(std::abs(drift_m_), config_.drift_return_m_per_s * config_.dt_s), drift_m_);
    const double cost = force_N * give;  // the extra work the return delivers to the slave
    const double spare = e_.margin_J + work;
    if (cost > 0.0 && cost > spare) give = spare > 0.0 ? give * spare / cost : 0.0;
    step += give;
    drift_m_ -= give;
  }
  book(-force_N * step);
  share(true);
  last_position_m_ = reference_m - drift_m_;
  // The held-back reference moves at the channel's velocity less the drift's rate.
  return Reference{last_position_m_,
                   reference_velocity_m_per_s - (drift_m_ - drift_before_m) / config_.dt_s};
}

}  // namespace teleop::core
