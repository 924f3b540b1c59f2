// SPDX-License-Identifier: Apache-2.0
// teleop::mujoco_device: the robot and its world simulated by MuJoCo (2.2) behind hw::Device.
// The model's joints are the axes, in order; the command is a generalised force per joint
// (N for a slide, N m for a hinge, added to qfrc_applied); MuJoCo steps at the model's own
// timestep, a whole number of which make one control period. Only this target sees MuJoCo.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "teleop/core/axes.hpp"
#include "teleop/core/sensor.hpp"
#include "teleop/core/world.hpp"
#include "teleop/hw/device.hpp"
#include "teleop/hw/side.hpp"

struct mjModel_;
struct mjData_;

namespace teleop::mujoco {

class MujocoDevice final : public hw::Device {
 public:
  using Result = hw::Result;
  using Reading = hw::Reading;

  /// The operator at the master (docs/manipulators.md "The MuJoCo device").
  struct Operator {
    enum class Kind {
      kJoint,  ///< axis i's human profile is a generalised force on joint i (as the linear plant)
      kForce,  ///< F = h_0(t) direction at the end-effector site; joints get J^T F
      kHand,   ///< a spring-damper from a target moving along direction to the end-effector site
    };
    Kind kind = Kind::kJoint;
    /// Per axis (kJoint); kForce uses axis 0's profile as the force's magnitude.
    std::vector<core::HumanForce::Config> human;
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< normalised at construction
    // kHand: target(t) = p0 + offset_m + direction amplitude_m sin(w t + phase), p0 the site's
    // initial position; F = K (target - p) - B p'.
    double stiffness_N_per_m = 0.0;
    double damping_Ns_per_m = 0.0;
    double amplitude_m = 0.0;
    double frequency_rad_per_s = 0.0;
    double phase_rad = 0.0;
    Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
    // kHand, turning the handle too: a rotational spring-damper from a target orientation
    // turned by turn_amplitude_rad sin(turn_frequency t) about turn_axis (world frame) from the
    // site's initial orientation, tau = K_r log(R_t R^T) - B_r w, at the site's body (J_r^T tau).
    // 0 stiffness: the hand only pushes (a force, as before).
    double turn_stiffness_Nm_per_rad = 0.0;
    double turn_damping_Nms_per_rad = 0.0;
    Eigen::Vector3d turn_axis = Eigen::Vector3d::UnitZ();  ///< normalised at construction
    double turn_amplitude_rad = 0.0;
    double turn_frequency_rad_per_s = 0.0;
    // kHand, a scripted path: path_offset_m[i] at path_time_s[i] (strictly increasing), linear
    // between, held before the first and after the last, added to the target above.
    std::vector<double> path_time_s;
    std::vector<Eigen::Vector3d> path_offset_m;
    /// Intervals [from, to) of the run in which the operator holds the device's clutch button
    /// (Reading::buttons, hw::kButtonClutch).
    std::vector<std::array<double, 2>> clutch_s;
  };

  /// A geom whose contacts follow an explicit compliant law instead of MuJoCo's constraint
  /// solver: MuJoCo detects them (penetration depth, normal, point), the device applies
  /// F = K depth + B depth' along the normal (never pulling), as core::Environment does.
  struct CompliantContact {
    std::string geom;
    double stiffness_N_per_m = 0.0;
    double damping_Ns_per_m = 0.0;
  };

  struct Config {
    hw::Side side = hw::Side::kMaster;
    std::string model_path;  ///< the MJCF file
    int axes = 1;            ///< expected joint count (the config's `axes`), checked
    double control_period_s = 0.001;
    std::vector<double> initial_position;  ///< per joint (m or rad); empty: the model's qpos0
    std::vector<double> initial_velocity;  ///< per joint; empty: at rest
    std::string end_effector_site;         ///< empty: no Cartesian truth
    Operator op;                           ///< master only
    std::vector<CompliantContact> compliant;
    /// While active, the device adds MuJoCo's bias force (qfrc_bias: gravity, Coriolis and
    /// centrifugal, at each sub-step's state) to the command, as a torque-controlled arm's own
    /// controller does in its gravity-compensated torque mode; the command is then what acts
    /// on top of that. Off: the command alone (the robot under gravity).
    bool compensate_bias = false;
    // Sensor and actuator realism, as the simulated device's (per axis; 0 = ideal).
    std::vector<double> encoder_resolution_m;
    std::vector<double> noise_stddev_m;
    std::uint64_t noise_seed = 1;
    int sample_delay_ticks = 0;
    std::vector<double> force_limit_N;
  };

