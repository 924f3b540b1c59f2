#include "teleop/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace teleop::config {
namespace {

enum class Constraint { kAny, kPositive, kNonNegative };

// Sanity bounds that keep tick counts and buffers in range.
constexpr double kMaxDelayS = 60.0;
constexpr double kMaxDurationS = 1e6;  // 11.5 days
constexpr double kMaxSubsteps = 100000.0;

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Shared by every reader of one file.
struct Context {
  std::string file;
  std::string base_dir;
  int axes = 1;
  std::set<std::string> overridden;  ///< key paths given with --set, for messages

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    std::string where = path.empty() ? "" : path + ": ";
    const bool from_cli = overridden.count(path) != 0;
    throw ConfigError(file + ": " + where + problem + (from_cli ? " (set with --set)" : ""));
  }
};

/// Reads one YAML map, tracks which keys were used and rejects the rest.
class MapReader {
 public:
  MapReader(YAML::Node node, std::string path, const Context& ctx)
      : node_(std::move(node)), path_(std::move(path)), ctx_(ctx) {
    if (!node_.IsMap()) ctx_.fail(path_, "expected a map of keys");
    // YAML parsers keep the first of two equal keys; a silently ignored value is worse.
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) ctx_.fail(path_, "map keys must be plain names");
      if (!seen.insert(kv.first.Scalar()).second) {
        ctx_.fail(pathOf(kv.first.Scalar()), "duplicate key");
      }
    }
  }

  [[nodiscard]] bool has(const std::string& key) const {
    const YAML::Node n = node_[key];
    return n.IsDefined() && !n.IsNull();
  }

  [[nodiscard]] std::string pathOf(const std::string& key) const { return join(path_, key); }
  [[nodiscard]] const Context& context() const { return ctx_; }

  YAML::Node get(const std::string& key) {
    used_.insert(key);
    const YAML::Node n = node_[key];
    if (!n.IsDefined() || n.IsNull()) ctx_.fail(pathOf(key), "missing required key");
    return n;
  }

  MapReader child(const std::string& key) { return MapReader(get(key), pathOf(key), ctx_); }

  /// Marks an optional key as known when it is absent (so finish() does not need it).
  void allow(const std::string& key) { used_.insert(key); }

  double number(const std::string& key, Constraint c = Constraint::kAny) {
    return toNumber(get(key), pathOf(key), c);
  }
  double number(const std::string& key, double fallback, Constraint c = Constraint::kAny) {
    used_.insert(key);
    return has(key) ? number(key, c) : fallback;
  }

  int integer(const std::string& key) {
    const YAML::Node n = get(key);
    const double v = toNumber(n, pathOf(key), Constraint::kAny);
    if (v != std::floor(v) || std::abs(v) > 1e9) {
      ctx_.fail(pathOf(key), "expected an integer, got " + fmt(v));
    }
    return static_cast<int>(v);
  }

  bool boolean(const std::string& key, bool fallback) {
    used_.insert(key);
    if (!has(key)) return fallback;
    const YAML::Node n = node_[key];
    bool value = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
      ctx_.fail(pathOf(key), "expected true or false, got '" + scalarText(n) + "'");
    }
    return value;
  }

  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& fallback) {
    used_.insert(key);
    if (!has(key)) return fallback;
    const YAML::Node n = node_[key];
    const std::string v = n.IsScalar() ? n.Scalar() : std::string();
    for (const std::string& a : allowed) {
      if (v == a) return v;
    }
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    ctx_.fail(pathOf(key), "expected one of " + list + ", got '" + scalarText(n) + "'");
  }

  /// A scalar (the same for every axis) or a list of exactly `axes` numbers.
  std::vector<double> perAxis(const std::string& key, Constraint c = Constraint::kAny) {
    return perAxisOf(get(key), pathOf(key), c);
  }
  std::vector<double> perAxis(const std::string& key, double fallback,
                              Constraint c = Constraint::kAny) {
    used_.insert(key);
    if (!has(key)) return std::vector<double>(static_cast<std::size_t>(ctx_.axes), fallback);
    return perAxis(key, c);
  }

  /// Rejects keys nobody asked for (typos would otherwise be silently ignored).
  void finish() const {
    for (const auto& kv : node_) {
      const std::string& key = kv.first.Scalar();
      if (used_.count(key) == 0) ctx_.fail(pathOf(key), "unknown key");
    }
  }

  static std::string scalarText(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "nothing";
  }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    ctx_.fail(pathOf(key), problem);
  }

 private:
  double toNumber(const YAML::Node& n, const std::string& path, Constraint c) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) {
      ctx_.fail(path, "expected a number, got '" + scalarText(n) + "'");
    }
    if (!std::isfinite(v)) ctx_.fail(path, "must be finite, got " + n.Scalar());
    if (c == Constraint::kPositive && !(v > 0.0)) ctx_.fail(path, "must be > 0, got " + fmt(v));
    if (c == Constraint::kNonNegative && !(v >= 0.0)) {
      ctx_.fail(path, "must be >= 0, got " + fmt(v));
    }
    return v;
  }

  std::vector<double> perAxisOf(const YAML::Node& n, const std::string& path, Constraint c) const {
    const auto axes = static_cast<std::size_t>(ctx_.axes);
    if (n.IsSequence()) {
      if (n.size() != axes) {
        ctx_.fail(path, "expected a number or a list of " + std::to_string(axes) +
                            " numbers (one per axis), got a list of " + std::to_string(n.size()));
      }
      std::vector<double> out;
      for (std::size_t i = 0; i < axes; ++i) {
        out.push_back(toNumber(n[i], path + "[" + std::to_string(i) + "]", c));
      }
      return out;
    }
    return std::vector<double>(axes, toNumber(n, path, c));
  }

  YAML::Node node_;
  std::string path_;
  const Context& ctx_;
  std::set<std::string> used_;
};

