// SPDX-License-Identifier: Apache-2.0
// One control period of each side: the code the in-process run and the DDS nodes share.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "teleop/core/axes.hpp"
#include "teleop/core/dynamics.hpp"
#include "teleop/core/impedance_controller.hpp"
#include "teleop/core/joint_controllers.hpp"
#include "teleop/core/joint_observer.hpp"
#include "teleop/core/messages.hpp"
#include "teleop/core/passivity.hpp"
#include "teleop/core/sensor.hpp"
#include "teleop/core/sliding_mode_controller.hpp"
#include "teleop/core/sliding_mode_observer.hpp"
#include "teleop/core/task_controllers.hpp"
#include "teleop/core/task_mapping.hpp"
#include "teleop/core/wave.hpp"

namespace teleop::core {

/// What a side's step did. The loop never throws: a bad measurement is reported, not raised.
enum class StepStatus {
  kOk,
  /// The measurement had the wrong axis count or a non-finite value: the observers were not
  /// advanced and the command is zero (no actuation) for this tick.
  kRejectedMeasurement,
};

/// What both sides share: per-axis observers and controllers, the command limit, the last
/// command (which the observers integrate), and how they restart. `Controller` is the side's
/// law (ImpedanceController or SlidingModeController).
template <class Controller>
class SideBase {
 public:
  struct AxisConfig {
    SlidingModeObserver::Config observer;
    typename Controller::Config controller;
    /// `scheme: wave`: the channel carries wave variables at this axis (WavePort; its
    /// `enabled` switches it). The master renders F_m in place of F^_e^d, the slave tracks the
    /// wave's x_sd in place of x^m1^d, without the paper's feed-forward terms.
    WavePort::Config wave;
  };
  struct Config {
    int axes = 1;
    double control_period_s = 0.001;
    std::vector<AxisConfig> axis;  ///< exactly `axes` entries
    /// |u| <= limit per axis, applied to the command before it leaves the side (so the
    /// observer integrates the command actually sent); empty or 0: unlimited. Clipped commands
    /// are counted (saturations()).
    std::vector<double> command_limit_N;
    /// The rigid_body path (docs/manipulators.md): makes this side's dynamics model (called
    /// once, at construction). Then the observer and the controller are the joint-space ones
    /// over all axes at once (JointSpaceObserver, JointImpedanceController /
    /// JointSlidingModeController) and the per-axis plant m, b, k are not used. Empty: the
    /// per-axis linear path of eqs. (14)-(21), unchanged.
    std::function<std::unique_ptr<DynamicsModel>()> make_dynamics;
    ModelEvaluation model_evaluation = ModelEvaluation::kPerPeriod;
    /// Friction the model adds to the dynamics model's own (rigid_body path only).
    JointFriction model_friction;
    /// The passivity layer at this side's port of the channel, per axis (PassivityPort): the
    /// observer always runs; its controller acts only when `passivity.controller`.
    PassivityPort::Config passivity;
    /// The task-space path (docs/task_space.md): with `make_kinematics` (which needs
    /// make_dynamics), the channel carries the tool, not the joints. The observers stay the
    /// joint-space ones; the master renders through TaskImpedanceRenderer, the slave maps the
    /// master's tool (TaskSpaceMapping: it has its own measured pose without delay, so an
    /// anchor never jumps) and runs TaskSlidingModeController. Per-axis passivity ports and
    /// waves are not used on this path.
    struct TaskSpace {
      /// The tool of this side's model (called at construction; the slave calls it twice: one
      /// at q^ for the law, one at the measured q for the mapping).
      std::function<std::unique_ptr<KinematicsModel>()> make_kinematics;
      TaskImpedanceRenderer::Config renderer;  ///< the master's
      TaskSlidingModeController::Config law;   ///< the slave's (dt_s: the control period)
      TaskSpaceMapping::Config mapping;        ///< the slave's (dt_s: the control period)
      /// The master's controls before any operator command: following enabled, the scale.
      bool start_enabled = true;
      double position_scale = 1.0;
    };
    TaskSpace task_space;
  };

  /// A node joining a peer that is already running starts its observers on its first
  /// measurement, at rest (SlidingModeObserver::restartAt), with no previous command; after a
  /// gap in the measurements they restart moving at the velocity the gap implies. Ignored for
  /// a bad measurement. Does not allocate.
  void restartObserversAt(const AxisVector& measured_position_m);
  void restartObserversAt(const AxisVector& measured_position_m,
                          const AxisVector& velocity_m_per_s);

  /// The device did not apply the command this side computed last (a failed write): the
  /// observer integrates `applied_N` over that period instead. Does not allocate.
  void setAppliedCommand(const AxisVector& applied_N);

