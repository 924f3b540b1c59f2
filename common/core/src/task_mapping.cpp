// SPDX-License-Identifier: Apache-2.0
#include "teleop/core/task_mapping.hpp"

#include "teleop/core/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("TaskSpaceMapping: ") + what);
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && q.coeffs().norm() > 1e-9;
}

/// `p` into [lo, hi]: hard, or within `soft` of a face the exponential approach of
/// Config::workspace_soft_m. `slope` is dp'/dp (1 inside, 0 clamped hard).
double boxed(double p, double lo, double hi, double soft, double& slope) {
  slope = 1.0;
  if (soft <= 0.0) {
    if (p > hi || p < lo) slope = 0.0;
    return std::clamp(p, lo, hi);
  }
  if (p > hi - soft) {
    slope = std::exp(-(p - (hi - soft)) / soft);
    return hi - soft * slope;
  }
  if (p < lo + soft) {
    slope = std::exp(-((lo + soft) - p) / soft);
    return lo + soft * slope;
  }
  return p;
}

/// The inverse of boxed() (soft > 0): the p that boxed() maps to `q`, for q inside the box (a q
/// on or beyond a face is taken a hair inside it). With a hard clamp, q itself.
double unboxed(double q, double lo, double hi, double soft) {
  if (soft <= 0.0) return q;
  const double hair = 1e-9 * soft;
  q = std::clamp(q, lo + hair, hi - hair);
  if (q > hi - soft) return (hi - soft) + soft * std::log(soft / (hi - q));
  if (q < lo + soft) return (lo + soft) - soft * std::log(soft / (q - lo));
  return q;
}

/// `v` with its magnitude at most `limit`, its direction kept.
Eigen::Vector3d saturated(const Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector3d(v * (limit / n)) : v;
}

}  // namespace

TaskSpaceMapping::TaskSpaceMapping(const Config& config) : config_(config) {
  const Config& c = config;
  require(std::isfinite(c.dt_s) && c.dt_s > 0.0, "dt_s must be finite and > 0");
  require(std::isfinite(c.position_scale) && c.position_scale > 0.0,
          "position_scale must be finite and > 0");
  require(std::isfinite(c.force_scale) && c.force_scale >= 0.0,
          "force_scale must be finite and >= 0");
  require(finite(c.registration_rotation), "registration_rotation must be a finite rotation");
  require(finite(c.registration_offset_m), "registration_offset_m must be finite");
  require(finite(c.workspace_min_m) && finite(c.workspace_max_m) &&
              (c.workspace_min_m.array() < c.workspace_max_m.array()).all(),
          "the workspace box must be finite with min < max on every axis");
  require(std::isfinite(c.workspace_soft_m) && c.workspace_soft_m >= 0.0 &&
              (2.0 * c.workspace_soft_m < (c.workspace_max_m - c.workspace_min_m).array()).all(),
          "workspace_soft_m must be finite, >= 0 and less than half the box on every axis");
  for (const double v : {c.align_orientation_rad, c.align_speed_m_per_s,
                         c.workspace_stiffness_N_per_m, c.max_force_N, c.force_ramp_s,
                         c.cannot_follow_m, c.cannot_follow_s, c.follow_error_stiffness_N_per_m}) {
    require(std::isfinite(v) && v >= 0.0,
            "tolerances, stiffnesses, the force limit and times must be finite and >= 0");
  }
  config_.registration_rotation.normalize();
  scale_ = c.position_scale;
}

const char* TaskSpaceMapping::reasonText(Reason r) {
  switch (r) {
    case Reason::kNotEnabled:
      return "not enabled";
    case Reason::kOrientationMisaligned:
      return "aligning: turn the handle to the tool's orientation";
    case Reason::kMasterMoving:
      return "aligning: hold the handle still";
    case Reason::kFollowing:
      return "following";
    case Reason::kClutchHeld:
      return "clutched: the slave holds, the master is free";
    case Reason::kSlaveCannotReach:
      return "cannot follow: the slave cannot reach its target (limit, workspace or contact)";
  }
  return "?";
}

const char* TaskSpaceMapping::stateText(State s) {
  switch (s) {
    case State::kDisabled:
      return "disabled";
    case State::kAligning:
      return "aligning";
    case State::kFollowing:
      return "following";
    case State::kClutched:
      return "clutched";
    case State::kCannotFollow:
      return "cannot follow";
  }
  return "?";
}

