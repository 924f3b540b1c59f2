// SPDX-License-Identifier: Apache-2.0
// The hardware interface: what a node needs from a haptic device or a robot, in the spirit of
// ros2_control's SystemInterface. Only positions are measured (the paper's point): velocity and
// force come from the observer. Ground truth is optional and only for telemetry.
#pragma once

#include <cstdint>

#include "teleop/core/axes.hpp"

namespace teleop::hw {

/// Outcome of a lifecycle call or a per-tick read/write.
enum class Status {
  kOk,
  kError,       ///< this call failed; the node goes to its safe state and reports `message`
  kDeactivate,  ///< the device asks to be deactivated (e.g. its own e-stop)
};

struct Result {
  Status status = Status::kOk;
  /// A static or device-owned string (no allocation in the loop); empty when ok.
  const char* message = "";

  [[nodiscard]] bool ok() const { return status == Status::kOk; }
  static Result success() { return {}; }
  static Result error(const char* why) { return {Status::kError, why}; }
};

/// One tick's measurement. Vectors are sized to axes() by the device.
/// Reading::buttons: the bit a held clutch sets.
inline constexpr std::uint32_t kButtonClutch = 1u << 0;

struct Reading {
  core::AxisVector position_m;
  /// Ground truth when the device knows it (a simulation); false for real hardware, in which
  /// case the fields below are left at zero and telemetry marks them unknown.
  bool truth_known = false;
  core::AxisVector true_position_m;  ///< differs from position_m with sensor effects
  core::AxisVector true_velocity_m_per_s;
  core::AxisVector true_force_N;  ///< the external force: F_h at the master, F_e at the slave
  /// Cartesian truth, for a device that knows its end effector (the MuJoCo device with an
  /// `end_effector` site); false otherwise, and the two vectors are then left at zero.
  bool cartesian_known = false;
  Eigen::Vector3d end_effector_m = Eigen::Vector3d::Zero();  ///< world frame
  /// World frame. Master: the operator's force on the end effector (its J^T F is true_force_N;
  /// zero when the operator acts on the joints directly).
  /// Slave: the contact force the robot exerts on its environment (sum over its contacts), so
  /// that pressing into a wall along +x gives a positive x, as F_e does.
  Eigen::Vector3d cartesian_force_N = Eigen::Vector3d::Zero();
  /// The device's buttons, one bit each (a haptic device's stylus buttons; 0 for a device with
  /// none). kButtonClutch held: the task-space path's clutch (docs/task_space.md).
  std::uint32_t buttons = 0;

  /// Sizes (and zeroes) the per-axis vectors unless they already have `axes` entries: a device
  /// calls it first in read(), so that only the first read of a fresh Reading sizes anything.
  void sizeTo(int axes) {
    if (position_m.size() == axes) return;
    for (core::AxisVector* v :
         {&position_m, &true_position_m, &true_velocity_m_per_s, &true_force_N}) {
      *v = core::zeroAxes(axes);
    }
  }
};

/// Lifecycle: constructed -> configure() -> activate() -> {read(), write()}* -> deactivate().
/// read() is valid once configured; write() moves the device only while active: commands sent
/// while inactive are ignored (the device is passive), never queued.
class Device {
 public:
  virtual ~Device() = default;

  [[nodiscard]] virtual int axes() const = 0;
  virtual Result configure() = 0;
  virtual Result activate() = 0;
  virtual Result deactivate() = 0;
  /// The state at time t_s (the start of the control period of length dt_s).
  virtual Result read(double t_s, double dt_s, Reading& out) = 0;
  /// Applies `command_N` over [t_s, t_s + dt_s).
  virtual Result write(double t_s, double dt_s, const core::AxisVector& command_N) = 0;
  /// Commands clipped at the actuator's force limit so far (reported in telemetry).
  [[nodiscard]] virtual std::uint64_t saturationCount() const { return 0; }
};

}  // namespace teleop::hw
