// SPDX-License-Identifier: Apache-2.0
#include "teleop/hw/factory.hpp"

#include <array>
#include <stdexcept>

#include "teleop/hw/plugin_loader.hpp"
#if TELEOP_HAVE_MUJOCO
#include "teleop/mujoco/mujoco_device.hpp"
#endif

namespace teleop::hw {

namespace {

const config::DeviceConfig& deviceOf(const config::SystemConfig& system, Side side) {
  return side == Side::kMaster ? system.master_device : system.slave_device;
}

std::unique_ptr<Device> makeMujoco(const config::SystemConfig& system, Side side) {
#if TELEOP_HAVE_MUJOCO
  const config::DeviceConfig& d = deviceOf(system, side);
  const bool master = side == Side::kMaster;
  mujoco::MujocoDevice::Config c;
  c.side = side;
  c.model_path = d.model;
  c.axes = system.axes;
  c.control_period_s = system.control_period_s;
  for (const core::PlantSimulator::Config& p : master ? system.master_plant : system.slave_plant) {
    c.initial_position.push_back(p.initial.position_m);
    c.initial_velocity.push_back(p.initial.velocity_m_per_s);
  }
  c.end_effector_site = d.end_effector;
  using Kind = mujoco::MujocoDevice::Operator::Kind;
  c.op.kind = d.op == config::DeviceConfig::Operator::kForce  ? Kind::kForce
              : d.op == config::DeviceConfig::Operator::kHand ? Kind::kHand
                                                              : Kind::kJoint;
  if (master) c.op.human = system.human;
  c.op.direction = Eigen::Vector3d(d.op_direction[0], d.op_direction[1], d.op_direction[2]);
  c.op.stiffness_N_per_m = d.hand_stiffness_N_per_m;
  c.op.damping_Ns_per_m = d.hand_damping_Ns_per_m;
  c.op.amplitude_m = d.hand_amplitude_m;
  c.op.frequency_rad_per_s = d.hand_frequency_rad_per_s;
  c.op.phase_rad = d.hand_phase_rad;
  c.op.offset_m = Eigen::Vector3d(d.hand_offset_m[0], d.hand_offset_m[1], d.hand_offset_m[2]);
  c.op.turn_stiffness_Nm_per_rad = d.hand_turn_stiffness_Nm_per_rad;
  c.op.turn_damping_Nms_per_rad = d.hand_turn_damping_Nms_per_rad;
  c.op.turn_axis = Eigen::Vector3d(d.hand_turn_axis[0], d.hand_turn_axis[1], d.hand_turn_axis[2]);
  c.op.turn_amplitude_rad = d.hand_turn_amplitude_rad;
  c.op.turn_frequency_rad_per_s = d.hand_turn_frequency_rad_per_s;
  for (const std::array<double, 4>& row : d.hand_path) {
    c.op.path_time_s.push_back(row[0]);
    c.op.path_offset_m.emplace_back(row[1], row[2], row[3]);
  }
  c.op.clutch_s = d.hand_clutch_s;
  for (const config::DeviceConfig::Compliant& k : d.compliant) {
    c.compliant.push_back({k.geom, k.stiffness_N_per_m, k.damping_Ns_per_m});
  }
  c.compensate_bias = d.compensate_bias;
  c.encoder_resolution_m = d.encoder_resolution_m;
  c.noise_stddev_m = d.noise_stddev_m;
  c.noise_seed = d.noise_seed;
  c.sample_delay_ticks = d.sample_delay_ticks;
  c.force_limit_N = d.force_limit_N;
  return std::make_unique<mujoco::MujocoDevice>(std::move(c));
#else
  (void)system;
  (void)side;
  throw std::invalid_argument(
      "device.driver: mujoco needs a build with MuJoCo (libmujoco-dev; scripts/install_deps.sh)");
#endif
}

}  // namespace

std::unique_ptr<Device> makeDevice(const config::SystemConfig& system, Side side) {
  const config::DeviceConfig& d = deviceOf(system, side);
  switch (d.driver) {
    case config::DeviceConfig::Driver::kSimulated:
      return std::make_unique<SimulatedDevice>(SimulatedDevice::fromSystem(system, side));
    case config::DeviceConfig::Driver::kMujoco:
      return makeMujoco(system, side);
    case config::DeviceConfig::Driver::kPlugin:
      break;
  }
  DeviceParams params;
  params.axes = system.axes;
  params.control_period_s = system.control_period_s;
  params.values = d.params;
  return loadDevicePlugin(d.library, params);
}

std::unique_ptr<Device> makeSimulationDevice(const config::SystemConfig& system, Side side) {
  if (deviceOf(system, side).driver == config::DeviceConfig::Driver::kPlugin) {
    // teleop_sim runs a plugin's side as the ideal plant of the config (docs/devices.md).
    return std::make_unique<SimulatedDevice>(
        SimulatedDevice::fromSimulation(system.simulation(), side));
  }
  return makeDevice(system, side);
}

}  // namespace teleop::hw
