// SPDX-License-Identifier: Apache-2.0
// The `task_space` section (docs/task_space.md): the tool, not the joints, crosses the link. Each
// side's tool site on its rigid_body model, the master's Cartesian rendering, the slave's
// task-space law and the mapping between them (scale, registration, workspace, follow state).
#include "task_space.hpp"

#include <array>
#include <cmath>
#include <string>

#if TELEOP_HAVE_MUJOCO
#include "teleop/mujoco/mujoco_kinematics.hpp"
#endif

namespace teleop::config::detail {
namespace {

/// `key`: a list of N finite numbers (each meeting `c`), or `fallback` when absent.
template <int N>
Eigen::Matrix<double, N, 1> fixedList(MapReader& r, const std::string& key,
                                      const Eigen::Matrix<double, N, 1>& fallback,
                                      Constraint c = Constraint::kAny) {
  r.allow(key);
  if (!r.has(key)) return fallback;
  const std::string what = "a list of " + std::to_string(N) + " numbers";
  const YAML::Node n = r.get(key, what.c_str());
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N)) r.fail(key, "expected " + what);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    const YAML::Node e = n[static_cast<std::size_t>(i)];
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, v(i)) || !std::isfinite(v(i))) {
      r.fail(key, "expected " + what + ", all finite");
    }
    if ((c == Constraint::kPositive && !(v(i) > 0.0)) ||
        (c == Constraint::kNonNegative && v(i) < 0.0)) {
      r.fail(key, std::string("every entry must be ") +
                      (c == Constraint::kPositive ? "> 0" : ">= 0") + ", got " + fmt(v(i)));
    }
  }
  return v;
}

std::string site(MapReader& r) {
  const YAML::Node n = r.get("site", "site name");
  if (!n.IsScalar() || n.Scalar().empty()) r.fail("site", "expected a site name");
  return n.Scalar();
}