Eigen::Quaterniond TaskSpaceMapping::mappedOrientation(const Eigen::Quaterniond& master) const {
  const Eigen::Quaterniond qm = config_.registration_rotation * master;  // R q_m
  if (config_.orientation == OrientationMode::kAbsolute) {
    // (R q_m) q_off, q_off = (R q_m0)^-1 q_s0: the handle's orientation, with the small offset
    // of the engage (alignment bounds it).
    return qm * (master_anchor_q_.conjugate() * slave_anchor_q_);
  }
  // q_s0 (q_m0^-1 q_m): the handle's rotation since the engage, in its own frame, applied in the
  // tool's.
  return slave_anchor_q_ * (master_anchor_q_.conjugate() * qm);
}

TaskSpaceMapping::Pose TaskSpaceMapping::mapped(const Inputs& in) const {
  Pose p;
  const Eigen::Vector3d pm = config_.registration_rotation * in.master.position_m;  // + t cancels
  p.position_m = slave_anchor_m_ + scale_ * (pm - master_anchor_m_);
  p.orientation = mappedOrientation(in.master.orientation.normalized());
  return p;
}

void TaskSpaceMapping::anchor(const Inputs& in) {
  master_anchor_m_ = config_.registration_rotation * in.master.position_m;
  // The anchor in the box's unclamped coordinates, so that the boxed target starts exactly on
  // the slave's tool even inside a soft band (else it would step by up to the band's width).
  for (int i = 0; i < 3; ++i) {
    slave_anchor_m_(i) = unboxed(in.slave.position_m(i), config_.workspace_min_m(i),
                                 config_.workspace_max_m(i), config_.workspace_soft_m);
  }
  master_anchor_q_ = config_.registration_rotation * in.master.orientation.normalized();
  slave_anchor_q_ = in.slave.orientation.normalized();
  scale_ = in.position_scale;
  holding_ = false;
  since_engage_s_ = 0.0;
  unreachable_s_ = 0.0;
  out_.anchored = true;
}

void TaskSpaceMapping::rescale(const Inputs& in) {
  // p = p_s0 + k R (p_m - p_m0) with the anchor moved to this tick's (R p_m, p): the target is
  // where it was, and moves at the new scale from here. Anchoring on the measured tool instead
  // (as an engage does) would step the target by the tracking error, and the command with it.
  const Eigen::Vector3d pm = config_.registration_rotation * in.master.position_m;
  slave_anchor_m_ += scale_ * (pm - master_anchor_m_);
  master_anchor_m_ = pm;
  scale_ = in.position_scale;
  out_.anchored = true;
}

void TaskSpaceMapping::holdSlave(const Inputs& in) {
  // Latched on entering a hold (disabled, aligning, the clutch): a target re-taken from every
  // measurement would hold nothing, and the slave would drift wherever it is pushed.
  if (holding_) return;
  holding_ = true;
  out_.target.position_m = in.slave.position_m;
  out_.target.orientation = in.slave.orientation.normalized();
}

