// SPDX-License-Identifier: Apache-2.0
// The task-space path of MasterSide and SlaveSide (docs/task_space.md): the joint-space observers
// as on the rigid_body path, the tool from the side's kinematics, and the task-space law in place
// of the joint-space one. The per-axis bookkeeping (the command limit, the outgoing joint state,
// the telemetry) is the joint path's.
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "teleop/core/sides.hpp"

namespace teleop::core {
namespace {

/// The side's kinematics, checked against its axis count (`who` names the side). Either side's
/// config (SideBase<...>::Config).
template <class Config>
std::unique_ptr<KinematicsModel> makeKinematics(const Config& c, const char* who) {
  if (!c.make_dynamics) {
    throw std::invalid_argument(std::string(who) +
                                ": the task-space path needs the rigid_body dynamics model");
  }
  if (!c.axis.empty() && c.axis.front().wave.enabled) {
    throw std::invalid_argument(std::string(who) + ": the task-space path has no wave scheme");
  }
  std::unique_ptr<KinematicsModel> k = c.task_space.make_kinematics();
  if (!k || k->dof() != c.axes) {
    throw std::invalid_argument(std::string(who) + ": the kinematics model has " +
                                std::to_string(k ? k->dof() : 0) + " joints, axes is " +
                                std::to_string(c.axes));
  }
  return k;
}

}  // namespace

void MasterSide::initTask() {
  if (!config_.task_space.make_kinematics) return;
  kinematics_ = makeKinematics(config_, "MasterSide");
  renderer_ = std::make_unique<TaskImpedanceRenderer>(config_.task_space.renderer, config_.axes);
  const double scale = config_.task_space.position_scale;
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    throw std::invalid_argument("MasterSide: task_space.position_scale must be finite and > 0");
  }
  controls_.enabled = config_.task_space.start_enabled;
  controls_.position_scale = scale;
}

void MasterSide::setControls(const Controls& controls) {
  controls_.enabled = controls.enabled;
  controls_.clutch = controls.clutch;
  if (std::isfinite(controls.position_scale) && controls.position_scale > 0.0) {
    controls_.position_scale = controls.position_scale;
  }
}

void MasterSide::stepTask(const AxisVector& measured_position_m, const SlaveToMaster& from_slave,
                          bool peer, Result& out) {
  const int n = config_.axes;
  const JointSpaceObserver::Output& est =
      joint_observer_->step(measured_position_m, last_command_N_);
  model_->update(est.position, est.velocity);
  kinematics_->update(est.position);
  const SlaveTool& s = from_slave.tool;
  const bool tool = peer && s.valid && s.render_force_N.allFinite();
  const Eigen::Vector3d render_N = tool ? s.render_force_N : Eigen::Vector3d::Zero();
  JointVector u(n);
  renderer_->command(*model_, *kinematics_, joint_observer_->frictionForce(est.velocity),
                     est.velocity, render_N, u);
  // The rendered force as joint torques (J_v^T F), for the per-axis telemetry's F^_e^d.
  const JointVector rendered = kinematics_->jacobian().topRows<3>().transpose() * render_N;
  for (int i = 0; i < n; ++i) {
    emitAxis(i, u[i], est.position[i], est.velocity[i], est.unknown_input[i], est.injection[i],
             rendered[i], out);
  }
  MasterTool& m = out.to_slave.tool;
  m.valid = true;
  m.position_m = kinematics_->toolPosition_m();
  m.orientation = kinematics_->toolOrientation();
  m.velocity_m_per_s = kinematics_->jacobian().topRows<3>() * est.velocity;
  m.enabled = controls_.enabled;
  m.clutch = controls_.clutch;
  m.position_scale = controls_.position_scale;
  out.telemetry.task_space = true;
  out.telemetry.tool_position_m = m.position_m;
  out.telemetry.tool_orientation = m.orientation;
  out.telemetry.render_force_N = render_N;
  out.telemetry.clutch = controls_.clutch;
  out.telemetry.follow_state = tool ? s.follow_state : 0;
  out.telemetry.follow_reason = tool ? s.reason : 0;
}

