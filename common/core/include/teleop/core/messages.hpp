// SPDX-License-Identifier: Apache-2.0
// What crosses the link each control period (ARCHITECTURE.md "What crosses the link").
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "teleop/core/axes.hpp"

namespace teleop::core {

/// The task-space path's part of a master sample (docs/task_space.md): the master's tool in its
/// own base frame, from its model at the observer's q^, and the operator's controls. `valid` is
/// false on the joint-space path (and then nothing here is read).
struct MasterTool {
  bool valid = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_m_per_s = Eigen::Vector3d::Zero();
  /// The operator wants the slave to follow (false: hold; the slave holds its pose).
  bool enabled = false;
  bool clutch = false;          ///< the clutch is held: the slave holds, the master is free
  double position_scale = 1.0;  ///< slave motion per master motion (a change re-anchors)
};

/// The task-space path's part of a slave sample: what the slave's mapping decided (its follow
/// state and why) and the force the master is to render, already in the master's frame and
/// scaled (core::TaskSpaceMapping::Output::master_force_N); the slave's tool and its wrench
/// estimate, its base frame, for display and the recording.
struct SlaveTool {
  bool valid = false;
  Eigen::Vector3d render_force_N = Eigen::Vector3d::Zero();
  std::uint8_t follow_state = 0;  ///< TaskSpaceMapping::State
  std::uint8_t reason = 0;        ///< TaskSpaceMapping::Reason
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();  ///< the mapped target
  Eigen::Matrix<double, 6, 1> wrench_hat = Eigen::Matrix<double, 6, 1>::Zero();  ///< N, N m
};

/// Master -> slave. `valid` is false until a sample has been received; the receiver then uses
/// zeros for every field (documented behaviour before the first sample).
struct MasterToSlave {
  bool valid = false;
  std::uint64_t seq = 0;            ///< the master's tick
  double stamp_s = 0.0;             ///< the sender's clock (simulated time in the in-process run)
  AxisVector position_hat_m;        ///< x^m1
  AxisVector velocity_hat_m_per_s;  ///< x^m2
  AxisVector human_force_hat_N;     ///< F^_h
  AxisVector injection_m_per_s2;    ///< z2_m, the master's second equivalent injection
  AxisVector env_force_hat_echo_N;  ///< the F^_e the master used at this tick (-> F^_e^dd)
  std::uint64_t echo_seq = 0;       ///< sequence number of that slave sample
  bool echo_valid = false;          ///< false while the master has received nothing
  /// The master port's cumulative input energy, J (PassivityPort): the slave's observer keeps
  /// the largest it receives.
  AxisVector energy_in_J;
  // The on-wire clock exchange (ClockEstimator), in ns of the clocks the runtime stamps with;
  // 0 where nothing stamps (the in-process run, lock-step):
  std::int64_t wire_stamp_ns = 0;    ///< received: the sender's stamp of this sample
  std::int64_t arrival_ns = 0;       ///< received: its network arrival on the receiver's clock
  std::int64_t echo_stamp_ns = 0;    ///< sent: the stamp of the slave sample echoed above
  std::int64_t echo_arrival_ns = 0;  ///< sent: when that sample arrived here
  /// The wave u_m the master sends under `scheme: wave` (WavePort; 0 otherwise), sqrt(W).
  AxisVector wave;
  MasterTool tool;

  static MasterToSlave zeros(int axes);
};

/// Slave -> master.
struct SlaveToMaster {
  bool valid = false;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  AxisVector env_force_hat_N;       ///< F^_e
  AxisVector position_hat_m;        ///< x^s1, for display
  AxisVector velocity_hat_m_per_s;  ///< x^s2, for display
  AxisVector energy_in_J;           ///< the slave port's cumulative input energy, J
  // The on-wire clock exchange, as in MasterToSlave: the master sample this one echoes.
  std::uint64_t echo_seq = 0;
  bool echo_valid = false;
  std::int64_t wire_stamp_ns = 0;
  std::int64_t arrival_ns = 0;
  std::int64_t echo_stamp_ns = 0;
  std::int64_t echo_arrival_ns = 0;
  /// The wave v_s the slave sends under `scheme: wave` (0 otherwise), sqrt(W).
  AxisVector wave;
  SlaveTool tool;

  static SlaveToMaster zeros(int axes);
};

inline MasterToSlave MasterToSlave::zeros(int axes) {
  MasterToSlave m;
  m.position_hat_m = zeroAxes(axes);
  m.velocity_hat_m_per_s = zeroAxes(axes);
  m.human_force_hat_N = zeroAxes(axes);
  m.injection_m_per_s2 = zeroAxes(axes);
  m.env_force_hat_echo_N = zeroAxes(axes);
  m.energy_in_J = zeroAxes(axes);
  m.wave = zeroAxes(axes);
  return m;
}

inline SlaveToMaster SlaveToMaster::zeros(int axes) {
  SlaveToMaster s;
  s.env_force_hat_N = zeroAxes(axes);
  s.position_hat_m = zeroAxes(axes);
  s.velocity_hat_m_per_s = zeroAxes(axes);
  s.energy_in_J = zeroAxes(axes);
  s.wave = zeroAxes(axes);
  return s;
}

}  // namespace teleop::core
