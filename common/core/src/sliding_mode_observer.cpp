#include "teleop/core/sliding_mode_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {
namespace {

double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

void requirePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("SlidingModeObserver: ") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

void requireNonNegative(double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("SlidingModeObserver: ") + name +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

}  // namespace

SlidingModeObserver::SlidingModeObserver(const Config& config)
    : config_(config), a1_(0.0), a2_(0.0) {
  requirePositive(config.mass_kg, "mass_kg");
  requireNonNegative(config.damping_Ns_per_m, "damping_Ns_per_m");
  requireNonNegative(config.stiffness_N_per_m, "stiffness_N_per_m");
  requirePositive(config.lambda1_m_per_s, "lambda1_m_per_s");
  requirePositive(config.lambda2_m_per_s2, "lambda2_m_per_s2");
  requirePositive(config.substep_s, "substep_s");
  requireNonNegative(config.e1_gate_band_m, "e1_gate_band_m");
  if (config.substeps_per_period < 1) {
    throw std::invalid_argument("SlidingModeObserver: substeps_per_period must be >= 1, got " +
                                std::to_string(config.substeps_per_period));
  }
  if (!std::isfinite(config.initial_position_m) ||
      !std::isfinite(config.initial_velocity_m_per_s)) {
    throw std::invalid_argument("SlidingModeObserver: initial conditions must be finite");
  }
  a1_ = LowPassFilter({config.w1_rad_per_s, config.substep_s}).alpha();
  a2_ = LowPassFilter({config.w2_rad_per_s, config.substep_s}).alpha();
  state_.position_m = config.initial_position_m;
  state_.velocity_m_per_s = config.initial_velocity_m_per_s;
}

SlidingModeObserver::Output SlidingModeObserver::step(double measured_position_m,
                                                      double command_N) {
  const Config& c = config_;
  State& s = state_;
  const double h = c.substep_s;
  const int n = c.substeps_per_period;
  const double inv_m = 1.0 / c.mass_kg;
  const bool improved = c.mode == ObserverMode::kImproved;

  // First-order hold in the improved mode: y ramps from the previous sample to this one.
  const double y_start =
      (improved && s.has_measurement) ? s.last_measurement_m : measured_position_m;
  const double dy = (measured_position_m - y_start) / static_cast<double>(n);
  // Between the samples the plant moves on a curve, not on the chord: with the acceleration the
  // model expects over the period (known command, estimated unknown input), the chord is bent
  // by -a tau (T - tau) / 2, which is exact for a constant acceleration.
  const double accel_hat = improved ? (command_N - c.stiffness_N_per_m * s.position_m -
                                       c.damping_Ns_per_m * s.velocity_m_per_s) *
                                              inv_m +
                                          s.z2_m_per_s2
                                    : 0.0;
  const double period_s = h * static_cast<double>(n);
  const double inv_lambda1_h = 1.0 / (c.lambda1_m_per_s * h);  // hoisted: no divide per sub-step

  double x1 = s.position_m;
  double x2 = s.velocity_m_per_s;
  double z1 = s.z1_m_per_s;
  double z2 = s.z2_m_per_s2;
  for (int i = 1; i <= n; ++i) {
    double v1 = 0.0;
    double e1 = 0.0;
    if (improved) {
      // Implicit sgn: choose v1 in lambda1*Sgn(e1[i]) with e1 evaluated after the sub-step.
      // The residual r is e1[i] if v1 were 0; |r| <= lambda1 h means the surface is reached
      // within this sub-step and v1 is exactly what keeps x^1 on it.
      const double tau = h * static_cast<double>(i);
      const double y_end =
          y_start + dy * static_cast<double>(i) - 0.5 * accel_hat * tau * (period_s - tau);
      const double r = y_end - x1 - h * x2;
      v1 = c.lambda1_m_per_s * std::clamp(r * inv_lambda1_h, -1.0, 1.0);
      e1 = y_end - x1;
    } else {
      e1 = measured_position_m - x1;
      v1 = c.lambda1_m_per_s * sgn(e1);  // eqs. (14), (16)
    }
    z1 += a1_ * (v1 - z1);  // x~2 - x^2 = (lambda1 sgn(e1))_eq
    const double gate = (!c.e1_gate || std::abs(e1) <= c.e1_gate_band_m) ? 1.0 : 0.0;
    const double v2 = gate * c.lambda2_m_per_s2 * sgn(z1);  // eqs. (15), (17)
    z2 += a2_ * (v2 - z2);
    const double x2_dot =
        (-c.stiffness_N_per_m * x1 - c.damping_Ns_per_m * x2 + command_N) * inv_m + v2;
    x1 += h * (x2 + v1);
    x2 += h * x2_dot;
  }
  s.position_m = x1;
  s.velocity_m_per_s = x2;
  s.z1_m_per_s = z1;
  s.z2_m_per_s2 = z2;
  s.last_measurement_m = measured_position_m;
  s.has_measurement = true;
  return output();
}

SlidingModeObserver::Output SlidingModeObserver::output() const {
  return Output{state_.position_m, state_.velocity_m_per_s, state_.z2_m_per_s2,
                config_.mass_kg * state_.z2_m_per_s2};  // eq. (36)
}

}  // namespace teleop::core
