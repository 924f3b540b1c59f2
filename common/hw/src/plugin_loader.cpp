#include "teleop/hw/plugin_loader.hpp"

#include <dlfcn.h>

#include <array>

namespace teleop::hw {
namespace {

/// Owns a device made by a plugin and the library handle: destroy through the plugin, then
/// dlclose, in that order.
class PluginDevice final : public Device {
 public:
  PluginDevice(void* handle, const DevicePlugin* plugin, Device* device)
      : handle_(handle), plugin_(plugin), device_(device) {}
  ~PluginDevice() override {
    plugin_->destroy(device_);
    dlclose(handle_);
  }
  PluginDevice(const PluginDevice&) = delete;
  PluginDevice& operator=(const PluginDevice&) = delete;

  [[nodiscard]] int axes() const override { return device_->axes(); }
  Result configure() override { return device_->configure(); }
  Result activate() override { return device_->activate(); }
  Result deactivate() override { return device_->deactivate(); }
  Result read(double t, double dt, Reading& out) override { return device_->read(t, dt, out); }
  Result write(double t, double dt, const core::AxisVector& u) override {
    return device_->write(t, dt, u);
  }
  [[nodiscard]] std::uint64_t saturationCount() const override {
    return device_->saturationCount();
  }

 private:
  void* handle_;
  const DevicePlugin* plugin_;
  Device* device_;
};

}  // namespace

std::unique_ptr<Device> loadDevicePlugin(const std::string& library, const DeviceParams& params) {
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw PluginError("cannot load device driver '" + library +
                      "': " + (why != nullptr ? why : "unknown error"));
  }
  using EntryPoint = const DevicePlugin* (*)();
  void* symbol = dlsym(handle, TELEOP_DEVICE_PLUGIN_SYMBOL);
  if (symbol == nullptr) {
    dlclose(handle);
    throw PluginError("device driver '" + library +
                      "' has no " TELEOP_DEVICE_PLUGIN_SYMBOL
                      "() entry point (not a teleop driver, or built without "
                      "TELEOP_DEVICE_PLUGIN)");
  }
  const DevicePlugin* plugin = reinterpret_cast<EntryPoint>(symbol)();
  if (plugin == nullptr || plugin->abi_version != TELEOP_DEVICE_ABI_VERSION) {
    const std::string got = plugin == nullptr ? "none" : std::to_string(plugin->abi_version);
    dlclose(handle);
    throw PluginError("device driver '" + library + "' was built for driver ABI version " + got +
                      ", this build needs version " + std::to_string(TELEOP_DEVICE_ABI_VERSION) +
                      " (rebuild the driver)");
  }
  std::array<char, 256> error{};
  Device* device = plugin->create(params, error.data(), error.size());
  if (device == nullptr) {
    error.back() = '\0';
    // Build the message before dlclose: the driver's name lives in its library.
    const std::string message =
        "device driver '" + library + "' (" + plugin->name +
        ") failed to create its device: " + (error[0] != '\0' ? error.data() : "no reason given");
    dlclose(handle);
    throw PluginError(message);
  }
  if (device->axes() != params.axes) {
    const int got = device->axes();
    plugin->destroy(device);
    dlclose(handle);
    throw PluginError("device driver '" + library + "' made a device with " + std::to_string(got) +
                      " axes, the config has " + std::to_string(params.axes));
  }
  return std::make_unique<PluginDevice>(handle, plugin, device);
}

}  // namespace teleop::hw
