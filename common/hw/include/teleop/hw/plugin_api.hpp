// The entry point a device driver plugin exports. A driver is a shared library built against
// this header (find_package(teleop), target teleop::device_api) and loaded at run time from
// the config: device: {driver: plugin, library: libmydriver.so, params: {...}}.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "teleop/hw/device.hpp"

/// Bumped whenever Device, DeviceParams or DevicePlugin change incompatibly. The loader refuses
/// a driver built for another version (with a message naming both).
#define TELEOP_DEVICE_ABI_VERSION 1

namespace teleop::hw {

/// What a driver is created with: the node's axis count and period, and the config's
/// `device.params` as text (the driver parses its own values and reports bad ones).
struct DeviceParams {
  int axes = 1;
  double control_period_s = 0.001;
  std::vector<std::pair<std::string, std::string>> values;

  /// The value of `key`, or nullptr.
  [[nodiscard]] const std::string* find(const std::string& key) const {
    for (const auto& kv : values) {
      if (kv.first == key) return &kv.second;
    }
    return nullptr;
  }
};

/// Returned by the entry point. `create` returns nullptr on failure and writes a one-line
/// reason into `error` (at most `error_size` bytes, NUL-terminated); `destroy` frees what
/// `create` made (the library that allocated it frees it).
struct DevicePlugin {
  std::uint32_t abi_version;
  const char* name;
  Device* (*create)(const DeviceParams& params, char* error, std::size_t error_size);
  void (*destroy)(Device* device);
};

}  // namespace teleop::hw

/// The symbol the loader looks up.
#define TELEOP_DEVICE_PLUGIN_SYMBOL "teleop_device_plugin"

/// Defines the entry point: TELEOP_DEVICE_PLUGIN(plugin_struct_instance)
#define TELEOP_DEVICE_PLUGIN(instance)                                              \
  extern "C" __attribute__((visibility("default"))) const teleop::hw::DevicePlugin* \
  teleop_device_plugin() {                                                          \
    return &(instance);                                                             \
  }
