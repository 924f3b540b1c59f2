// SPDX-License-Identifier: Apache-2.0
#include "teleop/core/task_controllers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TaskSlidingModeController: " + what);
}

}  // namespace

TaskSlidingModeController::TaskSlidingModeController(const Config& config, int dof)
    : config_(config), dof_(dof), dls_(config.dls) {
  require(dof >= 1 && dof <= kMaxAxes,
          "1 to " + std::to_string(kMaxAxes) + " joints, got " + std::to_string(dof));
  require(std::isfinite(config.dt_s) && config.dt_s > 0.0, "dt_s must be finite and > 0");
  require((config.task_rows & DampedLeastSquares::kFull) != 0 &&
              (config.task_rows & ~DampedLeastSquares::kFull) == 0,
          "task_rows must name one or more of the six rows");
  for (int r = 0; r < 6; ++r) {
    if (!((config.task_rows >> r) & 1u)) continue;
    row_on_(r) = 1.0;
    require(std::isfinite(config.mass(r)) && config.mass(r) > 0.0,
            "mass[" + std::to_string(r) + "] must be finite and > 0");
    require(std::isfinite(config.damping(r)) && config.damping(r) >= 0.0 &&
                std::isfinite(config.stiffness(r)) && config.stiffness(r) >= 0.0,
            "damping and stiffness[" + std::to_string(r) + "] must be finite and >= 0");
  }
  require(std::isfinite(config.gain_Kg) && config.gain_Kg > 0.0, "gain_Kg must be finite and > 0");
  require(std::isfinite(config.boundary_layer_eps) && config.boundary_layer_eps > 0.0,
          "boundary_layer_eps must be finite and > 0");
  require(config.posture.size() == 0 || config.posture.size() == dof,
          "posture has " + std::to_string(config.posture.size()) + " entries, the arm " +
              std::to_string(dof) + " joints");
  const Contact& k = config.contact;
  if (k.enabled) {
    require(std::isfinite(k.damping_Ns_per_m) && k.damping_Ns_per_m >= 0.0,
            "contact.damping_Ns_per_m must be finite and >= 0");
    require(std::isfinite(k.force_off_N) && k.force_off_N > 0.0 && std::isfinite(k.force_on_N) &&
                k.force_on_N > k.force_off_N,
            "contact: 0 < force_off_N < force_on_N");
    require(std::isfinite(k.engage_s) && k.engage_s > 0.0 && std::isfinite(k.release_s) &&
                k.release_s > 0.0,
            "contact.engage_s and release_s must be finite and > 0");
    require(std::isfinite(k.normal_rate_rad_per_s) && k.normal_rate_rad_per_s >= 0.0 &&
                std::isfinite(k.slip_speed_m_per_s) && k.slip_speed_m_per_s > 0.0,
            "contact.normal_rate_rad_per_s must be finite and >= 0, slip_speed_m_per_s > 0");
  }
  require(config.posture.allFinite() && std::isfinite(config.posture_stiffness) &&
              config.posture_stiffness >= 0.0 && std::isfinite(config.posture_damping) &&
              config.posture_damping >= 0.0,
          "the posture task must be finite, its gains >= 0");
  previous_jacobian_.setZero(6, dof);
}

