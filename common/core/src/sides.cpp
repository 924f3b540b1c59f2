// SPDX-License-Identifier: Apache-2.0
#include "teleop/core/sides.hpp"

#include <stdexcept>
#include <string>

namespace teleop::core {
namespace {

/// Checks the axis count and the per-axis blocks; returns the axis count (for initialisers).
int checkAxes(int axes, std::size_t blocks, const char* who) {
  if (axes < 1 || axes > kMaxAxes) {
    throw std::invalid_argument(std::string(who) + ": axes must be in [1, " +
                                std::to_string(kMaxAxes) + "], got " + std::to_string(axes));
  }
  if (blocks != static_cast<std::size_t>(axes)) {
    throw std::invalid_argument(std::string(who) + ": expected " + std::to_string(axes) +
                                " per-axis blocks, got " + std::to_string(blocks));
  }
  return axes;
}

bool measurementOk(const AxisVector& measured, int axes) {
  return measured.size() == axes && measured.allFinite();
}

void resizeAll(int axes, std::initializer_list<AxisVector*> vectors) {
  for (AxisVector* v : vectors) *v = zeroAxes(axes);
}

/// Both sides' restartObserversAt: every axis's observer restarts at its measurement with the
/// given velocity, and no previous command is integrated. Ignored for a bad measurement.
void restartObservers(std::vector<SlidingModeObserver>& observers, int axes,
                      const AxisVector& measured_position_m, const AxisVector& velocity_m_per_s,
                      AxisVector& last_command_N) {
  if (!measurementOk(measured_position_m, axes) || !measurementOk(velocity_m_per_s, axes)) return;
  for (int i = 0; i < axes; ++i) {
    observers[static_cast<std::size_t>(i)].restartAt(measured_position_m[i], velocity_m_per_s[i]);
  }
  last_command_N.setZero();
}

/// The energy tank (PassivityPort): the master's target damper goes through the channel. Its
/// controller realises the target without it (eq. 18 with bbar_m = 0) and MasterSide renders
/// bbar_m x^m2 as part of the channel's force, which eq. (18) turns into the same command; the
/// slave's law is unchanged.
ImpedanceController::Config withoutChannelDamping(ImpedanceController::Config c, bool tank) {
  if (tank) c.desired.damping_Ns_per_m = 0.0;
  return c;
}
const SlidingModeController::Config& withoutChannelDamping(const SlidingModeController::Config& c,
                                                           bool /*tank*/) {
  return c;
}

}  // namespace

template <class Controller>
SideBase<Controller>::SideBase(const Config& config, const char* who)
    : config_(config),
      limit_(config.command_limit_N, checkAxes(config.axes, config.axis.size(), who)) {
  observers_.reserve(config.axis.size());
  controllers_.reserve(config.axis.size());
  ports_.reserve(config.axis.size());
  PassivityPort::Config port = config.passivity;
  port.dt_s = config.control_period_s;
  waves_.reserve(config.axis.size());
  wave_ = !config.axis.empty() && config.axis.front().wave.enabled;
  for (const AxisConfig& a : config.axis) {
    observers_.emplace_back(a.observer);
    controllers_.emplace_back(withoutChannelDamping(a.controller, port.tank));
    ports_.emplace_back(port);
    if (a.wave.enabled != wave_) {
      throw std::invalid_argument(std::string(who) + ": the wave scheme is on some axes only");
    }
    WavePort::Config w = a.wave;
    w.dt_s = config.control_period_s;
    waves_.emplace_back(w);
  }
  last_command_N_ = zeroAxes(config.axes);
  if (!config.make_dynamics) return;
  model_ = config.make_dynamics();
  if (!model_ || model_->dof() != config.axes) {
    throw std::invalid_argument(std::string(who) + ": the dynamics model has " +
                                std::to_string(model_ ? model_->dof() : 0) + " joints, axes is " +
                                std::to_string(config.axes));
  }
  JointSpaceObserver::Config oc;
  for (const AxisConfig& a : config.axis) oc.joint.push_back(a.observer);
  oc.evaluation = config.model_evaluation;
  oc.friction = config.model_friction;
  joint_observer_ = std::make_unique<JointSpaceObserver>(oc, *model_);
}

template <class Controller>
void SideBase<Controller>::restartObserversAt(const AxisVector& measured_position_m) {
  restartObserversAt(measured_position_m, zeroAxes(config_.axes));
}

template <class Controller>
void SideBase<Controller>::restartObserversAt(const AxisVector& measured_position_m,
                                              const AxisVector& velocity_m_per_s) {
  restartObservers(observers_, config_.axes, measured_position_m, velocity_m_per_s,
                   last_command_N_);
  if (joint_observer_ && measurementOk(measured_position_m, config_.axes) &&
      measurementOk(velocity_m_per_s, config_.axes)) {
    joint_observer_->restartAt(measured_position_m, velocity_m_per_s);
  }
}

template <class Controller>
void SideBase<Controller>::receivePeerEnergies(const AxisVector& energy_in_J) {
  if (energy_in_J.size() != config_.axes) return;
  for (int i = 0; i < config_.axes; ++i) {
    ports_[static_cast<std::size_t>(i)].receivePeer(energy_in_J[i]);
  }
}

template <class Controller>
void SideBase<Controller>::setAppliedCommand(const AxisVector& applied_N) {
  if (applied_N.size() == config_.axes && applied_N.allFinite()) last_command_N_ = applied_N;
}

MasterSide::Result MasterSide::Result::zeros(int axes) {
  Result r;
  r.command_N = zeroAxes(axes);
  r.to_slave = MasterToSlave::zeros(axes);
  resizeAll(axes, {&r.telemetry.position_hat_m, &r.telemetry.velocity_hat_m_per_s,
                   &r.telemetry.human_force_hat_N, &r.telemetry.env_force_hat_delayed_N,
                   &r.telemetry.command_N, &r.telemetry.energy_in_J, &r.telemetry.energy_out_J,
                   &r.telemetry.energy_margin_J});
  return r;
}

SlaveSide::Result SlaveSide::Result::zeros(int axes) {
  Result r;
  r.command_N = zeroAxes(axes);
  r.to_master = SlaveToMaster::zeros(axes);
  resizeAll(axes,
            {&r.telemetry.position_hat_m, &r.telemetry.velocity_hat_m_per_s,
             &r.telemetry.env_force_hat_N, &r.telemetry.command_N, &r.telemetry.sliding_variable,
             &r.telemetry.position_error_m, &r.telemetry.master_position_hat_delayed_m,
             &r.telemetry.energy_in_J, &r.telemetry.energy_out_J, &r.telemetry.energy_margin_J});
  return r;
}

template class SideBase<ImpedanceController>;
template class SideBase<SlidingModeController>;

namespace {

/// The ports' energies into a side's telemetry and its outgoing sample.
template <class Telemetry>
void publishEnergies(const std::vector<PassivityPort>& ports, Telemetry& t, AxisVector& sent) {
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const PassivityPort::Energies& e = ports[i].energies();
    const auto k = static_cast<Eigen::Index>(i);
    t.energy_in_J[k] = e.in_J;
    t.energy_out_J[k] = e.out_J;
    t.energy_margin_J[k] = e.margin_J;
    sent[k] = e.in_J;
  }
}

/// The per-axis controller blocks of a side's config, for the joint-space controllers.
template <class AxisConfigs>
auto controllerConfigs(const AxisConfigs& axis) {
  std::vector<decltype(axis.front().controller)> blocks;
  for (const auto& a : axis) blocks.push_back(a.controller);
  return blocks;
}

}  // namespace

