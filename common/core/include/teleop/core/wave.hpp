// SPDX-License-Identifier: Apache-2.0
// Wave variables (Niemeyer & Slotine 1991, "Stable adaptive teleoperation"; 2004,
// "Telemanipulation with time delays"), the classic passive channel, as the `wave` scheme
// (docs/stiff_contact.md "Wave variables"). Instead of the power variables (a force one way, a
// position the other), each side sends a wave
//   u = (b x' + F) / sqrt(2 b)   master -> slave,     v = (b x' - F) / sqrt(2 b)   slave -> master,
// b the wave impedance (N s/m). The power a port puts into the channel is (u^2 - v^2) / 2, so a
// pure delay stores what it carries and gives out no more than it received: the channel is
// passive for any constant delay, and the loop with passive operator and environment is
// stable however stiff the wall.
//
// Per axis, in this runtime's terms:
//   master port: from its velocity estimate x^m2 and the received v_s, the force it renders in
//     place of F^_e^d, F_m = b x^m2 - sqrt(2 b) v_s, and the wave it sends,
//     u_m = sqrt(2 b) x^m2 - v_s.
//   slave port: the slave's controller makes it the target impedance (mbar_s, bbar_s, kbar_s of
//     eq. 20) coupled to the reference it tracks, so the force the channel meets there is that
//     coupling's, F_s = kbar_s (x_sd - x^s1) + bbar_s (x_sd' - x^s2) (in steady contact it is
//     F_e): known exactly, unlike F^_e, whose filter lag would make the port active. From the
//     received u_m and F_s, the velocity it tracks, x_sd' = (sqrt(2 b) u_m - F_s) / b (solved
//     together with F_s, which depends on it), integrated into the position it tracks, and the
//     wave it sends, v_s = u_m - sqrt(2 / b) F_s. The slave's law runs without the paper's
//     feed-forward of the master's acceleration (SlidingModeController::Config::
//     master_feed_forward), which does not describe the wave's reference.
// Two additions of Niemeyer & Slotine's: each received wave passes a first-order low-pass
// (gain <= 1 at every frequency: passive in the wave domain), which stops the waves that a
// mismatched impedance reflects from bouncing between the sides; and the slave's integrated
// position, which drifts from the master's under reflections and force, is pulled towards the
// delayed master position x^m1^d at `drift_rad_per_s` (a small position feedback: not passive
// in itself, bounded by the gain).
#pragma once

namespace teleop::core {

class WavePort {
 public:
  struct Config {
    bool enabled = false;
    double dt_s = 0.001;
    double impedance_Ns_per_m = 50.0;  ///< b: the channel's characteristic impedance
    double filter_rad_per_s = 30.0;    ///< the received-wave low-pass; 0: none
    double drift_rad_per_s = 0.2;      ///< slave: position drift correction; 0: none
  };

  /// Throws std::invalid_argument naming the bad field.
  explicit WavePort(const Config& config);

  struct MasterOutput {
    double force_N = 0.0;  ///< F_m: what the master renders in place of F^_e^d
    double wave = 0.0;     ///< u_m: what it sends
  };
  /// Master port, once per period. `received`: whether `received_wave` (the slave's v_s, after
  /// the link) is a wave at all (before the first slave sample the channel is silent: v = 0).
  MasterOutput masterStep(double velocity_m_per_s, double received_wave, bool received);

  struct SlaveOutput {
    double position_m = 0.0;        ///< x_sd: what the slave tracks in place of x^m1^d
    double velocity_m_per_s = 0.0;  ///< x_sd', the drift correction included
    /// The wave's own velocity (sqrt(2b) u - F_s) / b and the coupling's force F_s: the flow
    /// and the effort of the channel's slave port, whose power F_s x' is exactly
    /// (u^2 - v^2) / 2.
    double wave_velocity_m_per_s = 0.0;
    double force_N = 0.0;
    double wave = 0.0;  ///< v_s: what it sends
  };
  /// The coupling between the reference and the slave at one period (kbar_s, bbar_s in free
  /// motion): under the contact law it changes with the engagement
  /// (SlidingModeController::referenceCoupling), and F_s must be the force the slave's target
  /// dynamics actually exert on the reference for the port's power to be the channel's
  /// (u^2 - v^2) / 2.
  struct Coupling {
    double stiffness_N_per_m = 0.0;
    double damping_Ns_per_m = 0.0;
  };
  /// Slave port, once per period: the received u_m (when `received`), the slave's position and
  /// velocity estimates (x^s1, x^s2), the delayed master position x^m1^d (for the drift
  /// correction; the start position too: x_sd starts there at the first master sample) and the
  /// coupling the slave's law has now.
  SlaveOutput slaveStep(double received_wave, bool received, double slave_position_m,
                        double slave_velocity_m_per_s, double master_position_d_m,
                        const Coupling& coupling);

  [[nodiscard]] const Config& config() const { return config_; }

 private:
  double filter(double wave);

  Config config_;
  double sqrt_2b_;
  double alpha_;  ///< the low-pass's step gain, 1 - exp(-w dt) (1: no filter)
  double filtered_ = 0.0;
  bool started_ = false;
  double position_m_ = 0.0;
};

}  // namespace teleop::core
