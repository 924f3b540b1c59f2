// Driver plugins for the loader and contract tests. One source, built into several libraries by
// compile definitions: a good driver (a free mass integrated in the plugin), one built for
// another ABI version, and one without the entry point.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "teleop/hw/plugin_api.hpp"

namespace {

using teleop::core::AxisVector;
using teleop::hw::Device;
using teleop::hw::DeviceParams;
using teleop::hw::Reading;
using teleop::hw::Result;

/// A 1 kg mass per axis, no spring, no damping: x'' = u. Commands are applied only while active.
class FreeMass final : public Device {
 public:
  FreeMass(int axes, bool fail_configure) : axes_(axes), fail_configure_(fail_configure) {}
  [[nodiscard]] int axes() const override { return axes_; }
  Result configure() override {
    if (fail_configure_) return Result::error("test driver told to fail configure");
    x_ = teleop::core::zeroAxes(axes_);
    v_ = teleop::core::zeroAxes(axes_);
    configured_ = true;
    return Result::success();
  }
  Result activate() override {
    if (!configured_) return Result::error("activate() before configure()");
    active_ = true;
    return Result::success();
  }
  Result deactivate() override {
    active_ = false;
    return Result::success();
  }
  Result read(double, double, Reading& out) override {
    if (!configured_) return Result::error("read() before configure()");
    out.position_m = x_;
    out.truth_known = false;
    out.true_position_m = teleop::core::zeroAxes(axes_);
    out.true_velocity_m_per_s = teleop::core::zeroAxes(axes_);
    out.true_force_N = teleop::core::zeroAxes(axes_);
    return Result::success();
  }
  Result write(double, double dt, const AxisVector& u) override {
    if (!configured_) return Result::error("write() before configure()");
    if (u.size() != axes_) return Result::error("command has the wrong axis count");
    for (int i = 0; i < axes_; ++i) {
      const double a = active_ ? u[i] : 0.0;
      x_[i] += dt * v_[i] + 0.5 * dt * dt * a;
      v_[i] += dt * a;
    }
    return Result::success();
  }

 private:
  int axes_;
  bool fail_configure_;
  bool configured_ = false;
  bool active_ = false;
  AxisVector x_;
  AxisVector v_;
};

Device* create(const DeviceParams& p, char* error, std::size_t n) {
  if (const std::string* f = p.find("fail_create"); f != nullptr && *f == "true") {
    std::snprintf(error, n, "test driver told to fail create (param fail_create)");
    return nullptr;
  }
  const std::string* fc = p.find("fail_configure");
  return new FreeMass(p.axes, fc != nullptr && *fc == "true");
}

void destroy(Device* d) { delete d; }

#ifndef TEST_PLUGIN_ABI
#define TEST_PLUGIN_ABI TELEOP_DEVICE_ABI_VERSION
#endif

const teleop::hw::DevicePlugin kPlugin{TEST_PLUGIN_ABI, "test free mass", create, destroy};

}  // namespace

#ifndef TEST_PLUGIN_NO_ENTRY
TELEOP_DEVICE_PLUGIN(kPlugin)
#else
extern "C" int not_the_entry_point() { return kPlugin.abi_version == 0 ? 1 : 0; }
#endif
