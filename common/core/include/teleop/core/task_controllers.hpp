// SPDX-License-Identifier: Apache-2.0
// The slave's law of eqs. (20)-(21) in task space (docs/task_space.md, issue 21): the tool, not
// the joints, is made the target impedance, coupled to a task-space target (the mapping's), with
// the joint-space observers' estimates as they are. Beside JointSlidingModeController, which it
// reduces to for a square, well-conditioned J with the tool's coordinates as the joints.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "teleop/core/dynamics.hpp"
#include "teleop/core/kinematics.hpp"

namespace teleop::core {

/// Per task row r (of the twist's six; the rows outside `task_rows` are not controlled), with
/// e = (x - x_t, the rotation vector of R R_t^T) the tool's error to its target:
///   target:  Lbar_r e_r'' + Bbar_r e_r' + Kbar_r e_r = -F_e,r                     (eq. 20's)
///   surface: s^ = e^' + integral(Lbar^-1 (Bbar e^' + Kbar e^ + F^_e))              (eq. 20)
///   reaching law s^' = -Kg sat(s^/eps) (eq. 42), made to hold through the model:
///     x''* = x_t'' - Lbar^-1 (Bbar e^' + Kbar e^ + F^_e) - Kg sat(s^/eps)
///     q''* = J# (x''* - J' q'^) + (I - J# J) q''_0                 (DampedLeastSquares J#)
///     u_s  = n(q^, q'^) + n_extra - M(q^) z2_s + M(q^) q''*                      (eq. 21's)
/// where F^_e = J#T tau^_e is the tool wrench the observer's torque estimate tau^_e = -M z2_s
/// balances (no force sensor), J' q' is the Jacobian's change over the last period times q'^,
/// and q''_0 = -k_p (q^ - q_posture) - k_d q'^ is a posture task in the null space (redundant
/// arms, or a position-only task). -M z2_s cancels the estimated external torque as eq. (21)'s
/// z2_s term does; the target impedance then yields to F^_e.
///
/// The contact law of the linear path (SlidingModeController::Contact, docs/stiff_contact.md) in
/// the translation rows, for stiff surfaces: engaged while |F^_e| passes force_on_N (released
/// below force_off_N once the target has withdrawn out of the surface along the contact normal
/// n), ramped in with the engagement g, it
///   1. makes the impedance yield to the equivalent force F~_e = F^_e - g Lbar Kg sat(s^/eps)
///      (the force the robust term rejects, added to the estimate): no filter lag in contact;
///   2. along n, turns the target into a spring to the target's position damped to ground:
///      Lbar x_n'' + (Bbar + b_c) x_n' + Kbar (x_n - x_t,n) = -F_e,n (the target's velocity and
///      acceleration no longer fed forward there, b_c taking the impact's energy). Across n the
///      target stays the free law's, so the tool follows the target along the surface (damped
///      to ground there it would lag by (Bbar + b_c) / Kbar times the sliding speed).
/// n is F^_e's direction at the touch; while the tool slides (faster than slip_speed_m_per_s) it
/// is F^_e less its component along the slip, low-passed at normal_rate_rad_per_s: friction
/// acts along the slip, so the rest is the surface's normal force (the force's own direction
/// leans by the friction angle, and a leaning n turns the sliding speed into a normal force).
/// The normal's filter is slow so that the velocity estimate's noise does not turn it.
class TaskSlidingModeController {
 public:
  using TaskVector = Eigen::Matrix<double, 6, 1>;

  struct Contact {
    bool enabled = false;
    double damping_Ns_per_m = 0.0;  ///< b_c at full engagement
    double force_on_N = 3.0;
    double force_off_N = 0.5;
    double engage_s = 0.002;
    double release_s = 0.05;
    double normal_rate_rad_per_s = 1.0;  ///< the contact normal's low-pass while sliding
    double slip_speed_m_per_s = 0.01;    ///< below this the tool is not taken to slide
  };

  struct Config {
    double dt_s = 0.001;
    unsigned task_rows = DampedLeastSquares::kFull;
    TaskVector mass = TaskVector::Ones();       ///< Lbar: kg (rows 0-2), kg m^2 (rows 3-5)
    TaskVector damping = TaskVector::Ones();    ///< Bbar: N s/m, N m s/rad
    TaskVector stiffness = TaskVector::Ones();  ///< Kbar: N/m, N m/rad
    double gain_Kg = 5.0;                       ///< per row, m/s^2 (rad/s^2)
    double boundary_layer_eps = 0.2;            ///< m/s (rad/s)
    DampedLeastSquares::Config dls;
    JointVector posture;              ///< q_posture (dof entries; empty: no posture task)
    double posture_stiffness = 25.0;  ///< k_p, 1/s^2
    double posture_damping = 10.0;    ///< k_d, 1/s
    Contact contact;
  };

