#include "teleop/core/sliding_mode_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::core {
namespace {

void requirePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("SlidingModeController: ") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

}  // namespace

SlidingModeController::SlidingModeController(const Config& config) : config_(config) {
  validateImpedance(config.slave_plant, "SlidingModeController slave_plant");
  validateImpedance(config.slave_desired, "SlidingModeController slave_desired");
  validateImpedance(config.master_desired, "SlidingModeController master_desired");
  requirePositive(config.master_mass_kg, "master_mass_kg");
  requirePositive(config.gain_Kg, "gain_Kg");
  requirePositive(config.boundary_layer_eps, "boundary_layer_eps");
  requirePositive(config.dt_s, "dt_s");
  if (config.sigma != 1.0 && config.sigma != -1.0) {
    throw std::invalid_argument("SlidingModeController: sigma must be +1 or -1, got " +
                                std::to_string(config.sigma));
  }
}

SlidingModeController::Output SlidingModeController::step(const Inputs& in) {
  const Config& c = config_;
  const Impedance& p = c.slave_plant;
  const Impedance& ds = c.slave_desired;
  const Impedance& dm = c.master_desired;

  const double er1 = in.slave_position_hat_m - in.master_position_hat_d_m;
  const double er2 = in.slave_velocity_hat_m_per_s - in.master_velocity_hat_d_m_per_s;
  const double s_hat = er2 + state_.integral_m_per_s;  // eq. (20)

  const double ks = ds.stiffness_N_per_m / ds.mass_kg;  // kbar_s / mbar_s
  const double bs = ds.damping_Ns_per_m / ds.mass_kg;   // bbar_s / mbar_s
  const double km = dm.stiffness_N_per_m / dm.mass_kg;  // kbar_m / mbar_m
  const double bm = dm.damping_Ns_per_m / dm.mass_kg;   // bbar_m / mbar_m
  const double sat = std::clamp(s_hat / c.boundary_layer_eps, -1.0, 1.0);

  // eq. (21), corrected from eq. (42): the bracket is what makes ds^/dt = -Kg sat(s^/eps)
  // up to the observers' switching residuals.
  const double bracket =
      (ks - p.stiffness_N_per_m / p.mass_kg) * in.slave_position_hat_m +
      (bs - p.damping_Ns_per_m / p.mass_kg) * in.slave_velocity_hat_m_per_s +
      (km - ks) * in.master_position_hat_d_m + (bm - bs) * in.master_velocity_hat_d_m_per_s -
      (1.0 / dm.mass_kg - 1.0 / c.master_mass_kg) * in.human_force_hat_d_N +
      in.env_force_hat_dd_N / dm.mass_kg + c.sigma * in.env_force_hat_N / ds.mass_kg +
      in.slave_injection_m_per_s2 - in.master_injection_d_m_per_s2 + c.gain_Kg * sat;
  const double u_s = -p.mass_kg * bracket;

  // eq. (20): the integrand, held over the period this command acts for.
  state_.integral_m_per_s +=
      c.dt_s * (bs * er2 + ks * er1 + c.sigma * in.env_force_hat_N / ds.mass_kg);

  return Output{u_s, s_hat, er1, er2};
}

}  // namespace teleop::core
