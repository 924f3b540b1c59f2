// The deterministic in-process run: both sides, both simulated plants, the world and the delay
// lines in one loop. The reference every distributed run is compared against.
#pragma once

#include <cstdint>
#include <vector>

#include "teleop/core/axes.hpp"
#include "teleop/core/delay_line.hpp"
#include "teleop/core/plant.hpp"
#include "teleop/core/sensor.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/core/world.hpp"

namespace teleop::core {

/// One row of the analysis contract (the teleop_sim CSV): true and estimated states, forces,
/// commands and the slave sliding variable at one tick, per axis.
struct TelemetryRow {
  double t_s = 0.0;
  AxisVector xm, xm_hat, vm, vm_hat;
  AxisVector xs, xs_hat, vs, vs_hat;
  AxisVector fh, fh_hat, fe, fe_hat;
  AxisVector um, us, s_hat;

  /// Every vector sized to `axes` and zeroed.
  static TelemetryRow zeros(int axes);
};

class Simulation {
 public:
  struct Config {
    MasterSide::Config master;
    SlaveSide::Config slave;
    std::vector<PlantSimulator::Config> master_plant;  ///< per axis: the simulated master device
    std::vector<PlantSimulator::Config> slave_plant;   ///< per axis: the simulated slave device
    std::vector<HumanForce::Config> human;             ///< per axis
    std::vector<Environment::Config> environment;      ///< per axis
    std::uint32_t delay_master_to_slave_ticks = 1;     ///< >= 1
    std::uint32_t delay_slave_to_master_ticks = 1;     ///< >= 1
    std::uint64_t ticks = 0;                           ///< run length
    SensorModel::Config master_sensor;                 ///< default: ideal
    SensorModel::Config slave_sensor;
    std::vector<double> master_force_limit_N;  ///< empty: unlimited
    std::vector<double> slave_force_limit_N;
  };

  /// Throws std::invalid_argument for inconsistent axis counts or bad blocks.
  explicit Simulation(const Config& config);

  /// Runs tick `tick()`: samples both plants, steps both sides with the delayed peer samples,
  /// then advances both plants over the period with the new commands. Returns the row for the
  /// tick just run (the state at its start, and the commands computed from it).
  const TelemetryRow& step();

  [[nodiscard]] bool done() const { return tick_ >= config_.ticks; }
  [[nodiscard]] std::uint64_t tick() const { return tick_; }
  [[nodiscard]] int axes() const { return config_.master.axes; }
  [[nodiscard]] const Config& config() const { return config_; }
  /// Commands clipped so far: at the simulated devices' force limits and at the sides'
  /// command limits.
  [[nodiscard]] std::uint64_t saturations() const {
    return master_limit_.saturations() + slave_limit_.saturations() + master_.saturations() +
           slave_.saturations();
  }

 private:
  Config config_;
  MasterSide master_;
  SlaveSide slave_;
  std::vector<PlantSimulator> master_plant_;
  std::vector<PlantSimulator> slave_plant_;
  std::vector<HumanForce> human_;
  std::vector<Environment> environment_;
  SensorModel master_sensor_;
  SensorModel slave_sensor_;
  ActuatorLimit master_limit_;
  ActuatorLimit slave_limit_;
  DelayLine<MasterToSlave> to_slave_;
  DelayLine<SlaveToMaster> to_master_;
  MasterSide::Result master_out_;
  SlaveSide::Result slave_out_;
  AxisVector xm_, xs_;
  TelemetryRow row_;
  std::uint64_t tick_ = 0;
};

}  // namespace teleop::core