/// The side's kinematics factory, the model loaded once here to check the site.
std::function<std::unique_ptr<core::KinematicsModel>()> kinematics(MapReader& r,
                                                                   const std::string& mjcf,
                                                                   const std::string& tool,
                                                                   int axes) {
#if TELEOP_HAVE_MUJOCO
  const mujoco::MujocoKinematics::Config c{mjcf, tool};
  try {
    const mujoco::MujocoKinematics probe(c);
    if (probe.dof() != axes) {
      r.fail("site", "the model has " + std::to_string(probe.dof()) + " joints, axes is " +
                         std::to_string(axes));
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    r.fail("site", e.what());
  }
  return [c]() -> std::unique_ptr<core::KinematicsModel> {
    return std::make_unique<mujoco::MujocoKinematics>(c);
  };
#else
  (void)mjcf;
  (void)tool;
  (void)axes;
  r.fail("site", "the task-space path needs MuJoCo, and this build has none (libmujoco-dev)");
#endif
}

unsigned taskRows(MapReader& r) {
  r.allow("rows");
  if (!r.has("rows")) return core::DampedLeastSquares::kFull;
  const YAML::Node n = r.get("rows", "list of x, y, z, rx, ry, rz");
  const char* names[] = {"x", "y", "z", "rx", "ry", "rz"};
  unsigned mask = 0;
  if (!n.IsSequence() || n.size() == 0 || n.size() > 6) {
    r.fail("rows", "expected a list of one to six of x, y, z, rx, ry, rz");
  }
  for (const YAML::Node& e : n) {
    unsigned bit = 0;
    for (unsigned i = 0; i < 6; ++i) {
      if (e.IsScalar() && e.Scalar() == names[i]) bit = 1u << i;
    }
    if (bit == 0 || (mask & bit) != 0) {
      r.fail("rows", "expected distinct names among x, y, z, rx, ry, rz, got '" +
                         (e.IsScalar() ? e.Scalar() : std::string("?")) + "'");
    }
    mask |= bit;
  }
  return mask;
}

/// `workspace`: a box {min_m, max_m, stiffness_N_per_m[, soft_m]} (the master's has no soft
/// band: `soft` null), the defaults kept where a key is absent.
void readBox(MapReader& r, Eigen::Vector3d& min_m, Eigen::Vector3d& max_m,
             double& stiffness_N_per_m, double* soft_m) {
  if (!r.has("workspace")) {
    r.allow("workspace");
    return;
  }
  MapReader w = r.child("workspace");
  min_m = fixedList<3>(w, "min_m", min_m);
  max_m = fixedList<3>(w, "max_m", max_m);
  if (!(min_m.array() < max_m.array()).all()) w.fail("max_m", "must exceed min_m on every axis");
  stiffness_N_per_m = w.number("stiffness_N_per_m", stiffness_N_per_m, Constraint::kNonNegative);
  if (soft_m != nullptr) {
    *soft_m = w.number("soft_m", *soft_m, Constraint::kNonNegative);
    if (!(2.0 * *soft_m < (max_m - min_m).array()).all()) {
      w.fail("soft_m", "must be less than half the box on every axis");
    }
  }
  w.finish();
}

void readMaster(MapReader& r, const std::string& mjcf, int axes,
                core::MasterSide::Config::TaskSpace& t) {
  t.make_kinematics = kinematics(r, mjcf, site(r), axes);
  core::TaskImpedanceRenderer::Config& c = t.renderer;
  c.damping_Ns_per_m =
      fixedList<3>(r, "damping_Ns_per_m", c.damping_Ns_per_m, Constraint::kNonNegative);
  c.stiffness_N_per_m =
      fixedList<3>(r, "stiffness_N_per_m", c.stiffness_N_per_m, Constraint::kNonNegative);
  c.home_m = fixedList<3>(r, "home_m", c.home_m);
  readBox(r, c.workspace_min_m, c.workspace_max_m, c.workspace_stiffness_N_per_m, nullptr);
  r.allow("actuated_joints");
  c.actuated = (1u << axes) - 1u;
  if (r.has("actuated_joints")) {
    const YAML::Node n = r.get("actuated_joints", "list of joint indices");
    c.actuated = 0;
    if (!n.IsSequence() || n.size() == 0 || n.size() > static_cast<std::size_t>(axes)) {
      r.fail("actuated_joints",
             "expected a list of 1 to " + std::to_string(axes) + " joint indices");
    }
    for (const YAML::Node& e : n) {
      int j = -1;
      if (!e.IsScalar() || !YAML::convert<int>::decode(e, j) || j < 0 || j >= axes ||
          (c.actuated & (1u << j)) != 0) {
        r.fail("actuated_joints",
               "expected distinct joint indices in [0, " + std::to_string(axes - 1) + "]");
      }
      c.actuated |= 1u << j;
    }
  }
  r.finish();
}

void readSlave(MapReader& r, const std::string& mjcf, int axes, Scheme scheme,
               core::SlaveSide::Config::TaskSpace& t) {
  t.make_kinematics = kinematics(r, mjcf, site(r), axes);
  core::TaskSlidingModeController::Config& c = t.law;
  using Six = core::TaskSlidingModeController::TaskVector;
  c.task_rows = taskRows(r);
  c.mass = fixedList<6>(r, "mass", Six::Ones(), Constraint::kPositive);
  c.damping = fixedList<6>(r, "damping", Six::Ones(), Constraint::kNonNegative);
  c.stiffness = fixedList<6>(r, "stiffness", Six::Ones(), Constraint::kNonNegative);
  c.gain_Kg = r.number("gain_Kg", c.gain_Kg, Constraint::kPositive);
  c.boundary_layer_eps =
      r.number("boundary_layer_eps", c.boundary_layer_eps, Constraint::kPositive);
  c.dls.singular_threshold =
      r.number("singular_threshold", c.dls.singular_threshold, Constraint::kPositive);
  c.dls.max_damping = r.number("max_damping", c.dls.max_damping, Constraint::kPositive);
  r.allow("posture");
  if (r.has("posture")) {
    const std::vector<double> q = r.perAxis("posture");
    c.posture = Eigen::Map<const core::JointVector>(q.data(), static_cast<Eigen::Index>(q.size()));
  }
  c.posture_stiffness =
      r.number("posture_stiffness", c.posture_stiffness, Constraint::kNonNegative);
  c.posture_damping = r.number("posture_damping", c.posture_damping, Constraint::kNonNegative);
  // The contact law in the translation rows: read under every scheme, used under `contact`.
  c.contact.enabled = usesContactLaw(scheme);
  c.contact.damping_Ns_per_m = kDefaultContactDamping_Ns_per_m;
  if (r.has("contact")) {
    MapReader k = r.child("contact");
    core::TaskSlidingModeController::Contact& law = c.contact;
    law.damping_Ns_per_m =
        k.number("damping_Ns_per_m", law.damping_Ns_per_m, Constraint::kNonNegative);
    law.force_on_N = k.number("force_on_N", law.force_on_N, Constraint::kPositive);
    law.force_off_N = k.number("force_off_N", law.force_off_N, Constraint::kPositive);
    law.engage_s = k.number("engage_s", law.engage_s, Constraint::kPositive);
    law.release_s = k.number("release_s", law.release_s, Constraint::kPositive);
    law.normal_rate_rad_per_s =
        k.number("normal_rate_rad_per_s", law.normal_rate_rad_per_s, Constraint::kNonNegative);
    law.slip_speed_m_per_s =
        k.number("slip_speed_m_per_s", law.slip_speed_m_per_s, Constraint::kPositive);
    if (!(law.force_on_N > law.force_off_N)) {
      k.fail("force_on_N",
             "must be > force_off_N (" + fmt(law.force_off_N) + "), got " + fmt(law.force_on_N));
    }
    k.finish();
  } else {
    r.allow("contact");
  }
  r.finish();
}

void readMapping(MapReader& r, core::TaskSpaceMapping::Config& c, bool& start_enabled) {
  c.position_scale = r.number("position_scale", c.position_scale, Constraint::kPositive);
  if (c.position_scale < 1e-3 || c.position_scale > 1e3) {
    r.fail("position_scale",
           "must be in [0.001, 1000] (what the wire carries), got " + fmt(c.position_scale));
  }
  c.force_scale = r.number("force_scale", c.force_scale, Constraint::kNonNegative);
  c.orientation = r.choice("orientation", {"absolute", "relative"}, "absolute") == "relative"
                      ? core::TaskSpaceMapping::OrientationMode::kRelative
                      : core::TaskSpaceMapping::OrientationMode::kAbsolute;
  if (r.has("registration")) {
    MapReader g = r.child("registration");
    const Eigen::Vector4d q = fixedList<4>(g, "rotation_wxyz", Eigen::Vector4d(1.0, 0.0, 0.0, 0.0));
    if (!(q.norm() > 1e-6)) g.fail("rotation_wxyz", "must be a non-zero quaternion (w, x, y, z)");
    c.registration_rotation = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
    c.registration_offset_m = fixedList<3>(g, "offset_m", c.registration_offset_m);
    g.finish();
  } else {
    r.allow("registration");
  }
  c.align_orientation_rad =
      r.number("align_orientation_rad", c.align_orientation_rad, Constraint::kNonNegative);
  c.align_speed_m_per_s =
      r.number("align_speed_m_per_s", c.align_speed_m_per_s, Constraint::kNonNegative);
  readBox(r, c.workspace_min_m, c.workspace_max_m, c.workspace_stiffness_N_per_m,
          &c.workspace_soft_m);
  c.max_force_N = r.number("max_force_N", c.max_force_N, Constraint::kNonNegative);
  c.force_ramp_s = r.number("force_ramp_s", c.force_ramp_s, Constraint::kNonNegative);
  c.cannot_follow_m = r.number("cannot_follow_m", c.cannot_follow_m, Constraint::kNonNegative);
  c.cannot_follow_s = r.number("cannot_follow_s", c.cannot_follow_s, Constraint::kNonNegative);
  c.follow_error_stiffness_N_per_m = r.number(
      "follow_error_stiffness_N_per_m", c.follow_error_stiffness_N_per_m, Constraint::kNonNegative);
  start_enabled = r.boolean("start_enabled", true);
  r.finish();
}

}  // namespace

