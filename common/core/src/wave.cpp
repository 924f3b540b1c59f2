// SPDX-License-Identifier: Apache-2.0
#include "teleop/core/wave.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("WavePort: ") + what);
}

}  // namespace

WavePort::WavePort(const Config& config) : config_(config) {
  require(std::isfinite(config.dt_s) && config.dt_s > 0.0, "dt_s must be finite and > 0");
  require(std::isfinite(config.impedance_Ns_per_m) && config.impedance_Ns_per_m > 0.0,
          "impedance_Ns_per_m must be finite and > 0");
  require(std::isfinite(config.filter_rad_per_s) && config.filter_rad_per_s >= 0.0,
          "filter_rad_per_s must be finite and >= 0");
  require(std::isfinite(config.drift_rad_per_s) && config.drift_rad_per_s >= 0.0 &&
              config.drift_rad_per_s * config.dt_s < 1.0,
          "drift_rad_per_s must be finite, >= 0 and below 1 / dt_s");
  sqrt_2b_ = std::sqrt(2.0 * config.impedance_Ns_per_m);
  // The exact discretisation of w / (s + w) under a zero-order hold: a gain of at most 1.
  alpha_ =
      config.filter_rad_per_s > 0.0 ? 1.0 - std::exp(-config.filter_rad_per_s * config.dt_s) : 1.0;
}

double WavePort::filter(double wave) {
  filtered_ += alpha_ * (wave - filtered_);
  return filtered_;
}

WavePort::MasterOutput WavePort::masterStep(double velocity_m_per_s, double received_wave,
                                            bool received) {
  const double b = config_.impedance_Ns_per_m;
  const double v = filter(received ? received_wave : 0.0);
  MasterOutput out;
  out.force_N = b * velocity_m_per_s - sqrt_2b_ * v;  // from v = (b x' - F) / sqrt(2b)
  out.wave = sqrt_2b_ * velocity_m_per_s - v;         // u = (b x' + F) / sqrt(2b)
  return out;
}

WavePort::SlaveOutput WavePort::slaveStep(double received_wave, bool received,
                                          double slave_position_m, double slave_velocity_m_per_s,
                                          double master_position_d_m, const Coupling& coupling) {
  const double b = config_.impedance_Ns_per_m;
  // Negative or non-finite gains would make the solve below divide by b + b_c <= 0: none.
  const double k_c =
      std::isfinite(coupling.stiffness_N_per_m) ? std::max(0.0, coupling.stiffness_N_per_m) : 0.0;
  const double b_c =
      std::isfinite(coupling.damping_Ns_per_m) ? std::max(0.0, coupling.damping_Ns_per_m) : 0.0;
  const double u = filter(received ? received_wave : 0.0);
  if (received && !started_) {
    started_ = true;
    position_m_ = master_position_d_m;
  }
  SlaveOutput out;
  out.position_m = position_m_;
  if (!started_) {  // nothing received yet: the reference holds, the channel is silent
    out.force_N = k_c * (position_m_ - slave_position_m) - b_c * slave_velocity_m_per_s;
    out.wave = -(2.0 / sqrt_2b_) * out.force_N;
    return out;
  }
  // x' = (sqrt(2b) u - F_s) / b with F_s = k_c (x_sd - x^s1) + b_c (x' - x^s2), solved for x'.
  const double spring_N = k_c * (position_m_ - slave_position_m);
  out.wave_velocity_m_per_s = (sqrt_2b_ * u - spring_N + b_c * slave_velocity_m_per_s) / (b + b_c);
  out.force_N = spring_N + b_c * (out.wave_velocity_m_per_s - slave_velocity_m_per_s);
  out.wave = u - (2.0 / sqrt_2b_) * out.force_N;  // v = (b x' - F) / sqrt(2b)
  // x_sd' with the drift correction: what the reference actually moves at.
  out.velocity_m_per_s =
      out.wave_velocity_m_per_s + config_.drift_rad_per_s * (master_position_d_m - position_m_);
  position_m_ += config_.dt_s * out.velocity_m_per_s;
  return out;
}

}  // namespace teleop::core
