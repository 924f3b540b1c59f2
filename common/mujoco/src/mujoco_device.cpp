// SPDX-License-Identifier: Apache-2.0
#include "teleop/mujoco/mujoco_device.hpp"

#include <mujoco/mujoco.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "error_trap.hpp"
#include "model_files.hpp"
#include "teleop/core/kinematics.hpp"

namespace teleop::mujoco {

namespace {

constexpr long kMaxSubsteps = 100000;

/// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working
/// directory, from inside mj_step: the loop must not print. The device reads the warning
/// counters instead (diverged()), and reports them as a status.
void silentWarning(const char* /*msg*/) {}

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::invalid_argument("MuJoCo device: model '" + path + "': " + why);
}

mjModel* loadModel(const std::string& path) {
  const std::string problem = detail::modelFilesProblem(path);
  if (!problem.empty()) fail(path, problem);
  char error[1000] = "";
  mjModel* m = nullptr;
  if (const char* fatal =
          detail::guarded([&] { m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error)); })) {
    fail(path, std::string("MuJoCo: ") + fatal);
  }
  if (m == nullptr) {
    std::string why(error);
    for (char& c : why) {
      if (c == '\n' || c == '\r') c = ' ';  // one line
    }
    fail(path, "does not load: " + why);
  }
  return m;
}

int warningCount(const mjData* d) {
  return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQPOS].number +
         d->warning[mjWARN_BADQVEL].number;
}

bool moving(const mjModel* m, int body) { return body > 0 && m->body_weldid[body] != 0; }

}  // namespace