  [[nodiscard]] int axes() const { return config_.axes; }
  [[nodiscard]] const Config& config() const { return config_; }
  [[nodiscard]] const SlidingModeObserver& observer(int axis) const {
    return observers_[static_cast<std::size_t>(axis)];
  }
  /// The rigid_body path's observer and model; null on the linear path.
  [[nodiscard]] const JointSpaceObserver* jointObserver() const { return joint_observer_.get(); }
  [[nodiscard]] const DynamicsModel* dynamics() const { return model_.get(); }
  /// Commands clipped at command_limit_N so far (one per axis and tick).
  [[nodiscard]] std::uint64_t saturations() const { return limit_.saturations(); }
  [[nodiscard]] const PassivityPort& port(int axis) const {
    return ports_[static_cast<std::size_t>(axis)];
  }

 protected:
  /// Throws std::invalid_argument for a bad axis count or a bad per-axis block (`who` names
  /// the side in the message).
  SideBase(const Config& config, const char* who);

  /// The start of a step: sizes `out` on the first call; false (and a zero command, none
  /// integrated next) for a measurement with the wrong axis count or a non-finite value.
  template <class Result>
  bool begin(const AxisVector& measured_position_m, Result& out) {
    if (out.command_N.size() != config_.axes) out = Result::zeros(config_.axes);
    if (measured_position_m.size() == config_.axes && measured_position_m.allFinite()) {
      return true;
    }
    out.command_N.setZero();
    out.telemetry.command_N.setZero();
    last_command_N_.setZero();
    return false;
  }

  /// The peer's input energies, per axis, into the ports' observers (any order, any age).
  void receivePeerEnergies(const AxisVector& energy_in_J);

  Config config_;
  ActuatorLimit limit_;
  std::vector<SlidingModeObserver> observers_;
  std::vector<Controller> controllers_;
  std::vector<PassivityPort> ports_;
  std::vector<WavePort> waves_;
  bool wave_ = false;  ///< every axis's wave port is enabled (checked at construction)
  AxisVector last_command_N_;
  // rigid_body path (on the heap: the observer keeps a reference to the model).
  std::unique_ptr<DynamicsModel> model_;
  std::unique_ptr<JointSpaceObserver> joint_observer_;
};

/// The master (operator) side: observer -> impedance controller (eq. 18), per axis.
class MasterSide : public SideBase<ImpedanceController> {
 public:
  /// What this side knows at one tick (no ground truth: that comes from the device).
  struct Telemetry {
    std::uint64_t tick = 0;
    AxisVector position_hat_m;
    AxisVector velocity_hat_m_per_s;
    AxisVector human_force_hat_N;        ///< F^_h
    AxisVector env_force_hat_delayed_N;  ///< F^_e^d, the reflected force
    AxisVector command_N;                ///< u_m
    /// The master port's passivity observer (PassivityPort::Energies), J.
    AxisVector energy_in_J, energy_out_J, energy_margin_J;
    bool peer_valid = false;
    /// Task space: the tool (base frame, at q^), the controls sent and the force rendered.
    bool task_space = false;
    Eigen::Vector3d tool_position_m = Eigen::Vector3d::Zero();
    Eigen::Quaterniond tool_orientation = Eigen::Quaterniond::Identity();
    Eigen::Vector3d render_force_N = Eigen::Vector3d::Zero();
    bool clutch = false;
    std::uint8_t follow_state = 0;   ///< the slave's, as last received
    std::uint8_t follow_reason = 0;  ///< and why
  };

  /// The operator's controls on the task-space path (a device button, the command topic).
  struct Controls {
    bool enabled = true;
    bool clutch = false;
    double position_scale = 1.0;
  };

  struct Result {
    AxisVector command_N;
    MasterToSlave to_slave;
    Telemetry telemetry;
    /// Every vector sized to `axes` and zeroed (what a tick that never stepped reports).
    static Result zeros(int axes);
  };

  /// Throws std::invalid_argument for a bad axis count or a bad per-axis block.
  explicit MasterSide(const Config& config);

  /// One control period: the observer integrates the period that ended with
  /// `measured_position_m` (under the previous command), then the controller computes the next
  /// command from the estimates and the delayed slave sample. Does not allocate or throw.
  /// A peer sample that is not valid (nothing received yet) or has the wrong axis count counts
  /// as zeros.
  [[nodiscard]] StepStatus step(std::uint64_t tick, const AxisVector& measured_position_m,
                                const SlaveToMaster& from_slave, Result& out);

  /// Task space: the controls the next steps send (non-finite or non-positive scales are
  /// ignored). Does not allocate.
  void setControls(const Controls& controls);
  [[nodiscard]] const Controls& controls() const { return controls_; }
  [[nodiscard]] bool taskSpace() const { return kinematics_ != nullptr; }