/// A per-axis block: one map for every axis, or a list of one map per axis.
std::vector<YAML::Node> perAxisMaps(MapReader& parent, const std::string& key) {
  const YAML::Node n = parent.get(key);
  const auto axes = static_cast<std::size_t>(parent.context().axes);
  if (n.IsSequence()) {
    if (n.size() != axes) {
      parent.fail(key, "expected a map or a list of " + std::to_string(axes) +
                           " maps (one per axis), got a list of " + std::to_string(n.size()));
    }
    std::vector<YAML::Node> out;
    for (std::size_t i = 0; i < axes; ++i) out.push_back(n[i]);
    return out;
  }
  return std::vector<YAML::Node>(axes, n);
}

core::Impedance readImpedance(MapReader r, std::size_t axis) {
  core::Impedance imp;
  imp.mass_kg = r.perAxis("mass_kg", Constraint::kPositive)[axis];
  imp.damping_Ns_per_m = r.perAxis("damping_Ns_per_m", Constraint::kNonNegative)[axis];
  imp.stiffness_N_per_m = r.perAxis("stiffness_N_per_m", Constraint::kNonNegative)[axis];
  r.finish();
  return imp;
}

bool isMultiple(double value, double unit) {
  const double ratio = value / unit;
  return std::abs(ratio - std::round(ratio)) <= 1e-9 * std::max(1.0, ratio);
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

std::vector<std::pair<double, double>> readForceTable(const std::string& file,
                                                      const std::string& key_path,
                                                      const Context& ctx) {
  const std::string path =
      (!file.empty() && file.front() == '/') ? file : ctx.base_dir + "/" + file;
  std::ifstream in(path);
  if (!in) ctx.fail(key_path, "cannot open force table '" + path + "'");
  std::vector<std::pair<double, double>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    const std::string a = line.substr(0, comma);
    const std::string b = comma == std::string::npos ? "" : line.substr(comma + 1);
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double t = std::strtod(a.c_str(), &end_a);
    const double f = std::strtod(b.c_str(), &end_b);
    const bool ok = comma != std::string::npos && end_a != a.c_str() && *end_a == '\0' &&
                    end_b != b.c_str() && *end_b == '\0';
    if (!ok) {
      if (rows.empty() && line_no == 1) continue;  // a header line such as "t,F"
      ctx.fail(key_path, "force table '" + path + "' line " + std::to_string(line_no) +
                             ": expected 'time_s,force_N'");
    }
    if (!std::isfinite(t) || !std::isfinite(f)) {
      ctx.fail(key_path,
               "force table '" + path + "' line " + std::to_string(line_no) + ": non-finite value");
    }
    if (!rows.empty() && !(t > rows.back().first)) {
      ctx.fail(key_path, "force table '" + path + "' line " + std::to_string(line_no) +
                             ": times must be strictly increasing");
    }
    rows.emplace_back(t, f);
  }
  if (rows.empty()) ctx.fail(key_path, "force table '" + path + "' has no rows");
  return rows;
}