MasterSide::MasterSide(const Config& config) : SideBase(config, "MasterSide") {
  if (model_) {
    joint_controller_ = std::make_unique<JointImpedanceController>(controllerConfigs(config.axis));
  }
  initTask();
  // The energy tank's damper through the channel (withoutChannelDamping): the linear path only.
  channel_damping_Ns_per_m_.assign(config.axis.size(), 0.0);
  if (config.passivity.tank) {
    if (model_ || kinematics_) {
      throw std::invalid_argument("MasterSide: the energy tank is implemented on the linear path");
    }
    for (std::size_t i = 0; i < config.axis.size(); ++i) {
      channel_damping_Ns_per_m_[i] = config.axis[i].controller.desired.damping_Ns_per_m;
    }
  }
}

SlaveSide::SlaveSide(const Config& config) : SideBase(config, "SlaveSide") {
  if (model_) {
    joint_controller_ =
        std::make_unique<JointSlidingModeController>(controllerConfigs(config.axis));
  }
  initTask();
}

// Both paths end in the same per-axis bookkeeping: the limited command (which the observer
// integrates next period) and what is published and logged.

double MasterSide::render(int i, double position_m, double velocity_m_per_s, double fe_d_N) {
  return ports_[static_cast<std::size_t>(i)].masterStep(position_m, velocity_m_per_s, fe_d_N);
}