  struct Target {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
    Twist twist = Twist::Zero();         ///< x_t' (v, w)
    Twist acceleration = Twist::Zero();  ///< x_t''
  };

  struct Inputs {
    JointVector position_hat;   ///< q^ (the model and the kinematics evaluated here)
    JointVector velocity_hat;   ///< q'^
    JointVector injection;      ///< z2_s
    JointVector env_force_hat;  ///< tau^_e = -M z2_s
    Target target;
  };

  struct Output {
    JointVector command;
    Twist error = Twist::Zero();             ///< e^ (m, rad)
    Twist error_rate = Twist::Zero();        ///< e^' (m/s, rad/s)
    Twist sliding_variable = Twist::Zero();  ///< s^
    Wrench force_hat = Wrench::Zero();       ///< F^_e (N, N m)
    double dls_damping = 0.0;                ///< lambda^2 of this tick
    double contact_engagement = 0.0;         ///< g in [0, 1] (0 when the contact law is off)
    Eigen::Vector3d contact_normal = Eigen::Vector3d::UnitZ();  ///< n (the last contact's)
  };

  /// Throws std::invalid_argument naming the bad field.
  TaskSlidingModeController(const Config& config, int dof);

  /// `model` (update()d) and `kinematics` (update()d) both at q^; `n_extra` the friction the
  /// model lacks. Computes u_s, then advances the surface integral by one period. Does not
  /// allocate or throw.
  void step(const DynamicsModel& model, const KinematicsModel& kinematics,
            const JointVector& n_extra, const Inputs& in, Output& out);

  [[nodiscard]] const Config& config() const { return config_; }
  [[nodiscard]] const Twist& integral() const { return integral_; }

 private:
  Config config_;
  int dof_;
  DampedLeastSquares dls_;
  TaskVector row_on_ = TaskVector::Zero();  ///< 1 on a task row, 0 off
  Twist integral_ = Twist::Zero();
  bool engaged_ = false;
  double engagement_ = 0.0;
  Eigen::Vector3d contact_normal_ = Eigen::Vector3d::UnitZ();  ///< n (the class comment)
  TaskJacobian previous_jacobian_;
  bool have_previous_ = false;
};

/// The master's side in task space: a desk device renders a force at its handle through J^T,
/// with the model's gravity and joint damping compensated and a Cartesian damper and spring:
///   u_m = n(q^, q'^) + f(q'^) + n_extra + J_a^T (F_render - Bbar x' - Kbar (x - x_home))
/// over the position rows, J_a the Jacobian's columns of the actuated joints (a sensed gimbal
/// is not driven: its commands are 0). Impedance-type rendering, as haptic devices' own SDKs do:
/// the device's inertia is not reshaped (eq. 18's mbar_m, which needs F^_h in task space, is
/// not done here), so the operator feels the handle's own light mass, the damper, the spring,
/// the master's own workspace box and F_render (the slave's scaled wrench, the slave's
/// workspace box, the spring to a slave that cannot follow: TaskSpaceMapping's master force).
class TaskImpedanceRenderer {
 public:
  struct Config {
    Eigen::Vector3d damping_Ns_per_m = Eigen::Vector3d::Constant(2.0);  ///< Bbar
    Eigen::Vector3d stiffness_N_per_m = Eigen::Vector3d::Zero();        ///< Kbar, to x_home
    Eigen::Vector3d home_m = Eigen::Vector3d::Zero();                   ///< x_home, base frame
    /// Which joints have an actuator (bit i: joint i); the others get no command.
    unsigned actuated = 0x3F;
    /// The master's own workspace box (its base frame): outside it the handle is pushed back by
    /// a spring, -K (x - clamp(x)), so the operator feels the device's range before its
    /// mechanical stops. The default box is unbounded.
    Eigen::Vector3d workspace_min_m = Eigen::Vector3d::Constant(-1e3);
    Eigen::Vector3d workspace_max_m = Eigen::Vector3d::Constant(1e3);
    double workspace_stiffness_N_per_m = 500.0;
  };

  /// Throws std::invalid_argument naming the bad field.
  TaskImpedanceRenderer(const Config& config, int dof);

  /// `model` and `kinematics` update()d at q^. Writes u_m. Does not allocate or throw.
  void command(const DynamicsModel& model, const KinematicsModel& kinematics,
               const JointVector& n_extra, const JointVector& velocity_hat,
               const Eigen::Vector3d& render_N, JointVector& command) const;

  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  int dof_;
};

}  // namespace teleop::core