  /// Loads and checks the model. Throws std::invalid_argument with one line naming the file
  /// and the problem: it does not load, a joint that is not a hinge or slide, a joint count other
  /// than `axes`, a period that is not a whole number of timesteps, RK4 (mj_step1/2 need Euler
  /// or implicit), an unknown site or geom, an operator that needs a site without one.
  explicit MujocoDevice(Config config);
  ~MujocoDevice() override;
  MujocoDevice(const MujocoDevice&) = delete;
  MujocoDevice& operator=(const MujocoDevice&) = delete;

  [[nodiscard]] int axes() const override { return axes_; }
  Result configure() override;
  Result activate() override;
  Result deactivate() override;
  /// Positions (through the sensor model), and as truth: q, q', true_force_N per joint
  /// (master: the operator's generalised force; slave: F_e = minus the contacts' generalised
  /// force on the robot) and, with an end-effector site, its position and the Cartesian force.
  Result read(double t_s, double dt_s, Reading& out) override;
  /// Holds the command over the period's sub-steps. A non-finite command is applied as 0 and
  /// reported as an error; so is a simulation MuJoCo had to reset (diverged).
  Result write(double t_s, double dt_s, const core::AxisVector& command_N) override;
  [[nodiscard]] std::uint64_t saturationCount() const override {
    return limit_ ? limit_->saturations() : 0;
  }

  [[nodiscard]] int substepsPerPeriod() const { return substeps_; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  using Jacobian = std::array<double, 3 * static_cast<std::size_t>(core::kMaxAxes)>;
  /// A point's translational Jacobian, 3 x n (n <= kMaxAxes: no allocation).
  using JacobianMatrix =
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, core::kMaxAxes>;
  void positionStage();  ///< mj_step1 at the current state, unless already done
  /// The operator's Cartesian force at time t (zero for kJoint) and its generalised force.
  void operatorForce(double t_s, Eigen::Vector3d& force_N, core::AxisVector& joint) const;
  /// The hand's scripted path offset at time t (zero without one).
  [[nodiscard]] Eigen::Vector3d pathOffset(double t_s) const;
  /// Explicit-law contacts at the current state: generalised force on the robot, and the
  /// Cartesian force the robot exerts on its environment.
  void compliantForce(core::AxisVector& joint, Eigen::Vector3d& on_environment_N) const;
  /// MuJoCo-solved contacts of the sub-step just taken (efc_force), the same two quantities.
  void solverContactForce(core::AxisVector& joint, Eigen::Vector3d& on_environment_N) const;
  /// mj_jac into the scratch buffer, viewed as 3 x n.
  [[nodiscard]] Eigen::Map<const JacobianMatrix> jacobian(int body, const double* point) const;
  [[nodiscard]] const double* sitePosition() const;
  [[nodiscard]] Eigen::Quaterniond siteOrientation() const;
  /// J^T f at `point` of `body` (world frame), added to `joint`.
  void addJacobianTranspose(int body, const double* point, const Eigen::Vector3d& f,
                            core::AxisVector& joint) const;
  void pointVelocity(int body, const double* point, Eigen::Vector3d& v) const;
  [[nodiscard]] bool diverged();
  /// A fatal MuJoCo error in the loop: the device is failed from then on, with this message.
  hw::Result mujocoFailed(const char* what, const char* message);

  Config config_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  int axes_ = 0;
  int substeps_ = 1;
  int site_ = -1;
  std::vector<int> compliant_geom_;               ///< geom id per CompliantContact
  std::vector<core::Environment> compliant_law_;  ///< its law, with the wall at depth 0
  std::vector<int> compliant_of_geom_;            ///< per geom: index into the above, -1
  std::vector<core::HumanForce> human_;
  Eigen::Vector3d hand_origin_m_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond hand_orientation_ = Eigen::Quaterniond::Identity();  ///< the site's, at start
  bool configured_ = false;
  bool active_ = false;
  bool failed_ = false;                 ///< MuJoCo reported a fatal error in the loop
  std::array<char, 640> error_text_{};  ///< its message (Result::message points here)
  bool stage1_fresh_ = false;           ///< mj_step1 has run on the current state
  int warnings_seen_ = 0;
  std::optional<core::SensorModel> sensor_;
  std::optional<core::ActuatorLimit> limit_;
  core::AxisVector truth_;
  core::AxisVector applied_;       ///< scratch: the generalised force of one sub-step
  core::AxisVector scratch_;       ///< scratch: one contribution to it
  core::AxisVector solver_joint_;  ///< solver contacts, generalised: the last period's mean
  Eigen::Vector3d solver_cartesian_N_ = Eigen::Vector3d::Zero();
  mutable Jacobian jacp_{};  ///< scratch for mj_jac (3 x nv, row-major)
  mutable Jacobian jacr_{};  ///< its rotational part (the hand's turn)
};

}  // namespace teleop::mujoco