void MasterSide::emitAxis(int i, double u, double position_m, double velocity_m_per_s,
                          double human_force_N, double injection_m_per_s2, double fe_d_N,
                          Result& out) {
  u = limit_.apply(i, u);
  last_command_N_[i] = u;
  out.command_N[i] = u;
  out.to_slave.position_hat_m[i] = position_m;
  out.to_slave.velocity_hat_m_per_s[i] = velocity_m_per_s;
  out.to_slave.human_force_hat_N[i] = human_force_N;  // F^_h = m z2, eq. (36)
  out.to_slave.injection_m_per_s2[i] = injection_m_per_s2;
  out.to_slave.env_force_hat_echo_N[i] = fe_d_N;
  out.telemetry.position_hat_m[i] = position_m;
  out.telemetry.velocity_hat_m_per_s[i] = velocity_m_per_s;
  out.telemetry.human_force_hat_N[i] = human_force_N;
  out.telemetry.env_force_hat_delayed_N[i] = fe_d_N;
  out.telemetry.command_N[i] = u;
}

StepStatus MasterSide::step(std::uint64_t tick, const AxisVector& measured_position_m,
                            const SlaveToMaster& from_slave, Result& out) {
  const int n = config_.axes;
  const bool measured = begin(measured_position_m, out);
  out.telemetry.tick = tick;
  if (!measured) return StepStatus::kRejectedMeasurement;
  const bool peer = from_slave.valid && from_slave.env_force_hat_N.size() == n;
  if (peer) receivePeerEnergies(from_slave.energy_in_J);
  if (kinematics_) {
    stepTask(measured_position_m, from_slave, peer, out);
  } else if (joint_controller_) {
    stepJoint(measured_position_m, from_slave, peer, out);
  } else {
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const SlidingModeObserver::Output est =
          observers_[ui].step(measured_position_m[i], last_command_N_[i]);
      // F^_e^d (or the wave's F_m), and under the energy tank the target damper, through the
      // port's passivity controller (unchanged when it is off)
      const double damper_N = channel_damping_Ns_per_m_[ui] * est.velocity_m_per_s;
      const double rendered_N =
          render(i, measured_position_m[i], est.velocity_m_per_s,
                 channelForce(i, est.velocity_m_per_s, from_slave, peer, out) + damper_N);
      const double u = controllers_[ui].command(est.position_m, est.velocity_m_per_s,
                                                est.unknown_input_N, rendered_N);  // eq. (18)
      // Published and echoed: the environment's part, F^_e^d after the port's controller (the
      // damper is the master's own target, as without the tank).
      emitAxis(i, u, est.position_m, est.velocity_m_per_s, est.unknown_input_N,
               est.injection_m_per_s2, rendered_N - damper_N, out);
    }
  }
  publishEnergies(ports_, out.telemetry, out.to_slave.energy_in_J);
  out.to_slave.valid = true;
  out.to_slave.seq = tick;
  out.to_slave.stamp_s = static_cast<double>(tick) * config_.control_period_s;
  out.to_slave.echo_valid = peer;
  out.to_slave.echo_seq = peer ? from_slave.seq : 0;
  out.to_slave.echo_stamp_ns = peer ? from_slave.wire_stamp_ns : 0;
  out.to_slave.echo_arrival_ns = peer ? from_slave.arrival_ns : 0;
  out.telemetry.peer_valid = peer;
  return StepStatus::kOk;
}

