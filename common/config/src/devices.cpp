// SPDX-License-Identifier: Apache-2.0
// The `device` section of a side: simulated, plugin or MuJoCo, with the realism keys.
#include "devices.hpp"

#include <array>
#include <cmath>
#include <string>

namespace teleop::config::detail {
namespace {

std::array<double, 3> readVector3(MapReader& r, const std::string& key) {
  const YAML::Node n = r.get(key, "list of 3 numbers");
  std::array<double, 3> v{};
  if (!n.IsSequence() || n.size() != 3) r.fail(key, "expected a list of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v[i]) || !std::isfinite(v[i])) {
      r.fail(key, "expected a list of 3 finite numbers");
    }
  }
  return v;
}

/// Rows of `width` finite numbers (a list of lists), at most kMaxRows of them; an empty list
/// only if `may_be_empty`.
template <std::size_t width>
std::vector<std::array<double, width>> readRows(MapReader& r, const std::string& key,
                                                const char* what, bool may_be_empty = false) {
  constexpr std::size_t kMaxRows = 10000;
  const YAML::Node n = r.get(key, what);
  const std::string expected = std::string("expected ") + what;
  if (!n.IsSequence() || (n.size() == 0 && !may_be_empty)) r.fail(key, expected);
  if (n.size() > kMaxRows) r.fail(key, "at most " + std::to_string(kMaxRows) + " rows");
  std::vector<std::array<double, width>> rows(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsSequence() || n[i].size() != width) r.fail(key, expected);
    for (std::size_t j = 0; j < width; ++j) {
      double& v = rows[i][j];
      if (!n[i][j].IsScalar() || !YAML::convert<double>::decode(n[i][j], v) || !std::isfinite(v)) {
        r.fail(key, expected + " (row " + std::to_string(i) + " is not finite numbers)");
      }
    }
  }
  return rows;
}

void readMujocoDevice(MapReader& r, const Context& ctx, bool master, DeviceConfig& d) {
  const YAML::Node model = r.get("model", "file name (MJCF)");
  if (!model.IsScalar() || model.Scalar().empty()) r.fail("model", "expected a file name");
  d.model = model.Scalar().front() == '/' ? model.Scalar() : ctx.base_dir + "/" + model.Scalar();
  if (r.has("end_effector")) {
    const YAML::Node site = r.get("end_effector", "site name");
    if (!site.IsScalar() || site.Scalar().empty()) r.fail("end_effector", "expected a site name");
    d.end_effector = site.Scalar();
  } else {
    r.allow("end_effector");
  }
  if (r.has("operator")) {
    if (!master) r.fail("operator", "only the master has an operator");
    MapReader o = r.child("operator");
    const std::string type = o.choice("type", {"joint", "force", "hand"}, "joint");
    d.op = type == "force"  ? DeviceConfig::Operator::kForce
           : type == "hand" ? DeviceConfig::Operator::kHand
                            : DeviceConfig::Operator::kJoint;
    if (d.op != DeviceConfig::Operator::kJoint) {
      d.op_direction = readVector3(o, "direction");
      if (d.end_effector.empty()) {
        o.fail("type",
               "a " + type + " operator acts at the end effector: give device.end_effector");
      }
    }
    if (d.op == DeviceConfig::Operator::kHand) {
      d.hand_stiffness_N_per_m = o.number("stiffness_N_per_m", Constraint::kPositive);
      d.hand_damping_Ns_per_m = o.number("damping_Ns_per_m", 0.0, Constraint::kNonNegative);
      d.hand_amplitude_m = o.number("amplitude_m", 0.0);
      d.hand_frequency_rad_per_s = o.number("frequency_rad_per_s", 0.0, Constraint::kNonNegative);
      d.hand_phase_rad = o.number("phase_rad", 0.0);
      o.allow("offset_m");
      if (o.has("offset_m")) d.hand_offset_m = readVector3(o, "offset_m");
      if (o.has("turn")) {
        MapReader t = o.child("turn");
        d.hand_turn_stiffness_Nm_per_rad = t.number("stiffness_Nm_per_rad", Constraint::kPositive);
        d.hand_turn_damping_Nms_per_rad =
            t.number("damping_Nms_per_rad", 0.0, Constraint::kNonNegative);
        d.hand_turn_axis = readVector3(t, "axis");
        const double n = std::sqrt(d.hand_turn_axis[0] * d.hand_turn_axis[0] +
                                   d.hand_turn_axis[1] * d.hand_turn_axis[1] +
                                   d.hand_turn_axis[2] * d.hand_turn_axis[2]);
        if (!(n > 0.0)) t.fail("axis", "must be a non-zero vector");
        d.hand_turn_amplitude_rad = t.number("amplitude_rad", 0.0);
        d.hand_turn_frequency_rad_per_s =
            t.number("frequency_rad_per_s", 0.0, Constraint::kNonNegative);
        t.finish();
      } else {
        o.allow("turn");
      }
      o.allow("path");
      if (o.has("path")) {
        d.hand_path = readRows<4>(o, "path", "a list of [t_s, x_m, y_m, z_m] rows");
        for (std::size_t i = 1; i < d.hand_path.size(); ++i) {
          if (!(d.hand_path[i][0] > d.hand_path[i - 1][0])) {
            o.fail("path", "the times must be strictly increasing (row " + std::to_string(i) + ")");
          }
        }
      }
    }
    o.allow("clutch_s");
    if (o.has("clutch_s")) {
      // [] clears a config's scripted clutch (the operator's commands, teleop_ctl, alone).
      d.hand_clutch_s =
          readRows<2>(o, "clutch_s", "a list of [from_s, to_s] intervals", /*may_be_empty=*/true);
      for (std::size_t i = 0; i < d.hand_clutch_s.size(); ++i) {
        if (!(d.hand_clutch_s[i][1] > d.hand_clutch_s[i][0])) {
          o.fail("clutch_s", "interval " + std::to_string(i) + " needs from_s < to_s");
        }
      }
    }
    o.finish();
  } else {
    r.allow("operator");
  }
  d.compensate_bias = r.boolean("compensate_bias", false);
  if (r.has("compliant_contact")) {
    for (const YAML::Node& n : detail::perAxisMaps(r, "compliant_contact")) {
      MapReader c(n, r.pathOf("compliant_contact"), ctx);
      DeviceConfig::Compliant law;
      const YAML::Node geom = c.get("geom", "geom name");
      if (!geom.IsScalar() || geom.Scalar().empty()) c.fail("geom", "expected a geom name");
      law.geom = geom.Scalar();
      law.stiffness_N_per_m = c.number("stiffness_N_per_m", Constraint::kNonNegative);
      law.damping_Ns_per_m = c.number("damping_Ns_per_m", 0.0, Constraint::kNonNegative);
      c.finish();
      d.compliant.push_back(law);
    }
  } else {
    r.allow("compliant_contact");
  }
}

}  // namespace

