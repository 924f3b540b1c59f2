#include "teleop/hw/factory.hpp"

#include "teleop/hw/plugin_loader.hpp"

namespace teleop::hw {

std::unique_ptr<Device> makeDevice(const config::SystemConfig& system, Side side) {
  const config::DeviceConfig& d =
      side == Side::kMaster ? system.master_device : system.slave_device;
  if (d.driver == config::DeviceConfig::Driver::kSimulated) {
    return std::make_unique<SimulatedDevice>(SimulatedDevice::fromSystem(system, side));
  }
  DeviceParams params;
  params.axes = system.axes;
  params.control_period_s = system.control_period_s;
  params.values = d.params;
  return loadDevicePlugin(d.library, params);
}

}  // namespace teleop::hw
