// Slave-side sliding surface and sliding-mode controller, eqs. (20)-(21) as corrected.
#pragma once

#include "teleop/core/impedance.hpp"

namespace teleop::core {

/// Drives the slave onto the target impedance relative to the delayed master,
///   mbar_s e'' + bbar_s e' + kbar_s e = -sigma F_e,   e = x_s - x_m^d,
/// through the estimated sliding variable (eq. 20, with the environment-force sign sigma)
///   s^ = e^r2 + integral(bbar_s/mbar_s e^r2 + kbar_s/mbar_s e^r1 + sigma F^_e/mbar_s)
/// and the control derived from eq. (42) (the printed eq. 21 has three typos, see
/// ARCHITECTURE.md):
///   u_s = -m_s [ (kbar_s/mbar_s - k_s/m_s) x^s1 + (bbar_s/mbar_s - b_s/m_s) x^s2
///              + (kbar_m/mbar_m - kbar_s/mbar_s) x^m1^d + (bbar_m/mbar_m - bbar_s/mbar_s) x^m2^d
///              - (1/mbar_m - 1/m_m) F^_h^d + F^_e^dd/mbar_m + sigma F^_e/mbar_s
///              + z2_s - z2_m^d + Kg sat(s^/eps) ]
/// sigma = +1 is the passive choice (default); sigma = -1 is the paper as printed, with which
/// sustained contact is unstable at the paper's delay.
class SlidingModeController {
 public:
  struct Config {
    Impedance slave_plant;            ///< m_s, b_s, k_s
    Impedance slave_desired;          ///< mbar_s, bbar_s, kbar_s
    Impedance master_desired;         ///< mbar_m, bbar_m, kbar_m (the master's target impedance)
    double master_mass_kg = 0.0;      ///< m_m
    double gain_Kg = 0.0;             ///< sliding gain Kg, m/s^2
    double boundary_layer_eps = 0.0;  ///< eps, m/s (units of s^)
    double sigma = 1.0;               ///< environment-force sign, +1 or -1
    double dt_s = 0.0;                ///< control period: the surface integral's step
  };

  /// Everything the law needs at one tick. "_d" is received from the master after the
  /// forward delay; "_dd" is the slave's own estimate after the round trip.
  struct Inputs {
    double slave_position_hat_m = 0.0;           ///< x^s1
    double slave_velocity_hat_m_per_s = 0.0;     ///< x^s2
    double env_force_hat_N = 0.0;                ///< F^_e
    double slave_injection_m_per_s2 = 0.0;       ///< z2_s
    double master_position_hat_d_m = 0.0;        ///< x^m1^d
    double master_velocity_hat_d_m_per_s = 0.0;  ///< x^m2^d
    double human_force_hat_d_N = 0.0;            ///< F^_h^d
    double master_injection_d_m_per_s2 = 0.0;    ///< z2_m^d
    double env_force_hat_dd_N = 0.0;             ///< F^_e^dd
  };

  struct State {
    double integral_m_per_s = 0.0;  ///< the integral term of eq. (20)
  };

  struct Output {
    double command_N = 0.0;
    double sliding_variable = 0.0;        ///< s^ at this tick
    double position_error_m = 0.0;        ///< e^r1 = x^s1 - x^m1^d
    double velocity_error_m_per_s = 0.0;  ///< e^r2
  };

  /// Throws std::invalid_argument naming the bad field.
  explicit SlidingModeController(const Config& config);

  /// Computes u_s from s^ at this tick, then advances the surface integral by one period
  /// (forward Euler: the integrand is held over the period the command is applied for).
  Output step(const Inputs& in);

  [[nodiscard]] const State& state() const { return state_; }
  [[nodiscard]] const Config& config() const { return config_; }

  /// Boundary-layer width below which one control period overshoots the layer: inside it
  /// one step multiplies s^ by (1 - Kg dt/eps), so eps <= Kg dt/2 makes the saturation act as
  /// a relay (chattering). Config validation warns about it.
  [[nodiscard]] static double relayThreshold(double gain_Kg, double dt_s) {
    return gain_Kg * dt_s / 2.0;
  }

 private:
  Config config_;
  State state_;
};

}  // namespace teleop::core