MujocoDevice::MujocoDevice(Config config) : config_(std::move(config)) {
  const std::string& path = config_.model_path;
  mju_user_warning = silentWarning;
  model_ = loadModel(path);
  try {
    const mjModel* m = model_;
    if (m->nq != m->nv || m->njnt != m->nv) {
      fail(path, "only hinge and slide joints are supported (nq " + std::to_string(m->nq) +
                     ", nv " + std::to_string(m->nv) + ", " + std::to_string(m->njnt) + " joints)");
    }
    for (int j = 0; j < m->njnt; ++j) {
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
        const char* name = mj_id2name(m, mjOBJ_JOINT, j);
        fail(path, "joint " + std::to_string(j) + " ('" + (name ? name : "") +
                       "') is not a hinge or a slide");
      }
    }
    if (m->nv != config_.axes) {
      fail(path, "has " + std::to_string(m->nv) + " joints, the config's axes is " +
                     std::to_string(config_.axes) + " (one axis per joint, in the model's order)");
    }
    axes_ = m->nv;
    if (m->opt.integrator == mjINT_RK4) {
      fail(path,
           "integrator RK4 is not supported (the device steps with mj_step1/mj_step2: "
           "use Euler or implicit)");
    }
    const double h = m->opt.timestep;
    const double ratio = config_.control_period_s / h;
    const long n = std::lround(ratio);
    if (!(h > 0.0) || n < 1 || n > kMaxSubsteps ||
        std::abs(ratio - static_cast<double>(n)) > 1e-9 * std::max(1.0, ratio)) {
      fail(path, "the control period (" + std::to_string(config_.control_period_s) +
                     " s) must be a whole number (1.." + std::to_string(kMaxSubsteps) +
                     ") of the model's timestep (" + std::to_string(h) + " s, <option timestep>)");
    }
    substeps_ = static_cast<int>(n);
    for (const std::vector<double>* v : {&config_.initial_position, &config_.initial_velocity}) {
      if (!v->empty() && static_cast<int>(v->size()) != axes_) {
        fail(path, "initial state has " + std::to_string(v->size()) + " values, expected " +
                       std::to_string(axes_));
      }
    }
    if (!config_.end_effector_site.empty()) {
      site_ = mj_name2id(m, mjOBJ_SITE, config_.end_effector_site.c_str());
      if (site_ < 0) fail(path, "has no site '" + config_.end_effector_site + "'");
    }
    compliant_of_geom_.assign(static_cast<std::size_t>(m->ngeom), -1);
    for (const CompliantContact& c : config_.compliant) {
      const int g = mj_name2id(m, mjOBJ_GEOM, c.geom.c_str());
      if (g < 0) fail(path, "has no geom '" + c.geom + "'");
      if (compliant_of_geom_[static_cast<std::size_t>(g)] >= 0) {
        fail(path, "geom '" + c.geom + "' is given two compliant laws");
      }
      core::Environment::Config law;
      law.kind = core::Environment::Kind::kSpringWall;
      law.wall_position_m = 0.0;  // the law's argument is the penetration depth
      law.stiffness_N_per_m = c.stiffness_N_per_m;
      law.damping_Ns_per_m = c.damping_Ns_per_m;
      compliant_of_geom_[static_cast<std::size_t>(g)] = static_cast<int>(compliant_law_.size());
      compliant_law_.emplace_back(law);
      compliant_geom_.push_back(g);
      // Detected, never solved: a contact is given to the constraint solver only while
      // dist < margin - gap, so a huge gap keeps MuJoCo's collision detection (the contact's
      // depth, normal and point) and leaves the force to the explicit law.
      model_->geom_gap[g] = 1e10;
    }
    const Operator& op = config_.op;
    if (config_.side == hw::Side::kMaster) {
      if (op.kind != Operator::Kind::kJoint && site_ < 0) {
        fail(path,
             "the operator's force and hand act at the end-effector site: give "
             "end_effector");
      }
      if (op.kind == Operator::Kind::kJoint && static_cast<int>(op.human.size()) != axes_) {
        fail(path, "one human force profile per joint is needed");
      }
      if (op.kind == Operator::Kind::kForce && op.human.empty()) {
        fail(path, "the operator's force needs a human force profile (its magnitude)");
      }
      if (op.kind != Operator::Kind::kJoint) {
        const double norm = op.direction.norm();
        if (!(norm > 0.0) || !std::isfinite(norm)) {
          fail(path, "the operator's direction must be a finite, non-zero vector");
        }
        config_.op.direction /= norm;
      }
      if (op.kind == Operator::Kind::kHand) {
        const double axis = op.turn_axis.norm();
        if (!std::isfinite(op.turn_stiffness_Nm_per_rad) || op.turn_stiffness_Nm_per_rad < 0.0 ||
            !std::isfinite(op.turn_damping_Nms_per_rad) || op.turn_damping_Nms_per_rad < 0.0 ||
            !std::isfinite(op.turn_amplitude_rad) || !std::isfinite(op.turn_frequency_rad_per_s) ||
            !(axis > 0.0) || !std::isfinite(axis)) {
          fail(path,
               "the hand's turn needs a finite, non-zero axis and finite gains and motion, the "
               "gains >= 0");
        }
        config_.op.turn_axis /= axis;
        if (op.path_time_s.size() != op.path_offset_m.size()) {
          fail(path, "the hand's path needs one time per offset");
        }
        for (std::size_t i = 0; i < op.path_time_s.size(); ++i) {
          if (!std::isfinite(op.path_time_s[i]) || !op.path_offset_m[i].allFinite() ||
              (i > 0 && !(op.path_time_s[i] > op.path_time_s[i - 1]))) {
            fail(path, "the hand's path needs finite offsets at finite, strictly increasing times");
          }
        }
      }
      for (const std::array<double, 2>& c : op.clutch_s) {
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !(c[1] > c[0])) {
          fail(path, "each clutch interval needs finite times, from < to");
        }
      }
      for (const core::HumanForce::Config& hc : op.human) human_.emplace_back(hc);
    }
    if (const char* fatal = detail::guarded([this] { data_ = mj_makeData(model_); })) {
      fail(path, std::string("mj_makeData: MuJoCo: ") + fatal);
    }
    if (data_ == nullptr) fail(path, "mj_makeData failed");
  } catch (...) {
    mj_deleteModel(model_);
    throw;
  }
  truth_ = core::zeroAxes(axes_);
  applied_ = core::zeroAxes(axes_);
  scratch_ = core::zeroAxes(axes_);
  solver_joint_ = core::zeroAxes(axes_);
  auto perAxis = [this](std::vector<double>& v) {
    if (v.empty()) v.assign(static_cast<std::size_t>(axes_), 0.0);
  };
  perAxis(config_.encoder_resolution_m);
  perAxis(config_.noise_stddev_m);
  perAxis(config_.force_limit_N);
}

MujocoDevice::~MujocoDevice() {
  if (data_ != nullptr) mj_deleteData(data_);
  mj_deleteModel(model_);
}