void MasterSide::stepJoint(const AxisVector& measured_position_m, const SlaveToMaster& from_slave,
                           bool peer, Result& out) {
  const int n = config_.axes;
  const JointSpaceObserver::Output& est =
      joint_observer_->step(measured_position_m, last_command_N_);
  JointVector fe_d(n);  // tau^_e^d, or the wave's
  for (int i = 0; i < n; ++i) {
    fe_d[i] = render(i, measured_position_m[i], est.velocity[i],
                     channelForce(i, est.velocity[i], from_slave, peer, out));
  }
  // The controller's model terms at the estimates (x^1, x^2), as eq. (18) uses them.
  model_->update(est.position, est.velocity);
  JointVector u(n);
  joint_controller_->command(*model_, joint_observer_->frictionForce(est.velocity), est.position,
                             est.velocity, est.unknown_input, fe_d, u);
  for (int i = 0; i < n; ++i) {
    emitAxis(i, u[i], est.position[i], est.velocity[i], est.unknown_input[i], est.injection[i],
             fe_d[i], out);
  }
}

double MasterSide::channelForce(int i, double velocity_m_per_s, const SlaveToMaster& from_slave,
                                bool peer, Result& out) {
  if (!wave_) return peer ? from_slave.env_force_hat_N[i] : 0.0;
  const WavePort::MasterOutput w = waves_[static_cast<std::size_t>(i)].masterStep(
      velocity_m_per_s, peer ? from_slave.wave[i] : 0.0, peer);
  out.to_slave.wave[i] = w.wave;
  return w.force_N;
}

PassivityPort::Reference SlaveSide::reference(int i, double position_d_m, double velocity_d_m_per_s,
                                              double fe_N, double slave_position_m,
                                              double slave_velocity_m_per_s,
                                              const MasterToSlave& from_master, bool peer,
                                              Result& out) {
  if (wave_) {
    // The wave's reference in place of x^m1^d, x^m2^d; the port's effort is the coupling's
    // force F_s, the channel's own (WavePort), with the coupling the slave's law has now
    // (the contact law moves its damper to ground as it engages: scheme wave_contact).
    const auto ui = static_cast<std::size_t>(i);
    const SlidingModeController::ReferenceCoupling c = controllers_[ui].referenceCoupling();
    const WavePort::SlaveOutput w = waves_[ui].slaveStep(
        peer ? from_master.wave[i] : 0.0, peer, slave_position_m, slave_velocity_m_per_s,
        position_d_m, {c.stiffness_N_per_m, c.damping_Ns_per_m});
    out.to_master.wave[i] = w.wave;
    position_d_m = w.position_m;
    velocity_d_m_per_s = w.velocity_m_per_s;
    fe_N = w.force_N;
  }
  return ports_[static_cast<std::size_t>(i)].slaveStep(position_d_m, velocity_d_m_per_s, fe_N);
}

void SlaveSide::emitAxis(int i, double u, double position_m, double velocity_m_per_s, double fe_N,
                         double sliding_variable, double position_error_m,
                         double master_position_d_m, Result& out) {
  u = limit_.apply(i, u);
  last_command_N_[i] = u;
  out.command_N[i] = u;
  out.to_master.env_force_hat_N[i] = fe_N;
  out.to_master.position_hat_m[i] = position_m;
  out.to_master.velocity_hat_m_per_s[i] = velocity_m_per_s;
  out.telemetry.position_hat_m[i] = position_m;
  out.telemetry.velocity_hat_m_per_s[i] = velocity_m_per_s;
  out.telemetry.env_force_hat_N[i] = fe_N;
  out.telemetry.command_N[i] = u;
  out.telemetry.sliding_variable[i] = sliding_variable;
  out.telemetry.position_error_m[i] = position_error_m;
  out.telemetry.master_position_hat_delayed_m[i] = master_position_d_m;
}