const TaskSpaceMapping::Output& TaskSpaceMapping::step(const Inputs& in) {
  const Config& c = config_;
  if (!finite(in.master.position_m) || !finite(in.master.orientation) ||
      !finite(in.slave.position_m) || !finite(in.slave.orientation) ||
      !finite(in.master_velocity_m_per_s) || !finite(in.slave_force_N) ||
      !std::isfinite(in.position_scale) || !(in.position_scale > 0.0)) {
    return out_;  // hold: the last target and state
  }
  out_.anchored = false;
  out_.target_velocity_m_per_s.setZero();
  out_.workspace_force_N.setZero();
  out_.follow_error_force_N.setZero();
  out_.master_force_N.setZero();

  if (!in.enabled) {
    out_.state = State::kDisabled;
    out_.reason = Reason::kNotEnabled;
    holdSlave(in);
  } else {
    if (out_.state == State::kDisabled) out_.state = State::kAligning;
    switch (out_.state) {
      case State::kAligning: {
        const Eigen::Quaterniond qm = c.registration_rotation * in.master.orientation.normalized();
        const bool aligned =
            c.orientation == OrientationMode::kRelative ||
            rotationError(qm, in.slave.orientation.normalized()).norm() <= c.align_orientation_rad;
        const bool still = in.master_velocity_m_per_s.norm() <= c.align_speed_m_per_s;
        holdSlave(in);
        if (in.clutch) {
          out_.reason = Reason::kClutchHeld;
        } else if (!aligned) {
          out_.reason = Reason::kOrientationMisaligned;
        } else if (!still) {
          out_.reason = Reason::kMasterMoving;
        } else {
          anchor(in);
          out_.state = State::kFollowing;
        }
        break;
      }
      case State::kClutched:
        if (!in.clutch) {
          anchor(in);  // re-anchored on the slave's measured pose: nothing jumps
          out_.state = State::kFollowing;
        }
        break;
      case State::kFollowing:
      case State::kCannotFollow:
        if (in.clutch) {
          out_.state = State::kClutched;
          out_.reason = Reason::kClutchHeld;
          holdSlave(in);  // held from here until the clutch is released
        } else if (in.position_scale != scale_) {
          rescale(in);
        }
        break;
      case State::kDisabled:
        break;
    }
  }

  const bool following = out_.state == State::kFollowing || out_.state == State::kCannotFollow;
  if (following) {
    Pose target = mapped(in);
    // The workspace box: the target is clamped into it, the clamped-off part felt as a spring.
    Eigen::Vector3d clamped, slope;
    for (int i = 0; i < 3; ++i) {
      clamped(i) = boxed(target.position_m(i), c.workspace_min_m(i), c.workspace_max_m(i),
                         c.workspace_soft_m, slope(i));
    }
    const Eigen::Vector3d outside = target.position_m - clamped;  // slave frame
    target.position_m = clamped;
    // Held on a face (or slowed towards it) along an axis: its velocity so too.
    const Eigen::Vector3d v =
        (scale_ * (c.registration_rotation * in.master_velocity_m_per_s)).cwiseProduct(slope);
    out_.target_velocity_m_per_s = v;
    // A displacement d in the slave's frame is R^-1 d / scale at the master.
    const Eigen::Matrix3d to_master = c.registration_rotation.conjugate().toRotationMatrix();
    out_.workspace_force_N = -c.workspace_stiffness_N_per_m * (to_master * outside) / scale_;
    out_.target = target;

    // Cannot follow: the slave has stayed far from its target.
    const Eigen::Vector3d error = in.slave.position_m - out_.target.position_m;
    const double e = error.norm();
    unreachable_s_ = e > c.cannot_follow_m ? unreachable_s_ + c.dt_s : 0.0;
    if (out_.state == State::kFollowing && unreachable_s_ >= c.cannot_follow_s &&
        c.cannot_follow_s > 0.0) {
      out_.state = State::kCannotFollow;
    } else if (out_.state == State::kCannotFollow && e < 0.5 * c.cannot_follow_m) {
      out_.state = State::kFollowing;
    }
    out_.reason =
        out_.state == State::kCannotFollow ? Reason::kSlaveCannotReach : Reason::kFollowing;
    if (out_.state == State::kCannotFollow) {
      // The master feels where the slave actually is: a spring towards it.
      out_.follow_error_force_N = c.follow_error_stiffness_N_per_m * (to_master * error) / scale_;
    }

    // The slave's force, felt: its reaction, scaled, saturated keeping its direction, ramped in.
    since_engage_s_ += c.dt_s;
    const double ramp =
        c.force_ramp_s > 0.0 ? std::min(1.0, since_engage_s_ / c.force_ramp_s) : 1.0;
    const Eigen::Vector3d felt =
        saturated(-c.force_scale * (to_master * in.slave_force_N), c.max_force_N) * ramp;
    out_.master_force_N =
        saturated(felt + out_.workspace_force_N + out_.follow_error_force_N, c.max_force_N);
  }

  // No hemisphere flips: the target quaternion keeps the side of the last one.
  if (out_.target.orientation.dot(last_target_q_) < 0.0) {
    out_.target.orientation.coeffs() *= -1.0;
  }
  last_target_q_ = out_.target.orientation;
  out_.orientation_error_rad =
      rotationError(out_.target.orientation, in.slave.orientation.normalized()).norm();
  return out_;
}

}  // namespace teleop::core