core::HumanForce::Config readHuman(MapReader r, std::size_t axis) {
  using P = core::HumanForce::Profile;
  core::HumanForce::Config h;
  const std::string profile =
      r.choice("profile", {"constant", "sine", "step", "chirp", "table"}, "");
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
  } else {
    h.profile = P::kTable;
    const YAML::Node f = r.get("file");
    if (!f.IsScalar()) r.fail("file", "expected a file name");
    for (const auto& [t, force] : readForceTable(f.Scalar(), r.pathOf("file"), r.context())) {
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

DeviceConfig readDevice(MapReader& side, const Context& ctx) {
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
  const std::string driver = r.choice("driver", {"simulated", "plugin"}, "simulated");
  if (driver == "plugin") {
    d.driver = DeviceConfig::Driver::kPlugin;
    const YAML::Node lib = r.get("library");
    if (!lib.IsScalar() || lib.Scalar().empty()) r.fail("library", "expected a file name");
    d.library = lib.Scalar().front() == '/' ? lib.Scalar() : ctx.base_dir + "/" + lib.Scalar();
    if (r.has("params")) {
      const YAML::Node params = r.get("params");
      if (!params.IsMap()) r.fail("params", "expected a map of names to values");
      for (const auto& kv : params) {
        if (!kv.first.IsScalar() || !kv.second.IsScalar()) {
          r.fail("params", "names and values must be plain scalars");
        }
        d.params.emplace_back(kv.first.Scalar(), kv.second.Scalar());
      }
    } else {
      r.allow("params");
    }
  } else {
    d.encoder_resolution_m = r.perAxis("encoder_resolution_m", 0.0, Constraint::kNonNegative);
    d.noise_stddev_m = r.perAxis("noise_stddev_m", 0.0, Constraint::kNonNegative);
    const double seed = r.number("noise_seed", 1.0, Constraint::kNonNegative);
    if (seed != std::floor(seed) || seed > 9.007199254740992e15) {
      r.fail("noise_seed", "expected a non-negative integer, got " + fmt(seed));
    }
    d.noise_seed = static_cast<std::uint64_t>(seed);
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

core::PlantSimulator::Config plantSim(const core::Impedance& plant, const Timing& t, double x0,
                                      double v0) {
  core::PlantSimulator::Config p;
  p.plant = plant;
  p.substep_s = t.plant_h_s;
  p.substeps_per_period = static_cast<int>(std::lround(t.period_s / t.plant_h_s));
  p.initial = {x0, v0};
  return p;
}

/// Applies one "a.b.c=value" to the document, creating maps on the way.
void applyOverride(YAML::Node& root, const std::string& text, Context& ctx) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(ctx.file + ": --set: expected key.path=value, got '" + text + "'");
  }
  const std::string key_path = text.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(ctx.file + ": --set " + key_path + ": cannot parse value: " + e.msg);
  }
  std::vector<std::string> parts;
  std::stringstream ss(key_path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) {
      throw ConfigError(ctx.file + ": --set: empty key in '" + key_path + "'");
    }
    parts.push_back(part);
  }
  // Walk with fresh handles (yaml-cpp's Node assignment writes through, so never reassign).
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
      throw ConfigError(ctx.file + ": --set " + key_path + ": '" + parts[i] + "' is not a map");
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
  ctx.overridden.insert(key_path);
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

  {
    MapReader t = top.child("timing");
    cfg.control_period_s = t.number("control_period_s", Constraint::kPositive);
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
          cfg.control_period_s / h > kMaxSubsteps) {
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
    const double seed = l.number("seed", 1.0, Constraint::kNonNegative);
    if (seed != std::floor(seed) || seed > 9.007199254740992e15) {
      l.fail("seed", "expected a non-negative integer, got " + fmt(seed));
    }
    cfg.link_seed = static_cast<std::uint64_t>(seed);
    l.finish();
  }

  if (top.has("safety")) {
    MapReader sf = top.child("safety");
    cfg.safety_watchdog_s = sf.number("watchdog_s", 0.05, Constraint::kPositive);
    cfg.safety_fade_s = sf.number("fade_s", 0.2, Constraint::kPositive);
    cfg.safety_reengage_s = sf.number("reengage_s", 0.5, Constraint::kPositive);
    cfg.safety_device_error_s = sf.number("device_error_s", 0.5, Constraint::kPositive);
    if (cfg.safety_device_error_s < cfg.control_period_s) {
      sf.fail("device_error_s", "must be at least one control period (" +
                                    fmt(cfg.control_period_s) + " s), got " +
                                    fmt(cfg.safety_device_error_s));
    }
    if (cfg.safety_watchdog_s < 2.0 * cfg.control_period_s) {
      sf.fail("watchdog_s", "must be at least two control periods (" +
                                fmt(2.0 * cfg.control_period_s) + " s), got " +
                                fmt(cfg.safety_watchdog_s));
    }
    sf.finish();
  } else {
    top.allow("safety");
  }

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
  cfg.master_device = readDevice(master, ctx);
  cfg.slave_device = readDevice(slave, ctx);
  // Side-level command limits (docs/safety.md): |u| <= limit per axis, 0 = unlimited.
  cfg.master.command_limit_N = master.perAxis("command_limit_N", 0.0, Constraint::kNonNegative);
  cfg.slave.command_limit_N = slave.perAxis("command_limit_N", 0.0, Constraint::kNonNegative);

  std::vector<YAML::Node> human_nodes;
  if (master.has("human")) {
    human_nodes = perAxisMaps(master, "human");
  } else {
    master.get("human");
  }
  std::vector<YAML::Node> env_nodes;
  if (slave.has("environment")) {
    env_nodes = perAxisMaps(slave, "environment");
  } else {
    slave.get("environment");
  }

  for (std::size_t a = 0; a < axes; ++a) {
    const std::string suffix = cfg.axes == 1 ? "" : "[" + std::to_string(a) + "]";
    core::MasterSide::AxisConfig mc;
    mc.observer = readObserver(master.child("observer"), timing, a);
    mc.observer.mass_kg = m_plant[a].mass_kg;
    mc.observer.damping_Ns_per_m = m_plant[a].damping_Ns_per_m;
    mc.observer.stiffness_N_per_m = m_plant[a].stiffness_N_per_m;
    mc.controller.plant = m_plant[a];
    mc.controller.desired = m_desired[a];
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
  for (const std::string& o : overrides) applyOverride(root, o, ctx);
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

SystemConfig loadConfigFromString(const std::string& yaml_text, const std::string& name,
                                  const std::vector<std::string>& overrides,
                                  const std::string& base_dir) {
  Context ctx;
  ctx.file = name;
  ctx.base_dir = base_dir;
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

SystemConfig loadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return loadConfigFromString(buffer.str(), path, overrides, dir.empty() ? "/" : dir);
}

}  // namespace teleop::config
