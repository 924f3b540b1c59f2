// SPDX-License-Identifier: Apache-2.0
// Task-space mapping between dissimilar devices (docs/task_space.md, issue 21): where the slave's
// tool should be, given the master's tool, the operator's clutch and the pair's registration and
// scale; and the follow state machine that decides when the slave follows at all. Pure math, one
// call per period, no allocation, no throw in step().
//
// The mapping (the da Vinci Research Kit's, with Force Dimension's and sai2's refinements):
//   registration: a master base-frame vector v is R v in the slave's base frame, a position p
//     is R p + t (from the config);
//   translation, relative to an anchor taken at every engage (clutch-in, the end of aligning):
//     p_target = p_s0 + scale R (p_m - p_m0), where p_m0 is the master's tool and p_s0 the
//     slave's *measured* tool at the anchor, so nothing jumps at the engage; a scale change
//     while following moves the anchor to the current master and target instead (the target
//     continues, at the new scale; the orientation's anchor is kept);
//   orientation, `kAbsolute`: q_target = (R q_m) q_offset with the offset q_offset =
//     (R q_m0)^-1 q_s0 captured at the anchor (the tool turns as the handle does, in the slave's
//     frame); `kRelative`: q_target = (R dq R^-1) q_s0 with dq = q_m q_m0^-1, the handle's rotation
//     since the anchor applied to the slave's tool. Both are q_s0 at the anchor, and the target
//     quaternion keeps the hemisphere of the last one (no sign flips);
//   a workspace box on the slave's side: the target is clamped into it (softly, within
//     `workspace_soft_m` of a face), and the master feels the clamped-off part as a spring
//     (`workspace_force_N`, in the master's frame);
//   the force the master renders is the slave's wrench estimate times force_scale, saturated in
//     magnitude keeping its direction, and ramped in over `force_ramp_s` after each engage.
//
// The follow state machine:
//   kDisabled    the pair is not enabled: the target holds the slave's measured pose, as it was
//                when the hold began (a hold re-taken from every measurement holds nothing);
//   kAligning    enabled, waiting until the master's orientation, mapped, is within
//                `align_orientation_rad` of the slave's (absolute orientation only; relative
//                needs no alignment) and the master is still (speed below `align_speed_m_per_s`);
//   kFollowing   the target follows the master as above;
//   kClutched    the operator holds the clutch: the target holds the slave's measured pose at the
//                clutch, the master is free; releasing it re-anchors and follows;
//   kCannotFollow following, but the slave's measured tool has stayed more than
//                `cannot_follow_m` from its target for `cannot_follow_s` (a joint limit, the
//                workspace, a wall): reported, and the master feels a spring to where the slave
//                actually is (`follow_error_force_N`); it follows again once the error is back
//                under half that distance.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

namespace teleop::core {

class TaskSpaceMapping {
 public:
  enum class State : std::uint8_t {
    kDisabled = 0,
    kAligning = 1,
    kFollowing = 2,
    kClutched = 3,
    kCannotFollow = 4
  };
  enum class OrientationMode : std::uint8_t { kAbsolute, kRelative };
  /// Why the pair is where it is (what an operator's display says).
  enum class Reason : std::uint8_t {
    kNotEnabled,
    kOrientationMisaligned,
    kMasterMoving,
    kFollowing,
    kClutchHeld,
    kSlaveCannotReach
  };

