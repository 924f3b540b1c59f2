// The device a config asks for: the simulated plant or a driver plugin.
#pragma once

#include <memory>

#include "teleop/config/config.hpp"
#include "teleop/hw/device.hpp"
#include "teleop/hw/simulated_device.hpp"

namespace teleop::hw {

/// Throws PluginError (plugin problems) or std::invalid_argument. Not yet configured.
std::unique_ptr<Device> makeDevice(const config::SystemConfig& system, Side side);

}  // namespace teleop::hw