void TaskSlidingModeController::step(const DynamicsModel& model, const KinematicsModel& kinematics,
                                     const JointVector& n_extra, const Inputs& in, Output& out) {
  const Config& c = config_;
  const TaskJacobian& j = kinematics.jacobian();
  const Target& t = in.target;
  // e^ and e^' of the tool against its target (the rows off the task are zeroed throughout).
  out.error.head<3>() = kinematics.toolPosition_m() - t.position_m;
  out.error.tail<3>() = rotationError(kinematics.toolOrientation(), t.orientation);
  out.error = out.error.cwiseProduct(row_on_);
  const Twist tool_twist = j * in.velocity_hat;
  out.error_rate = (tool_twist - t.twist).cwiseProduct(row_on_);
  out.dls_damping = dls_.update(j, c.task_rows);
  dls_.wrench(in.env_force_hat, out.force_hat);       // F^_e = J#T tau^_e
  out.sliding_variable = out.error_rate + integral_;  // eq. (20)
  Twist sat;
  for (int r = 0; r < 6; ++r) {
    sat(r) = row_on_(r) * std::clamp(out.sliding_variable(r) / c.boundary_layer_eps, -1.0, 1.0);
  }

  // The force the target impedance yields to: F^_e, or under the contact law F~_e and the
  // contact terms (the class comment), in the translation rows.
  Wrench yield = out.force_hat;
  if (c.contact.enabled) {
    const Contact& k = c.contact;
    const Eigen::Vector3d on = row_on_.head<3>();
    const Eigen::Vector3d f = out.force_hat.head<3>().cwiseProduct(on);
    const Eigen::Vector3d into = t.position_m - kinematics.toolPosition_m();  // target - tool
    if (!engaged_ && f.norm() > k.force_on_N) {
      engaged_ = true;
      contact_normal_ = f.normalized();
    } else if (engaged_ && f.dot(contact_normal_) < k.force_off_N &&
               into.dot(contact_normal_) < 0.0) {
      engaged_ = false;
    }
    const Eigen::Vector3d v = tool_twist.head<3>().cwiseProduct(on);
    const double speed_m_per_s = v.norm();
    if (engaged_ && speed_m_per_s > k.slip_speed_m_per_s) {
      // Friction acts along the slip: the rest of the force is the surface's normal one.
      const Eigen::Vector3d slip = v / speed_m_per_s;
      const Eigen::Vector3d normal = f - f.dot(slip) * slip;
      if (normal.norm() > k.force_off_N) {
        const double a = std::min(1.0, k.normal_rate_rad_per_s * c.dt_s);
        const Eigen::Vector3d turned =
            contact_normal_ + a * (normal.normalized() - contact_normal_);
        if (turned.norm() > 1e-6) contact_normal_ = turned.normalized();  // (not a reversal)
      }
    }
    const double rate = engaged_ ? c.dt_s / k.engage_s : c.dt_s / k.release_s;
    engagement_ += std::clamp((engaged_ ? 1.0 : 0.0) - engagement_, -rate, rate);
    const double g = engagement_;
    // What turns the target into a spring to x_t damped to ground, as a force: applied along
    // n only (the class comment).
    Eigen::Vector3d grounded = Eigen::Vector3d::Zero();
    for (int r = 0; r < 3; ++r) {
      if (row_on_(r) == 0.0) continue;
      grounded(r) =
          c.mass(r) * t.acceleration(r) + c.damping(r) * t.twist(r) + k.damping_Ns_per_m * v(r);
    }
    grounded = contact_normal_ * contact_normal_.dot(grounded);
    for (int r = 0; r < 3; ++r) {
      if (row_on_(r) == 0.0) continue;
      yield(r) = out.force_hat(r) + g * (-c.mass(r) * c.gain_Kg * sat(r) + grounded(r));  // F~_e
    }
  }
  out.contact_engagement = engagement_;
  out.contact_normal = contact_normal_;

  // Lbar^-1 (Bbar e^' + Kbar e^ + F): the surface's integrand, row by row.
  const Twist integrand =
      ((c.damping.cwiseProduct(out.error_rate) + c.stiffness.cwiseProduct(out.error) + yield)
           .cwiseQuotient(c.mass))
          .cwiseProduct(row_on_);
  Twist accel = t.acceleration - integrand - c.gain_Kg * sat;
  // J' q': the Jacobian's change over the last period times q'^ (none at the first tick).
  if (have_previous_) accel -= ((j - previous_jacobian_) / c.dt_s) * in.velocity_hat;
  previous_jacobian_ = j;
  have_previous_ = true;

  JointVector qdd(dof_);
  dls_.solve(accel, qdd);  // q''* = J# (x''* - J' q')
  if (c.posture.size() == dof_) {
    // The posture task in the null space: q''_0 - J# J q''_0.
    const JointVector qdd0 =
        -c.posture_stiffness * (in.position_hat - c.posture) - c.posture_damping * in.velocity_hat;
    JointVector back(dof_);
    dls_.solve(j * qdd0, back);
    qdd += qdd0 - back;
  }
  // eq. (21) through the model: n + n_extra - M z2_s + M q''*.
  out.command = model.bias() + model.damping() + n_extra;
  out.command.noalias() += model.massMatrix() * (qdd - in.injection);
  integral_ += c.dt_s * integrand;  // eq. (20), forward Euler over the period
}

TaskImpedanceRenderer::TaskImpedanceRenderer(const Config& config, int dof)
    : config_(config), dof_(dof) {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument("TaskImpedanceRenderer: " + what);
  };
  if (dof < 1 || dof > kMaxAxes) bad("1 to " + std::to_string(kMaxAxes) + " joints");
  if (!config.damping_Ns_per_m.allFinite() || (config.damping_Ns_per_m.array() < 0.0).any() ||
      !config.stiffness_N_per_m.allFinite() || (config.stiffness_N_per_m.array() < 0.0).any()) {
    bad("damping and stiffness must be finite and >= 0");
  }
  if (!config.home_m.allFinite()) bad("home_m must be finite");
  if (!config.workspace_min_m.allFinite() || !config.workspace_max_m.allFinite() ||
      !(config.workspace_min_m.array() < config.workspace_max_m.array()).all() ||
      !std::isfinite(config.workspace_stiffness_N_per_m) ||
      config.workspace_stiffness_N_per_m < 0.0) {
    bad("the workspace box must be finite with min < max, its stiffness finite and >= 0");
  }
  if ((config.actuated & ((1u << dof) - 1u)) == 0) bad("no joint is actuated");
}

void TaskImpedanceRenderer::command(const DynamicsModel& model, const KinematicsModel& kinematics,
                                    const JointVector& n_extra, const JointVector& velocity_hat,
                                    const Eigen::Vector3d& render_N, JointVector& command) const {
  const TaskJacobian& j = kinematics.jacobian();
  const Eigen::Vector3d velocity = j.topRows<3>() * velocity_hat;
  const Eigen::Vector3d& x = kinematics.toolPosition_m();
  const Eigen::Vector3d outside =
      x - x.cwiseMax(config_.workspace_min_m).cwiseMin(config_.workspace_max_m);
  const Eigen::Vector3d force = render_N - config_.damping_Ns_per_m.cwiseProduct(velocity) -
                                config_.stiffness_N_per_m.cwiseProduct(x - config_.home_m) -
                                config_.workspace_stiffness_N_per_m * outside;
  command = model.bias() + model.damping() + n_extra;
  command.noalias() += j.topRows<3>().transpose() * force;  // J^T F
  for (int i = 0; i < dof_; ++i) {
    if (!((config_.actuated >> i) & 1u)) command(i) = 0.0;  // a sensed joint: not driven
  }
}

}  // namespace teleop::core