DeviceConfig readDevice(MapReader& side, const Context& ctx, bool master) {
  DeviceConfig d;
  const auto axes = static_cast<std::size_t>(ctx.axes);
  d.encoder_resolution_m.assign(axes, 0.0);
  d.noise_stddev_m.assign(axes, 0.0);
  d.force_limit_N.assign(axes, 0.0);
  if (!side.has("device")) {
    side.allow("device");
    return d;
  }
  MapReader r = side.child("device");
  const std::string driver = r.choice("driver", {"simulated", "plugin", "mujoco"}, "simulated");
  if (driver == "plugin") {
    d.driver = DeviceConfig::Driver::kPlugin;
    const YAML::Node lib = r.get("library", "file name (shared library)");
    if (!lib.IsScalar() || lib.Scalar().empty()) r.fail("library", "expected a file name");
    d.library = lib.Scalar().front() == '/' ? lib.Scalar() : ctx.base_dir + "/" + lib.Scalar();
    if (r.has("params")) {
      const YAML::Node params = r.get("params", "map of name: value");
      if (!params.IsMap()) r.fail("params", "expected a map of names to values");
      std::size_t text_bytes = 0;
      for (const auto& kv : params) {
        if (!kv.first.IsScalar() || !kv.second.IsScalar()) {
          r.fail("params", "names and values must be plain scalars");
        }
        // A driver reads its params as C strings: an embedded NUL would silently cut a value.
        if (kv.first.Scalar().find('\0') != std::string::npos ||
            kv.second.Scalar().find('\0') != std::string::npos) {
          r.fail("params", "names and values must not contain NUL bytes");
        }
        text_bytes += kv.first.Scalar().size() + kv.second.Scalar().size();
        if (d.params.size() >= detail::kMaxPluginParams ||
            text_bytes > detail::kMaxPluginParamsBytes) {
          r.fail("params", "at most " + std::to_string(detail::kMaxPluginParams) +
                               " entries of at most " +
                               std::to_string(detail::kMaxPluginParamsBytes) +
                               " bytes of names and values in total");
        }
        d.params.emplace_back(kv.first.Scalar(), kv.second.Scalar());
      }
    } else {
      r.allow("params");
    }
  } else {
    if (driver == "mujoco") {
      d.driver = DeviceConfig::Driver::kMujoco;
      readMujocoDevice(r, ctx, master, d);
    }
    d.encoder_resolution_m = r.perAxis("encoder_resolution_m", 0.0, Constraint::kNonNegative);
    d.noise_stddev_m = r.perAxis("noise_stddev_m", 0.0, Constraint::kNonNegative);
    d.noise_seed = r.unsignedInteger("noise_seed", 1);
    const double delay = r.number("sample_delay_ticks", 0.0, Constraint::kNonNegative);
    if (delay != std::floor(delay) || delay > 10000.0) {
      r.fail("sample_delay_ticks",
             "expected a whole number of ticks up to 10000, got " + fmt(delay));
    }
    d.sample_delay_ticks = static_cast<int>(delay);
    d.force_limit_N = r.perAxis("force_limit_N", 0.0, Constraint::kNonNegative);
  }
  r.finish();
  return d;
}

}  // namespace teleop::config::detail