hw::Result MujocoDevice::configure() {
  failed_ = false;
  const char* fatal = detail::guarded([this] {
    mj_resetData(model_, data_);
    for (int i = 0; i < axes_; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!config_.initial_position.empty()) data_->qpos[i] = config_.initial_position[ui];
      if (!config_.initial_velocity.empty()) data_->qvel[i] = config_.initial_velocity[ui];
    }
    mj_forward(model_, data_);  // every stage at the initial state, with no applied force
    solverContactForce(solver_joint_, solver_cartesian_N_);
  });
  if (fatal != nullptr) return mujocoFailed("configure", fatal);
  stage1_fresh_ = true;
  if (site_ >= 0) {
    hand_origin_m_ = Eigen::Map<const Eigen::Vector3d>(sitePosition());
    hand_orientation_ = siteOrientation();
  }
  for (int i = 0; i < axes_; ++i) truth_[i] = data_->qpos[i];
  sensor_.emplace(core::SensorModel::Config{config_.encoder_resolution_m, config_.noise_stddev_m,
                                            config_.noise_seed, config_.sample_delay_ticks},
                  axes_, truth_);
  limit_.emplace(config_.force_limit_N, axes_);
  warnings_seen_ = warningCount(data_);
  configured_ = true;
  return Result::success();
}

hw::Result MujocoDevice::activate() {
  if (!configured_) return Result::error("activate() before configure()");
  active_ = true;
  return Result::success();
}

hw::Result MujocoDevice::deactivate() {
  active_ = false;
  return Result::success();
}

void MujocoDevice::positionStage() {
  if (stage1_fresh_) return;
  mj_step1(model_, data_);  // kinematics, collision, constraints' geometry, velocities
  stage1_fresh_ = true;
}

Eigen::Map<const MujocoDevice::JacobianMatrix> MujocoDevice::jacobian(int body,
                                                                      const double* point) const {
  mj_jac(model_, data_, jacp_.data(), nullptr, point, body);  // 3 x nv, row-major
  return {jacp_.data(), 3, axes_};
}

void MujocoDevice::addJacobianTranspose(int body, const double* point, const Eigen::Vector3d& f,
                                        core::AxisVector& joint) const {
  if (!moving(model_, body)) return;
  joint += jacobian(body, point).transpose() * f;
}

void MujocoDevice::pointVelocity(int body, const double* point, Eigen::Vector3d& v) const {
  v.setZero();
  if (!moving(model_, body)) return;
  v = jacobian(body, point) * Eigen::Map<const Eigen::VectorXd>(data_->qvel, axes_);
}

const double* MujocoDevice::sitePosition() const {
  return data_->site_xpos + static_cast<std::ptrdiff_t>(3) * site_;
}

Eigen::Quaterniond MujocoDevice::siteOrientation() const {
  mjtNum quat[4];  // (w, x, y, z)
  mju_mat2Quat(quat, data_->site_xmat + static_cast<std::ptrdiff_t>(9) * site_);
  return {quat[0], quat[1], quat[2], quat[3]};
}

void MujocoDevice::operatorForce(double t_s, Eigen::Vector3d& force_N,
                                 core::AxisVector& joint) const {
  joint.setZero();
  force_N.setZero();
  const Operator& op = config_.op;
  if (op.kind == Operator::Kind::kJoint) {
    for (int i = 0; i < axes_; ++i) joint[i] = human_[static_cast<std::size_t>(i)].force_N(t_s);
    return;
  }
  const double* p = sitePosition();
  if (op.kind == Operator::Kind::kForce) {
    force_N = human_.front().force_N(t_s) * op.direction;
  } else {
    // The hand: a spring-damper from a target moving along the direction to the handle.
    const double s_m = op.amplitude_m * std::sin(op.frequency_rad_per_s * t_s + op.phase_rad);
    const Eigen::Vector3d target =
        hand_origin_m_ + op.offset_m + s_m * op.direction + pathOffset(t_s);
    Eigen::Vector3d v;
    pointVelocity(model_->site_bodyid[site_], p, v);
    force_N = op.stiffness_N_per_m * (target - Eigen::Map<const Eigen::Vector3d>(p)) -
              op.damping_Ns_per_m * v;
  }
  addJacobianTranspose(model_->site_bodyid[site_], p, force_N, joint);  // J^T F
  const int body = model_->site_bodyid[site_];
  if (op.kind == Operator::Kind::kHand && op.turn_stiffness_Nm_per_rad > 0.0 &&
      moving(model_, body)) {
    // The hand turns the handle: tau = K_r log(R_t R^T) - B_r w at the site's body, J_r^T tau.
    const double angle = op.turn_amplitude_rad * std::sin(op.turn_frequency_rad_per_s * t_s);
    const Eigen::Quaterniond target =
        Eigen::Quaterniond(Eigen::AngleAxisd(angle, op.turn_axis)) * hand_orientation_;
    mj_jac(model_, data_, jacp_.data(), jacr_.data(), p, body);
    const Eigen::Map<const JacobianMatrix> jr(jacr_.data(), 3, axes_);
    const Eigen::Vector3d w = jr * Eigen::Map<const Eigen::VectorXd>(data_->qvel, axes_);
    const Eigen::Vector3d tau =
        op.turn_stiffness_Nm_per_rad * core::rotationError(target, siteOrientation()) -
        op.turn_damping_Nms_per_rad * w;
    joint += jr.transpose() * tau;
  }
}

