// SPDX-License-Identifier: Apache-2.0
// SystemConfig assembly: each section of the YAML read with the helpers of yaml_reader.hpp,
// checked against the bounds there, and converted to the core's configs.
#include "teleop/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "devices.hpp"
#include "schemes.hpp"
#include "task_space.hpp"
#include "teleop/config/pair_name.hpp"
#include "yaml_reader.hpp"
#if TELEOP_HAVE_MUJOCO
#include <memory>
#include <stdexcept>

#include "teleop/mujoco/mujoco_dynamics.hpp"
#endif

namespace teleop::config {
namespace {

using detail::Constraint;
using detail::Context;
using detail::fmt;
using detail::isMultiple;
using detail::kMaxDelayS;
using detail::kMaxDelayTicks;
using detail::kMaxDurationS;
using detail::kMaxSafetyS;
using detail::kMaxSubsteps;
using detail::MapReader;
using detail::readBurstLoss;
using detail::readContact;
using detail::readDelayTrace;
using detail::readDevice;
using detail::readHandPath;
using detail::readPassivity;

core::Impedance readImpedance(MapReader r, std::size_t axis) {
  core::Impedance imp;
  imp.mass_kg = r.perAxis("mass_kg", Constraint::kPositive)[axis];
  imp.damping_Ns_per_m = r.perAxis("damping_Ns_per_m", Constraint::kNonNegative)[axis];
  imp.stiffness_N_per_m = r.perAxis("stiffness_N_per_m", Constraint::kNonNegative)[axis];
  r.finish();
  return imp;
}

struct Timing {
  double period_s;
  double observer_h_s;
  double plant_h_s;
};

core::SlidingModeObserver::Config readObserver(MapReader r, const Timing& t, std::size_t axis) {
  core::SlidingModeObserver::Config o;
  const std::string mode = r.choice("mode", {"paper", "improved"}, "paper");
  o.mode = mode == "improved" ? core::ObserverMode::kImproved : core::ObserverMode::kPaper;
  o.lambda1_m_per_s = r.perAxis("lambda1_m_per_s", Constraint::kPositive)[axis];
  o.lambda2_m_per_s2 = r.perAxis("lambda2_m_per_s2", Constraint::kPositive)[axis];
  o.w1_rad_per_s = r.perAxis("w1_rad_per_s", Constraint::kPositive)[axis];
  o.w2_rad_per_s = r.perAxis("w2_rad_per_s", Constraint::kPositive)[axis];
  o.initial_position_m = r.perAxis("initial_position_m", 0.0)[axis];
  o.initial_velocity_m_per_s = r.perAxis("initial_velocity_m_per_s", 0.0)[axis];
  o.e1_gate = r.boolean("e1_gate", false);
  o.e1_gate_band_m = r.perAxis("e1_gate_band_m", 5e-4, Constraint::kPositive)[axis];
  r.finish();
  o.substep_s = t.observer_h_s;
  o.substeps_per_period = static_cast<int>(std::lround(t.period_s / t.observer_h_s));
  return o;
}

core::HumanForce::Config readHuman(MapReader r, std::size_t axis) {
  using P = core::HumanForce::Profile;
  core::HumanForce::Config h;
  const std::string profile =
      r.choice("profile", {"constant", "sine", "step", "chirp", "table", "hand"}, "");
  if (profile.empty()) r.get("profile");  // reports the missing key
  if (profile == "constant") {
    h.profile = P::kConstant;
    h.offset_N = r.perAxis("force_N")[axis];
  } else if (profile == "sine") {
    h.profile = P::kSine;
    h.amplitude_N = r.perAxis("amplitude_N")[axis];
    h.frequency_rad_per_s = r.perAxis("frequency_rad_per_s", Constraint::kNonNegative)[axis];
    h.phase_rad = r.perAxis("phase_rad", 0.0)[axis];
    h.offset_N = r.perAxis("offset_N", 0.0)[axis];
  } else if (profile == "step") {
    h.profile = P::kStep;
    h.step_time_s = r.perAxis("time_s", Constraint::kNonNegative)[axis];
    h.before_N = r.perAxis("before_N", 0.0)[axis];
    h.after_N = r.perAxis("after_N")[axis];
  } else if (profile == "chirp") {
    h.profile = P::kChirp;
    h.amplitude_N = r.perAxis("amplitude_N")[axis];
    h.frequency_rad_per_s = r.perAxis("start_frequency_rad_per_s", Constraint::kNonNegative)[axis];
    h.end_frequency_rad_per_s =
        r.perAxis("end_frequency_rad_per_s", Constraint::kNonNegative)[axis];
    h.sweep_duration_s = r.perAxis("sweep_duration_s", Constraint::kPositive)[axis];
    h.phase_rad = r.perAxis("phase_rad", 0.0)[axis];
    h.offset_N = r.perAxis("offset_N", 0.0)[axis];
  } else if (profile == "hand") {
    h.profile = P::kHand;
    h.hand_mass_kg = r.perAxis("mass_kg", Constraint::kNonNegative)[axis];
    h.hand_damping_Ns_per_m = r.perAxis("damping_Ns_per_m", Constraint::kNonNegative)[axis];
    h.hand_stiffness_N_per_m = r.perAxis("stiffness_N_per_m", Constraint::kNonNegative)[axis];
    h.offset_N = r.perAxis("offset_N", 0.0)[axis];
    readHandPath(r, h);
  } else {
    h.profile = P::kTable;
    const YAML::Node f = r.get("file", "file name (CSV: time_s,force_N)");
    if (!f.IsScalar()) r.fail("file", "expected a file name");
    for (const auto& [t, force] :
         detail::readForceTable(f.Scalar(), r.pathOf("file"), r.context())) {
      h.table_time_s.push_back(t);
      h.table_force_N.push_back(force);
    }
  }
  r.finish();
  return h;
}

core::Environment::Config readEnvironment(MapReader r, std::size_t axis) {
  core::Environment::Config e;
  const std::string type = r.choice("type", {"free_space", "spring_wall"}, "");
  if (type.empty()) r.get("type");
  if (type == "spring_wall") {
    e.kind = core::Environment::Kind::kSpringWall;
    e.wall_position_m = r.perAxis("wall_position_m")[axis];
    e.stiffness_N_per_m = r.perAxis("stiffness_N_per_m", Constraint::kNonNegative)[axis];
    e.damping_Ns_per_m = r.perAxis("damping_Ns_per_m", 0.0, Constraint::kNonNegative)[axis];
  }
  r.finish();
  return e;
}

/// A side's command_limit_N: in (0, kMaxCommandLimitN] per axis, kDefaultCommandLimitN when
/// absent. 0 no longer means unlimited (it did before): refused with a message saying so.
std::vector<double> commandLimit(MapReader& side) {
  const std::vector<double> limit_N =
      side.perAxis("command_limit_N", detail::kDefaultCommandLimitN, Constraint::kNonNegative);
  for (const double l : limit_N) {
    if (!(l > 0.0 && l <= detail::kMaxCommandLimitN)) {
      side.fail("command_limit_N", "must be in (0, " + fmt(detail::kMaxCommandLimitN) +
                                       "] N per axis (there is no unlimited), got " + fmt(l));
    }
  }
  return limit_N;
}

/// Key `dynamics` of a side: which model its observer and controller use
/// (docs/manipulators.md). `linear` (default) is the per-axis plant of eqs. (8)-(11); `rigid_body`
/// is an MJCF model computed by MuJoCo, loaded here once to check it (file, joints, axis count).
/// Returns the MJCF's path (empty for `linear`).
template <class SideConfig>
std::string readDynamics(MapReader& side, const Context& ctx, SideConfig& out) {
  if (!side.has("dynamics")) {
    side.allow("dynamics");
    return {};
  }
  MapReader r = side.child("dynamics");
  const std::string model = r.choice("model", {"linear", "rigid_body"}, "linear");
  if (model == "linear") {
    for (const char* key : {"mjcf", "evaluation", "friction"}) {
      if (r.has(key)) r.fail(key, "applies to model: rigid_body only");
      r.allow(key);
    }
    r.finish();
    return {};
  }
  const YAML::Node file = r.get("mjcf", "file name (MJCF)");
  if (!file.IsScalar() || file.Scalar().empty()) r.fail("mjcf", "expected an MJCF file name");
  const std::string path =
      file.Scalar().front() == '/' ? file.Scalar() : ctx.base_dir + "/" + file.Scalar();
  out.model_evaluation =
      r.choice("evaluation", {"per_period", "per_substep"}, "per_period") == "per_substep"
          ? core::ModelEvaluation::kPerSubstep
          : core::ModelEvaluation::kPerPeriod;
  if (r.has("friction")) {
    MapReader f = r.child("friction");
    const std::vector<double> viscous = f.perAxis("viscous", 0.0, Constraint::kNonNegative);
    const std::vector<double> coulomb = f.perAxis("coulomb", 0.0, Constraint::kNonNegative);
    out.model_friction.viscous = Eigen::Map<const core::JointVector>(
        viscous.data(), static_cast<Eigen::Index>(viscous.size()));
    out.model_friction.coulomb = Eigen::Map<const core::JointVector>(
        coulomb.data(), static_cast<Eigen::Index>(coulomb.size()));
    f.finish();
  } else {
    r.allow("friction");
  }
#if TELEOP_HAVE_MUJOCO
  try {
    const mujoco::MujocoDynamics probe({path});
    if (probe.dof() != ctx.axes) {
      r.fail("mjcf", "the model has " + std::to_string(probe.dof()) + " joints, axes is " +
                         std::to_string(ctx.axes));
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    r.fail("mjcf", e.what());
  }
  out.make_dynamics = [path]() -> std::unique_ptr<core::DynamicsModel> {
    return std::make_unique<mujoco::MujocoDynamics>(mujoco::MujocoDynamics::Config{path});
  };
#else
  r.fail("model", "rigid_body needs MuJoCo, and this build has none (libmujoco-dev)");
#endif
  r.finish();
  return path;
}

core::PlantSimulator::Config plantSim(const core::Impedance& plant, const Timing& t, double x0,
                                      double v0) {
  core::PlantSimulator::Config p;
  p.plant = plant;
  p.substep_s = t.plant_h_s;
  p.substeps_per_period = static_cast<int>(std::lround(t.period_s / t.plant_h_s));
  p.initial = {x0, v0};
  return p;
}

SystemConfig build(YAML::Node root, Context& ctx) {
  SystemConfig cfg;
  cfg.source = ctx.file;
  if (!root.IsDefined() || root.IsNull()) ctx.fail("", "the file is empty");
  MapReader top(root, "", ctx);

  cfg.axes = top.integer("axes");
  if (cfg.axes < 1 || cfg.axes > core::kMaxAxes) {
    ctx.fail("axes", "must be between 1 and " + std::to_string(core::kMaxAxes) + ", got " +
                         std::to_string(cfg.axes));
  }
  ctx.axes = cfg.axes;
  const auto axes = static_cast<std::size_t>(cfg.axes);

  top.allow("pair");
  if (top.has("pair")) {
    const YAML::Node n = top.get("pair", "name");
    const std::string name = n.IsScalar() ? n.Scalar() : MapReader::scalarText(n);
    const std::string problem = pairNameProblem(name);
    if (!problem.empty()) top.fail("pair", problem);
    cfg.pair = name;
  }
  top.allow("dds_naming");
  if (top.has("dds_naming")) {
    const YAML::Node n = top.get("dds_naming", "text");
    const std::string text = n.IsScalar() ? n.Scalar() : MapReader::scalarText(n);
    const std::string problem = ddsNamingProblem(text);
    if (!problem.empty()) top.fail("dds_naming", problem);
    cfg.dds_naming = *parseDdsNaming(text);
  }

  {
    MapReader t = top.child("timing");
    cfg.control_period_s = t.number("control_period_s", Constraint::kPositive);
    if (cfg.control_period_s < detail::kMinControlPeriodS ||
        cfg.control_period_s > detail::kMaxControlPeriodS) {
      t.fail("control_period_s", "must be between " + fmt(detail::kMinControlPeriodS) +
                                     " s (10 kHz) and " + fmt(detail::kMaxControlPeriodS) +
                                     " s, got " + fmt(cfg.control_period_s));
    }
    cfg.observer_substep_s = t.number("observer_substep_s", 1e-5, Constraint::kPositive);
    cfg.plant_substep_s = t.number("plant_substep_s", 1e-4, Constraint::kPositive);
    cfg.duration_s = t.number("duration_s", 20.0, Constraint::kPositive);
    if (cfg.duration_s < cfg.control_period_s || cfg.duration_s > kMaxDurationS) {
      t.fail("duration_s", "must be between one control period (" + fmt(cfg.control_period_s) +
                               " s) and " + fmt(kMaxDurationS) + " s, got " + fmt(cfg.duration_s));
    }
    for (const char* key : {"observer_substep_s", "plant_substep_s"}) {
      const double h =
          std::string(key) == "observer_substep_s" ? cfg.observer_substep_s : cfg.plant_substep_s;
      if (h > cfg.control_period_s || !isMultiple(cfg.control_period_s, h) ||
          cfg.control_period_s / h > kMaxSubsteps + 0.5) {
        t.fail(key, "must divide timing.control_period_s (" + fmt(cfg.control_period_s) +
                        ") into a whole number of sub-steps (at most " + fmt(kMaxSubsteps) +
                        "), got " + fmt(h));
      }
    }
    t.finish();
  }
  const Timing timing{cfg.control_period_s, cfg.observer_substep_s, cfg.plant_substep_s};

  {
    MapReader l = top.child("link");
    cfg.delay_master_to_slave_s = l.number("delay_master_to_slave_s", Constraint::kNonNegative);
    cfg.delay_slave_to_master_s = l.number("delay_slave_to_master_s", Constraint::kNonNegative);
    for (const char* key : {"delay_master_to_slave_s", "delay_slave_to_master_s"}) {
      const double d = std::string(key) == "delay_master_to_slave_s" ? cfg.delay_master_to_slave_s
                                                                     : cfg.delay_slave_to_master_s;
      if (d > kMaxDelayS) {
        l.fail(key, "must be at most " + fmt(kMaxDelayS) + " s, got " + fmt(d));
      }
      if (!isMultiple(d, cfg.control_period_s)) {
        l.fail(key, "must be a whole multiple of timing.control_period_s (" +
                        fmt(cfg.control_period_s) + "), got " + fmt(d));
      }
      // The node's buffers are sized by the delays in ticks (kMaxDelayTicks).
      if (d / cfg.control_period_s > kMaxDelayTicks + 0.5) {
        l.fail(key, "must be at most " + fmt(kMaxDelayTicks) + " control periods (" +
                        fmt(kMaxDelayTicks * cfg.control_period_s) + " s at " +
                        fmt(cfg.control_period_s) + " s), got " + fmt(d) + " s (" +
                        fmt(std::round(d / cfg.control_period_s)) + " periods)");
      }
      if (d < cfg.control_period_s) {
        cfg.warnings.push_back(ctx.file + ": link." + key + " = " + fmt(d) +
                               " is below one control period; the run uses one period (" +
                               fmt(cfg.control_period_s) + " s), the least a sample can take");
      }
    }
    cfg.link_jitter_s = l.number("jitter_s", 0.0, Constraint::kNonNegative);
    if (cfg.link_jitter_s > kMaxDelayS) {
      l.fail("jitter_s",
             "must be at most " + fmt(kMaxDelayS) + " s, got " + fmt(cfg.link_jitter_s));
    }
    cfg.link_keep_order = l.boolean("keep_order", true);
    cfg.link_loss_probability = l.number("loss_probability", 0.0, Constraint::kNonNegative);
    if (cfg.link_loss_probability >= 1.0) {
      l.fail("loss_probability", "must be in [0, 1), got " + fmt(cfg.link_loss_probability));
    }
    cfg.link_loss.loss_good = cfg.link_loss_probability;
    readBurstLoss(l, cfg);
    readDelayTrace(l, ctx, cfg);
    // Every sample's delay stays within what the buffers are sized for.
    for (const bool m2s : {true, false}) {
      const double base = m2s ? cfg.delay_master_to_slave_s : cfg.delay_slave_to_master_s;
      const auto& trace = m2s ? cfg.link_trace_master_to_slave_s : cfg.link_trace_slave_to_master_s;
      const double most = base + cfg.link_jitter_s +
                          (trace.empty() ? 0.0 : *std::max_element(trace.begin(), trace.end()));
      if (most > kMaxDelayS || most / cfg.control_period_s > kMaxDelayTicks + 0.5) {
        l.fail(trace.empty() ? "jitter_s" : "delay_trace",
               std::string("the ") + (m2s ? "master -> slave" : "slave -> master") +
                   " delay reaches " + fmt(most) + " s with it, more than " +
                   fmt(std::min(kMaxDelayS, kMaxDelayTicks * cfg.control_period_s)) +
                   " s (the most a link may delay a sample)");
      }
    }
    cfg.link_seed = l.unsignedInteger("seed", 1);
    l.finish();
  }

  if (top.has("safety")) {
    MapReader sf = top.child("safety");
    cfg.safety_watchdog_s = sf.number("watchdog_s", 0.05, Constraint::kPositive);
    cfg.safety_fade_s = sf.number("fade_s", 0.2, Constraint::kPositive);
    cfg.safety_reengage_s = sf.number("reengage_s", 0.5, Constraint::kPositive);
    cfg.safety_device_error_s = sf.number("device_error_s", 0.5, Constraint::kPositive);
    // Each time in [min periods, kMaxSafetyS]: shorter is below what a tick can resolve,
    // longer overflows nothing but disables the safety it stands for (1e300 s watchdog).
    const struct {
      const char* key;
      double value;
      double min_periods;
      const char* periods;
    } times[] = {{"watchdog_s", cfg.safety_watchdog_s, 2.0, "two control periods"},
                 {"fade_s", cfg.safety_fade_s, 1.0, "one control period"},
                 {"reengage_s", cfg.safety_reengage_s, 1.0, "one control period"},
                 {"device_error_s", cfg.safety_device_error_s, 1.0, "one control period"}};
    for (const auto& tm : times) {
      const double min_s = tm.min_periods * cfg.control_period_s;
      if (tm.value < min_s || tm.value > kMaxSafetyS) {
        sf.fail(tm.key, "must be at least " + std::string(tm.periods) + " (" + fmt(min_s) +
                            " s) and at most " + fmt(kMaxSafetyS) + " s, got " + fmt(tm.value));
      }
    }
    sf.finish();
  } else {
    top.allow("safety");
  }

  const std::string scheme =
      top.choice("scheme", {"paper", "passivity", "contact", "wave", "wave_contact"}, "paper");
  {
    cfg.scheme = scheme == "contact"        ? Scheme::kContact
                 : scheme == "passivity"    ? Scheme::kPassivity
                 : scheme == "wave"         ? Scheme::kWave
                 : scheme == "wave_contact" ? Scheme::kWaveContact
                                            : Scheme::kPaper;
  }
  readPassivity(top, cfg);
  MapReader master = top.child("master");
  MapReader slave = top.child("slave");
  cfg.master.axes = cfg.slave.axes = cfg.axes;
  cfg.master.control_period_s = cfg.slave.control_period_s = cfg.control_period_s;

  // Each per-axis block is read once per axis (scalars apply to all axes); the readers reject
  // unknown keys on the first pass.
  std::vector<core::Impedance> m_plant;
  std::vector<core::Impedance> m_desired;
  std::vector<core::Impedance> s_plant;
  std::vector<core::Impedance> s_desired;
  for (std::size_t a = 0; a < axes; ++a) {
    m_plant.push_back(readImpedance(master.child("plant"), a));
    m_desired.push_back(readImpedance(master.child("impedance"), a));
    s_plant.push_back(readImpedance(slave.child("plant"), a));
    s_desired.push_back(readImpedance(slave.child("impedance"), a));
  }

  const std::vector<double> xm0 = master.perAxis("initial_position_m", 0.0);
  const std::vector<double> vm0 = master.perAxis("initial_velocity_m_per_s", 0.0);
  const std::vector<double> xs0 = slave.perAxis("initial_position_m", 0.0);
  const std::vector<double> vs0 = slave.perAxis("initial_velocity_m_per_s", 0.0);
  cfg.master_device = readDevice(master, ctx, true);
  cfg.slave_device = readDevice(slave, ctx, false);
  const bool mujoco_master = cfg.master_device.driver == DeviceConfig::Driver::kMujoco;
  const bool mujoco_slave = cfg.slave_device.driver == DeviceConfig::Driver::kMujoco;
  detail::TaskSpaceModels models;
  models.master_mjcf = readDynamics(master, ctx, cfg.master);
  models.slave_mjcf = readDynamics(slave, ctx, cfg.slave);
  detail::readTaskSpace(top, models, cfg);
  const bool task_space = static_cast<bool>(cfg.slave.task_space.make_kinematics);
  if ((usesContactLaw(cfg.scheme) || usesWaves(cfg.scheme)) && cfg.slave.make_dynamics &&
      !(task_space && cfg.scheme == Scheme::kContact)) {
    top.fail("scheme", scheme + " is not yet available with slave.dynamics (the rigid_body path)");
  }
  if (cfg.master.passivity.tank && (cfg.master.make_dynamics || cfg.slave.make_dynamics)) {
    top.fail("passivity.tank",
             "is implemented on the linear path (no <side>.dynamics): it "
             "renders the per-axis target damper of eq. (18) through the "
             "channel");
  }
  // Side-level command limits (docs/safety.md): |u| <= limit per axis, always finite.
  cfg.master.command_limit_N = commandLimit(master);
  cfg.slave.command_limit_N = commandLimit(slave);

  // A MuJoCo master with a hand needs no force profile; a MuJoCo slave's environment is its
  // model's geoms, so slave.environment would be silently unused there: refused.
  std::vector<YAML::Node> human_nodes;
  if (master.has("human")) {
    human_nodes = detail::perAxisMaps(master, "human");
  } else if (mujoco_master && cfg.master_device.op == DeviceConfig::Operator::kHand) {
    master.allow("human");
    human_nodes.assign(axes, YAML::Load("{profile: constant, force_N: 0}"));
  } else {
    master.get("human");
  }
  std::vector<YAML::Node> env_nodes;
  if (mujoco_slave) {
    if (slave.has("environment")) {
      slave.fail("environment",
                 "not used with device.driver: mujoco (the environment is the model's geoms)");
    }
    slave.allow("environment");
    env_nodes.assign(axes, YAML::Load("{type: free_space}"));
  } else if (slave.has("environment")) {
    env_nodes = detail::perAxisMaps(slave, "environment");
  } else {
    slave.get("environment");
  }

  for (std::size_t a = 0; a < axes; ++a) {
    const std::string suffix = cfg.axes == 1 ? "" : "[" + std::to_string(a) + "]";
    if (mujoco_master && human_nodes[a].IsMap() && human_nodes[a]["profile"].IsScalar() &&
        human_nodes[a]["profile"].Scalar() == "hand") {
      ctx.fail(master.pathOf("human") + suffix + ".profile",
               "hand is for the simulated device; a MuJoCo master's hand is "
               "master.device.operator: hand");
    }
    core::MasterSide::AxisConfig mc;
    mc.observer = readObserver(master.child("observer"), timing, a);
    mc.observer.mass_kg = m_plant[a].mass_kg;
    mc.observer.damping_Ns_per_m = m_plant[a].damping_Ns_per_m;
    mc.observer.stiffness_N_per_m = m_plant[a].stiffness_N_per_m;
    mc.controller.plant = m_plant[a];
    mc.controller.desired = m_desired[a];
    mc.wave = readWave(top, cfg.scheme, a, s_desired[a].damping_Ns_per_m, cfg.control_period_s);
    cfg.master.axis.push_back(mc);

    core::SlaveSide::AxisConfig sc;
    sc.observer = readObserver(slave.child("observer"), timing, a);
    sc.observer.mass_kg = s_plant[a].mass_kg;
    sc.observer.damping_Ns_per_m = s_plant[a].damping_Ns_per_m;
    sc.observer.stiffness_N_per_m = s_plant[a].stiffness_N_per_m;
    MapReader ctl = slave.child("controller");
    sc.controller.slave_plant = s_plant[a];
    sc.controller.slave_desired = s_desired[a];
    sc.controller.master_desired = m_desired[a];
    sc.controller.master_mass_kg = m_plant[a].mass_kg;
    sc.controller.gain_Kg = ctl.perAxis("gain_Kg", Constraint::kPositive)[a];
    sc.controller.boundary_layer_eps = ctl.perAxis("boundary_layer_eps", Constraint::kPositive)[a];
    const double sigma = ctl.perAxis("sigma", 1.0)[a];
    if (sigma != 1.0 && sigma != -1.0) {
      ctl.fail("sigma",
               "must be +1 (passive, default) or -1 (the paper as printed), got " + fmt(sigma));
    }
    sc.controller.sigma = sigma;
    sc.controller.dt_s = cfg.control_period_s;
    ctl.finish();
    sc.controller.contact = readContact(slave, cfg.scheme, a);
    sc.wave = mc.wave;
    sc.controller.master_feed_forward = !usesWaves(cfg.scheme);
    const double relay =
        core::SlidingModeController::relayThreshold(sc.controller.gain_Kg, cfg.control_period_s);
    if (sc.controller.boundary_layer_eps <= relay && (a == 0 || cfg.axes > 1)) {
      cfg.warnings.push_back(
          ctx.file + ": slave.controller.boundary_layer_eps" + suffix + " = " +
          fmt(sc.controller.boundary_layer_eps) + " <= Kg*Ts/2 = " + fmt(relay) +
          ": the boundary layer will act as a relay (the slave command chatters)");
    }
    cfg.slave.axis.push_back(sc);

    cfg.master_plant.push_back(plantSim(m_plant[a], timing, xm0[a], vm0[a]));
    cfg.slave_plant.push_back(plantSim(s_plant[a], timing, xs0[a], vs0[a]));
    cfg.human.push_back(
        readHuman(MapReader(human_nodes[a], master.pathOf("human") + suffix, ctx), a));
    cfg.environment.push_back(
        readEnvironment(MapReader(env_nodes[a], slave.pathOf("environment") + suffix, ctx), a));
  }
  master.finish();
  slave.finish();
  top.finish();
  return cfg;
}

SystemConfig loadFromNode(YAML::Node root, Context& ctx,
                          const std::vector<std::string>& overrides) {
  if (!root.IsDefined() || root.IsNull()) {
    if (overrides.empty()) ctx.fail("", "the file is empty");
    root = YAML::Node(YAML::NodeType::Map);
  }
  if (overrides.size() > detail::kMaxOverrides) {
    throw ConfigError(ctx.file + ": --set: at most " + std::to_string(detail::kMaxOverrides) +
                      " overrides, got " + std::to_string(overrides.size()));
  }
  for (const std::string& o : overrides) detail::applyOverride(root, o, ctx);
  return build(root, ctx);
}

}  // namespace

std::uint32_t SystemConfig::delayMasterToSlaveTicks() const {
  return static_cast<std::uint32_t>(
      std::max(1L, std::lround(delay_master_to_slave_s / control_period_s)));
}

std::uint32_t SystemConfig::delaySlaveToMasterTicks() const {
  return static_cast<std::uint32_t>(
      std::max(1L, std::lround(delay_slave_to_master_s / control_period_s)));
}

std::uint64_t SystemConfig::durationTicks() const {
  return static_cast<std::uint64_t>(std::llround(duration_s / control_period_s));
}

core::SimulationConfig SystemConfig::simulation() const {
  core::SimulationConfig s;
  s.master = master;
  s.slave = slave;
  s.master_plant = master_plant;
  s.slave_plant = slave_plant;
  s.human = human;
  s.environment = environment;
  s.delay_master_to_slave_ticks = delayMasterToSlaveTicks();
  s.delay_slave_to_master_ticks = delaySlaveToMasterTicks();
  s.link_master_to_slave = linkModel(true);
  s.link_slave_to_master = linkModel(false);
  s.ticks = durationTicks();
  auto sensor = [](const DeviceConfig& d) {
    return core::SensorModel::Config{d.encoder_resolution_m, d.noise_stddev_m, d.noise_seed,
                                     d.sample_delay_ticks};
  };
  // A plugin device has no simulation here; teleop_sim runs its side ideal.
  if (master_device.driver == DeviceConfig::Driver::kSimulated) {
    s.master_sensor = sensor(master_device);
    s.master_force_limit_N = master_device.force_limit_N;
  }
  if (slave_device.driver == DeviceConfig::Driver::kSimulated) {
    s.slave_sensor = sensor(slave_device);
    s.slave_force_limit_N = slave_device.force_limit_N;
  }
  return s;
}

namespace {

SystemConfig loadText(const std::string& yaml_text, const std::string& name,
                      const std::vector<std::string>& overrides, const std::string& base_dir,
                      KeyLog* key_log) {
  if (yaml_text.size() > detail::kMaxConfigBytes) {
    throw ConfigError(name + ": the config is " + std::to_string(yaml_text.size()) +
                      " bytes, more than the " + std::to_string(detail::kMaxConfigBytes) +
                      " a config may have");
  }
  Context ctx;
  ctx.file = name;
  ctx.base_dir = base_dir;
  ctx.key_log = key_log;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  try {
    return loadFromNode(root, ctx, overrides);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": " + e.msg);
  }
}

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return dir.empty() ? "/" : dir;
}

}  // namespace

SystemConfig loadConfigFromString(const std::string& yaml_text, const std::string& name,
                                  const std::vector<std::string>& overrides,
                                  const std::string& base_dir) {
  return loadText(yaml_text, name, overrides, base_dir, nullptr);
}

SystemConfig loadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  return loadText(detail::readConfigText(path), path, overrides, directoryOf(path), nullptr);
}

void recordKeys(const std::string& path, KeyLog& log) {
  (void)loadText(detail::readConfigText(path), path, {}, directoryOf(path), &log);
}

}  // namespace teleop::config