StepStatus SlaveSide::step(std::uint64_t tick, const AxisVector& measured_position_m,
                           const MasterToSlave& from_master, Result& out) {
  const int n = config_.axes;
  const bool measured = begin(measured_position_m, out);
  out.telemetry.tick = tick;
  if (!measured) return StepStatus::kRejectedMeasurement;
  const bool peer = from_master.valid && from_master.position_hat_m.size() == n;
  if (peer) receivePeerEnergies(from_master.energy_in_J);
  if (kinematics_) {
    stepTask(measured_position_m, from_master, peer, out);
  } else if (joint_controller_) {
    stepJoint(measured_position_m, from_master, peer, out);
  } else {
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const SlidingModeObserver::Output est =
          observers_[ui].step(measured_position_m[i], last_command_N_[i]);
      SlidingModeController::Inputs in;
      in.slave_position_hat_m = est.position_m;
      in.slave_velocity_hat_m_per_s = est.velocity_m_per_s;
      in.env_force_hat_N = -est.unknown_input_N;  // F^_e = -m_s z2_s, eq. (36)
      in.slave_injection_m_per_s2 = est.injection_m_per_s2;
      if (peer) {
        in.master_position_hat_d_m = from_master.position_hat_m[i];
        in.master_velocity_hat_d_m_per_s = from_master.velocity_hat_m_per_s[i];
        if (!wave_) {  // the paper's feed-forward of the master's acceleration, eq. (21)
          in.human_force_hat_d_N = from_master.human_force_hat_N[i];
          in.master_injection_d_m_per_s2 = from_master.injection_m_per_s2[i];
          in.env_force_hat_dd_N =
              from_master.echo_valid ? from_master.env_force_hat_echo_N[i] : 0.0;
        }
      }
      // x^m1^d, x^m2^d (or the wave's) through the port's passivity controller (unchanged
      // when it is off)
      const PassivityPort::Reference ref = reference(
          i, in.master_position_hat_d_m, in.master_velocity_hat_d_m_per_s, in.env_force_hat_N,
          est.position_m, est.velocity_m_per_s, from_master, peer, out);
      in.master_position_hat_d_m = ref.position_m;
      in.master_velocity_hat_d_m_per_s = ref.velocity_m_per_s;
      const SlidingModeController::Output ctl = controllers_[ui].step(in);
      emitAxis(i, ctl.command_N, est.position_m, est.velocity_m_per_s, in.env_force_hat_N,
               ctl.sliding_variable, ctl.position_error_m, in.master_position_hat_d_m, out);
    }
  }
  publishEnergies(ports_, out.telemetry, out.to_master.energy_in_J);
  out.to_master.echo_valid = peer;
  out.to_master.echo_seq = peer ? from_master.seq : 0;
  out.to_master.echo_stamp_ns = peer ? from_master.wire_stamp_ns : 0;
  out.to_master.echo_arrival_ns = peer ? from_master.arrival_ns : 0;
  out.to_master.valid = true;
  out.to_master.seq = tick;
  out.to_master.stamp_s = static_cast<double>(tick) * config_.control_period_s;
  out.telemetry.peer_valid = peer;
  return StepStatus::kOk;
}

void SlaveSide::stepJoint(const AxisVector& measured_position_m, const MasterToSlave& from_master,
                          bool peer, Result& out) {
  const int n = config_.axes;
  const JointSpaceObserver::Output& est =
      joint_observer_->step(measured_position_m, last_command_N_);
  const JointVector zeros = zeroAxes(n);
  JointSlidingModeController::Inputs in;
  in.slave_position_hat = est.position;
  in.slave_velocity_hat = est.velocity;
  in.env_force_hat = -est.unknown_input;  // tau^_e = -M_s z2_s, eq. (36)
  in.slave_injection = est.injection;
  in.master_position_hat_d = peer ? from_master.position_hat_m : zeros;
  in.master_velocity_hat_d = peer ? from_master.velocity_hat_m_per_s : zeros;
  const bool feed_forward = peer && !wave_;  // eq. (21)'s, not under the wave scheme
  in.human_force_hat_d = feed_forward ? from_master.human_force_hat_N : zeros;
  in.env_force_hat_dd =
      feed_forward && from_master.echo_valid ? from_master.env_force_hat_echo_N : zeros;
  for (int i = 0; i < n; ++i) {
    const PassivityPort::Reference ref =
        reference(i, in.master_position_hat_d[i], in.master_velocity_hat_d[i], in.env_force_hat[i],
                  est.position[i], est.velocity[i], from_master, peer, out);
    in.master_position_hat_d[i] = ref.position_m;
    in.master_velocity_hat_d[i] = ref.velocity_m_per_s;
  }
  model_->update(est.position, est.velocity);  // the law's model terms at the estimates
  JointSlidingModeController::Output ctl;
  joint_controller_->step(*model_, joint_observer_->frictionForce(est.velocity), in, ctl);
  for (int i = 0; i < n; ++i) {
    emitAxis(i, ctl.command[i], est.position[i], est.velocity[i], in.env_force_hat[i],
             ctl.sliding_variable[i], ctl.position_error[i], in.master_position_hat_d[i], out);
  }
}

}  // namespace teleop::core
