// World models for simulation: the operator's force at the master, the environment at the slave.
#pragma once

#include <vector>

namespace teleop::core {

/// The force the operator applies to the master, as a function of time.
class HumanForce {
 public:
  enum class Profile { kConstant, kSine, kStep, kChirp, kTable };

  struct Config {
    Profile profile = Profile::kSine;
    double amplitude_N = 0.0;              ///< sine, chirp
    double frequency_rad_per_s = 0.0;      ///< sine; chirp start frequency
    double end_frequency_rad_per_s = 0.0;  ///< chirp frequency reached at sweep_duration_s
    double sweep_duration_s = 0.0;         ///< chirp
    double phase_rad = 0.0;                ///< sine, chirp
    double offset_N = 0.0;                 ///< added to sine and chirp; the value of kConstant
    double step_time_s = 0.0;  ///< step: before_N until step_time_s, after_N from then on
    double before_N = 0.0;
    double after_N = 0.0;
    std::vector<double> table_time_s;   ///< table: strictly increasing times
    std::vector<double> table_force_N;  ///< table: forces, linearly interpolated, held at ends
  };

  /// Throws std::invalid_argument for inconsistent parameters (e.g. a non-increasing table).
  explicit HumanForce(Config config);

  /// The paper's profile: 20 N, 2/3 rad/s, phase -pi/4.
  static Config paperSine();

  [[nodiscard]] double force_N(double t_s) const;
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
};

/// What the slave touches. F_e > 0 when the slave presses into the environment; the slave plant
/// receives -F_e (eq. 11).
class Environment {
 public:
  enum class Kind { kFreeSpace, kSpringWall };

  struct Config {
    Kind kind = Kind::kFreeSpace;
    double wall_position_m = 0.0;  ///< contact when position > wall_position_m
    double stiffness_N_per_m = 0.0;
    double damping_Ns_per_m = 0.0;  ///< optional: Kelvin-Voigt contact damping
  };

  /// Throws std::invalid_argument for negative stiffness or damping.
  explicit Environment(const Config& config);

  /// The contact force; the wall can only push (a damped wall never pulls the slave back in).
  [[nodiscard]] double force_N(double position_m, double velocity_m_per_s) const {
    if (config_.kind == Kind::kFreeSpace) return 0.0;
    const double penetration_m = position_m - config_.wall_position_m;
    if (penetration_m <= 0.0) return 0.0;
    const double f =
        config_.stiffness_N_per_m * penetration_m + config_.damping_Ns_per_m * velocity_m_per_s;
    return f > 0.0 ? f : 0.0;
  }

  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace teleop::core
