// SPDX-License-Identifier: Apache-2.0
// Typed configuration loaded from YAML, validated, with --set overrides.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "teleop/config/dds_naming.hpp"
#include "teleop/config/pair_name.hpp"
#include "teleop/core/link_model.hpp"
#include "teleop/core/simulation_config.hpp"

namespace teleop::config {

/// A configuration problem. The message is one line: "<file>: <key.path>: <problem>".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Key `scheme`: the bilateral control scheme (docs/stiff_contact.md). `paper`: eqs. (14)-(21)
/// as published (corrected); `passivity`: the paper's with the passivity controller at both
/// ports (core::PassivityPort); `contact`: the slave's contact-stabilised law
/// (core::SlidingModeController::Contact), for stiff environments.
enum class Scheme { kPaper, kPassivity, kContact, kWave, kWaveContact };

/// Whether `s` runs the slave's contact law (`contact`, `wave_contact`).
inline bool usesContactLaw(Scheme s) { return s == Scheme::kContact || s == Scheme::kWaveContact; }
/// Whether `s` runs the wave-variable channel (`wave`, `wave_contact`).
inline bool usesWaves(Scheme s) { return s == Scheme::kWave || s == Scheme::kWaveContact; }

/// The contact law's damper when `slave.contact.damping_Ns_per_m` is not given.
inline constexpr double kDefaultContactDamping_Ns_per_m = 1000.0;

/// Which device a node drives, and how (config key `master.device` / `slave.device`).
struct DeviceConfig {
  enum class Driver { kSimulated, kPlugin, kMujoco };
  Driver driver = Driver::kSimulated;
  // Simulated and MuJoCo device realism (all per axis; 0 means ideal):
  std::vector<double> encoder_resolution_m;  ///< positions are quantised to this step
  std::vector<double> noise_stddev_m;        ///< seeded Gaussian measurement noise
  std::uint64_t noise_seed = 1;
  int sample_delay_ticks = 0;         ///< the position read is this many ticks old
  std::vector<double> force_limit_N;  ///< actuator saturation, |u| <= limit
  // Plugin:
  std::string library;  ///< path to the driver's shared library (relative to the YAML file)
  std::vector<std::pair<std::string, std::string>> params;  ///< passed to the driver as text
  // MuJoCo (docs/manipulators.md "The MuJoCo device"):
  std::string model;         ///< the MJCF file (relative to the YAML file)
  std::string end_effector;  ///< a site of the model: Cartesian truth, the operator's point
  /// The master's operator: the human profiles on the joints, a Cartesian force of the
  /// profile's magnitude along `direction`, or a spring-damper hand along `direction`.
  enum class Operator { kJoint, kForce, kHand };
  Operator op = Operator::kJoint;
  std::array<double, 3> op_direction{1.0, 0.0, 0.0};
  double hand_stiffness_N_per_m = 0.0;
  double hand_damping_Ns_per_m = 0.0;
  double hand_amplitude_m = 0.0;
  double hand_frequency_rad_per_s = 0.0;
  double hand_phase_rad = 0.0;
  std::array<double, 3> hand_offset_m{0.0, 0.0, 0.0};
  /// The hand turning the handle (`turn`): a rotational spring-damper to a target turned by
  /// amplitude sin(frequency t) about `axis` from the tool's initial orientation (0 stiffness:
  /// none).
  double hand_turn_stiffness_Nm_per_rad = 0.0;
  double hand_turn_damping_Nms_per_rad = 0.0;
  std::array<double, 3> hand_turn_axis{0.0, 0.0, 1.0};
  double hand_turn_amplitude_rad = 0.0;
  double hand_turn_frequency_rad_per_s = 0.0;
  /// The hand's scripted path (`path`): rows (t_s, x, y, z), an offset of the hand's target at
  /// each time, linear between (docs/task_space.md).
  std::vector<std::array<double, 4>> hand_path;
  /// `clutch_s`: intervals [from, to) in which the hand holds the device's clutch button.
  std::vector<std::array<double, 2>> hand_clutch_s;
  /// Geoms whose contacts follow an explicit spring-damper law (MuJoCo detects, we apply).
  struct Compliant {
    std::string geom;
    double stiffness_N_per_m = 0.0;
    double damping_Ns_per_m = 0.0;
  };
  std::vector<Compliant> compliant;
  bool compensate_bias = false;  ///< the device adds gravity + Coriolis to the command
};

/// Everything a run needs, already converted to the core's configs. The same file configures
/// teleop_sim and both nodes, so the slave knows the master's target impedance (eq. 21).
struct SystemConfig {
  std::string source;  ///< the file it came from
  /// Key `pair`: which master and slave pair up on a shared domain (pair_name.hpp); a node's
  /// --pair wins over it.
  std::string pair = kDefaultPair;
  /// Key `dds_naming`: native or ros2 (dds_naming.hpp); a node's --dds-naming wins over it.
  DdsNaming dds_naming = DdsNaming::kNative;
  Scheme scheme = Scheme::kPaper;
  int axes = 1;
  double control_period_s = 0.0;
  double observer_substep_s = 0.0;
  double plant_substep_s = 0.0;
  double duration_s = 0.0;
  double delay_master_to_slave_s = 0.0;
  double delay_slave_to_master_s = 0.0;
  /// Real-time runs only (lock-step delays are exact): extra delay drawn per sample from
  /// [0, jitter_s], whether jitter may reorder samples, and the probability that a received
  /// sample is dropped. Both directions; the seed makes a run repeatable.
  double link_jitter_s = 0.0;
  bool link_keep_order = true;
  double link_loss_probability = 0.0;
  std::uint64_t link_seed = 1;
  /// Bursty loss (`link.loss`), or `loss_probability` as its good state's loss.
  core::LinkModel::GilbertElliott link_loss;
  /// `link.delay_trace`: extra delay per direction at each send time, added to the constant.
  std::vector<double> link_trace_time_s;
  std::vector<double> link_trace_master_to_slave_s;
  std::vector<double> link_trace_slave_to_master_s;
  /// Real time: the watchdog and the safe mode's fade and re-engagement ramp (section
  /// `safety`; docs/safety.md).
  double safety_watchdog_s = 0.05;
  double safety_fade_s = 0.2;
  double safety_reengage_s = 0.5;
  /// Real time: a device whose read or write keeps failing for this long ends the run (exit 1);
  /// shorter failures are ridden out in safe mode (docs/safety.md).
  double safety_device_error_s = 0.5;