 private:
  void stepJoint(const AxisVector& measured_position_m, const SlaveToMaster& from_slave, bool peer,
                 Result& out);
  void initTask();
  void stepTask(const AxisVector& measured_position_m, const SlaveToMaster& from_slave, bool peer,
                Result& out);
  void emitAxis(int i, double u, double position_m, double velocity_m_per_s, double human_force_N,
                double injection_m_per_s2, double fe_d_N, Result& out);
  /// The force to render for axis i from the slave's (PassivityPort::masterStep).
  double render(int i, double position_m, double velocity_m_per_s, double fe_d_N);
  /// What the channel gives axis i to render: F^_e^d, or under the wave scheme the wave's
  /// F_m (the wave it sends goes into `out`).
  double channelForce(int i, double velocity_m_per_s, const SlaveToMaster& from_slave, bool peer,
                      Result& out);

  std::unique_ptr<JointImpedanceController> joint_controller_;
  // task space
  std::unique_ptr<KinematicsModel> kinematics_;
  std::unique_ptr<TaskImpedanceRenderer> renderer_;
  /// Per axis: the target damper rendered through the channel under the energy tank
  /// (bbar_m; 0 otherwise). Sized at construction.
  std::vector<double> channel_damping_Ns_per_m_;
  Controls controls_;
};

/// The slave (robot) side: observer -> sliding-mode controller (eqs. 20-21), per axis.
class SlaveSide : public SideBase<SlidingModeController> {
 public:
  struct Telemetry {
    std::uint64_t tick = 0;
    AxisVector position_hat_m;
    AxisVector velocity_hat_m_per_s;
    AxisVector env_force_hat_N;                ///< F^_e
    AxisVector command_N;                      ///< u_s
    AxisVector sliding_variable;               ///< s^
    AxisVector position_error_m;               ///< e^r1 = x^s1 - x^m1^d
    AxisVector master_position_hat_delayed_m;  ///< x^m1^d, the reference (after the
                                               ///< passivity controller, if any)
    /// The slave port's passivity observer, J.
    AxisVector energy_in_J, energy_out_J, energy_margin_J;
    bool peer_valid = false;
    /// Task space (docs/task_space.md): the mapped target and the measured tool (base frame),
    /// the angle between their orientations, the wrench estimate F^_e (N, N m), the follow
    /// state and why, and whether the master's clutch is held.
    bool task_space = false;
    Eigen::Vector3d tool_target_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d tool_position_m = Eigen::Vector3d::Zero();
    Eigen::Quaterniond tool_orientation = Eigen::Quaterniond::Identity();
    double tool_rotation_error_rad = 0.0;
    Eigen::Matrix<double, 6, 1> wrench_hat = Eigen::Matrix<double, 6, 1>::Zero();
    std::uint8_t follow_state = 0;  ///< TaskSpaceMapping::State
    std::uint8_t reason = 0;        ///< TaskSpaceMapping::Reason
    bool clutch = false;
  };

  struct Result {
    AxisVector command_N;
    SlaveToMaster to_master;
    Telemetry telemetry;
    static Result zeros(int axes);
  };

  explicit SlaveSide(const Config& config);

  /// As MasterSide::step, with the sliding-mode controller.
  [[nodiscard]] StepStatus step(std::uint64_t tick, const AxisVector& measured_position_m,
                                const MasterToSlave& from_master, Result& out);

  [[nodiscard]] bool taskSpace() const { return kinematics_ != nullptr; }
  /// The task-space mapping (null on the joint-space path).
  [[nodiscard]] const TaskSpaceMapping* mapping() const { return mapping_.get(); }

 private:
  void stepJoint(const AxisVector& measured_position_m, const MasterToSlave& from_master, bool peer,
                 Result& out);
  void initTask();
  void stepTask(const AxisVector& measured_position_m, const MasterToSlave& from_master, bool peer,
                Result& out);
  void emitAxis(int i, double u, double position_m, double velocity_m_per_s, double fe_N,
                double sliding_variable, double position_error_m, double master_position_d_m,
                Result& out);
  /// The reference axis i tracks: x^m1^d, x^m2^d (or under the wave scheme the wave's, the
  /// wave it sends into `out`), through PassivityPort::slaveStep.
  PassivityPort::Reference reference(int i, double position_d_m, double velocity_d_m_per_s,
                                     double fe_N, double slave_position_m,
                                     double slave_velocity_m_per_s,
                                     const MasterToSlave& from_master, bool peer, Result& out);

  std::unique_ptr<JointSlidingModeController> joint_controller_;
  // task space: the tool at q^ (the law's) and at the measured q (the mapping's)
  std::unique_ptr<KinematicsModel> kinematics_;
  std::unique_ptr<KinematicsModel> measured_kinematics_;
  std::unique_ptr<TaskSlidingModeController> law_;
  std::unique_ptr<TaskSpaceMapping> mapping_;
  TaskSlidingModeController::Output law_out_;
};

extern template class SideBase<ImpedanceController>;
extern template class SideBase<SlidingModeController>;

}  // namespace teleop::core
