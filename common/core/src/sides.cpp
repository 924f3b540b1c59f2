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

}  // namespace

template <class Controller>
SideBase<Controller>::SideBase(const Config& config, const char* who)
    : config_(config),
      limit_(config.command_limit_N, checkAxes(config.axes, config.axis.size(), who)) {
  observers_.reserve(config.axis.size());
  controllers_.reserve(config.axis.size());
  for (const AxisConfig& a : config.axis) {
    observers_.emplace_back(a.observer);
    controllers_.emplace_back(a.controller);
  }
  last_command_N_ = zeroAxes(config.axes);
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
                   &r.telemetry.command_N});
  return r;
}

SlaveSide::Result SlaveSide::Result::zeros(int axes) {
  Result r;
  r.command_N = zeroAxes(axes);
  r.to_master = SlaveToMaster::zeros(axes);
  resizeAll(axes,
            {&r.telemetry.position_hat_m, &r.telemetry.velocity_hat_m_per_s,
             &r.telemetry.env_force_hat_N, &r.telemetry.command_N, &r.telemetry.sliding_variable,
             &r.telemetry.position_error_m, &r.telemetry.master_position_hat_delayed_m});
  return r;
}

template class SideBase<ImpedanceController>;
template class SideBase<SlidingModeController>;

StepStatus MasterSide::step(std::uint64_t tick, const AxisVector& measured_position_m,
                            const SlaveToMaster& from_slave, Result& out) {
  const int n = config_.axes;
  const bool measured = begin(measured_position_m, out);
  out.telemetry.tick = tick;
  if (!measured) return StepStatus::kRejectedMeasurement;
  const bool peer = from_slave.valid && from_slave.env_force_hat_N.size() == n;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const SlidingModeObserver::Output est =
        observers_[ui].step(measured_position_m[i], last_command_N_[i]);
    const double fe_d = peer ? from_slave.env_force_hat_N[i] : 0.0;  // F^_e^d
    const double u = limit_.apply(i, controllers_[ui].command(est.position_m, est.velocity_m_per_s,
                                                              est.unknown_input_N, fe_d));  // (18)
    last_command_N_[i] = u;
    out.command_N[i] = u;
    out.to_slave.position_hat_m[i] = est.position_m;
    out.to_slave.velocity_hat_m_per_s[i] = est.velocity_m_per_s;
    out.to_slave.human_force_hat_N[i] = est.unknown_input_N;  // F^_h = m z2, eq. (36)
    out.to_slave.injection_m_per_s2[i] = est.injection_m_per_s2;
    out.to_slave.env_force_hat_echo_N[i] = fe_d;
    out.telemetry.position_hat_m[i] = est.position_m;
    out.telemetry.velocity_hat_m_per_s[i] = est.velocity_m_per_s;
    out.telemetry.human_force_hat_N[i] = est.unknown_input_N;
    out.telemetry.env_force_hat_delayed_N[i] = fe_d;
    out.telemetry.command_N[i] = u;
  }
  out.to_slave.valid = true;
  out.to_slave.seq = tick;
  out.to_slave.stamp_s = static_cast<double>(tick) * config_.control_period_s;
  out.to_slave.echo_valid = peer;
  out.to_slave.echo_seq = peer ? from_slave.seq : 0;
  out.telemetry.peer_valid = peer;
  return StepStatus::kOk;
}

StepStatus SlaveSide::step(std::uint64_t tick, const AxisVector& measured_position_m,
                           const MasterToSlave& from_master, Result& out) {
  const int n = config_.axes;
  const bool measured = begin(measured_position_m, out);
  out.telemetry.tick = tick;
  if (!measured) return StepStatus::kRejectedMeasurement;
  const bool peer = from_master.valid && from_master.position_hat_m.size() == n;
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
      in.human_force_hat_d_N = from_master.human_force_hat_N[i];
      in.master_injection_d_m_per_s2 = from_master.injection_m_per_s2[i];
      in.env_force_hat_dd_N = from_master.echo_valid ? from_master.env_force_hat_echo_N[i] : 0.0;
    }
    const SlidingModeController::Output ctl = controllers_[ui].step(in);
    const double u = limit_.apply(i, ctl.command_N);
    last_command_N_[i] = u;
    out.command_N[i] = u;
    out.to_master.env_force_hat_N[i] = in.env_force_hat_N;
    out.to_master.position_hat_m[i] = est.position_m;
    out.to_master.velocity_hat_m_per_s[i] = est.velocity_m_per_s;
    out.telemetry.position_hat_m[i] = est.position_m;
    out.telemetry.velocity_hat_m_per_s[i] = est.velocity_m_per_s;
    out.telemetry.env_force_hat_N[i] = in.env_force_hat_N;
    out.telemetry.command_N[i] = u;
    out.telemetry.sliding_variable[i] = ctl.sliding_variable;
    out.telemetry.position_error_m[i] = ctl.position_error_m;
    out.telemetry.master_position_hat_delayed_m[i] = in.master_position_hat_d_m;
  }
  out.to_master.valid = true;
  out.to_master.seq = tick;
  out.to_master.stamp_s = static_cast<double>(tick) * config_.control_period_s;
  out.telemetry.peer_valid = peer;
  return StepStatus::kOk;
}

}  // namespace teleop::core