  core::MasterSide::Config master;
  core::SlaveSide::Config slave;
  std::vector<core::PlantSimulator::Config> master_plant;  ///< simulated master device, per axis
  std::vector<core::PlantSimulator::Config> slave_plant;   ///< simulated slave device, per axis
  std::vector<core::HumanForce::Config> human;             ///< per axis
  std::vector<core::Environment::Config> environment;      ///< per axis
  DeviceConfig master_device;
  DeviceConfig slave_device;

  /// Non-fatal findings (e.g. a boundary layer that will act as a relay), one line each.
  std::vector<std::string> warnings;

  [[nodiscard]] std::uint32_t delayMasterToSlaveTicks() const;
  [[nodiscard]] std::uint32_t delaySlaveToMasterTicks() const;
  [[nodiscard]] std::uint64_t durationTicks() const;
  /// One direction's network (core::LinkModel): the constant delay, the trace, the jitter, the
  /// loss and the direction's seed (the link seed with the receiving side's constant, as the
  /// real-time receiver draws).
  [[nodiscard]] core::LinkModel::Config linkModel(bool master_to_slave) const;
  /// Whether either direction models more than its constant delay (a trace, jitter or loss).
  [[nodiscard]] bool linkVaries() const;

  /// The in-process run this config describes.
  [[nodiscard]] core::SimulationConfig simulation() const;
};

/// Loads and validates `path`, applying `overrides` ("key.path=value", value parsed as YAML)
/// first. Throws ConfigError naming the file and the key on any problem.
SystemConfig loadConfig(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from YAML text; `name` stands for the file in messages and relative paths are
/// resolved against `base_dir`.
SystemConfig loadConfigFromString(const std::string& yaml_text, const std::string& name,
                                  const std::vector<std::string>& overrides = {},
                                  const std::string& base_dir = ".");

}  // namespace teleop::config