Eigen::Vector3d MujocoDevice::pathOffset(double t_s) const {
  const std::vector<double>& t = config_.op.path_time_s;
  const std::vector<Eigen::Vector3d>& p = config_.op.path_offset_m;
  if (t.empty()) return Eigen::Vector3d::Zero();
  if (t_s <= t.front()) return p.front();
  if (t_s >= t.back()) return p.back();
  const auto i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_s) - t.begin());
  const double a = (t_s - t[i - 1]) / (t[i] - t[i - 1]);
  return (1.0 - a) * p[i - 1] + a * p[i];
}

void MujocoDevice::compliantForce(core::AxisVector& joint, Eigen::Vector3d& on_env_N) const {
  joint.setZero();
  on_env_N.setZero();
  if (compliant_law_.empty()) return;
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    int law = compliant_of_geom_[static_cast<std::size_t>(c.geom1)];
    if (law < 0) law = compliant_of_geom_[static_cast<std::size_t>(c.geom2)];
    if (law < 0 || !(c.dist < 0.0)) continue;
    // MuJoCo's normal points from geom1 to geom2; the depth grows while geom1 moves along it
    // relative to geom2. The law pushes the two apart: +f n on geom2, -f n on geom1.
    const Eigen::Vector3d n(c.frame[0], c.frame[1], c.frame[2]);
    const int b1 = model_->geom_bodyid[c.geom1];
    const int b2 = model_->geom_bodyid[c.geom2];
    Eigen::Vector3d v1;
    Eigen::Vector3d v2;
    pointVelocity(b1, c.pos, v1);
    pointVelocity(b2, c.pos, v2);
    const double depth_m = -c.dist;
    const double f_N =
        compliant_law_[static_cast<std::size_t>(law)].force_N(depth_m, n.dot(v1 - v2));
    const Eigen::Vector3d on2 = f_N * n;
    addJacobianTranspose(b2, c.pos, on2, joint);
    addJacobianTranspose(b1, c.pos, -on2, joint);
    if (moving(model_, b2) && !moving(model_, b1)) on_env_N -= on2;
    if (moving(model_, b1) && !moving(model_, b2)) on_env_N += on2;
  }
}

void MujocoDevice::solverContactForce(core::AxisVector& joint, Eigen::Vector3d& on_env_N) const {
  joint.setZero();
  on_env_N.setZero();
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    if (c.exclude != 0 || c.efc_address < 0) continue;
    mjtNum local[6];
    mj_contactForce(model_, data_, i, local);  // in the contact frame: normal, tangents
    // World frame: the frame's rows are its axes. This is the force on geom2 (-it on geom1).
    Eigen::Vector3d on2 = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      on2 += local[k] *
             Eigen::Map<const Eigen::Vector3d>(c.frame + static_cast<std::ptrdiff_t>(3) * k);
    }
    const int b1 = model_->geom_bodyid[c.geom1];
    const int b2 = model_->geom_bodyid[c.geom2];
    addJacobianTranspose(b2, c.pos, on2, joint);
    addJacobianTranspose(b1, c.pos, -on2, joint);
    if (moving(model_, b2) && !moving(model_, b1)) on_env_N -= on2;
    if (moving(model_, b1) && !moving(model_, b2)) on_env_N += on2;
  }
}

bool MujocoDevice::diverged() {
  const int now = warningCount(data_);
  const bool grew = now != warnings_seen_;
  warnings_seen_ = now;
  return grew;
}