  struct Config {
    double dt_s = 0.001;
    double position_scale = 1.0;  ///< slave motion per master motion (0.5: 2:1 into the slave)
    double force_scale = 1.0;     ///< master force per slave force
    Eigen::Quaterniond registration_rotation = Eigen::Quaterniond::Identity();  ///< R
    Eigen::Vector3d registration_offset_m = Eigen::Vector3d::Zero();            ///< t
    OrientationMode orientation = OrientationMode::kAbsolute;
    double align_orientation_rad = 0.1;
    double align_speed_m_per_s = 0.02;
    /// The slave's workspace box (its base frame); the target never leaves it.
    Eigen::Vector3d workspace_min_m = Eigen::Vector3d::Constant(-1e3);
    Eigen::Vector3d workspace_max_m = Eigen::Vector3d::Constant(1e3);
    double workspace_stiffness_N_per_m = 500.0;  ///< the box felt at the master
    /// The soft band inside each face, m (0: a hard clamp). Within it the target approaches the
    /// face exponentially, p' = face -+ d exp(-|p - knee| / d) past the knee d inside the face,
    /// so it slows to the face instead of stopping at it and the tool, which cannot stop at
    /// once, does not overshoot it (a hard clamp let it out by its braking distance). The
    /// target's velocity is scaled by the same slope; the master feels p - p'.
    double workspace_soft_m = 0.0;
    double max_force_N = 20.0;  ///< |rendered force| at most this
    double force_ramp_s = 0.5;  ///< after each engage
    double cannot_follow_m = 0.01;
    double cannot_follow_s = 0.2;
    double follow_error_stiffness_N_per_m = 200.0;  ///< the spring to the slave, felt
  };

  struct Pose {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  };

  struct Inputs {
    bool enabled = false;
    bool clutch = false;  ///< held by the operator
    Pose master;          ///< the master's tool, its base frame
    Eigen::Vector3d master_velocity_m_per_s = Eigen::Vector3d::Zero();
    Pose slave;                                               ///< the slave's measured tool
    Eigen::Vector3d slave_force_N = Eigen::Vector3d::Zero();  ///< its wrench estimate (force)
    double position_scale = 1.0;  ///< the operator's current scale (a change re-anchors)
  };

  struct Output {
    State state = State::kDisabled;
    Reason reason = Reason::kNotEnabled;
    Pose target;  ///< where the slave's tool should be
    /// How fast it moves (slave frame): scale R x'_m while following, none along an axis the box
    /// holds it on or while the slave holds. A law that feeds it forward stops at the box.
    Eigen::Vector3d target_velocity_m_per_s = Eigen::Vector3d::Zero();
    double orientation_error_rad = 0.0;  ///< between the target and the slave's tool
    /// What the master renders, its frame: the slave's force times force_scale (saturated,
    /// ramped), the workspace box and, when it cannot follow, the spring to the slave.
    Eigen::Vector3d master_force_N = Eigen::Vector3d::Zero();
    Eigen::Vector3d workspace_force_N = Eigen::Vector3d::Zero();
    Eigen::Vector3d follow_error_force_N = Eigen::Vector3d::Zero();
    bool anchored = false;  ///< this tick took a new anchor
  };

  /// Throws std::invalid_argument naming the bad field.
  explicit TaskSpaceMapping(const Config& config);

  /// One period. Does not allocate or throw; non-finite inputs leave the state as it was and
  /// hold the last target.
  const Output& step(const Inputs& in);

  [[nodiscard]] const Output& output() const { return out_; }
  [[nodiscard]] const Config& config() const { return config_; }
  static const char* reasonText(Reason r);
  static const char* stateText(State s);

 private:
  void anchor(const Inputs& in);
  void rescale(const Inputs& in);
  [[nodiscard]] Pose mapped(const Inputs& in) const;
  [[nodiscard]] Eigen::Quaterniond mappedOrientation(const Eigen::Quaterniond& master) const;
  void holdSlave(const Inputs& in);

  Config config_;
  Output out_;
  Eigen::Vector3d master_anchor_m_ = Eigen::Vector3d::Zero();  ///< slave frame, registered
  Eigen::Vector3d slave_anchor_m_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond master_anchor_q_ = Eigen::Quaterniond::Identity();  ///< registered
  Eigen::Quaterniond slave_anchor_q_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond last_target_q_ = Eigen::Quaterniond::Identity();
  double scale_ = 1.0;
  double since_engage_s_ = 0.0;
  double unreachable_s_ = 0.0;
  bool holding_ = false;  ///< the target is latched on the slave's pose (holdSlave)
};

}  // namespace teleop::core