void readTaskSpace(MapReader& top, const TaskSpaceModels& models, SystemConfig& cfg) {
  if (!top.has("task_space")) {
    top.allow("task_space");
    return;
  }
  MapReader t = top.child("task_space");
  if (models.master_mjcf.empty() || models.slave_mjcf.empty()) {
    t.fail("master", "the task-space path needs dynamics: {model: rigid_body} on both sides");
  }
  if (usesWaves(cfg.scheme) || cfg.scheme == Scheme::kPassivity) {
    top.fail("scheme", "the task-space path runs scheme paper or contact");
  }
  MapReader m = t.child("master");
  readMaster(m, models.master_mjcf, cfg.axes, cfg.master.task_space);
  MapReader s = t.child("slave");
  readSlave(s, models.slave_mjcf, cfg.axes, cfg.scheme, cfg.slave.task_space);
  core::TaskSpaceMapping::Config map;
  bool start_enabled = true;
  if (t.has("mapping")) {
    MapReader g = t.child("mapping");
    readMapping(g, map, start_enabled);
  } else {
    t.allow("mapping");
  }
  map.dt_s = cfg.control_period_s;
  cfg.slave.task_space.mapping = map;
  cfg.slave.task_space.law.dt_s = cfg.control_period_s;
  cfg.master.task_space.start_enabled = start_enabled;
  cfg.master.task_space.position_scale = map.position_scale;
  t.finish();
}

}  // namespace teleop::config::detail