hw::Result MujocoDevice::mujocoFailed(const char* what, const char* message) {
  failed_ = true;
  std::snprintf(error_text_.data(), error_text_.size(), "MuJoCo error in %s: %s", what, message);
  return Result::error(error_text_.data());
}

hw::Result MujocoDevice::read(double t_s, double /*dt_s*/, Reading& out) {
  if (!configured_) return Result::error("read() before configure()");
  if (failed_) return Result::error(error_text_.data());
  out.sizeTo(axes_);
  if (const char* fatal = detail::guarded([this] { positionStage(); })) {
    return mujocoFailed("mj_step1", fatal);
  }
  for (int i = 0; i < axes_; ++i) truth_[i] = data_->qpos[i];
  const core::AxisVector& measured = sensor_->measure(truth_);
  out.truth_known = true;
  for (int i = 0; i < axes_; ++i) {
    out.position_m[i] = measured[i];
    out.true_position_m[i] = data_->qpos[i];
    out.true_velocity_m_per_s[i] = data_->qvel[i];
  }
  if (config_.side == hw::Side::kMaster) {
    operatorForce(t_s, out.cartesian_force_N, out.true_force_N);
  } else {
    // F_e > 0 pressing into the environment: minus the contacts' generalised force on the robot.
    compliantForce(scratch_, out.cartesian_force_N);
    out.true_force_N = -(scratch_ + solver_joint_);
    out.cartesian_force_N += solver_cartesian_N_;
  }
  out.buttons = 0;
  for (const std::array<double, 2>& c : config_.op.clutch_s) {
    if (config_.side == hw::Side::kMaster && t_s >= c[0] && t_s < c[1])
      out.buttons = hw::kButtonClutch;
  }
  out.cartesian_known = site_ >= 0;
  if (site_ >= 0) {
    out.end_effector_m = Eigen::Map<const Eigen::Vector3d>(sitePosition());
  } else {
    out.end_effector_m.setZero();
    out.cartesian_force_N.setZero();
  }
  return Result::success();
}

hw::Result MujocoDevice::write(double t_s, double /*dt_s*/, const core::AxisVector& command_N) {
  if (!configured_) return Result::error("write() before configure()");
  if (command_N.size() != axes_) return Result::error("command has the wrong axis count");
  if (failed_) return Result::error(error_text_.data());
  const bool finite = command_N.allFinite();
  core::AxisVector& u = applied_;
  for (int i = 0; i < axes_; ++i) u[i] = active_ ? limit_->apply(i, command_N[i]) : 0.0;
  const double h = model_->opt.timestep;
  // Everything in the jump's way is trivially destructible (Eigen fixed-size, scalars).
  const char* fatal = detail::guarded([&] {
    Eigen::Vector3d cartesian;
    // The solver's contact force over the period: the mean of its sub-steps' (the impulse over
    // the period, per second), the truth until the next write. One sub-step's would be a sample
    // of a force that a sliding or chattering contact makes and breaks within the period.
    solver_joint_.setZero();
    solver_cartesian_N_.setZero();
    for (int s = 0; s < substeps_; ++s) {
      positionStage();
      const bool compensate = active_ && config_.compensate_bias;
      for (int i = 0; i < axes_; ++i) {
        data_->qfrc_applied[i] = u[i] + (compensate ? data_->qfrc_bias[i] : 0.0);
      }
      if (config_.side == hw::Side::kMaster) {
        operatorForce(t_s + s * h, cartesian, scratch_);
        for (int i = 0; i < axes_; ++i) data_->qfrc_applied[i] += scratch_[i];
      }
      compliantForce(scratch_, cartesian);
      for (int i = 0; i < axes_; ++i) data_->qfrc_applied[i] += scratch_[i];
      mj_step2(model_, data_);  // actuation, acceleration, constraint solver, integration
      stage1_fresh_ = false;
      solverContactForce(scratch_, cartesian);
      solver_joint_ += scratch_;
      solver_cartesian_N_ += cartesian;
    }
    solver_joint_ /= static_cast<double>(substeps_);
    solver_cartesian_N_ /= static_cast<double>(substeps_);
  });
  if (fatal != nullptr) return mujocoFailed("mj_step", fatal);
  if (diverged()) {
    return Result::error("MuJoCo reset the simulation: the state became unstable (bad qacc)");
  }
  if (!finite) return Result::error("a command is not finite (0 applied on that joint)");
  return Result::success();
}

}  // namespace teleop::mujoco