void SlaveSide::initTask() {
  if (!config_.task_space.make_kinematics) return;
  kinematics_ = makeKinematics(config_, "SlaveSide");
  measured_kinematics_ = makeKinematics(config_, "SlaveSide");
  TaskSlidingModeController::Config law = config_.task_space.law;
  law.dt_s = config_.control_period_s;
  law_ = std::make_unique<TaskSlidingModeController>(law, config_.axes);
  TaskSpaceMapping::Config map = config_.task_space.mapping;
  map.dt_s = config_.control_period_s;
  mapping_ = std::make_unique<TaskSpaceMapping>(map);
  law_out_.command = zeroAxes(config_.axes);
}

void SlaveSide::stepTask(const AxisVector& measured_position_m, const MasterToSlave& from_master,
                         bool peer, Result& out) {
  const int n = config_.axes;
  const JointSpaceObserver::Output& est =
      joint_observer_->step(measured_position_m, last_command_N_);
  model_->update(est.position, est.velocity);
  kinematics_->update(est.position);                  // the law's: at q^
  measured_kinematics_->update(measured_position_m);  // the mapping's: where the tool is
  const MasterTool& m = from_master.tool;
  const bool tool = peer && m.valid;
  TaskSpaceMapping::Inputs mi;
  mi.enabled = tool && m.enabled;
  mi.clutch = tool && m.clutch;
  if (tool) {
    mi.master.position_m = m.position_m;
    mi.master.orientation = m.orientation;
    mi.master_velocity_m_per_s = m.velocity_m_per_s;
    mi.position_scale = m.position_scale;
  } else {
    mi.position_scale = mapping_->config().position_scale;
  }
  mi.slave.position_m = measured_kinematics_->toolPosition_m();
  mi.slave.orientation = measured_kinematics_->toolOrientation();
  mi.slave_force_N = law_out_.force_hat.head<3>();  // the last period's estimate
  const TaskSpaceMapping::Output& mo = mapping_->step(mi);

  TaskSlidingModeController::Inputs li;
  li.position_hat = est.position;
  li.velocity_hat = est.velocity;
  li.injection = est.injection;
  li.env_force_hat = -est.unknown_input;  // tau^_e = -M_s z2_s, eq. (36)
  li.target.position_m = mo.target.position_m;
  li.target.orientation = mo.target.orientation;
  // The mapping's target velocity (a target differenced tick to tick carries the observer's
  // ripple times the rate).
  li.target.twist.head<3>() = mo.target_velocity_m_per_s;
  law_->step(*model_, *kinematics_, joint_observer_->frictionForce(est.velocity), li, law_out_);
  for (int i = 0; i < n; ++i) {
    // No per-joint surface or error on this path: the tool's are in the task telemetry.
    emitAxis(i, law_out_.command[i], est.position[i], est.velocity[i], li.env_force_hat[i], 0.0,
             0.0, peer ? from_master.position_hat_m[i] : 0.0, out);
  }
  SlaveTool& s = out.to_master.tool;
  s.valid = true;
  s.render_force_N = mo.master_force_N;
  s.follow_state = static_cast<std::uint8_t>(mo.state);
  s.reason = static_cast<std::uint8_t>(mo.reason);
  s.position_m = mi.slave.position_m;
  s.orientation = mi.slave.orientation;
  s.target_m = mo.target.position_m;
  s.wrench_hat = law_out_.force_hat;
  Telemetry& t = out.telemetry;
  t.task_space = true;
  t.tool_target_m = mo.target.position_m;
  t.tool_position_m = mi.slave.position_m;
  t.tool_orientation = mi.slave.orientation;
  t.tool_rotation_error_rad = mo.orientation_error_rad;
  t.wrench_hat = law_out_.force_hat;
  t.follow_state = s.follow_state;
  t.reason = s.reason;
  t.clutch = mi.clutch;
}

}  // namespace teleop::core
